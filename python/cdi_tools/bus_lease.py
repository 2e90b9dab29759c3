"""A bus of one run's own: the LCM ports a cdi-run run holds exclusively
while it lasts (docs/reference/safety.md, "Runs isolated from each other").

lcm-logger records every datagram on its port, and Linux hands a multicast
datagram to every socket bound to its port whatever group it joined: two
runs on one port would record each other. So each run's ports (the URL's
port + the offsets of the traffic classes it uses, messages/channels.json)
are held with one lock file per port (flock, released by the kernel when
the launcher ends, however it ends) in a runtime folder, per network
namespace. Without an explicit URL a run takes the first block of ports
from the default one on that no run holds and no socket is bound to; an
explicit URL that another run holds is refused.
"""

import contextlib
import errno
import fcntl
import os
import re
import stat
import tempfile
from dataclasses import dataclass

from cdi_tools import paths

# Blocks of ports tried from the default port on: as many concurrent runs per namespace.
MAX_BLOCKS = 64


class BusInUse(RuntimeError):
    """An explicit URL's port is held by another run, or no block is free."""


def runtime_dir() -> str:
    """Where the lock files are: $CDI_RUNTIME_DIR, else $XDG_RUNTIME_DIR/cdi, else <tmp>/cdi-<uid>; made 0700.
    @throws BusInUse when the folder is not a directory of this user's alone (a folder another user made
        first in a shared /tmp could hold every lock, or plant links among them)"""
    d = os.environ.get("CDI_RUNTIME_DIR") or (
        os.path.join(os.environ["XDG_RUNTIME_DIR"], "cdi")
        if os.environ.get("XDG_RUNTIME_DIR")
        else os.path.join(tempfile.gettempdir(), f"cdi-{os.geteuid()}")
    )
    os.makedirs(d, mode=0o700, exist_ok=True)
    st = os.lstat(d)
    if not stat.S_ISDIR(st.st_mode) or st.st_uid != os.geteuid() or st.st_mode & 0o077:
        raise BusInUse(
            f"{d}: the run's lock folder is not a directory of this user's alone (owner {st.st_uid}, mode "
            f"{stat.S_IMODE(st.st_mode):04o}): expected a 0700 directory of user {os.geteuid()} "
            "(set CDI_RUNTIME_DIR to one)"
        )
    return d


def _namespace() -> str:
    """The network namespace's id (ports are per namespace)."""
    try:
        return str(os.stat("/proc/self/ns/net").st_ino)
    except OSError:
        return "host"


def url_port(url: str) -> int | None:
    """The port of a udpm:// URL (7667 when it names none), None for another provider."""
    m = re.match(r"udpm://([^:?]+)(?::(\d+))?(\?.*)?$", url)
    return (int(m.group(2) or 7667)) if m else None


def bound_udp_ports() -> set[int]:
    """The UDP ports a socket is bound to in this namespace (/proc/net/udp, udp6)."""
    ports: set[int] = set()
    for table in ("/proc/net/udp", "/proc/net/udp6"):
        with contextlib.suppress(OSError):
            with open(table) as f:
                for line in list(f)[1:]:
                    fields = line.split()
                    if len(fields) > 1 and ":" in fields[1]:
                        ports.add(int(fields[1].rsplit(":", 1)[1], 16))
    return ports


@dataclass(frozen=True)
class Holder:
    """Who holds a port: what its lock file says."""

    port: int
    text: str  # "pid N, log PATH"


class BusLease:
    """The ports of one run, held until close() (or the process's end)."""

    def __init__(self, url: str, ports: list[int], fds: list[int]) -> None:
        self.url = url
        self.ports = ports
        self._fds = fds

    def close(self) -> None:
        for fd in self._fds:
            with contextlib.suppress(OSError):
                os.close(fd)  # closing the descriptor releases its flock
        self._fds = []


def _lock_ports(ports: list[int], owner: str) -> tuple[list[int] | None, Holder | None]:
    """(descriptors holding every port, None) or (None, the holder of the first port held elsewhere)."""
    d, ns = runtime_dir(), _namespace()
    fds: list[int] = []
    for port in ports:
        path = os.path.join(d, f"lcm-{ns}-{port}.lock")
        # No link is followed and nothing but a regular file of this user's is written.
        fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC | os.O_NOFOLLOW | os.O_NONBLOCK, 0o600)
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode) or st.st_uid != os.geteuid():
            os.close(fd)
            for f in fds:
                os.close(f)
            raise BusInUse(f"{path}: not a lock file of this user's (owner {st.st_uid}): expected a regular file")
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as e:
            if e.errno not in (errno.EWOULDBLOCK, errno.EAGAIN):
                raise
            text = os.pread(fd, 4096, 0).decode(errors="replace").strip() or "another run"
            os.close(fd)
            for f in fds:
                os.close(f)
            return None, Holder(port, text)
        os.ftruncate(fd, 0)
        os.pwrite(fd, owner.encode(), 0)
        fds.append(fd)
    return fds, None


def lease(url: str | None, offsets: list[int], log_path: str) -> BusLease:
    """The bus of a run that writes `log_path`, its traffic on the URL's port + each of `offsets`.
    @param url the user's URL, or None: a free block of ports from the default URL's on
    @throws BusInUse naming the URL, the port and its holder when an explicit URL is held by another run,
        or when no block of MAX_BLOCKS is free"""
    owner = f"pid {os.getpid()}, log {os.path.abspath(log_path)}\n"
    if url is not None:
        port = url_port(url)
        if port is None:
            return BusLease(url, [], [])  # not multicast: nothing shared on the host to hold
        ports = [port + o for o in offsets]
        fds, holder = _lock_ports(ports, owner)
        if fds is None:
            assert holder is not None
            raise BusInUse(
                f"--lcm-url {url}: port {holder.port} is held by another cdi run ({holder.text}); two runs on one "
                "bus would record each other's datagrams in their logs: expected a URL of this run's own, or no "
                "--lcm-url (each run then takes a block of ports of its own)"
            )
        return BusLease(url, ports, fds)
    default = paths.default_lcm_url()
    base = url_port(default)
    assert base is not None
    block = max(offsets) + 1
    bound = bound_udp_ports()
    for k in range(MAX_BLOCKS):
        ports = [base + k * block + o for o in offsets]
        if any(p in bound for p in ports):
            continue  # a process outside cdi-run (an lcm-spy, a hand-started cdi process) listens there
        fds, _ = _lock_ports(ports, owner)
        if fds is not None:
            return BusLease(paths.default_lcm_url(base + k * block), ports, fds)
    raise BusInUse(
        f"no free block of {block} LCM ports among the {MAX_BLOCKS} from {base} on (each held by a run or bound "
        "by another process); expected a run to end, or an explicit --lcm-url"
    )
