#!/usr/bin/env bash
# Builds the documentation and checks it; what scripts/test.sh runs (ctest
# docs.*), with warnings as errors throughout:
#   1. the generated reference pages (apps, config keys, messages) must equal
#      what scripts/gen_docs.py makes from the code (--update rewrites them);
#   2. the MkDocs site, mkdocs build --strict, into BUILD/site/;
#   3. the C++ API reference, Doxygen (Doxyfile, WARN_AS_ERROR), into
#      BUILD/site/api/;
#   4. every link and referenced file exists inside the repository
#      (scripts/check_docs.py);
#   5. every public function of the C++ API documents each parameter with
#      @param and its result with @returns (scripts/check_api_docs.py, on
#      Doxygen's XML in a temporary folder).
# Both Doxygen runs read the public headers CMake generates into BUILD too.
# Usage: scripts/docs.sh [--update] [--results OUT] [BUILD]
#   --update        rewrite the generated reference pages instead of checking them
#   --results OUT   first rewrite docs/results/, docs/img/ and README.md's table
#                   from the main job's output OUT (scripts/main.sh: out/paper)
# BUILD defaults to build/ (it must hold the built apps).
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
mode=--check
results=""
build="$repo/build"
while (($#)); do
  case "$1" in
    --update) mode=""; shift ;;
    --results) results="$2"; shift 2 ;;
    -*) echo "docs: unknown option $1" >&2; exit 2 ;;
    *) build="$(cd "$1" && pwd)"; shift ;;
  esac
done
py="$repo/.venv/bin/python"
[[ -x "$repo/.venv/bin/mkdocs" ]] || { echo "docs: .venv/bin/mkdocs is missing: run scripts/setup.sh" >&2; exit 1; }
command -v doxygen >/dev/null || { echo "docs: doxygen is missing: run scripts/setup.sh" >&2; exit 1; }
cd "$repo"
if [[ -n "$results" ]]; then
  "$py" scripts/gen_docs.py results --out "$results"
fi
# shellcheck disable=SC2086
"$py" scripts/gen_docs.py reference --build "$build" $mode
"$repo/.venv/bin/mkdocs" build --strict --quiet --site-dir "$build/site"
rm -rf "$build/doxygen"
log="$build/doxygen.log"
# The public headers CMake generates at configure time (cdi/messages/channels.h
# from messages/channels.json), beside the Doxyfile's INPUT.
generated="$build/generated/messages/include"
[[ -f "$generated/cdi/messages/channels.h" ]] ||
  { echo "docs: $generated/cdi/messages/channels.h is missing: configure $build first (scripts/build.sh)" >&2; exit 1; }
if ! { cat Doxyfile; echo "OUTPUT_DIRECTORY = $build/doxygen"
       echo "INPUT += $generated"; echo "STRIP_FROM_PATH += $generated"; echo "STRIP_FROM_INC_PATH += $generated"; } |
     doxygen - >"$log" 2>&1 || [[ -s "$log" ]]; then
  cat "$log" >&2
  echo "docs: doxygen reported the above (Doxyfile: warnings are errors)" >&2
  exit 1
fi
cp -r "$build/doxygen/html" "$build/site/api"
"$py" scripts/check_docs.py
"$py" scripts/check_api_docs.py --generated "$generated"
echo "docs: site and API reference in $build/site (index.html, api/index.html)"
