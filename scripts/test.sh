#!/usr/bin/env bash
# The test command: installs what is missing, builds, and runs the whole ctest
# suite inside a private loopback-only network namespace.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$repo/scripts/build.sh"
cd "$repo/build"
"$repo/scripts/in-netns.sh" ctest --output-on-failure -j 2 --timeout 600 "$@"
