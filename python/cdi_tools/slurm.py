"""cdi-run sweep --slurm: a sweep as a Slurm array job, from a login node.

One array task per shard runs `cdi-sweep SWEEP --shard i/N` into the output
folder (which must be on a file system the compute nodes share with the
login node, as cluster scratch is). The submitting process then follows the
job with squeue, prints a progress line (shards done, simulated hours, ETA),
resubmits every shard that ended without its result once (a killed task, a
failed node, a time limit), and merges the shards (`--merge-only`: the same
summary.json, byte for byte, as one in-process run) when all are done.

What a task leaves in OUT/slurm/:
  shards.sbatch               the batch script (one script, every attempt)
  shard-<i>-job-<J>.log       its output: cdi-sweep's progress lines
  shard-<i>.rc                cdi-sweep's exit status, written when it ends
  jobs.json                   the job id of every attempt and its shards
A shard is done when its rc file reads 0 and its rows-<i>-of-<N>.csv and
run-<i>-of-<N>.txt exist; a shard whose task has left the queue without
that has failed. Accounting (sacct) is not needed: only where it is
configured does the error message quote the task's state from it.
"""

import argparse
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from typing import Any

from cdi_tools import paths
from cdi_tools.argtypes import integer_in, number_in
from cdi_tools.sweep_summary import SweepSummary

MAX_ATTEMPTS = 2  # the first submission and one resubmission per shard
# squeue failing this many polls in a row (controller unreachable) ends the follow.
MAX_QUEUE_ERRORS = 5
# A task must be absent from the queue on this many consecutive polls before
# its shard counts as failed: a shared file system can show the rc file a
# little after the task has left the queue.
ABSENT_POLLS = 2

PROGRESS = re.compile(
    r"cdi-sweep: (\d+)/(\d+) runs, ([0-9.]+) h simulated, ([0-9.]+)x real time, "
    r"elapsed \S+, ETA (\S+)"
)


class SlurmError(RuntimeError):
    """Submission, queue or shard failure; the message names the shard and its log."""


def _tool(name: str) -> str:
    path = shutil.which(name)
    if not path:
        raise SlurmError(
            f"{name} not found on PATH: --slurm needs the Slurm client commands (sbatch, squeue, "
            "scancel), as on a cluster's login node"
        )
    return path


def _clock(seconds: float | None) -> str:
    if seconds is None or seconds < 0 or seconds != seconds:
        return "?"
    t = int(seconds + 0.5)
    return f"{t // 3600}h{(t // 60) % 60:02d}m" if t >= 3600 else f"{t // 60}m{t % 60:02d}s"


def _parse_clock(text: str) -> float | None:
    m = re.fullmatch(r"(\d+)h(\d+)m", text) or re.fullmatch(r"(\d+)m(\d+)s", text)
    if not m:
        return None
    a, b = int(m.group(1)), int(m.group(2))
    return a * 3600.0 + b * 60.0 if "h" in text else a * 60.0 + b


