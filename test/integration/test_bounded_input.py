"""Bounded work on any input (docs/reference/safety.md, "Bounded work on any
input"): every reader ends quickly with an error naming the path and what
was expected, whatever it is given, and leaves no file behind:
- a FIFO with no writer as the CSV of cdi-import, the replay log of
  cdi-observer, a --log of cdi-calibrate, and the log of cdi-plot: refused by
  type before it is opened (an open would wait for a writer for ever);
- a CSV line of NUL bytes, and a line longer than cdi-import's bound, a few
  megabytes each: refused naming the row, without reading the rest;
- a YAML alias bomb (13 nested anchors of 9 aliases, under a kilobyte that
  stands for 2.5e12 nodes) as an app's --arm file: refused naming the file and
  the node budget.
Each run has a generous subprocess timeout (TIMEOUT_S): the point is that it
ends, not how fast (the test prints the time each took; timing is never
asserted). The hostile inputs are generated here. No network is needed."""

import os
import shutil
import subprocess
import tempfile
import time
import unittest
from typing import Any

from test_safety import RIGID, SECOND, write_csv

from cdi_tools import auth, paths

TIMEOUT_S = 20  # an unbounded reader never returns; a bounded one takes well under a second
MAX_LINE_BYTES = 65536  # kMaxLineBytes, recording/include/cdi/recording/csv_import.h


