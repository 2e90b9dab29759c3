"""Starts cdi processes and lcm-logger on one LCM URL and channel prefix,
waits for each to be ready (handshakes, no sleeps), watches them, stops them.

Readiness: lcm-logger is ready when a probe message published on the bus
shows up in its log file; cdi-plant starts stepping only after its peers
publish HEALTH READY (it does that wait itself). If any process exits
non-zero, the others are stopped (SIGTERM, then SIGKILL after a grace time)
and the run is reported failed; the log written so far stays readable
(lcm-logger flushes every 100 ms and is stopped with SIGINT).
"""

import contextlib
import errno
import json
import os
import shutil
import signal
import struct
import subprocess
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from types import FrameType
from typing import Any, Literal

import lcm

from cdi_tools import atomic, auth, bus_lease, paths
from cdi_tools import hosts as lan_hosts

import cdi

DEFAULT_URL = paths.default_lcm_url()


@dataclass(frozen=True)
class ProcessAuth:
    """What one process's last HEALTH says of the authenticated bus."""

    refused: dict[str, int]  # {cause of auth.HEALTH_FIELDS: datagrams refused for it}, in that order
    accepted_unsigned: int
    alarms: int
    insecure: bool


@dataclass(frozen=True)
class AuthReport:
    """What a run's processes refused, by cause, and whether the bus was insecure (Run.auth_report)."""

    insecure: bool
    key_file: str | None  # the run's key (None when insecure)
    warnings: list[tuple[str, int]]  # (process, alarms) as the alarms rose
    launcher_refused: dict[str, int]  # what the launcher's own verifier refused, by cause
    processes: dict[str, ProcessAuth]  # {cdi process: its last HEALTH's counts}


class ProcessFailed(RuntimeError):
    pass


class Interrupted(RuntimeError):
    """SIGINT/SIGTERM arrived; every started process has been stopped."""


_interrupted = False


def install_interrupt_handler() -> None:
    """Makes Ctrl-C (and SIGTERM) a flag the launcher checks, instead of a
    KeyboardInterrupt that can fire anywhere — even at the first line of the
    clean-up that must stop the child processes."""

    def on_signal(signum: int, frame: FrameType | None) -> None:
        global _interrupted
        _interrupted = True

    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)


# The cdi processes a fault plan applies to (the logger is the stock binary).
CDI_PROCESSES = ("plant", "observer", "reaction")


@dataclass(frozen=True)
class ProcessFault:
    """One process fault of a plan: what the launcher does to a process, and when."""

    process: str  # plant, observer or reaction
    action: str  # stall, kill or restart
    at: float  # the plant's simulated time it applies at [s]
    duration: float  # a stall's length in wall time [s]


@dataclass(frozen=True)
class FaultPlan:
    """A fault plan as cdi-faults reads it."""

    seed: int
    network: list[dict[str, Any]]  # the network faults the processes apply themselves (--faults)
    processes: list[ProcessFault]  # the process faults the launcher applies


def load_fault_plan(path: str) -> FaultPlan:
    """A fault plan, validated by cdi-faults (the C++ reader; errors name
    file, key, value and expectation)."""
    r = subprocess.run([paths.app("cdi-faults"), path], capture_output=True, text=True)
    if r.returncode != 0:
        raise ProcessFailed(r.stderr.strip() or f"cdi-faults {path} failed")
    plan = json.loads(r.stdout)
    return FaultPlan(
        seed=int(plan["seed"]),
        network=list(plan["network"]),
        processes=[
            ProcessFault(
                process=str(f["process"]),
                action=str(f["action"]),
                at=float(f["at"]),
                duration=float(f["duration"]),
            )
            for f in plan["processes"]
        ],
    )


@contextlib.contextmanager
def _nothing() -> Iterator[None]:
    yield