def batch_script(
    sweep_file: str,
    out_dir: str,
    shards: int,
    cpus_per_task: int,
    partition: str | None = None,
    time_limit: str | None = None,
    sbatch_args: Sequence[str] = (),
    cdi_sweep: str | None = None,
) -> str:
    """The sbatch script: array task i runs shard i of `shards`.

    @param sweep_file sweep YAML (absolute path, visible on the compute nodes)
    @param out_dir output folder (absolute, on the shared file system)
    @param shards N, the number of shards (array tasks 0..N-1)
    @param cpus_per_task CPUs per task, cdi-sweep's --jobs
    @param partition Slurm partition, or None for the cluster's default
    @param time_limit sbatch --time per task (e.g. "2:00:00"), or None
    @param sbatch_args further `#SBATCH` options, each one word (e.g. "--account=X")
    @param cdi_sweep the cdi-sweep binary (default: this build's)
    @returns the script's text
    """
    exe = cdi_sweep or paths.app("cdi-sweep")
    log_dir = os.path.join(out_dir, "slurm")
    q = shlex.quote
    lines = [
        "#!/bin/bash",
        f"# cdi sweep {os.path.basename(sweep_file)} as a Slurm array, one shard per task (python/cdi_tools/slurm.py)",
        "#SBATCH --job-name=cdi-sweep-"
        + re.sub(r"[^A-Za-z0-9_.-]", "_", os.path.splitext(os.path.basename(sweep_file))[0]),
        "#SBATCH --ntasks=1",
        f"#SBATCH --cpus-per-task={cpus_per_task}",
        f"#SBATCH --output={log_dir}/shard-%a-job-%A.log",
    ]
    if partition:
        lines.append(f"#SBATCH --partition={partition}")
    if time_limit:
        lines.append(f"#SBATCH --time={time_limit}")
    lines += [f"#SBATCH {a}" for a in sbatch_args]
    lines += [
        "set -u",
        "i=$SLURM_ARRAY_TASK_ID",
        f"rc_file={q(log_dir)}/shard-$i.rc",
        'rm -f "$rc_file"',
        f"{q(exe)} {q(sweep_file)} --out {q(out_dir)} --root {q(paths.REPO)} "
        f'--jobs "${{SLURM_CPUS_PER_TASK:-{cpus_per_task}}}" --shard "$i/{shards}"',
        "rc=$?",
        'echo "$rc" > "$rc_file.$SLURM_JOB_ID" && mv -f "$rc_file.$SLURM_JOB_ID" "$rc_file"',
        'exit "$rc"',
        "",
    ]
    return "\n".join(lines)


def shard_done(out_dir: str, index: int, shards: int) -> bool:
    """True when shard `index` of `shards` ended with status 0 and left its rows and run record."""
    try:
        with open(os.path.join(out_dir, "slurm", f"shard-{index}.rc")) as f:
            if f.read().strip() != "0":
                return False
    except FileNotFoundError:
        return False
    tag = f"{index}-of-{shards}"
    rows = "rows.csv" if shards == 1 else f"rows-{tag}.csv"  # cdi-sweep's name for an unsharded run
    return os.path.exists(os.path.join(out_dir, rows)) and os.path.exists(os.path.join(out_dir, f"run-{tag}.txt"))


def _run_record(out_dir: str, index: int, shards: int) -> dict[str, str]:
    path = os.path.join(out_dir, f"run-{index}-of-{shards}.txt")
    with open(path) as f:
        return dict(line.split(" ", 1) for line in f.read().splitlines() if " " in line)


def _last_progress(log: str) -> tuple | None:
    """The last progress line cdi-sweep has written to a task's log:
    (runs done, runs, simulated h, times real time, ETA text), or None."""
    try:
        with open(log, "rb") as f:
            f.seek(max(0, os.path.getsize(log) - 4096))
            tail = f.read().decode(errors="replace")
    except OSError:
        return None
    found = PROGRESS.findall(tail)
    return found[-1] if found else None


