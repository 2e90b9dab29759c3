#!/usr/bin/env bash
# Builds the libFuzzer targets (test/fuzz/) with clang under AddressSanitizer
# and UndefinedBehaviorSanitizer in build-fuzz/, and runs each for a fixed
# number of executions (CDI_FUZZ_RUNS, default 100000) from its seed corpus
# (test/fuzz/corpus/<target>/; new inputs go to build-fuzz/corpus/, never
# into the repository; a crashing input is saved in build-fuzz/). Bounded:
# an input that runs over 20 s or 2 GB is a failure, and a target that has
# not done its executions in CDI_FUZZ_MAX_S (default 600 s) fails too. Exits non-zero on any crash, leak, hang or
# sanitizer report.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
runs="${CDI_FUZZ_RUNS:-100000}"
max_s="${CDI_FUZZ_MAX_S:-600}"
build="$repo/build-fuzz"
command -v clang++ >/dev/null || { echo "fuzz: clang++ missing (scripts/setup.sh installs clang)" >&2; exit 1; }
site="$("$repo/.venv/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')"
san="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fsanitize=fuzzer-no-link -fno-omit-frame-pointer -g -O1"
cmake -S "$repo" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_C_FLAGS="$san" -DCMAKE_CXX_FLAGS="$san" \
  -DCMAKE_C_FLAGS_RELWITHDEBINFO="-DNDEBUG" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-DNDEBUG" \
  -DCDI_FUZZ=ON -DCDI_BUILD_BENCHMARKS=OFF -DCDI_STRICT_WARNINGS=OFF \
  -DCMAKE_PREFIX_PATH="$site;$site/cmeel.prefix" -DCDI_VENV="$repo/.venv" >/dev/null
# Only the fuzz targets and what they link are built (not the tests).
targets=(lcm_decode yaml_configs fault_plan log_check csv_import)
cmake --build "$build" -j "$(nproc)" --target "${targets[@]/#/fuzz_}"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
for t in "${targets[@]}"; do
  mkdir -p "$build/corpus/$t"
  start=$(date +%s)
  "$build/test/fuzz/fuzz_$t" -runs="$runs" -seed=1 -max_len=4096 -close_fd_mask=3 \
    -timeout=20 -rss_limit_mb=2048 -max_total_time="$max_s" -artifact_prefix="$build/" -print_final_stats=1 \
    "$build/corpus/$t" "$repo/test/fuzz/corpus/$t" 2>"$build/fuzz_$t.log" ||
    { echo "fuzz: fuzz_$t FAILED (build-fuzz/fuzz_$t.log):" >&2; tail -40 "$build/fuzz_$t.log" >&2; exit 1; }
  done_runs=$(grep -m1 'stat::number_of_executed_units' "$build/fuzz_$t.log" | awk '{print $2}')
  if ((done_runs < runs)); then
    echo "fuzz: fuzz_$t: $done_runs of $runs executions in the ${max_s} s bound: FAILED (too slow)" >&2
    exit 1
  fi
  echo "fuzz: fuzz_$t: $done_runs executions, no crash, leak or sanitizer report ($(($(date +%s) - start)) s)"
done
