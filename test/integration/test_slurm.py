"""cdi-run sweep --slurm on a real single-node Slurm cluster (munged,
slurmctld, slurmd from the Debian packages, in a namespace of the test's
own: cdi_tools/slurm_cluster.py):
- a sweep sharded over array tasks merges to the in-process summary.json,
  rows.csv and conditions.csv, byte for byte;
- a shard whose cdi-sweep is killed and one whose task is cancelled
  (scancel) are resubmitted once each, and the merge is still the same; a shard that fails twice is an error
  naming its log;
- an output folder that already holds sweep output is refused before
  anything is submitted."""

import filecmp
import json
import os
import re
import signal
import subprocess
import sys
import time
import unittest
from typing import Any

import support
from cdi_tools import paths, slurm, slurm_cluster

TINY = os.path.join(paths.REPO, "config", "sweeps", "tiny.yaml")
CDI_RUN = [sys.executable, os.path.join(paths.REPO, "apps", "cdi-run", "cdi-run")]
RUN_TIMEOUT = 300.0  # [s] a --slurm run of the tiny sweep: seconds of CPU, minutes on a loaded machine
OUTPUTS = ("summary.json", "rows.csv", "conditions.csv")


def sweep_process(out_dir: str, shard: str) -> int | None:
    """Pid of the cdi-sweep running `shard` into `out_dir`, or None."""
    for p in os.listdir("/proc"):
        if not p.isdigit():
            continue
        try:
            with open(f"/proc/{p}/cmdline", "rb") as f:
                argv = f.read().decode(errors="replace").split("\0")
        except OSError:
            continue
        if (
            argv
            and os.path.basename(argv[0]) == "cdi-sweep"
            and "--shard" in argv
            and "--out" in argv
            and argv[argv.index("--shard") + 1] == shard
            and argv[argv.index("--out") + 1] == out_dir
        ):
            return int(p)
    return None