class SlurmSweep:
    """One sweep on a Slurm cluster: submit, follow, resubmit, (the caller) merge.

    @param sweep_file sweep YAML
    @param out_dir output folder on the shared file system (made; must not hold sweep output already)
    @param shards number of array tasks
    @param cpus_per_task CPUs per task (cdi-sweep --jobs)
    @param partition, time_limit, sbatch_args see batch_script
    @param poll seconds between squeue polls
    @param deadline seconds after which the job is cancelled and SlurmError raised (None: no limit)
    @param progress called with each progress line
    @throws SlurmError on a bad argument, an output folder with sweep output in it, or missing Slurm commands
    """

    def __init__(
        self,
        sweep_file: str,
        out_dir: str,
        shards: int,
        cpus_per_task: int = 1,
        partition: str | None = None,
        time_limit: str | None = None,
        sbatch_args: Sequence[str] = (),
        poll: float = 10.0,
        deadline: float | None = None,
        progress: Callable[[str], None] = print,
    ):
        if shards < 1:
            raise SlurmError(f"--shards {shards}: expected at least 1")
        if cpus_per_task < 1:
            raise SlurmError(f"--cpus-per-task {cpus_per_task}: expected at least 1")
        self.sweep_file = os.path.abspath(sweep_file)
        if not os.path.isfile(self.sweep_file):
            raise SlurmError(f"{self.sweep_file}: no such sweep file")
        self.out_dir = os.path.abspath(out_dir)
        if re.search(r"\s", self.out_dir):
            raise SlurmError(
                f"--out {self.out_dir!r}: a folder without white space, please (#SBATCH --output cannot quote it)"
            )
        self.shards, self.cpus = shards, cpus_per_task
        self.poll, self.deadline, self.progress = poll, deadline, progress
        self.sbatch, self.squeue, self.scancel = _tool("sbatch"), _tool("squeue"), _tool("scancel")
        os.makedirs(self.out_dir, exist_ok=True)
        stale = sorted(
            n
            for n in os.listdir(self.out_dir)
            if n in ("rows.csv", "summary.json") or re.fullmatch(r"(rows|run)-\d+-of-\d+\.(csv|txt)", n)
        )
        if stale:
            raise SlurmError(
                f"{self.out_dir}: holds sweep output already ({', '.join(stale[:4])}"
                f"{', ...' if len(stale) > 4 else ''}); give --slurm an empty folder"
            )
        os.makedirs(os.path.join(self.out_dir, "slurm"), exist_ok=True)
        for n in os.listdir(os.path.join(self.out_dir, "slurm")):
            if n.endswith(".rc") or ".rc." in n:
                os.remove(os.path.join(self.out_dir, "slurm", n))
        self.script = os.path.join(self.out_dir, "slurm", "shards.sbatch")
        with open(self.script, "w") as f:
            f.write(
                batch_script(self.sweep_file, self.out_dir, shards, cpus_per_task, partition, time_limit, sbatch_args)
            )
        self.attempts: dict[int, int] = {i: 0 for i in range(shards)}
        self.jobs: list[dict[str, Any]] = []  # {"job": id, "shards": [...]}
        self.absent: dict[int, int] = {}
        self.started = time.monotonic()

    def _save_jobs(self) -> None:
        path = os.path.join(self.out_dir, "slurm", "jobs.json")
        with open(path + ".tmp", "w") as f:
            json.dump({"shards": self.shards, "cpus_per_task": self.cpus, "jobs": self.jobs}, f, indent=1)
            f.write("\n")
        os.replace(path + ".tmp", path)

    def submit(self, indices: Sequence[int]) -> str:
        """Submits array tasks `indices`; returns the job id."""
        array = ",".join(str(i) for i in sorted(indices))
        r = subprocess.run([self.sbatch, "--parsable", f"--array={array}", self.script], capture_output=True, text=True)
        if r.returncode != 0:
            raise SlurmError(f"sbatch --array={array} {self.script} failed ({r.returncode}): {r.stderr.strip()}")
        job = r.stdout.strip().split(";")[0]
        if not re.fullmatch(r"\d+", job):
            raise SlurmError(f"sbatch printed {r.stdout.strip()!r}: expected a job id")
        for i in indices:
            self.attempts[i] += 1
            self.absent.pop(i, None)
        self.jobs.append({"job": job, "shards": sorted(indices)})
        self._save_jobs()
        return job

    def _latest_job(self, index: int) -> str | None:
        """The job of shard `index`'s last attempt."""
        for j in reversed(self.jobs):
            if index in j["shards"]:
                return j["job"]
        return None

    def queued(self, pending: Sequence[int]) -> dict[int, str] | None:
        """Shard -> state ("PENDING", "RUNNING", ...) of every shard in `pending`
        whose last attempt's task is still queued, or None when squeue failed.
        Only each shard's last job is asked about (one squeue per job): a job
        the controller has already forgotten is "Invalid job id" and has
        nothing queued."""
        want: dict[str, list[int]] = {}
        for i in pending:
            job = self._latest_job(i)
            if job is not None:
                want.setdefault(job, []).append(i)
        states: dict[int, str] = {}
        for job, shards in want.items():
            r = subprocess.run([self.squeue, "-h", "-r", "-j", job, "-o", "%F %K %T"], capture_output=True, text=True)
            if r.returncode != 0:
                if "Invalid job id" in r.stderr:
                    continue
                return None
            for line in r.stdout.split("\n"):
                parts = line.split()
                if len(parts) == 3 and parts[0] == job and parts[1].isdigit() and int(parts[1]) in shards:
                    states[int(parts[1])] = parts[2]
        return states

    def _log(self, index: int) -> str | None:
        job = self._latest_job(index)
        return os.path.join(self.out_dir, "slurm", f"shard-{index}-job-{job}.log") if job else None

    def _accounting(self, index: int) -> str:
        """The task's state and exit code from sacct, where accounting is on."""
        for j in reversed(self.jobs):
            if index in j["shards"] and shutil.which("sacct"):
                r = subprocess.run(
                    ["sacct", "-n", "-P", "-X", "-j", f"{j['job']}_{index}", "-o", "State,ExitCode"],
                    capture_output=True,
                    text=True,
                )
                if r.returncode == 0 and r.stdout.strip():
                    return f"; sacct: {r.stdout.strip().splitlines()[0]}"
                break
        return ""

    def status_line(self, done: Sequence[int], states: dict[int, str]) -> str:
        """The progress line: shards done / running / pending, simulated hours, ETA."""
        sim_h, planned_h = 0.0, []
        for i in done:
            h = float(_run_record(self.out_dir, i, self.shards).get("simulated_s", 0)) / 3600.0
            sim_h += h
            planned_h.append(h)
        for i, st in states.items():
            m = _last_progress(self._log(i) or "") if st == "RUNNING" else None
            if m:
                h, rate, eta = float(m[2]), float(m[3]), _parse_clock(m[4])
                sim_h += h
                if eta is not None and int(m[0]) > 0:
                    planned_h.append(h + rate * eta / 3600.0)
        elapsed = time.monotonic() - self.started
        eta_s = None
        if planned_h and sim_h > 0:
            total_h = sum(planned_h) / len(planned_h) * self.shards
            eta_s = max(0.0, total_h - sim_h) / (sim_h / elapsed)
        running = sum(1 for s in states.values() if s == "RUNNING")
        jobs = ",".join(j["job"] for j in self.jobs)
        return (
            f"cdi-run: slurm job {jobs}: {len(done)}/{self.shards} shards done, {running} running, "
            f"{len(states) - running} queued; {sim_h:.2f} h simulated, elapsed {_clock(elapsed)}, "
            f"ETA {_clock(eta_s) if len(done) < self.shards else '0m00s'}"
        )

    def cancel(self) -> None:
        """Cancels every job of this sweep (scancel)."""
        if self.jobs:
            subprocess.run([self.scancel] + [j["job"] for j in self.jobs], capture_output=True)

    def follow(self) -> None:
        """Polls until every shard is done, resubmitting failed shards once.

        @throws SlurmError when a shard fails twice, squeue keeps failing, or the deadline passes
        """
        queue_errors, last_line = 0, ""
        while True:
            done = [i for i in range(self.shards) if shard_done(self.out_dir, i, self.shards)]
            states = self.queued([i for i in range(self.shards) if i not in done])
            if states is None:
                queue_errors += 1
                if queue_errors >= MAX_QUEUE_ERRORS:
                    self.cancel()
                    raise SlurmError(
                        f"squeue failed {queue_errors} times in a row; jobs "
                        f"{', '.join(j['job'] for j in self.jobs)} cancelled"
                    )
                states = {}
            else:
                queue_errors = 0
            failed = []
            if queue_errors == 0:
                for i in range(self.shards):
                    if i in done or i in states:
                        self.absent.pop(i, None)
                        continue
                    self.absent[i] = self.absent.get(i, 0) + 1
                    if self.absent[i] >= ABSENT_POLLS:
                        failed.append(i)
            line = self.status_line(done, {i: s for i, s in states.items() if i not in done})
            if line.split(", elapsed")[0] != last_line.split(", elapsed")[0] or len(done) == self.shards:
                self.progress(line)
                last_line = line
            if len(done) == self.shards:
                return
            if failed:
                again = [i for i in failed if self.attempts[i] < MAX_ATTEMPTS]
                lost = [i for i in failed if self.attempts[i] >= MAX_ATTEMPTS]
                if lost:
                    self.cancel()
                    why = "; ".join(f"shard {i}: log {self._log(i)}{self._accounting(i)}" for i in lost)
                    raise SlurmError(f"shards {lost} of {self.shards} failed {MAX_ATTEMPTS} times ({why})")
                for i in again:
                    self.progress(
                        f"cdi-run: shard {i} ended without its result (log {self._log(i)}"
                        f"{self._accounting(i)}); resubmitting it once"
                    )
                job = self.submit(again)
                self.progress(f"cdi-run: resubmitted shards {again} as job {job}")
            if self.deadline is not None and time.monotonic() - self.started > self.deadline:
                self.cancel()
                raise SlurmError(
                    f"deadline of {self.deadline:.0f} s passed with {len(done)}/{self.shards} shards "
                    "done; jobs cancelled"
                )
            time.sleep(self.poll)


