"""A throw-away single-node Slurm cluster on this machine, for the tests and
the sharding benchmark: munged, slurmctld and slurmd (the Debian packages
munge and slurm-wlm, scripts/setup.sh) for one node, `localhost`, in a
network namespace of its own, with its own munge key, slurm.conf, state,
spool and log folders under one temporary folder. Needs root (slurmd runs
jobs as their submitter; the namespace needs CAP_SYS_ADMIN).

    with LocalCluster(cpus=2) as c:
        subprocess.run(c.wrap(["sbatch", ...]), env=c.env())

Slurm binds its ports with getaddrinfo(AI_ADDRCONFIG), which finds no
address in a namespace that has only loopback: the namespace gets a veth
pair whose ends both stay inside it, with 10.78.0.1/24 on one end; the
daemons still listen and talk on 127.0.0.1 (SlurmctldHost=localhost,
NodeAddr=127.0.0.1) and no datagram leaves the namespace. Process
tracking is proctrack/linuxproc and task/none (no cgroups needed, as in a
container); the cgroup plugin slurmd loads anyway is the version mounted at
/sys/fs/cgroup. close() cancels every job, stops the daemons (their process
groups) and kills whatever still runs in the namespace, also after a failure;
the daemons also get SIGTERM when the process that started them dies.
"""

import ctypes
import os
import signal
import subprocess
import tempfile
import time
from collections.abc import Callable, Sequence
from typing import Any

CLUSTER_SUBNET = "10.78.0"
PR_SET_PDEATHSIG = 1


def _die_with_parent() -> None:
    """In the child before exec: SIGTERM when the process that started it dies
    (a test killed by its timeout leaves no daemon behind)."""
    ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGTERM)


def _ip(*args: str) -> None:
    r = subprocess.run(["ip"] + list(args), capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"ip {' '.join(args)}: {r.stderr.strip()}")


def missing_commands() -> list[str]:
    """The commands a LocalCluster needs that are not installed."""
    need = ["munged", "slurmctld", "slurmd", "sbatch", "squeue", "scancel", "sinfo", "nsenter", "ip"]
    return [
        n
        for n in need
        if not any(
            os.access(os.path.join(d, n), os.X_OK)
            for d in os.environ.get("PATH", "").split(":") + ["/usr/sbin", "/sbin"]
        )
    ]


def _cgroup_plugin() -> str:
    """cgroup/v2 where /sys/fs/cgroup is the unified hierarchy, else cgroup/v1."""
    r = subprocess.run(["stat", "-f", "-c", "%T", "/sys/fs/cgroup"], capture_output=True, text=True)
    return "cgroup/v2" if r.stdout.strip() == "cgroup2fs" else "cgroup/v1"