class BoundedInput(unittest.TestCase):
    dir: str
    key: str
    log: str
    th: str

    @classmethod
    def setUpClass(cls) -> None:
        cls.dir = tempfile.mkdtemp(prefix="cdi-bounded-")
        cls.key = auth.write_key_file(os.path.join(cls.dir, "bus.key"))
        csv = os.path.join(cls.dir, "rec.csv")
        write_csv(csv)
        cls.log = os.path.join(cls.dir, "rec.lcm")
        r = cls.run_app("cdi-import", csv, "--arm", paths.config(RIGID), "--out", cls.log, "--key-file", cls.key)
        assert r.returncode == 0, r.stderr
        cls.th = os.path.join(cls.dir, "th.yaml")
        r = cls.run_app(
            "cdi-calibrate",
            "--arm",
            paths.config(RIGID),
            "--observer",
            paths.config(SECOND),
            "--log",
            cls.log,
            "--key-file",
            cls.key,
            "--out",
            cls.th,
        )
        assert r.returncode == 0, r.stderr

    @classmethod
    def tearDownClass(cls) -> None:
        shutil.rmtree(cls.dir, ignore_errors=True)

    @staticmethod
    def run_app(name: str, *args: str, **kw: Any) -> "subprocess.CompletedProcess[str]":
        return subprocess.run([paths.app(name), *args], capture_output=True, text=True, timeout=TIMEOUT_S, **kw)

    def timed(self, what: str, argv: list[str]) -> "subprocess.CompletedProcess[str]":
        start = time.monotonic()
        r = subprocess.run(argv, capture_output=True, text=True, timeout=TIMEOUT_S)
        print(f"\n  {what}: exit {r.returncode} after {time.monotonic() - start:.3f} s")
        return r

    def fifo(self, name: str) -> str:
        path = os.path.join(self.dir, name)
        if os.path.exists(path):
            os.unlink(path)
        os.mkfifo(path)
        return path

    def assert_no_temporary_files(self) -> None:
        self.assertEqual([n for n in os.listdir(self.dir) if ".tmp" in n], [])

    def test_a_fifo_input_is_refused_by_type_at_once(self) -> None:
        out = os.path.join(self.dir, "fifo_out.lcm")
        fifo = self.fifo("rec_fifo.csv")
        runs = {
            "cdi-import CSV": (
                [paths.app("cdi-import"), fifo, "--arm", paths.config(RIGID), "--out", out, "--key-file", self.key],
                "a CSV recording",
            ),
            "cdi-observer replay": (
                [
                    paths.app("cdi-observer"),
                    "--arm",
                    paths.config(RIGID),
                    "--observer",
                    paths.config(SECOND),
                    "--threshold",
                    self.th,
                    "--input-url",
                    f"file://{fifo}?speed=0",
                    "--lcm-url",
                    f"file://{out}?mode=w",
                    "--key-file",
                    self.key,
                ],
                "an LCM log to replay",
            ),
            "cdi-calibrate --log": (
                [
                    paths.app("cdi-calibrate"),
                    "--arm",
                    paths.config(RIGID),
                    "--observer",
                    paths.config(SECOND),
                    "--log",
                    fifo,
                    "--key-file",
                    self.key,
                    "--out",
                    os.path.join(self.dir, "fifo_th.yaml"),
                ],
                "an LCM log (--log)",
            ),
            "cdi-plot": (
                [paths.REPO + "/.venv/bin/cdi-plot", fifo, "--out", os.path.join(self.dir, "fifo.png")],
                "an LCM log",
            ),
        }
        for what, (argv, expected) in runs.items():
            with self.subTest(what):
                r = self.timed(what, argv)
                self.assertEqual(r.returncode, 1, r.stderr)
                self.assertIn(f"{fifo}: not a regular file (a FIFO): expected a regular file ({expected}", r.stderr)
                self.assertFalse(os.path.exists(out))
                self.assert_no_temporary_files()

    def import_error(self, name: str, body: bytes) -> str:
        csv = os.path.join(self.dir, name)
        write_csv(csv, rows=3)
        with open(csv, "ab") as f:
            f.write(body)
        out = os.path.join(self.dir, name + ".lcm")
        r = self.timed(
            f"cdi-import {name} ({os.path.getsize(csv)} bytes)",
            [paths.app("cdi-import"), csv, "--arm", paths.config(RIGID), "--out", out, "--key-file", self.key],
        )
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertFalse(os.path.exists(out))
        self.assert_no_temporary_files()
        return r.stderr

    def test_a_csv_line_of_nul_bytes_is_refused_naming_the_row(self) -> None:
        # A few megabytes of NUL bytes without a line end (a disk image, a copy of /dev/zero).
        err = self.import_error("nul.csv", b"\0" * (4 << 20))
        self.assertIn("nul.csv: row 5: value 'NUL byte at byte 1 of the line': expected a text file", err)

    def test_a_csv_line_beyond_the_bound_is_refused_naming_the_row(self) -> None:
        err = self.import_error("long.csv", b"0.004," + b"1" * (4 << 20) + b"\n")
        self.assertIn(f"long.csv: row 5: value 'a line longer than {MAX_LINE_BYTES} bytes'", err)
        # A line at the bound is read (and refused for what it holds: a cell of 65530 digits).
        err = self.import_error("at_bound.csv", b"0.004," + b"1" * (MAX_LINE_BYTES - 6) + b"\n")
        self.assertNotIn("longer than", err)
        self.assertIn("at_bound.csv: row 5", err)

    def test_a_yaml_alias_bomb_is_refused_naming_the_file_and_the_budget(self) -> None:
        lines = ["a0: &a0 [" + ",".join(["x"] * 9) + "]"]
        lines += [f"a{k}: &a{k} [" + ",".join([f"*a{k - 1}"] * 9) + "]" for k in range(1, 13)]
        bomb = os.path.join(self.dir, "bomb.yaml")
        with open(bomb, "w") as f:
            f.write("\n".join(lines) + "\n")
        r = self.timed(
            f"cdi-import --arm alias bomb ({os.path.getsize(bomb)} bytes)",
            [
                paths.app("cdi-import"),
                os.path.join(self.dir, "rec.csv"),
                "--arm",
                bomb,
                "--out",
                os.path.join(self.dir, "bomb.lcm"),
                "--key-file",
                self.key,
            ],
        )
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn(f"{bomb}: key 'a", r.stderr)
        self.assertIn("more than 100000 YAML nodes", r.stderr)


if __name__ == "__main__":
    unittest.main()
