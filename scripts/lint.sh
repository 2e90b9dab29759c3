#!/usr/bin/env bash
# The Python checks, what scripts/test.sh runs as its stage `lint`: ruff
# (ruff.toml: pycodestyle, pyflakes, import order, pyupgrade, bugbear,
# absolute imports) over every Python file of the repository, and mypy
# (mypy.ini: every function typed, every body checked) over the
# same files. Both come pinned from scripts/requirements.txt into .venv
# (scripts/setup.sh). Exits non-zero on any finding; prints its wall time.
# Usage: scripts/lint.sh
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="$repo/.venv"
for tool in ruff mypy; do
  [[ -x "$venv/bin/$tool" ]] || { echo "lint: .venv/bin/$tool is missing: run scripts/setup.sh" >&2; exit 1; }
done
cd "$repo"
start=$(date +%s%N)
status=0
"$venv/bin/ruff" check --quiet . || status=1
"$venv/bin/mypy" || status=1
elapsed=$(( ($(date +%s%N) - start) / 1000000 ))
echo "lint: ruff check + mypy: $((elapsed / 1000)).$(printf '%03d' $((elapsed % 1000))) s, $([[ $status == 0 ]] && echo "no findings" || echo "FINDINGS above")"
exit "$status"
