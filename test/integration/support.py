"""Shared helpers for the integration tests."""

import os
import signal
import tempfile
import threading
import unittest
from collections.abc import Callable, Sequence
from typing import Any

import lcm

from cdi_tools import launcher, logs, paths  # noqa: F401

import cdi

# A `during`: called with the run once its logger is up; returns what is
# called with each cdi.arm_state_t the run publishes.
OnState = Callable[[Any], object]
During = Callable[[launcher.Run], OnState]


def require_private_netns(test: object = None) -> None:
    """Refuses to send multicast outside a namespace made for the tests (in
    setUp, or with no argument in setUpClass)."""
    if os.environ.get("CDI_IN_NETNS") != "1":
        raise unittest.SkipTest("run through scripts/test.sh (private network namespace)")


def url(port: int) -> str:
    return paths.default_lcm_url(port)


def out_dir(name: str) -> str:
    return tempfile.mkdtemp(prefix=f"cdi-{name}-")


def run_key(log_path: str) -> str:
    """The key file of the run that wrote log_path (<log>.key); an AssertionError when there is none."""
    key = logs.run_key_file(log_path)
    assert key is not None, f"{log_path}: no run key file beside it"
    return key


class StateWatcher(threading.Thread):
    """Handles ARM_STATE in the background and calls on_state(msg) for each."""

    def __init__(self, lcm_url: str, on_state: OnState, prefix: str = "") -> None:
        super().__init__(daemon=True)
        self.lc = lcm.LCM(paths.channel_url(lcm_url, "ARM_STATE"))
        self.on_state = on_state
        self.stop = False
        self.lc.subscribe(prefix + "ARM_STATE", self._on_raw).set_queue_capacity(10000)

    def _on_raw(self, channel: str, data: bytes) -> None:
        try:
            msg = cdi.arm_state_t.decode(data)
        except ValueError:  # the tests inject garbage on this channel
            return
        self.on_state(msg)

    def run(self) -> None:
        while not self.stop:
            self.lc.handle_timeout(50)


def kill_at_step(process: str, step: int, killed: dict[str, int]) -> During:
    """A `during` for run_distributed / run_pair: SIGKILLs `process` when the
    state of `step` is seen, once, and records the step in killed["at"]."""

    def during(run: launcher.Run) -> OnState:
        def on_state(s: Any) -> None:
            if s.step == step and "at" not in killed:
                os.kill(run.procs[process].pid, signal.SIGKILL)
                killed["at"] = s.step

        return on_state

    return during


# A watcher (StateWatcher) acts on states from Python, which the placed
# lockstep loop (many times real time) can outrun by hundreds of steps: runs with
# one go at this multiple of real time, so that what it does lands where the
# test says.
WATCHED_LOCKSTEP_SPEED = 2.0


def paced(argv: Sequence[str]) -> list[str]:
    """A cdi-plant argv with --lockstep-speed WATCHED_LOCKSTEP_SPEED."""
    argv = list(argv)
    i = argv.index("--lockstep-speed")
    argv[i + 1] = str(WATCHED_LOCKSTEP_SPEED)
    return argv


# (log path, exit codes or None, ProcessFailed or None): what run_distributed returns.
RunResult = tuple[str, dict[str, int] | None, launcher.ProcessFailed | None]


def run_distributed(
    port: int,
    name: str,
    processes: Sequence[tuple[str, Sequence[str]]],
    during: During | None = None,
    expect_failure: bool = False,
) -> RunResult:
    """One recorded distributed run: lcm-logger first (ready by probe), an
    optional StateWatcher calling during(run) per state, then `processes`
    [(name, argv), ...] started in order; waits for all of them.

    Returns (log path, exit codes or None, ProcessFailed or None); a failure
    is raised unless expect_failure, and its recording is the run's
    failed_log_path."""
    out = out_dir(name)
    u = url(port)
    with launcher.Run(out, url=u) as r:
        r.start_logger()
        watcher = StateWatcher(u, during(r)) if during else None
        if watcher:
            watcher.start()
        for proc_name, argv in processes:
            r.start(proc_name, paced(argv) if during and proc_name == "plant" else argv)
        codes, failure = None, None
        try:
            codes = r.wait([n for n, _ in processes])
            r.drain_logger()
        except launcher.ProcessFailed as e:
            if not expect_failure:
                raise
            failure = e
        if watcher:
            watcher.stop = True
        r.stop_all(failed=failure is not None)
        return r.recording or r.log_path, codes, failure
