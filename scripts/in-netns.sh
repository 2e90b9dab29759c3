#!/usr/bin/env bash
# Runs a command inside a private network namespace in which only loopback
# exists: lo up, multicast on, 239.0.0.0/8 routed to lo. LCM's UDP multicast
# then never leaves this namespace (CONTRIBUTING.md). Root uses `unshare --net`;
# anyone else `unshare -rn` (a user namespace with a mapped root).
set -euo pipefail
if [[ "${CDI_IN_NETNS:-}" != "1" ]]; then
  if [[ $(id -u) -eq 0 ]]; then flags=(--net); else flags=(-r --net); fi
  exec env CDI_IN_NETNS=1 unshare "${flags[@]}" -- "$0" "$@"
fi
ip link set lo up
ip link set lo multicast on
ip route add 239.0.0.0/8 dev lo 2>/dev/null || true
exec "$@"
