#!/usr/bin/env bash
# The test command: installs what is missing, builds, runs the whole ctest
# suite inside a private loopback-only network namespace, then the fuzz
# targets (scripts/fuzz.sh) and the unit tests under sanitizers (scripts/asan.sh).
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$repo/scripts/build.sh"
cd "$repo/build"
"$repo/scripts/in-netns.sh" ctest --output-on-failure -j 2 --timeout 600 "$@"
# Every parser fuzzed for a fixed number of executions under ASan + UBSan
# (build-fuzz/; CDI_SKIP_FUZZ=1 leaves it out).
[[ "${CDI_SKIP_FUZZ:-0}" == 1 ]] || "$repo/scripts/fuzz.sh"
# The unit tests once more under ASan + UBSan (build-asan/; CDI_SKIP_ASAN=1
# leaves it out).
[[ "${CDI_SKIP_ASAN:-0}" == 1 ]] || "$repo/scripts/asan.sh"
