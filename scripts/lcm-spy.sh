#!/usr/bin/env bash
# Starts lcm-spy with cdi's Java message types on its class path, so every
# cdi channel decodes. Needs a display. Extra arguments go to lcm-spy
# (e.g. --lcm-url=...).
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
jar="$repo/build/lcmtypes/cdi_lcmtypes.jar"
[[ -f "$jar" ]] || { echo "lcm-spy.sh: $jar missing; run scripts/build.sh" >&2; exit 1; }
CLASSPATH="$jar${CLASSPATH:+:$CLASSPATH}" exec "$repo/.venv/bin/lcm-spy" "$@"
