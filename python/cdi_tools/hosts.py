"""Separate hosts on one machine (docs/guides/hosts.md): one network namespace per
host, each with a veth joined to a bridge, as machines on one LAN would be.

    control namespace (the launcher, the bridge br0, 10.77.0.254)
      ├── veth0 ── host 0: eth0 10.77.0.1
      ├── veth1 ── host 1: eth0 10.77.0.2   ...

Every host routes 239.0.0.0/8 to its eth0; the bridge floods multicast
(snooping off), so an LCM datagram with ttl=1 reaches every host and never
a router. The namespace the run was started in is not changed: the launcher
joins the LAN by opening its own LCM sockets inside the control namespace
(setns for the calling thread only). Needs root (CAP_SYS_ADMIN, as the tests
run). Everything made is removed by close(), also after a failure.
"""

import contextlib
import ctypes
import os
import re
import subprocess
from collections.abc import Iterator, Sequence

CLONE_NEWNET = 0x40000000
SUBNET = "10.77.0"
_libc = ctypes.CDLL(None, use_errno=True)


def _ip(*args: str) -> str:
    r = subprocess.run(["ip"] + list(args), capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"ip {' '.join(args)}: {r.stderr.strip()}")
    return r.stdout


def lan_url(url: str) -> str:
    """`url` with ttl=1: datagrams cross the bridge, never a router."""
    if "ttl=" in url:
        return re.sub(r"ttl=\d+", "ttl=1", url)
    return url + ("&" if "?" in url else "?") + "ttl=1"


class Lan:
    """`count` hosts plus the control namespace; host(i) is a namespace name."""

    def __init__(self, count: int, tag: str | None = None) -> None:
        if count < 1:
            raise ValueError(f"--hosts {count}: expected at least 1")
        self.tag = tag or f"cdi{os.getpid() % 100000}"
        self.control = f"{self.tag}c"
        self.hosts = [f"{self.tag}h{i}" for i in range(count)]
        self.made: list[str] = []
        try:
            self._make()
        except Exception:
            self.close()
            raise

    def _make(self) -> None:
        c = self.control
        _ip("netns", "add", c)
        self.made.append(c)
        _ip("-n", c, "link", "set", "lo", "up")
        _ip("-n", c, "link", "add", "br0", "type", "bridge", "mcast_snooping", "0")
        _ip("-n", c, "addr", "add", f"{SUBNET}.254/24", "dev", "br0")
        _ip("-n", c, "link", "set", "br0", "up")
        _ip("-n", c, "route", "add", "239.0.0.0/8", "dev", "br0")
        for i, h in enumerate(self.hosts):
            _ip("netns", "add", h)
            self.made.append(h)
            _ip("-n", c, "link", "add", f"veth{i}", "type", "veth", "peer", "name", "eth0", "netns", h)
            _ip("-n", c, "link", "set", f"veth{i}", "master", "br0", "up")
            _ip("-n", h, "link", "set", "lo", "up")
            _ip("-n", h, "addr", "add", f"{SUBNET}.{i + 1}/24", "dev", "eth0")
            _ip("-n", h, "link", "set", "eth0", "up")
            _ip("-n", h, "route", "add", "239.0.0.0/8", "dev", "eth0")

    def wrap(self, host: int, argv: Sequence[str]) -> list[str]:
        """argv run on host `host` (index)."""
        return ["ip", "netns", "exec", self.hosts[host]] + list(argv)

    @contextlib.contextmanager
    def in_control(self) -> Iterator[None]:
        """Sockets made inside this block live on the LAN (control namespace)."""
        own = os.open("/proc/thread-self/ns/net", os.O_RDONLY)
        target = os.open(f"/run/netns/{self.control}", os.O_RDONLY)
        try:
            if _libc.setns(target, CLONE_NEWNET) != 0:
                raise OSError(ctypes.get_errno(), f"setns into {self.control}")
            yield
        finally:
            _libc.setns(own, CLONE_NEWNET)
            os.close(own)
            os.close(target)

    def udp_receive_buffer_drops(self) -> int | None:
        """RcvbufErrors summed over the hosts' namespaces."""
        total = 0
        for h in self.hosts:
            out = subprocess.run(
                ["ip", "netns", "exec", h, "cat", "/proc/net/snmp"], capture_output=True, text=True
            ).stdout
            rows = [line.split() for line in out.splitlines() if line.startswith("Udp:")]
            if len(rows) < 2:
                return None
            total += int(dict(zip(rows[0][1:], rows[1][1:]))["RcvbufErrors"])
        return total

    def close(self) -> None:
        for ns in reversed(self.made):
            subprocess.run(["ip", "netns", "del", ns], capture_output=True)
        self.made = []
