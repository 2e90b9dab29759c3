#!/usr/bin/env bash
# The main job: the paper benchmark (cdi-run paper). {rigid, flexible} arm x
# {case A, case B} x {ideal, realistic sensors}, every observer side by side,
# as separate processes over LCM recorded by lcm-logger; writes results.json,
# report.md, PNG plots and the logs to $1 (default out/paper) and prints the
# detection table. Installs and builds what it needs first; runs inside a
# private loopback-only network namespace. About 3 minutes on 2 cores.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${1:-$repo/out/paper}"
"$repo/scripts/build.sh"
cd "$repo"
exec "$repo/scripts/in-netns.sh" "$repo/.venv/bin/python" "$repo/apps/cdi-run/cdi-run" paper --out "$out"
