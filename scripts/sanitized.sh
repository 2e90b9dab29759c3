#!/usr/bin/env bash
# The sanitized build that scripts/asan.sh and scripts/fuzz.sh share:
# configures build-san/ (clang, AddressSanitizer + UndefinedBehaviorSanitizer,
# libFuzzer's coverage instrumentation, -O1 -g, CDI_FUZZ=ON, no benchmarks)
# and builds the targets named on the command line, so the libraries are
# compiled once for both the unit tests and the fuzz targets.
# CDI_SAN_COMPILER=gcc builds the unit tests with gcc instead, in
# build-san-gcc/ (no fuzz targets: libFuzzer is clang's).
# Usage: scripts/sanitized.sh TARGET...
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
compiler="${CDI_SAN_COMPILER:-clang}"
site="$("$repo/.venv/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')"
san="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g -O1"
case "$compiler" in
  clang)
    command -v clang++ >/dev/null || { echo "sanitized: clang++ missing (scripts/setup.sh installs clang)" >&2; exit 1; }
    build="$repo/build-san"
    cc=(-DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DCDI_FUZZ=ON)
    san="$san -fsanitize=fuzzer-no-link" ;;
  gcc)
    build="$repo/build-san-gcc"
    cc=(-DCMAKE_C_COMPILER=gcc -DCMAKE_CXX_COMPILER=g++ -DCDI_FUZZ=OFF) ;;
  *) echo "sanitized: CDI_SAN_COMPILER is '$compiler': expected clang or gcc" >&2; exit 2 ;;
esac
# Warnings are the main build's job (the sanitizers make gcc warn inside
# Simbody headers).
cmake -S "$repo" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo "${cc[@]}" \
  -DCMAKE_C_FLAGS="$san" -DCMAKE_CXX_FLAGS="$san" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DCMAKE_C_FLAGS_RELWITHDEBINFO="-DNDEBUG" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-DNDEBUG" \
  -DCDI_BUILD_BENCHMARKS=OFF -DCDI_STRICT_WARNINGS=OFF \
  -DCMAKE_PREFIX_PATH="$site;$site/cmeel.prefix" -DCDI_VENV="$repo/.venv" >/dev/null
cmake --build "$build" -j "$(nproc)" --target "$@"
