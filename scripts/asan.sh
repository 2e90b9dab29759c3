#!/usr/bin/env bash
# The unit tests once more under AddressSanitizer and UndefinedBehaviorSanitizer
# (gcc, build-asan/): every unit test executable is built with the sanitizers
# and run by ctest (label "unit"); any report fails the run. Arguments go to
# ctest (e.g. -E 'Calibration' to leave the slowest out).
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$repo/build-asan"
site="$("$repo/.venv/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')"
san="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
cmake -S "$repo" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_FLAGS="$san" -DCMAKE_CXX_FLAGS="$san" -DCMAKE_EXE_LINKER_FLAGS="$san" \
  -DCDI_BUILD_BENCHMARKS=OFF -DCDI_STRICT_WARNINGS=OFF -DCMAKE_PREFIX_PATH="$site" -DCDI_VENV="$repo/.venv" \
  >/dev/null  # warnings: the main build enforces them (the sanitizers make gcc warn inside Simbody headers)
tests=(common_test model_test faults_test messages_test observer_test plant_test reaction_test reference_test
       sim_test sweep_test)
cmake --build "$build" -j "$(nproc)" --target "${tests[@]}"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
cd "$build"
ctest -L unit --output-on-failure -j "$(nproc)" --timeout 1800 "$@"
