#!/usr/bin/env bash
# The style and type checks, what scripts/test.sh runs as its stage `lint`:
# ruff check (ruff.toml: pycodestyle, pyflakes, import order, pyupgrade,
# bugbear, absolute imports) and ruff format --check (ruff.toml: the format)
# over every Python file of the repository, mypy
# (mypy.ini: every function typed, every body checked) over the same files,
# and clang-format (.clang-format) over every C++ file the repository tracks.
# ruff and mypy come pinned from scripts/requirements.txt into .venv,
# clang-format from Debian (scripts/setup.sh). Exits non-zero on any finding;
# prints its wall time. `.venv/bin/ruff format` and `clang-format -i FILE` fix
# a file's format.
# Usage: scripts/lint.sh
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="$repo/.venv"
for tool in ruff mypy; do
  [[ -x "$venv/bin/$tool" ]] || { echo "lint: .venv/bin/$tool is missing: run scripts/setup.sh" >&2; exit 1; }
done
command -v clang-format >/dev/null || { echo "lint: clang-format is missing: run scripts/setup.sh" >&2; exit 1; }
cd "$repo"
start=$(date +%s%N)
status=0
"$venv/bin/ruff" check --quiet . || status=1
# The files not in ruff.toml's format, one line each; ruff's own words for anything
# else (a syntax error, a bad ruff.toml).
if ! "$venv/bin/ruff" format --check --quiet --output-format concise . >/tmp/cdi-ruff-format.$$ 2>&1; then
  sed -e 's/^\([^:]*\):[0-9]*:[0-9]*: unformatted: .*/lint: not in ruff.toml format (.venv\/bin\/ruff format FILE): \1/' \
    -e '/^lint: not in/!s/^/lint: ruff format: /' /tmp/cdi-ruff-format.$$ >&2
  status=1
fi
rm -f /tmp/cdi-ruff-format.$$
"$venv/bin/mypy" || status=1
# The C++ files: those git tracks, or, outside a git checkout (a source
# tarball), every .h and .cc but the build folders and the venv.
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  mapfile -t cxx < <(git ls-files '*.h' '*.cc')
else
  mapfile -t cxx < <(find . \( -path ./.venv -o -path './build*' \) -prune -o \( -name '*.h' -o -name '*.cc' \) -print)
fi
if ((${#cxx[@]} == 0)); then
  # With no file clang-format would read standard input and check nothing.
  echo "lint: no C++ file found under $repo (expected the tracked .h and .cc files)" >&2
  status=1
elif ! clang-format --dry-run -Werror "${cxx[@]}" 2>/tmp/cdi-clang-format.$$; then
  if grep -q '^[^:]*:[0-9]*:[0-9]*: error' /tmp/cdi-clang-format.$$; then
    grep -o '^[^:]*:[0-9]*:[0-9]*: error' /tmp/cdi-clang-format.$$ | cut -d: -f1 | sort -u |
      sed 's/^/lint: not in .clang-format style (clang-format -i): /' >&2
  else  # clang-format itself failed (a missing file, a bad .clang-format): its own words
    sed 's/^/lint: clang-format: /' /tmp/cdi-clang-format.$$ >&2
  fi
  status=1
fi
rm -f /tmp/cdi-clang-format.$$
elapsed=$(( ($(date +%s%N) - start) / 1000000 ))
echo "lint: ruff check + ruff format + mypy + clang-format: $((elapsed / 1000)).$(printf '%03d' $((elapsed % 1000))) s," \
  "$([[ $status == 0 ]] && echo "no findings" || echo "FINDINGS above")"
exit "$status"