class Run:
    """One distributed run. Use as a context manager; `procs` maps names to
    Popen objects.

    With `faults` (a fault plan file) every cdi process gets --faults (the
    network faults it suffers on receipt), and the launcher applies the
    plan's process faults itself at the plant step they name: stall
    (SIGSTOP, SIGCONT after `duration` s of wall time), kill (SIGKILL), and
    restart (SIGKILL, then the same command again). Exits are then not
    failures: wait() returns every exit code and the caller judges them;
    `fault_events` lists what was applied when."""

    # With hosts=N, process → host index (mod N): 4 hosts give each its own.
    HOST_OF = {"plant": 0, "observer": 1, "reaction": 2, "logger": 3, "attacker": 4}

    def __init__(
        self,
        out_dir: str,
        url: str | None = None,
        prefix: str = "",
        log_name: str = "run.lcm",
        quiet: bool = True,
        faults: str | None = None,
        rate: float = 1000.0,
        traffic: str = "by-need",
        hosts: int = 1,
        placement: str = "loop",
        idle: str = "poll",
        key_file: str | None = None,
        insecure: bool = False,
        permissions: str | None = None,
    ) -> None:
        self.out_dir = out_dir
        make_private_dirs(out_dir)
        # The authenticated bus (auth.py, docs/guides/security.md): a fresh
        # key per run, 0600 beside the log (<log>.key), handed to the
        # processes by path. It is staged under a temporary name and renamed
        # to <log>.key with the log (stop_all): a run that fails keeps the
        # previous log and key as they were.
        # Insecure: no key at all (bare LCM both ways, for third-party tools).
        self.insecure = insecure
        self.log_path = os.path.join(out_dir, log_name)
        self.staged_key: str | None = None
        # The log the run's recording went to (commit): log_path, or failed_log_path after a failure.
        self.recording: str | None = None
        # With an installed key file, the run's keys derive from it and a
        # fresh run id (--run-id): no other run's datagrams authenticate.
        self.key_file: str | None = None
        self.run_id: str | None = None
        try:
            if not insecure:
                self.staged_key = atomic.temporary_path_beside(auth.run_key_path(self.log_path))
                self.key_file, self.run_id = auth.prepare_run_key(self.log_path, self.staged_key, key_file)
        except (auth.KeyFileError, OSError) as e:
            self._remove_staged_key()
            raise ProcessFailed(str(e)) from None
        self.permissions = os.path.abspath(permissions) if permissions else None  # None: the built-in table
        self.keys: auth.KeyRing | None = None
        self.signer: auth.Signer | None = None
        if not insecure:
            assert self.staged_key is not None  # prepare_run_key wrote it
            self.keys = auth.load_key_file(self.staged_key)
            self.signer = auth.Signer(self.keys, "launcher")
        self.verifier = auth.Verifier(self.keys, prefix, insecure=insecure)
        self.health_msgs: dict[str, Any] = {}  # process -> last authenticated cdi.health_t
        self.auth_warnings: list[tuple[str, int]] = []  # (process, alarms) as they rose
        if insecure:
            print(
                "cdi launcher: WARNING: INSECURE MODE: nothing on the bus is signed and the processes accept "
                "unsigned datagrams; anyone on the network can command the arm",
                file=sys.stderr,
            )
        # Placement "loop" (default): the cdi processes on the first CPU, the
        # loggers on the last. A lockstep loop runs one process at a time, and
        # a hop between processes on one CPU is far cheaper than one across
        # CPUs (waking an idle vCPU); cdi-run bench-distributed measures the
        # loop rate per placement.
        # "free": the scheduler decides.
        cpus = sorted(os.sched_getaffinity(0))
        self.loop_cpu = cpus[0] if placement == "loop" and len(cpus) > 1 else None
        # With placement "loop" and idle "poll" every cdi process holds a CPU
        # wake-up latency request of 0 (--cpu-dma-latency 0, as cyclictest
        # does): idle vCPUs poll instead of halting, so a datagram to a
        # logger on the other CPU needs no inter-processor interrupt
        # (cdi-run bench-distributed measures both). The request ends with the
        # processes. Without write access to /dev/cpu_dma_latency it is left
        # out and `idle_polling` says so.
        self.idle_polling = placement == "loop" and idle == "poll" and os.access("/dev/cpu_dma_latency", os.W_OK)
        # Separate hosts: one network namespace each on a bridged LAN
        # (hosts.py), LCM with ttl=1; the launcher's sockets join from the
        # LAN's control namespace.
        # A bus of the run's own (bus_lease.py): its ports are held while
        # the run lasts, so that its loggers record its datagrams alone.
        # Without `url`, a free block of ports from the default URL's on; an
        # explicit `url` another run holds is refused. Separate hosts have
        # namespaces of their own and hold nothing.
        self.lease: bus_lease.BusLease | None = None
        if hosts <= 1:
            try:
                self.lease = bus_lease.lease(
                    url, paths.traffic_classes() if traffic == "by-need" else [0], self.log_path
                )
            except (bus_lease.BusInUse, OSError) as e:
                self._remove_staged_key()
                raise ProcessFailed(str(e)) from None
            url = self.lease.url
        url = url or DEFAULT_URL
        self.lan = lan_hosts.Lan(hosts) if hosts > 1 else None
        if self.lan:
            url = lan_hosts.lan_url(url)
        self.url = url
        self.prefix = prefix
        # lcm-logger writes into RAM while the run lasts (its queue overflowed
        # during disk stalls) and the file is moved to log_path at the end.
        ram = "/dev/shm" if os.path.isdir("/dev/shm") else out_dir
        self.live_log_path = os.path.join(ram, f"cdi-{os.getpid()}-{id(self)}-{log_name}")
        # Traffic by need (channels.h): one bus, one lcm-logger and one live
        # file per traffic class; stop_all merges the files into log_path.
        self.traffic = traffic
        offsets = paths.traffic_classes() if traffic == "by-need" and url.startswith("udpm://") else [0]
        self.class_urls = [paths.class_url(url, o) for o in offsets]
        self.live_parts = [self.live_log_path + (f".{o}" if o else "") for o in offsets]
        self.logger_names = ["logger" + (f".{o}" if o else "") for o in offsets]
        self.procs: dict[str, subprocess.Popen[bytes]] = {}
        self.logger_placement: str | None = None  # set by start_logger
        # Datagrams the kernel dropped because a socket's receive buffer was
        # full, in this network namespace, during the run (set by stop_all).
        self._udp_drops_at_start = self.lan.udp_receive_buffer_drops() if self.lan else udp_receive_buffer_drops()
        self.udp_receive_drops: int | None = None
        self.quiet = quiet
        # The fault plan's own errors (a missing file, a bad key) are no
        # network problem: read it before any bus is opened.
        try:
            self.faults = os.path.abspath(faults) if faults else None
            self.fault_plan = load_fault_plan(self.faults) if self.faults else None
        except ProcessFailed:
            self._release()
            raise
        try:
            with self.lan.in_control() if self.lan else _nothing():
                self._open_buses(url, prefix, traffic, faults, rate)
        except RuntimeError as e:
            self._release()
            raise ProcessFailed(self.multicast_hint(f"LCM cannot open {url} ({e})")) from None

    def _open_buses(self, url: str, prefix: str, traffic: str, faults: str | None, rate: float) -> None:
        self.lc = lcm.LCM(url)
        self.health: dict[str, int] = {}  # process -> last cdi.health_t state
        self.lc.subscribe(prefix + "HEALTH", self._on_health).set_queue_capacity(10000)
        # (the plant step it applies at, the fault), in step order
        self._pending_faults = sorted(
            ((int(round(f.at * rate)), f) for f in (self.fault_plan.processes if self.fault_plan else [])),
            key=lambda x: x[0],
        )
        self._resume: list[tuple[float, str]] = []  # (monotonic time, process) of stalls to end
        self.fault_events: list[dict[str, Any]] = []  # {"process", "action", "step", ...} as applied
        self.argv: dict[str, list[str]] = {}
        self.plant_step = -1
        # True: a non-zero exit is not a failure; wait() returns every code
        # (fault runs and benchmarks judge them).
        self.exits_judged_by_caller = False
        # Publishers on every class (probes for each logger): an LCM that
        # only publishes opens no receive socket.
        self._class_pub = [lcm.LCM(u) for u in self.class_urls]
        self.lc_state = None
        if self._pending_faults:
            self.lc_state = lcm.LCM(paths.channel_url(url, "ARM_STATE", traffic=traffic))
            self.lc_state.subscribe(prefix + "ARM_STATE", self._on_state).set_queue_capacity(100000)

    def _handle(self, ms: int) -> None:
        """lcm handle_timeout; an interrupting signal raises Interrupted."""
        if _interrupted:
            raise Interrupted("interrupted")
        try:
            self.lc.handle_timeout(ms)
            self._lcm_errors = 0
        except OSError:
            # A signal makes the C call fail (EINTR) before the Python-level
            # handler has run; a persistent error is real.
            self._lcm_errors = getattr(self, "_lcm_errors", 0) + 1
            if self._lcm_errors > 3 and not _interrupted:
                raise
        if _interrupted:
            raise Interrupted("interrupted")

    def _on_health(self, channel: str, data: bytes) -> None:
        cause, data = self.verifier.check(channel, data)
        if cause != "accepted":
            return  # counted in self.verifier.counts
        try:
            h = cdi.health_t.decode(data)
        except ValueError:
            return
        self.health[h.process] = h.state
        last = self.health_msgs.get(h.process)
        if h.auth_alarms > (last.auth_alarms if last else 0):
            self.auth_warnings.append((h.process, h.auth_alarms))
            print(
                f"cdi launcher: WARNING: {h.process} refuses a burst of datagrams (alarm {h.auth_alarms}; "
                f"bad MAC {h.rejected_bad_mac}, unsigned {h.rejected_unsigned}, replay {h.rejected_replay}, "
                f"unknown sender {h.rejected_unknown_sender}, not permitted {h.rejected_not_permitted})",
                file=sys.stderr,
            )
        self.health_msgs[h.process] = h

    def _on_state(self, channel: str, data: bytes) -> None:
        if len(data) >= 24:  # fingerprint, utime, then the step (big-endian int64)
            self.plant_step = max(self.plant_step, struct.unpack(">q", data[16:24])[0])

    def _apply_process_faults(self) -> None:
        now = time.monotonic()
        for t, name in [x for x in self._resume if x[0] <= now]:
            self._resume.remove((t, name))
            if self.procs[name].poll() is None:
                os.kill(self.procs[name].pid, signal.SIGCONT)
            self.fault_events.append({"process": name, "action": "continue", "step": self.plant_step})
        while self._pending_faults and self.plant_step >= self._pending_faults[0][0]:
            at_step, f = self._pending_faults.pop(0)
            name, p = f.process, self.procs.get(f.process)
            event = {"process": name, "action": f.action, "step": self.plant_step, "at_step": at_step}
            self.fault_events.append(event)
            if p is None or p.poll() is not None:
                event["skipped"] = "not running"
                continue
            if f.action == "stall":
                os.kill(p.pid, signal.SIGSTOP)
                self._resume.append((now + f.duration, name))
            else:
                os.kill(p.pid, signal.SIGKILL)
                event["exit_code"] = p.wait()
                if f.action == "restart":
                    self._spawn(name, self.argv[name], append=True)
                    event["restarted_wall_s"] = time.monotonic() - now

    def wait_for_safe_state(self, names: Sequence[str], timeout: float = 3.0) -> bool:
        """After a process died: lets the others reach their safe state (each
        publishes HEALTH FAULT or exits) for up to `timeout` seconds."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            live = [n for n in names if n in self.procs and self.procs[n].poll() is None]
            if all(self.health.get(n) == cdi.health_t.FAULT for n in live):
                return True
            self._handle(50)
        return False

    def __enter__(self) -> "Run":
        return self

    def __exit__(self, *exc: object) -> Literal[False]:
        try:
            self.stop_all(failed=exc[0] is not None)
        finally:
            self._release()
        return False

    def _release(self) -> None:
        """Closes the LAN and lets the run's ports go (after its processes
        stopped); a staged key that no commit took is removed."""
        self._remove_staged_key()
        if self.lan:
            self.lan.close()
        if self.lease:
            self.lease.close()

    def _place(self, name: str, argv: Sequence[str]) -> list[str]:
        """argv on the process's host (a namespace of the LAN), or as is."""
        if not self.lan:
            return list(argv)
        role = "logger" if self.is_logger(name) else name
        return self.lan.wrap(self.HOST_OF.get(role, 0) % len(self.lan.hosts), argv)

    def _spawn(
        self, name: str, argv: Sequence[str], append: bool = False, preexec_fn: Callable[[], None] | None = None
    ) -> "subprocess.Popen[bytes]":
        self.argv[name] = list(argv)
        with open(os.path.join(self.out_dir, f"{name}.stderr"), "a" if append else "w") as err:
            self.procs[name] = subprocess.Popen(
                argv, stdout=err if self.quiet else None, stderr=err, start_new_session=True, preexec_fn=preexec_fn
            )
        return self.procs[name]

    def is_logger(self, name: str) -> bool:
        return name in self.logger_names

    def start_logger(self, timeout: float = 10.0, file_size_limit: int | None = None) -> None:
        """Starts lcm-logger (4 MiB receive buffer, flushes every 100 ms,
        writing to RAM), returns once a probe published on the bus is in its
        file, and places its threads (see place_logger_threads) so that its
        30-message subscription queue cannot overflow. `file_size_limit`
        [bytes] stands in for a full disk (tests)."""
        for p in self.live_parts:  # log_path itself is replaced only when the run's log is whole (commit_log)
            if os.path.exists(p):
                os.remove(p)
        limit: Callable[[], None] | None = None
        if file_size_limit is not None:  # a full disk, for tests: writes past it fail (SIGXFSZ)
            import resource

            def limit_file_size(size: int = file_size_limit) -> None:
                resource.setrlimit(resource.RLIMIT_FSIZE, (size, size))

            limit = limit_file_size
        for name, url, part in zip(self.logger_names, self.class_urls, self.live_parts):
            if "recv_buf_size" not in url:
                url += ("&" if "?" in url else "?") + "recv_buf_size=4194304"
            self._spawn(
                name,
                self._place(
                    name, [paths.lcm_tool("lcm-logger"), "-f", "--flush-interval=100", f"--lcm-url={url}", part]
                ),
                preexec_fn=limit,
            )
        if not self._probe("cdi-launcher-start", timeout):
            raise ProcessFailed(self.multicast_hint(f"lcm-logger recorded nothing within {timeout:.0f} s"))
        placements = {place_logger_threads(self.procs[n].pid) for n in self.logger_names}
        self.logger_placement = placements.pop() if len(placements) == 1 else "; ".join(sorted(placements))
        if self.logger_placement != "co-located":
            print(
                f"cdi launcher: WARNING: lcm-logger threads not placed ({self.logger_placement}); "
                "it may lose messages under load",
                file=sys.stderr,
            )

    def drain_logger(self, timeout: float = 10.0) -> None:
        """Returns once everything published before this call is on disk: a
        marker published after it must appear in the log (LCM delivers in order
        from one publisher host over loopback)."""
        if not self._probe(f"cdi-launcher-end-{os.getpid()}-{time.monotonic_ns()}", timeout):
            raise ProcessFailed(f"lcm-logger did not record the end marker within {timeout:.0f} s")

    def _probe(self, tag: str, timeout: float) -> bool:
        probe = cdi.health_t()
        probe.process = "launcher"
        probe.state = cdi.health_t.STARTING
        probe.fault_text = tag
        needle = tag.encode()
        deadline = time.monotonic() + timeout
        waiting = list(range(len(self.logger_names)))  # every class's logger must have it
        while time.monotonic() < deadline:
            for i in waiting:
                name = self.logger_names[i]
                if self.procs[name].poll() is not None:
                    raise ProcessFailed(f"lcm-logger exited: {self.stderr_tail(name)}")
                probe.utime = int(time.time() * 1e6)
                channel = self.prefix + "HEALTH"
                self._class_pub[i].publish(channel, self._seal(channel, probe.encode()))
            self._handle(50)  # 50 ms slices
            for i in list(waiting):
                part = self.live_parts[i]
                if os.path.exists(part):
                    with open(part, "rb") as f:
                        f.seek(max(0, os.path.getsize(part) - 65536))
                        if needle in f.read():
                            waiting.remove(i)
            if not waiting:
                return True
        return False

    def publish_operator(self, action: int) -> None:
        """Publishes a signed OPERATOR command (cdi.operator_command_t action) as the operator."""
        m = cdi.operator_command_t()
        m.utime = int(time.time() * 1e6)
        m.action = action
        channel = self.prefix + "OPERATOR"
        self._class_pub[0].publish(channel, self._seal(channel, m.encode()))

    def _seal(self, channel: str, encoded: bytes) -> bytes:
        """Signed as the launcher, or bare in insecure mode."""
        return self.signer.sign(channel, encoded) if self.signer else encoded

    def auth_report(self) -> AuthReport:
        """What the run's processes refused, by cause (their last HEALTH), and
        whether the bus was insecure: for the run's report."""
        return AuthReport(
            insecure=self.insecure,
            key_file=self.key_file,
            warnings=list(self.auth_warnings),
            launcher_refused=dict(self.verifier.counts),
            processes={
                p: ProcessAuth(
                    refused={c: getattr(h, f) for c, f in auth.HEALTH_FIELDS.items()},
                    accepted_unsigned=h.accepted_unsigned,
                    alarms=h.auth_alarms,
                    insecure=h.insecure,
                )
                for p, h in self.health_msgs.items()
                if p in CDI_PROCESSES
            },
        )

    def multicast_hint(self, what: str) -> str:
        return (
            f"{what}: LCM multicast on {self.url} is not routed to this host's own sockets. "
            "Route multicast over loopback (as root): `ip link set lo multicast on && "
            "ip route add 239.0.0.0/8 dev lo`, or run inside scripts/in-netns.sh, "
            "which makes a private namespace with exactly that."
        )

    def start(self, name: str, argv: Sequence[str]) -> "subprocess.Popen[bytes]":
        extra = ["--faults", self.faults] if self.faults and name in CDI_PROCESSES else []
        if name in CDI_PROCESSES:
            if self.insecure:
                extra += ["--traffic", self.traffic, "--insecure"]
            else:
                assert self.key_file is not None  # __init__: prepare_run_key made it
                extra += ["--traffic", self.traffic, "--key-file", self.key_file]
            extra += ["--permissions", self.permissions] if self.permissions else []
            extra += ["--run-id", self.run_id] if self.run_id else []
            if self.loop_cpu is not None and "--cpu" not in argv:
                extra += ["--cpu", str(self.loop_cpu)]
            if self.idle_polling and "--cpu-dma-latency" not in argv:
                extra += ["--cpu-dma-latency", "0"]
        return self._spawn(
            name, self._place(name, list(argv) + ["--lcm-url", self.url, "--prefix", self.prefix] + extra)
        )

    def check_alive(self) -> None:
        for name, p in self.procs.items():
            rc = p.poll()
            if rc is not None and rc != 0 and not self.is_logger(name):
                raise ProcessFailed(f"{name} exited with code {rc}: {self.stderr_tail(name)}")

    def stderr_tail(self, name: str) -> str:
        try:
            with open(os.path.join(self.out_dir, f"{name}.stderr")) as f:
                return f.read()[-2000:].strip()
        except OSError:
            return ""

    def wait(
        self, names: Sequence[str], timeout: float = 600.0, progress: Callable[[], None] | None = None
    ) -> dict[str, int]:
        """Waits for the named processes to exit. If any process exits
        non-zero, the others get up to 3 s to reach their safe state, then
        everything is stopped and ProcessFailed raised. Returns {name: code}."""
        deadline = time.monotonic() + timeout
        codes: dict[str, int] = {}
        judged_by_caller = self.exits_judged_by_caller or (
            self.fault_plan is not None and bool(self.fault_plan.processes)
        )
        while len(codes) < len(names):
            if judged_by_caller:
                self._apply_process_faults()
            for name, p in self.procs.items():
                rc = p.poll()
                if rc is None:
                    continue
                if self.is_logger(name):
                    # A recorder that stopped (a full disk, a killed logger)
                    # makes the run fail loudly; what it wrote stays readable.
                    self.stop_all(failed=True)
                    raise ProcessFailed(
                        f"lcm-logger exited with code {rc} during the run; the log so far is "
                        f"{self.failed_log_path}: {self.stderr_tail(name)}"
                    )
                if name in names:
                    codes[name] = rc
                if judged_by_caller:
                    continue
                if rc != 0:
                    others = [n for n in self.procs if n != name and not self.is_logger(n)]
                    safe = self.wait_for_safe_state(others)
                    self.stop_all(failed=True)
                    raise ProcessFailed(
                        f"{name} exited with code {rc}"
                        f"{'' if safe else ' (others not confirmed safe)'}: "
                        f"{self.stderr_tail(name)}"
                    )
            if time.monotonic() > deadline:
                self.stop_all(failed=True)
                raise ProcessFailed(f"timeout after {timeout:.0f} s waiting for {names}")
            if progress:
                progress()
            if judged_by_caller:
                self._handle(5)
                while self.lc_state is not None and self.lc_state.handle_timeout(0) > 0:
                    pass  # drain: the plant's step triggers process faults
            else:
                self._handle(50)
        return codes

    def stop_all(self, grace: float = 3.0, failed: bool = False) -> None:
        """SIGINT the logger (it flushes and closes the file), SIGTERM the
        rest, SIGKILL whatever is left after `grace` seconds, then commit the
        log and its key (commit). `failed`: the run failed, so its recording
        goes to failed_log_path and the previous log and key stay as they were."""
        for name, p in self.procs.items():
            if p.poll() is None:
                try:
                    os.killpg(p.pid, signal.SIGINT if self.is_logger(name) else signal.SIGTERM)
                except ProcessLookupError:
                    pass
        deadline = time.monotonic() + grace
        for p in self.procs.values():
            try:
                p.wait(timeout=max(0.0, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()
        self.commit(failed)
        now = self.lan.udp_receive_buffer_drops() if self.lan else udp_receive_buffer_drops()
        if now is not None and self._udp_drops_at_start is not None:
            self.udp_receive_drops = now - self._udp_drops_at_start

    @property
    def failed_log_path(self) -> str:
        """Where a failed run's recording goes: <log stem>.failed<ext> beside the log."""
        stem, ext = os.path.splitext(self.log_path)
        return f"{stem}.failed{ext}"

    def _remove_staged_key(self) -> None:
        if self.staged_key:
            with contextlib.suppress(FileNotFoundError):
                os.remove(self.staged_key)

    def commit(self, failed: bool = False) -> None:
        """Commits the recording (commit_log) and its staged key, once: to
        log_path and <log>.key after a run that ended as its caller meant, to
        failed_log_path (and its .key) after a failure, so that a failed run
        never replaces a previous result. An insecure run's log replaces a
        previous key beside it too (an unsigned log has none)."""
        parts = [p for p in self.live_parts if os.path.exists(p)]
        if not parts:
            self._remove_staged_key()
            return
        out = self.failed_log_path if failed else self.log_path
        commit_log(parts, out)
        self.recording = out
        key_path = auth.run_key_path(out)
        if self.staged_key and os.path.exists(self.staged_key):
            atomic.commit_temporary(self.staged_key, key_path, tool="cdi-run")
            if self.key_file == self.staged_key:
                self.key_file = key_path
        elif self.insecure and os.path.lexists(key_path):
            os.remove(key_path)  # a previous run's: not this log's
        if failed:
            print(f"cdi launcher: the failed run's recording is kept in {out}", file=sys.stderr)


def _umask() -> int:
    """The process's umask, read without changing it (/proc/self/status)."""
    with contextlib.suppress(OSError, ValueError):
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    return 0o022


def make_private_dirs(path: str) -> None:
    """Makes `path` and its missing parents writable by their owner only
    (the umask's bits and group and other write removed): the run's key goes
    there, and a key file is refused in a folder others may write to
    (auth.load_key_file, as OpenSSH refuses one), so a group-writable umask
    (002) must not make the run refuse its own key. A folder that exists
    already is left as it is."""
    missing = []
    p = os.path.abspath(path)
    while not os.path.isdir(p):
        missing.append(p)
        p = os.path.dirname(p)
    umask = _umask()
    for d in reversed(missing):
        with contextlib.suppress(FileExistsError):
            os.mkdir(d)
        os.chmod(d, 0o777 & ~umask & ~0o022)


def commit_log(parts: Sequence[str], out: str, tool: str = "cdi-run") -> None:
    """Writes the live files of a run (one per traffic class, in RAM) to the
    run's log `out` through the one atomic writer (atomic.open_atomic: an
    existing log is replaced whole, with a notice, or not at all), then
    removes them. Several parts are merged first (merge_logs), beside them.
    @throws atomic.OutputError naming `out`, the reason and where the
        recording is kept (the live files stay)"""
    source = parts[0]
    try:
        if len(parts) > 1:
            source = atomic.temporary_path_beside(parts[0])
            try:
                merge_logs(parts, source)
            except OSError as e:
                raise atomic.OutputError(e.errno, f"{out}: merging the live files: {e.strerror}") from None
        with atomic.open_atomic(out, "wb", tool=tool) as f, open(source, "rb") as src:
            shutil.copyfileobj(src, f, 1 << 20)
    except OSError as e:
        if source != parts[0]:
            with contextlib.suppress(OSError):
                os.remove(source)
        what = e.strerror if isinstance(e, atomic.OutputError) else f"{out}: write: {e.strerror or e}"
        raise atomic.OutputError(e.errno, f"{what}; the recording is kept in {', '.join(parts)}") from None
    for path in set(parts) | {source}:
        with contextlib.suppress(FileNotFoundError):
            os.remove(path)


LCM_EVENT_HEADER_BYTES = 4 + 8 + 8 + 4 + 4


def merge_logs(parts: Sequence[str], out: str) -> None:
    """Merges lcm-logger files (one per traffic class) into one log, in
    receive-time order (ties: class order, then each file's own order), with
    the events renumbered; the parts' whole events only (a truncated tail is
    left out, as LCM's reader leaves it).
    @throws OSError naming `out` when the merged file is not whole: LCM's
        writer does not report a failed final flush (a full RAM disk), so the
        file's size is checked against the events written"""
    events: list[tuple[int, int, int, str, bytes]] = []
    for i, path in enumerate(parts):
        log = lcm.EventLog(path, "r")
        events.extend((ev.timestamp, i, n, ev.channel, ev.data) for n, ev in enumerate(log))
        log.close()
    events.sort(key=lambda e: e[:3])
    w = lcm.EventLog(out, "w", overwrite=True)
    for t, _, _, channel, data in events:
        w.write_event(t, channel, data)
    w.close()
    # An event is its 28-byte header (sync word, number, timestamp, the two
    # lengths), the channel and the data.
    expected = sum(LCM_EVENT_HEADER_BYTES + len(e[3].encode()) + len(e[4]) for e in events)
    size = os.path.getsize(out)
    if size != expected:
        raise OSError(
            errno.EIO,
            f"{out}: merged log is {size} bytes of the {expected} its {len(events)} events take "
            "(the disk is full or failing)",
        )


def udp_receive_buffer_drops() -> int | None:
    """The kernel's count of UDP datagrams dropped for a full socket receive
    buffer (RcvbufErrors in /proc/net/snmp) in this network namespace, or
    None where it cannot be read. Every LCM process's socket receives every
    packet on the port, so any drop here may be a lost message."""
    try:
        with open("/proc/net/snmp") as f:
            rows = [line.split() for line in f if line.startswith("Udp:")]
        return int(dict(zip(rows[0][1:], rows[1][1:]))["RcvbufErrors"])
    except (OSError, IndexError, KeyError, ValueError):
        return None


LOGGER_CPU_PRIORITY = 10  # SCHED_FIFO priority of lcm-logger's dispatching thread


def place_logger_threads(pid: int) -> str:
    """Makes a running lcm-logger keep every message; returns "co-located" or
    why it could not.

    lcm-logger (statically linked, no option for it) has three threads: the
    main thread dispatches messages to its handler, LCM's UDP reader thread
    receives packets and queues them for the main thread, and a writer thread
    writes the file. The reader refuses a message when 30 are queued
    unhandled. On a shared VM one vCPU is stalled for 20-60 ms every few
    seconds; if that stalls the main thread while the reader runs on the other
    vCPU, the queue fills and messages are dropped silently (measured: 0-7.6 %
    of a flat-out lockstep run under load).

    The fix changes scheduling only, not lcm-logger:
    - all three threads are pinned to one CPU, so a stall stops the reader
      too and the kernel socket buffer (4 MiB) holds what arrives meanwhile;
    - the main thread runs SCHED_FIFO one level above the reader and the
      writer, so each message the reader queues preempts it at once and is
      handled before the next is read: the queue stays at about one message;
    - the reader and writer are SCHED_FIFO too, so busy cdi processes on
      that CPU cannot starve the reader until the socket buffer overflows
      (seen once when the reader was left at normal priority). None of the
      three ever spins: each blocks when it has nothing to do.
    Measured: 0 lost in 10 of 10 flat-out runs of 20 000 steps with two busy
    loops competing (unplaced: 0-7.6 % lost); test_closed_loop asserts it.
    Needs CAP_SYS_NICE (root, as the tests run)."""
    try:
        cpu = max(os.sched_getaffinity(0))
        # On Linux these calls act on one thread; the main thread's id is the pid.
        for tid in (int(t) for t in os.listdir(f"/proc/{pid}/task")):
            os.sched_setaffinity(tid, {cpu})
            prio = LOGGER_CPU_PRIORITY if tid == pid else LOGGER_CPU_PRIORITY - 1
            os.sched_setscheduler(tid, os.SCHED_FIFO, os.sched_param(prio))
        return "co-located"
    except (PermissionError, OSError) as e:
        return f"not permitted: {e}"


# Recorded lockstep runs are paced at this multiple of real time (0: as fast
# as the processes go). With the logger's threads placed it keeps every
# message flat out.
RECORDED_LOCKSTEP_SPEED = 0.0


def plant_argv(
    arm: str,
    scenario: str,
    sensor: str = "config/sensors/ideal.yaml",
    mode: str = "lockstep",
    duration: float | None = None,
    seed: int = 1,
    wait_for: Sequence[str] = ("reaction",),
    extra: Sequence[str] = (),
    lockstep_speed: float = RECORDED_LOCKSTEP_SPEED,
) -> list[str]:
    argv = [
        paths.app("cdi-plant"),
        "--arm",
        paths.config(arm),
        "--scenario",
        paths.config(scenario),
        "--sensor",
        paths.config(sensor),
        "--mode",
        mode,
        "--seed",
        str(seed),
        "--lockstep-speed",
        str(lockstep_speed),
    ]
    if duration is not None:
        argv += ["--duration", str(duration)]
    argv += ["--wait-for"] + list(wait_for) if wait_for else ["--wait-for", ""]
    return argv + list(extra)


def is_robot(arm: str) -> bool:
    """True for a robot YAML (a URDF, config/robots/), False for a planar arm file."""
    with open(paths.config(arm), encoding="utf-8") as f:
        text = f.read()
    return any(line.startswith(("urdf:", "extends:")) for line in text.splitlines())


def default_controller(arm: str) -> str:
    """The tracking controller a run of `arm` uses unless told otherwise:
    config/controllers/robot_tracking.yaml for a robot (one gain for every
    joint, the description's effort limits), tracking.yaml for a planar arm."""
    return "config/controllers/robot_tracking.yaml" if is_robot(arm) else "config/controllers/tracking.yaml"


def reaction_argv(
    arm: str,
    scenario: str,
    controller: str | None = None,
    reaction: str | None = None,
    observer: str = "",
    extra: Sequence[str] = (),
) -> list[str]:
    """cdi-reaction; with `observer` (a name) it follows that observer in
    lockstep; `controller` defaults to default_controller(arm), `reaction`
    to no reaction (robot_reaction_none.yaml for a robot)."""
    controller = controller or default_controller(arm)
    if reaction is None:
        reaction = (
            "config/controllers/robot_reaction_none.yaml" if is_robot(arm) else "config/controllers/reaction_none.yaml"
        )
    argv = [
        paths.app("cdi-reaction"),
        "--arm",
        paths.config(arm),
        "--scenario",
        paths.config(scenario),
        "--controller",
        paths.config(controller),
        "--reaction",
        paths.config(reaction),
    ]
    if observer:
        argv += ["--observer", observer]
    return argv + list(extra)


def observer_argv(
    arm: str, observers: Sequence[str], thresholds: Sequence[str], extra: Sequence[str] = ()
) -> list[str]:
    """cdi-observer with observers[i] judged by thresholds[i] (file paths)."""
    argv = [paths.app("cdi-observer"), "--arm", paths.config(arm)]
    for o, t in zip(observers, thresholds):
        argv += ["--observer", paths.config(o), "--threshold", t]
    return argv + list(extra)


def calibrate(
    arm: str, observer: str, out_path: str, sensor: str = "config/sensors/ideal.yaml", extra: Sequence[str] = ()
) -> str:
    """Runs cdi-calibrate (in process, no network); returns out_path."""
    subprocess.run(
        [
            paths.app("cdi-calibrate"),
            "--arm",
            paths.config(arm),
            "--observer",
            paths.config(observer),
            "--sensor",
            paths.config(sensor),
            "--controller",
            paths.config(default_controller(arm)),
            "--out",
            out_path,
        ]
        + list(extra),
        check=True,
        stdout=subprocess.DEVNULL,
    )
    return out_path