class SlurmTest(unittest.TestCase):
    # set by setUpClass
    whole: str
    cluster: slurm_cluster.LocalCluster

    @classmethod
    def setUpClass(cls) -> None:
        if os.geteuid() != 0:
            raise unittest.SkipTest("a Slurm node (slurmd) and a network namespace need root")
        missing = slurm_cluster.missing_commands()
        if missing:
            raise AssertionError(f"not installed: {missing}; scripts/setup.sh installs slurm-wlm and munge")
        cls.whole = support.out_dir("slurm-inprocess")
        subprocess.run(
            CDI_RUN + ["sweep", "--sweep", TINY, "--out", cls.whole, "--jobs", "1"],
            check=True,
            stdout=subprocess.DEVNULL,
            timeout=RUN_TIMEOUT,
        )
        cls.cluster = slurm_cluster.LocalCluster(cpus=2)

    @classmethod
    def tearDownClass(cls) -> None:
        if getattr(cls, "cluster", None):
            ns = cls.cluster.ns
            cls.cluster.close()
            left = subprocess.run(["ip", "netns", "list"], capture_output=True, text=True).stdout
            assert ns not in left, f"namespace {ns} left behind"

    def slurm_argv(self, out: str, shards: int) -> list[str]:
        return self.cluster.wrap(
            CDI_RUN
            + [
                "sweep",
                "--sweep",
                TINY,
                "--out",
                out,
                "--slurm",
                "--shards",
                str(shards),
                "--cpus-per-task",
                "1",
                "--poll",
                "0.5",
            ]
        )

    def assertSameAsInProcess(self, out: str) -> None:
        for name in OUTPUTS:
            self.assertTrue(
                filecmp.cmp(os.path.join(self.whole, name), os.path.join(out, name), shallow=False),
                f"{out}/{name} differs from the in-process {self.whole}/{name}",
            )

    def jobs(self, out: str) -> list[dict[str, Any]]:
        with open(os.path.join(out, "slurm", "jobs.json")) as f:
            return json.load(f)["jobs"]

    def test_sharded_array_job_merges_to_the_in_process_summary(self) -> None:
        out = support.out_dir("slurm-2")
        r = subprocess.run(
            self.slurm_argv(out, 2), env=self.cluster.env(), capture_output=True, text=True, timeout=RUN_TIMEOUT
        )
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertIn("2/2 shards done", r.stdout)
        self.assertSameAsInProcess(out)
        jobs = self.jobs(out)
        self.assertEqual(len(jobs), 1, jobs)  # nothing failed, nothing resubmitted
        self.assertEqual(jobs[0]["shards"], [0, 1])
        for i in range(2):  # each task ran its own shard and said so in its log
            with open(os.path.join(out, "slurm", f"shard-{i}-job-{jobs[0]['job']}.log")) as f:
                self.assertIn(f"shard {i}/2:", f.read())

    def test_killed_shards_are_resubmitted_and_the_merge_still_equals(self) -> None:
        # Shard 1: its cdi-sweep killed while it runs; shard 2: its task cancelled (scancel).
        out = support.out_dir("slurm-3-killed")
        proc = subprocess.Popen(
            self.slurm_argv(out, 3), env=self.cluster.env(), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True
        )
        try:
            end = time.monotonic() + RUN_TIMEOUT
            pid = None
            while pid is None and proc.poll() is None and time.monotonic() < end:
                pid = sweep_process(out, "1/3")
                if pid is None:
                    time.sleep(0.02)
            if pid is None:
                self.fail("shard 1's cdi-sweep never ran")
            os.kill(pid, signal.SIGKILL)
            first = self.jobs(out)[0]["job"]
            r = self.cluster.run(["scancel", f"{first}_2"], timeout=30)
            self.assertEqual(r.returncode, 0, r.stderr)
            text, _ = proc.communicate(timeout=max(1.0, end - time.monotonic()))
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
        self.assertEqual(proc.returncode, 0, text)
        self.assertIn("shard 1 ended without its result", text)
        self.assertIn("shard 2 ended without its result", text)
        jobs = self.jobs(out)
        self.assertEqual(jobs[0]["shards"], [0, 1, 2])
        again = sorted(i for j in jobs[1:] for i in j["shards"])
        self.assertEqual(again, [1, 2], jobs)  # each failed shard once, shard 0 never
        self.assertSameAsInProcess(out)

    def test_a_shard_failing_twice_is_an_error_that_names_its_log(self) -> None:
        bad = os.path.join(support.out_dir("slurm-bad-file"), "bad.yaml")
        with open(TINY) as f, open(bad, "w") as g:
            g.write(f.read().replace("seed: 777001", "seed: seven"))
        out = support.out_dir("slurm-bad")
        r = subprocess.run(
            self.cluster.wrap(
                CDI_RUN + ["sweep", "--sweep", bad, "--out", out, "--slurm", "--shards", "2", "--poll", "0.5"]
            ),
            env=self.cluster.env(),
            capture_output=True,
            text=True,
            timeout=RUN_TIMEOUT,
        )
        self.assertEqual(r.returncode, 1, r.stdout + r.stderr)
        # Both shards fail, but the two tasks may leave the queue in different
        # polls: then each is resubmitted on its own, and the error names the
        # shard (or shards) whose second attempt was seen to fail first.
        m = re.search(r"shards \[([0-9, ]+)\] of 2 failed 2 times", r.stderr)
        self.assertIsNotNone(m, r.stderr)
        assert m is not None
        lost = [int(i) for i in m.group(1).split(",")]
        jobs = self.jobs(out)
        self.assertEqual(jobs[0]["shards"], [0, 1], jobs)
        attempts = {i: sum(i in j["shards"] for j in jobs) for i in (0, 1)}
        self.assertTrue(all(n <= 2 for n in attempts.values()), jobs)  # resubmitted once, not again
        for i in lost:
            self.assertEqual(attempts[i], 2, jobs)
            last = [j for j in jobs if i in j["shards"]][-1]
            log = os.path.join(out, "slurm", f"shard-{i}-job-{last['job']}.log")
            self.assertIn(log, r.stderr)
            with open(log) as f:
                self.assertIn("seven", f.read())  # cdi-sweep's own error: file, key, value
        self.assertFalse(os.path.exists(os.path.join(out, "summary.json")))  # nothing merged

    def test_a_folder_with_sweep_output_is_refused(self) -> None:
        with self.assertRaisesRegex(slurm.SlurmError, r"holds sweep output already \(rows.csv"):
            slurm.SlurmSweep(TINY, self.whole, 2)
        r = subprocess.run(
            self.cluster.wrap(CDI_RUN + ["sweep", "--sweep", TINY, "--out", self.whole, "--slurm", "--shard", "0/2"]),
            env=self.cluster.env(),
            capture_output=True,
            text=True,
            timeout=60,
        )
        self.assertEqual(r.returncode, 1)
        self.assertIn("does not combine with --shard", r.stderr)


if __name__ == "__main__":
    unittest.main()
