#!/usr/bin/env bash
# The main job:
#  1. the quick detection sweep (cdi-run sweep, config/sweeps/quick.yaml, in
#     process on all cores) into $1/sweep: report.md, summary.json, rows.csv,
#     plots, and the table at 1 false alarm per hour beside the limit;
#  2. the robots' quick sweep (config/sweeps/robots_quick.yaml: Panda and UR5,
#     rigid and flexible) into $1/robots, and the robots report $1/robots.md:
#     every detector at 1 false alarm per hour on each robot beside the
#     planar arms;
#  3. the paper benchmark (cdi-run paper): {rigid, flexible} arm x {case A,
#     case B} x {ideal, realistic sensors}, every observer side by side, as
#     separate processes over LCM recorded by lcm-logger, and the obstacle
#     with each reaction strategy and with each detector under realistic
#     sensors; writes results.json, report.md (its fair comparison quotes the
#     sweep's equal-rate table beside the limit), PNG plots and the logs to $1
#     (default out/paper) and prints the detection table.
# Installs and builds what it needs first; runs inside a private
# loopback-only network namespace.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${1:-$repo/out/paper}"
"$repo/scripts/build.sh"
cd "$repo"
exec "$repo/scripts/in-netns.sh" bash -c '
  set -e
  "$1/.venv/bin/python" "$1/apps/cdi-run/cdi-run" sweep --sweep "$1/config/sweeps/quick.yaml" --out "$2/sweep"
  "$1/.venv/bin/python" "$1/apps/cdi-run/cdi-run" sweep --sweep "$1/config/sweeps/robots_quick.yaml" --out "$2/robots"
  "$1/.venv/bin/python" -m cdi_tools.robots_report --planar "$2/sweep" --robots "$2/robots" --out "$2/robots.md"
  "$1/.venv/bin/python" "$1/apps/cdi-run/cdi-run" paper --out "$2"
' main "$repo" "$out"
