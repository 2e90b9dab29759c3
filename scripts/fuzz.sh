#!/usr/bin/env bash
# Builds the libFuzzer targets (test/fuzz/) in the sanitized build that
# scripts/asan.sh shares (scripts/sanitized.sh: clang, AddressSanitizer +
# UndefinedBehaviorSanitizer, build-san/) and runs each for a fixed number of
# executions from its seed corpus (test/fuzz/corpus/<target>/; new inputs go
# to build-san/corpus/, never into the repository; a crashing input is saved
# in build-san/). Two targets run at a time (one per core).
#   scripts/fuzz.sh           what CI runs: CDI_FUZZ_RUNS (default 5·10⁴)
#                             executions per target
#   scripts/fuzz.sh --long    the long run: 10⁷ executions per target (hours;
#                             CDI_FUZZ_MAX_S defaults to 6 h there)
# Inputs are at most 8 KiB (-max_len), above the largest seed (a robot YAML
# of 5.5 KiB), so that no seed is cut short.
# Bounded: an input that runs over 20 s or 2 GB is a failure, and so is a
# target that has not done its executions in CDI_FUZZ_MAX_S (default 600 s).
# Exits non-zero on any crash, leak, hang or sanitizer report.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
runs="${CDI_FUZZ_RUNS:-50000}"
max_s="${CDI_FUZZ_MAX_S:-600}"
if [[ "${1:-}" == --long ]]; then
  runs="${CDI_FUZZ_RUNS:-10000000}"
  max_s="${CDI_FUZZ_MAX_S:-21600}"
elif (($#)); then
  echo "fuzz: unknown argument '$1' (expected --long or nothing)" >&2
  exit 2
fi
build="$repo/build-san"
max_len=8192
too_long=$(find "$repo/test/fuzz/corpus" -type f -size +"$max_len"c)
if [[ -n "$too_long" ]]; then
  echo "fuzz: seeds longer than -max_len=$max_len bytes would be cut short: $too_long" >&2
  exit 2
fi
targets=(lcm_decode yaml_configs fault_plan log_check urdf csv_import)
CDI_SAN_COMPILER=clang "$repo/scripts/sanitized.sh" "${targets[@]/#/fuzz_}"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# fuzz_one TARGET [RUNS [SEED]]: runs it RUNS times (default $runs) from libFuzzer seed SEED (default 1),
# checks its count; prints one line. Two parts of one target (two seeds) share its corpus folder.
fuzz_one() {
  local t="$1" runs="${2:-$runs}" seed="${3:-1}" start=$SECONDS done_runs log
  log="$build/fuzz_$t$([[ "${3:-1}" == 1 ]] || echo "-$seed").log"
  mkdir -p "$build/corpus/$t"
  if ! "$build/test/fuzz/fuzz_$t" -runs="$runs" -seed="$seed" -max_len="$max_len" -close_fd_mask=3 \
      -timeout=20 -rss_limit_mb=2048 -max_total_time="$max_s" -artifact_prefix="$build/" -print_final_stats=1 \
      "$build/corpus/$t" "$repo/test/fuzz/corpus/$t" 2>"$log"; then
    echo "fuzz: fuzz_$t FAILED ($log):" >&2
    tail -40 "$log" >&2
    return 1
  fi
  done_runs=$(grep -m1 'stat::number_of_executed_units' "$log" | awk '{print $2}')
  if ((done_runs < runs)); then
    echo "fuzz: fuzz_$t: $done_runs of $runs executions in the ${max_s} s bound: FAILED (too slow)" >&2
    return 1
  fi
  echo "fuzz: fuzz_$t (seed $seed): $done_runs executions, no crash, leak or sanitizer report ($((SECONDS - start)) s)"
}
# Two lanes of about equal length. yaml_configs, whose sweep files and robot
# YAMLs read URDFs and whole configurations per input, is the slowest per
# input, csv_import next: one lane runs csv_import, then 2/5 of
# yaml_configs' executions (seed 1); the other the four quick targets, then
# the other 3/5 (seed 2); together $runs.
yaml_first=$((runs * 2 / 5))
pids=()
( fuzz_one csv_import || exit 1; fuzz_one yaml_configs "$yaml_first" 1 ) & pids+=($!)
( for t in urdf fault_plan log_check lcm_decode; do fuzz_one "$t" || exit 1; done
  fuzz_one yaml_configs $((runs - yaml_first)) 2 ) & pids+=($!)
status=0
for p in "${pids[@]}"; do wait "$p" || status=1; done
exit "$status"
