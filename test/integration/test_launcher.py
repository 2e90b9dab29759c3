"""cdi-run as a user runs it: Ctrl-C leaves no process behind, and a host
without a multicast route gets a message that says how to fix it."""

import os
import signal
import struct
import subprocess
import sys
import unittest

import lcm

import support
from cdi_tools import launcher, logs, paths

RIGID = "config/arms/rigid_2link.yaml"
FREE = "config/scenarios/free_motion.yaml"

CDI_RUN = os.path.join(paths.REPO, "apps", "cdi-run", "cdi-run")


def processes_mentioning(text: str) -> list[tuple[int, str]]:
    found = []
    for pid in os.listdir("/proc"):
        if not pid.isdigit() or int(pid) == os.getpid():
            continue
        try:
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                cmd = f.read().replace(b"\0", b" ").decode(errors="replace")
        except OSError:
            continue
        if text in cmd:
            found.append((int(pid), cmd))
    return found


class Launcher(unittest.TestCase):
    def setUp(self) -> None:
        support.require_private_netns(self)

    def test_ctrl_c_stops_every_process(self) -> None:
        port = 17731
        u = support.url(port)
        running: dict[str, int] = {}
        watcher = support.StateWatcher(u, lambda s: running.setdefault("step", s.step) if s.step >= 300 else None)
        watcher.start()
        run = subprocess.Popen(
            [
                sys.executable,
                CDI_RUN,
                "closed-loop",
                "--out",
                support.out_dir("ctrlc"),
                "--scenario",
                paths.config("config/scenarios/free_motion.yaml"),
                "--lcm-url",
                u,
            ],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
        )

        def stop_run() -> None:
            if run.poll() is None:
                run.send_signal(signal.SIGINT)
                run.wait(60)

        self.addCleanup(stop_run)
        while "step" not in running and run.poll() is None:
            try:
                run.wait(timeout=0.05)
            except subprocess.TimeoutExpired:
                pass
        watcher.stop = True
        self.assertIsNone(run.poll(), "cdi-run ended before the test could interrupt it")
        self.assertTrue(processes_mentioning(f":{port}"), "no child processes seen while running")
        run.send_signal(signal.SIGINT)
        _, err = run.communicate(timeout=60)
        self.assertEqual(run.returncode, 130, err.decode())
        self.assertIn("interrupted", err.decode())
        left = processes_mentioning(f":{port}?")
        self.assertEqual(left, [], "processes left behind: " + "; ".join(c[:300] for _, c in left))

    def test_a_logger_that_cannot_write_fails_the_run_and_its_log_stays_readable(self) -> None:
        # A full disk, as the logger sees it: writes past 200 kB fail.
        out = support.out_dir("fulldisk")
        with launcher.Run(out, url=support.url(17732)) as r:
            r.start_logger(file_size_limit=200_000)
            r.start("reaction", launcher.reaction_argv(RIGID, FREE))
            r.start("plant", launcher.plant_argv(RIGID, FREE, duration=5.0))
            with self.assertRaises(launcher.ProcessFailed) as failed:
                r.wait(["plant", "reaction"])
            path = r.failed_log_path
        self.assertIn("lcm-logger exited", str(failed.exception))
        self.assertIn(path, str(failed.exception))
        self.assertFalse(os.path.exists(r.log_path), "a failed run wrote the run's log")
        # What it wrote reads back (under the failed run's name, with its key):
        # whole events up to the limit.
        log = logs.read(path)
        steps = [m.step for m in logs.messages(log, "ARM_STATE")]
        self.assertGreater(len(steps), 100)
        self.assertEqual(steps, list(range(len(steps))))
        self.assertLess(len(steps), 5001)  # it ended early: the part up to the full disk

    def test_a_run_log_is_replaced_whole_or_not_at_all(self) -> None:
        # The live file (in RAM while the run lasts) reaches the run's log
        # through the atomic writer: a write that fails (here past a file
        # size limit, EFBIG, as a full disk fails it) leaves the previous log
        # as it was and keeps the recording where it is.
        d = support.out_dir("commitlog")
        part, out = os.path.join(d, "live.lcm"), os.path.join(d, "run.lcm")
        w = lcm.EventLog(part, "w")
        for i in range(100):
            w.write_event(i, "ARM_STATE", bytes([i % 256]) * 1000)
        w.close()
        with open(part, "rb") as f:
            recording = f.read()
        with open(out, "wb") as f:
            f.write(b"the previous run's log")
        limited = (
            "import resource, signal, sys\n"
            "signal.signal(signal.SIGXFSZ, signal.SIG_IGN)\n"
            "resource.setrlimit(resource.RLIMIT_FSIZE, (50000, 50000))\n"
            "from cdi_tools import atomic, launcher\n"
            "try:\n"
            f"    launcher.commit_log([{part!r}], {out!r})\n"
            "except atomic.OutputError as e:\n"
            "    sys.exit(f'cdi-run: {e}')\n"
        )
        env = dict(os.environ, PYTHONPATH=os.path.join(paths.REPO, "python"))
        r = subprocess.run([sys.executable, "-c", limited], capture_output=True, text=True, env=env, timeout=60)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn(out, r.stderr)
        self.assertIn(f"the recording is kept in {part}", r.stderr)
        with open(out, "rb") as f:
            self.assertEqual(f.read(), b"the previous run's log")
        with open(part, "rb") as f:
            self.assertEqual(f.read(), recording)
        self.assertEqual([n for n in os.listdir(d) if n.startswith(".")], [])  # no temporary file left
        # Without the limit it is replaced, and the live file removed.
        launcher.commit_log([part], out)
        with open(out, "rb") as f:
            self.assertEqual(f.read(), recording)
        self.assertFalse(os.path.exists(part))

    def test_loop_placement_keeps_idle_cpus_polling_only_while_its_processes_run(self) -> None:
        # The kernel's aggregated CPU wake-up latency request (PM QoS) reads
        # back from /dev/cpu_dma_latency: 0 while a process holds its request,
        # the previous value once every holder has exited.
        if not os.access("/dev/cpu_dma_latency", os.W_OK):
            self.skipTest("no write access to /dev/cpu_dma_latency")

        def request_us() -> int:
            with open("/dev/cpu_dma_latency", "rb") as f:
                return struct.unpack("i", f.read(4))[0]

        before = request_us()
        self.assertGreater(before, 0, "another process already holds a request of 0")
        seen: dict[str, int] = {}
        watcher = support.StateWatcher(
            support.url(17733), lambda s: seen.setdefault("us", request_us()) if s.step >= 100 else None
        )
        with launcher.Run(support.out_dir("idlepoll"), url=support.url(17733)) as r:
            self.assertTrue(r.idle_polling)
            watcher.start()
            r.start_logger()
            r.start("reaction", launcher.reaction_argv(RIGID, FREE))
            r.start("plant", launcher.plant_argv(RIGID, FREE, duration=1.0))
            r.wait(["plant", "reaction"])
            watcher.stop = True
        self.assertEqual(seen.get("us"), 0)
        self.assertEqual(request_us(), before)
        # "free" placement leaves the idle state alone.
        with launcher.Run(support.out_dir("idlefree"), url=support.url(17733), placement="free") as r:
            self.assertFalse(r.idle_polling)

    def test_missing_multicast_route_is_explained(self) -> None:
        # A namespace of its own with loopback up but no multicast route.
        r = subprocess.run(
            [
                "unshare",
                "--net",
                "--",
                "sh",
                "-c",
                f"ip link set lo up && exec {sys.executable} {CDI_RUN} closed-loop "
                f"--out {support.out_dir('noroute')} "
                f"--scenario {paths.config('config/scenarios/free_motion.yaml')}",
            ],
            capture_output=True,
            timeout=120,
        )
        self.assertEqual(r.returncode, 1)
        self.assertIn("ip route add 239.0.0.0/8 dev lo", r.stderr.decode())


if __name__ == "__main__":
    unittest.main()
