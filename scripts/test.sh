#!/usr/bin/env bash
# The test command: installs what is missing, builds, checks the style and
# types (scripts/lint.sh: ruff, mypy, clang-format), runs the whole ctest
# suite inside a private loopback-only network namespace, then the fuzz
# targets (scripts/fuzz.sh) and the unit tests under sanitizers
# (scripts/asan.sh). Prints the wall time of each stage.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
times=()
stage() {  # stage NAME COMMAND...: runs it and records its wall time
  local name="$1" start=$SECONDS
  shift
  "$@"
  times+=("$name $((SECONDS - start)) s")
  echo "test.sh: $name: $((SECONDS - start)) s"
}
stage build "$repo/scripts/build.sh"
stage lint "$repo/scripts/lint.sh"  # after build: build.sh's set-up makes .venv with ruff and mypy
cd "$repo/build"
stage ctest "$repo/scripts/in-netns.sh" ctest --output-on-failure -j 2 --timeout 600 "$@"
# Every parser fuzzed for a fixed number of executions under ASan + UBSan
# (build-san/, shared with the next stage; CDI_SKIP_FUZZ=1 leaves it out).
[[ "${CDI_SKIP_FUZZ:-0}" == 1 ]] || stage fuzz "$repo/scripts/fuzz.sh"
# The unit tests once more under ASan + UBSan (build-san/; CDI_SKIP_ASAN=1
# leaves it out).
[[ "${CDI_SKIP_ASAN:-0}" == 1 ]] || stage asan "$repo/scripts/asan.sh"
echo "test.sh: stage times: ${times[*]}"
