#!/usr/bin/env bash
# Installs dependencies (scripts/setup.sh), configures and builds cdi into
# build/ (Release, strict warnings as errors). Extra arguments go to CMake.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$repo/scripts/setup.sh"
site="$("$repo/.venv/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')"
cmake -S "$repo" -B "$repo/build" -G Ninja \
  -DCMAKE_BUILD_TYPE=Release -DCDI_STRICT_WARNINGS=ON \
  -DCMAKE_PREFIX_PATH="$site;$site/cmeel.prefix" -DCDI_VENV="$repo/.venv" "$@" >/dev/null
cmake --build "$repo/build" -j "$(nproc)"
