#!/usr/bin/env bash
# clang-tidy over every C++ source of the project in build/'s compile database,
# with the checks of .clang-tidy (the ones the code's NOLINT comments name);
# any finding fails. Two files at a time. Not part of scripts/test.sh (about
# 2.5 min on 2 cores); run it after a change that adds or removes a NOLINT.
#   scripts/tidy.sh [BUILD]     BUILD defaults to build/
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$repo/build}"
tidy="$(command -v clang-tidy-14 || command -v clang-tidy || true)"
if [[ -z "$tidy" ]]; then
  echo "tidy: clang-tidy not found: apt-get install clang-tidy-14" >&2
  exit 2
fi
[[ -f "$build/compile_commands.json" ]] || { echo "tidy: no $build/compile_commands.json (scripts/build.sh)" >&2; exit 2; }
"$repo/.venv/bin/python" - "$build" "$repo" <<'PY' | xargs -0 -P2 -n8 "$tidy" -p "$build" --quiet
import json, sys
build, repo = sys.argv[1], sys.argv[2]
files = sorted({e["file"] for e in json.load(open(f"{build}/compile_commands.json"))
                if e["file"].startswith(repo + "/") and not e["file"].startswith(build)})
sys.stdout.write("\0".join(files))
PY
echo "tidy: no findings"