class LocalCluster:
    """One node (`localhost`, `cpus` CPUs, partition `debug`) and its controller.

    @param cpus CPUs the node offers (default: this machine's)
    @param tag namespace name (default from the pid)
    @param ready_timeout seconds to wait for the node to be idle
    @throws RuntimeError naming the daemon and its log when the cluster does not come up
    """

    def __init__(self, cpus: int | None = None, tag: str | None = None, ready_timeout: float = 60.0):
        self.cpus = cpus or os.cpu_count() or 1
        self.ns = tag or f"cdislurm{os.getpid() % 100000}"
        self.dir = tempfile.mkdtemp(prefix="cdi-slurm-")
        self.conf = os.path.join(self.dir, "slurm.conf")
        self.procs: dict[str, subprocess.Popen[bytes]] = {}
        self.made_ns = False
        try:
            self._configure()
            self._start(ready_timeout)
        except BaseException:
            self.close()
            raise

    def __enter__(self) -> "LocalCluster":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def env(self, extra: dict[str, str] | None = None) -> dict[str, str]:
        """This environment with SLURM_CONF pointing at the cluster's slurm.conf."""
        e = dict(os.environ, SLURM_CONF=self.conf)
        e.update(extra or {})
        return e

    def wrap(self, argv: Sequence[str]) -> list[str]:
        """argv run inside the cluster's namespace (nsenter: the mounts stay as they are)."""
        return ["nsenter", f"--net=/run/netns/{self.ns}", "--"] + list(argv)

    def run(self, argv: Sequence[str], **kw: Any) -> subprocess.CompletedProcess[str]:
        """A client command (sinfo, squeue, ...) against this cluster."""
        return subprocess.run(self.wrap(argv), env=self.env(), capture_output=True, text=True, **kw)

    def log(self, name: str) -> str:
        """Path of a daemon's log (munged, slurmctld, slurmd)."""
        return os.path.join(self.dir, "log", f"{name}.log")

    def _configure(self) -> None:
        d = self.dir
        for sub in ("munge", "state", "spool", "log"):
            os.makedirs(os.path.join(d, sub), exist_ok=True)
        os.chmod(os.path.join(d, "munge"), 0o700)
        key = os.path.join(d, "munge", "munge.key")
        with open(key, "wb") as f:
            f.write(os.urandom(1024))
        os.chmod(key, 0o400)
        self.socket = os.path.join(d, "munge", "munge.socket")
        with open(self.conf, "w") as f:
            f.write(f"""# A throw-away single-node cluster (python/cdi_tools/slurm_cluster.py)
ClusterName=cdi-local
SlurmctldHost=localhost
SlurmUser=root
SlurmctldPort=6817
SlurmdPort=6818
AuthType=auth/munge
AuthInfo=socket={self.socket}
CredType=cred/munge
StateSaveLocation={d}/state
SlurmdSpoolDir={d}/spool
SlurmctldPidFile={d}/slurmctld.pid
SlurmdPidFile={d}/slurmd.pid
SlurmctldLogFile={self.log("slurmctld")}
SlurmdLogFile={self.log("slurmd")}
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
SlurmdParameters=config_overrides
MinJobAge=600
NodeName=localhost NodeAddr=127.0.0.1 CPUs={self.cpus} State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
""")
        with open(os.path.join(d, "cgroup.conf"), "w") as f:
            f.write(f"CgroupPlugin={_cgroup_plugin()}\nCgroupAutomount=no\nConstrainCores=no\nConstrainRAMSpace=no\n")
        _ip("netns", "add", self.ns)
        self.made_ns = True
        _ip("-n", self.ns, "link", "set", "lo", "up")
        _ip("-n", self.ns, "link", "add", "slv0", "type", "veth", "peer", "name", "slv1")
        _ip("-n", self.ns, "addr", "add", f"{CLUSTER_SUBNET}.1/24", "dev", "slv0")
        _ip("-n", self.ns, "link", "set", "slv0", "up")
        _ip("-n", self.ns, "link", "set", "slv1", "up")

    def _spawn(self, name: str, argv: list[str]) -> None:
        out = open(os.path.join(self.dir, "log", f"{name}.stderr"), "w")
        self.procs[name] = subprocess.Popen(
            self.wrap(argv),
            env=self.env(),
            stdout=out,
            stderr=subprocess.STDOUT,
            start_new_session=True,
            preexec_fn=_die_with_parent,
        )
        out.close()

    def _wait(self, what: str, ok: Callable[[], bool], timeout: float, daemon: str) -> None:
        end = time.monotonic() + timeout
        while not ok():
            for n, p in self.procs.items():
                if p.poll() is not None:
                    raise RuntimeError(
                        f"{n} exited ({p.returncode}) while waiting for {what}; see "
                        f"{self.log(n)} and {os.path.join(self.dir, 'log', n + '.stderr')}"
                    )
            if time.monotonic() > end:
                raise RuntimeError(f"{what}: not within {timeout:.0f} s; see {self.log(daemon)}")
            time.sleep(0.1)

    def _start(self, timeout: float) -> None:
        d = self.dir
        self._spawn(
            "munged",
            [
                "munged",
                "-F",
                "--force",
                f"--socket={self.socket}",
                f"--key-file={d}/munge/munge.key",
                f"--pid-file={d}/munge/munged.pid",
                f"--log-file={self.log('munged')}",
                f"--seed-file={d}/munge/munged.seed",
            ],
        )
        self._wait("munged's socket", lambda: os.path.exists(self.socket), timeout, "munged")
        self._spawn("slurmctld", ["slurmctld", "-D", "-f", self.conf])
        self._spawn("slurmd", ["slurmd", "-D", "-f", self.conf, "-N", "localhost"])

        def idle() -> bool:
            r = self.run(["sinfo", "-h", "-n", "localhost", "-o", "%T"])
            return r.returncode == 0 and r.stdout.strip() == "idle"

        self._wait("node localhost idle (sinfo)", idle, timeout, "slurmd")

    def _in_namespace(self) -> list[int]:
        """Pids of every process in the cluster's namespace (daemons, slurmstepd, jobs)."""
        try:
            target = os.stat(f"/run/netns/{self.ns}").st_ino
        except OSError:
            return []
        pids = []
        for p in os.listdir("/proc"):
            if p.isdigit() and int(p) != os.getpid():
                try:
                    if os.stat(f"/proc/{p}/ns/net").st_ino == target:
                        pids.append(int(p))
                except OSError:
                    pass
        return pids

    def close(self) -> None:
        """Cancels every job, stops the daemons and removes the namespace (idempotent)."""
        if self.procs.get("slurmctld") and self.procs["slurmctld"].poll() is None:
            self.run(["scancel", "--user=root", "--full"], timeout=30)
            end = time.monotonic() + 20
            while time.monotonic() < end:
                r = self.run(["squeue", "-h", "-o", "%i"], timeout=30)
                if r.returncode != 0 or not r.stdout.strip():
                    break
                time.sleep(0.2)
        for name in ("slurmd", "slurmctld", "munged"):
            p = self.procs.get(name)
            if p and p.poll() is None:
                try:
                    os.killpg(p.pid, signal.SIGTERM)
                    p.wait(timeout=15)
                except subprocess.TimeoutExpired:
                    os.killpg(p.pid, signal.SIGKILL)
                    p.wait()
                except ProcessLookupError:
                    pass
        for pid in self._in_namespace():  # a slurmstepd or job that outlived its daemon
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        self.procs.clear()
        if self.made_ns:
            subprocess.run(["ip", "netns", "delete", self.ns], capture_output=True)
            self.made_ns = False
