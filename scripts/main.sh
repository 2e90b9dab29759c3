#!/usr/bin/env bash
# The main job. For now (foundation issue): the closed-loop run of the
# Simbody plant and the tracking controller as separate processes over LCM,
# in lockstep, for both arms, recorded with lcm-logger, with a summary.
# Installs and builds what it needs first. Runs inside a private loopback
# network namespace so no traffic leaves this process tree.
# Output directory: $1 (default out/).
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${1:-$repo/out}"
"$repo/scripts/build.sh"
cd "$repo"
exec "$repo/scripts/in-netns.sh" "$repo/.venv/bin/python" "$repo/apps/cdi-run/cdi-run" \
  closed-loop --arm both --scenario config/scenarios/paper_case_a.yaml --out "$out"