def run(s: SlurmSweep) -> SweepSummary:
    """cdi-run sweep --slurm: submits every shard of `s`, follows, resubmits
    failed shards once, then merges and reports exactly as
    `cdi-run sweep --merge-only` does.

    @param s the sweep, its folder and its Slurm options
    @returns the merged summary (as summary.json holds it)
    @throws SlurmError see SlurmSweep.follow
    """
    from cdi_tools import sweep  # the in-process sweep's merge and report

    shards = s.shards
    job = s.submit(range(shards))
    s.progress(f"cdi-run: submitted {s.script} as job {job} (array 0-{shards - 1}, {s.cpus} CPUs per task)")
    try:
        s.follow()
    except KeyboardInterrupt:
        s.cancel()
        print(f"cdi-run: interrupted; cancelled jobs {', '.join(j['job'] for j in s.jobs)}", file=sys.stderr)
        raise
    t0 = time.monotonic()
    summary = sweep.report(s.out_dir, s.sweep_file)
    s.progress(f"cdi-run: merged {shards} shards in {time.monotonic() - t0:.1f} s")
    return summary


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """cdi-run sweep's --slurm options (argparse)."""
    g = parser.add_argument_group("Slurm (a cluster's login node; docs/guides/cluster.md)")
    g.add_argument("--slurm", action="store_true", help="run as a Slurm array job, one shard per task, then merge")
    g.add_argument("--shards", type=integer_in(1, 1000), default=8, help="array tasks (default 8)")
    g.add_argument(
        "--cpus-per-task", type=integer_in(1, 1024), default=1, help="CPUs per task, cdi-sweep --jobs (default 1)"
    )
    g.add_argument("--partition", default=None, help="Slurm partition (default: the cluster's)")
    g.add_argument("--time", dest="time_limit", default=None, help="time limit per task, sbatch --time")
    g.add_argument("--sbatch-arg", action="append", default=[], help="a further #SBATCH option (repeatable)")
    g.add_argument(
        "--poll", type=number_in(0.1, 3600.0, "s"), default=10.0, help="seconds between squeue polls (default 10)"
    )


def run_from_args(args: argparse.Namespace, sweep_file: str) -> SweepSummary:
    """run() with cdi-run's parsed arguments.

    @throws SlurmError when --shard or --merge-only is combined with --slurm, and see SlurmSweep and run
    """
    if args.shard or args.merge_only:
        raise SlurmError("--slurm runs every shard and merges: it does not combine with --shard or --merge-only")
    if args.jobs and args.jobs != args.cpus_per_task:
        raise SlurmError(f"--jobs {args.jobs} with --slurm: each task uses --cpus-per-task threads")
    return run(
        SlurmSweep(
            sweep_file,
            args.out,
            args.shards,
            cpus_per_task=args.cpus_per_task,
            partition=args.partition,
            time_limit=args.time_limit,
            sbatch_args=args.sbatch_arg,
            poll=args.poll,
        )
    )
