"""Runs isolated from each other, and signals (docs/reference/safety.md,
"Runs isolated from each other" and "Interruption"): two concurrent cdi-run
runs record only their own datagrams; a bus another run holds is refused;
SIGINT and SIGTERM end a replay's input check and cdi-plant's start-up wait
with exit 130, "interrupted by SIG...", and no temporary file."""

import contextlib
import glob
import os
import signal
import subprocess
import sys
import time
import unittest

import lcm

import support
from cdi_tools import auth, bus_lease, launcher, logs, paths

RIGID = "config/arms/rigid_2link.yaml"
FREE = "config/scenarios/free_motion.yaml"
OBSERVER = "config/observers/first_order.yaml"
CDI_RUN = os.path.join(paths.REPO, "apps", "cdi-run", "cdi-run")
INTERRUPTED = 130  # ExitCode::kInterrupted


def short_scenario(path: str, duration: str) -> str:
    with open(paths.config(FREE)) as f:
        text = f.read()
    with open(path, "w") as f:
        f.write(text.replace("duration: ", f"duration: {duration}  # was ", 1))
    return path


def replay(log: str, out: str, threshold: str) -> "subprocess.Popen[str]":
    return subprocess.Popen(
        [
            paths.app("cdi-observer"),
            "--arm",
            paths.config(RIGID),
            "--observer",
            paths.config(OBSERVER),
            "--threshold",
            threshold,
            "--input-url",
            f"file://{log}?speed=0",
            "--lcm-url",
            f"file://{out}?mode=w",
            "--key-file",
            log + ".key",
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )


def remove_if_there(path: str) -> None:
    with contextlib.suppress(FileNotFoundError):
        os.remove(path)


def temporaries(folder: str) -> list[str]:
    return glob.glob(os.path.join(folder, ".*.tmp-*"))


class Isolation(unittest.TestCase):
    threshold: str

    @classmethod
    def setUpClass(cls) -> None:
        cls.threshold = launcher.calibrate(
            RIGID,
            OBSERVER,
            os.path.join(support.out_dir("isoth"), "th.yaml"),
            extra=["--speeds", "2", "--table-speed", "2"],
        )

    def setUp(self) -> None:
        support.require_private_netns(self)

    def test_two_concurrent_runs_each_record_only_their_own(self) -> None:
        folders = [support.out_dir(f"iso{i}") for i in range(2)]
        scenario = short_scenario(os.path.join(folders[0], "short.yaml"), "2.0")
        # Both on the default bus (no --lcm-url), started together.
        runs = [
            subprocess.Popen(
                [sys.executable, CDI_RUN, "closed-loop", "--out", d, "--scenario", scenario],
                stdout=subprocess.PIPE,
                stderr=subprocess.PIPE,
                text=True,
            )
            for d in folders
        ]
        results = [r.communicate(timeout=300) for r in runs]
        for r, (_, err) in zip(runs, results):
            self.assertEqual(r.returncode, 0, err)
        # Each on a bus of its own (cdi-run prints the URL it leased).
        urls = [
            next(line.split("bus url: ", 1)[1] for line in out.splitlines() if "bus url: " in line)
            for out, _ in results
        ]
        self.assertNotEqual(urls[0], urls[1])
        for d in folders:
            log = os.path.join(d, "closed_loop_rigid_2link.lcm")
            # The Python reader under the run's key refuses nothing: no datagram of the other run.
            read = logs.read(log, key_file=log + ".key")
            self.assertEqual({c: n for c, n in read.refused.items() if n}, {}, log)
            self.assertGreater(len(logs.messages(read, "ARM_STATE")), 1000, log)  # 2 s at 1 kHz
            # The C++ whole-log check (CheckLogFile, with the key) passes and the replay exits 0.
            out = os.path.join(d, "replay.lcm")
            p = replay(log, out, self.threshold)
            _, err = p.communicate(timeout=300)
            self.assertEqual(p.returncode, 0, err)
            self.assertNotIn("tampered", err)
            self.assertTrue(os.path.exists(out))

    def test_an_explicit_url_another_run_holds_is_refused(self) -> None:
        url = support.url(17850)
        held = bus_lease.lease(url, paths.traffic_classes(), "/elsewhere/other.lcm")
        try:
            d = support.out_dir("isoheld")
            r = subprocess.run(
                [
                    sys.executable,
                    CDI_RUN,
                    "closed-loop",
                    "--out",
                    d,
                    "--scenario",
                    paths.config(FREE),
                    "--lcm-url",
                    url,
                ],
                capture_output=True,
                text=True,
                timeout=120,
            )
            self.assertEqual(r.returncode, 1, r.stderr)
            self.assertIn(f"--lcm-url {url}: port 17850 is held by another cdi run", r.stderr)
            self.assertIn("log /elsewhere/other.lcm", r.stderr)
            self.assertEqual(os.listdir(d), [], "a refused run wrote something")
        finally:
            held.close()
        # Released: the same URL is usable again.
        again = bus_lease.lease(url, paths.traffic_classes(), "/elsewhere/other.lcm")
        again.close()

    def test_a_signal_during_a_replays_input_check_exits_130_and_leaves_no_temporary(self) -> None:
        d = support.out_dir("isosig")
        key = auth.write_key_file(os.path.join(d, "big.lcm.key"))
        log = os.path.join(d, "big.lcm")
        self.addCleanup(remove_if_there, log)  # over 100 MB
        # A multi-MB signed log: the whole-log check (every tag) takes long enough to be signalled in.
        signer = auth.Signer(auth.load_key_file(key), "plant")
        w = lcm.EventLog(log, "w", overwrite=True)
        payload = bytes(range(256)) * 2
        for i in range(200000):
            w.write_event(i, "ARM_STATE", signer.sign("ARM_STATE", payload))
        w.close()
        self.assertGreater(os.path.getsize(log), 50 << 20)
        for signo, name in ((signal.SIGTERM, "SIGTERM"), (signal.SIGINT, "SIGINT")):
            out = os.path.join(d, f"out_{name}.lcm")
            p = replay(log, out, self.threshold)
            deadline = time.monotonic() + 60
            # The output's temporary file appears just before the check starts.
            # Before it, the writability probe (FileUrlOutput) makes and removes one
            # within microseconds: wait for a file that two looks 1 ms apart both see.
            opened: list[str] = []
            while p.poll() is None and time.monotonic() < deadline:
                now = temporaries(d)
                if now and now == opened:
                    break
                opened = now
                time.sleep(0.001)
            if not opened:
                _, err = p.communicate(timeout=60)
                self.fail(f"the replay's output was never opened (exit {p.returncode}): {err}")
            p.send_signal(signo)
            _, err = p.communicate(timeout=60)
            self.assertEqual(p.returncode, INTERRUPTED, err)
            self.assertIn(f"cdi-observer: interrupted by {name}", err)
            self.assertEqual(temporaries(d), [], "a temporary file was left")
            self.assertFalse(os.path.exists(out))

    def test_a_signal_during_the_plants_start_up_wait_is_an_interruption(self) -> None:
        d = support.out_dir("isoplant")
        key = auth.write_key_file(os.path.join(d, "bus.key"))
        url = support.url(17860)
        seen: list[str] = []
        lc = lcm.LCM(url)
        lc.subscribe("HEALTH", lambda channel, data: seen.append(channel))
        argv = [
            paths.app("cdi-plant"),
            "--arm",
            paths.config(RIGID),
            "--scenario",
            paths.config(FREE),
            "--sensor",
            paths.config("config/sensors/ideal.yaml"),
            "--wait-for",
            "reaction",
            "--lcm-url",
            url,
            "--traffic",
            "shared",
            "--key-file",
            key,
            "--startup-timeout",  # far beyond the test's own time-out: only the signal can end the wait
            "3600",
        ]
        for signo, name in ((signal.SIGINT, "SIGINT"), (signal.SIGTERM, "SIGTERM")):
            seen.clear()
            t0 = time.monotonic()
            p = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
            while not seen and p.poll() is None and time.monotonic() - t0 < 20:
                lc.handle_timeout(50)  # its first HEALTH READY: it is waiting for its peers
            self.assertTrue(
                seen,
                f"the plant published no HEALTH (exit {p.poll()})"
                + (p.stderr.read() if p.poll() is not None and p.stderr else ""),
            )
            p.send_signal(signo)
            _, err = p.communicate(timeout=20)
            self.assertEqual(p.returncode, INTERRUPTED, err)
            self.assertIn(f"cdi-plant: interrupted by {name}", err)
            self.assertNotIn("not ready within", err)


if __name__ == "__main__":
    unittest.main()
