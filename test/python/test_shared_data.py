"""Unit tests of the data C++ and Python share (cmake/SharedData.cmake):
messages/channels.json (channel names, traffic classes, the default LCM URL)
and sweep/report_columns.json (the sweep report's CSV columns). Python reads
each file as it stands, the built C++ apps carry the same values (their
headers are generated from the files), bad files are refused with the file
and the key (by Python and by CMake's generator, `cmake -P`), and
scripts/check_docs.py catches a page that disagrees with a file. No process
runs but one app's --help and cmake."""

import copy
import csv
import importlib.util
import json
import os
import shutil
import subprocess
import tempfile
import unittest
from types import ModuleType
from typing import Any

from cdi_tools import paths, sweep


def check_docs() -> ModuleType:
    """scripts/check_docs.py as a module (a script, not a package)."""
    spec = importlib.util.spec_from_file_location("check_docs", os.path.join(paths.REPO, "scripts", "check_docs.py"))
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def load(relative: str) -> Any:
    with open(os.path.join(paths.REPO, relative), encoding="utf-8") as f:
        return json.load(f)


class ChannelsTest(unittest.TestCase):
    def test_python_reads_the_file(self) -> None:
        data = load("messages/channels.json")
        offsets = {c["constant"]: c["offset"] for c in data["traffic_classes"]}
        self.assertEqual(paths.channel_names(), [c["name"] for c in data["channels"]])
        self.assertEqual(paths.channel_ports(), {c["name"]: offsets[c["class"]] for c in data["channels"]})
        self.assertEqual(paths.traffic_classes(), sorted(set(offsets.values())))
        self.assertEqual(paths.default_lcm_url(), data["default_url"]["value"])
        self.assertEqual(len(paths.channel_names()), 8)  # an empty or truncated read fails here

    def test_cpp_app_has_the_default_url(self) -> None:
        """cdi-plant's default --lcm-url is kDefaultUrl of the header CMake generated from the file."""
        out = subprocess.run([paths.app("cdi-plant"), "--help"], capture_output=True, text=True, check=True).stdout
        self.assertIn(f"--lcm-url TEXT={paths.default_lcm_url()}", out)

    def test_bad_file_names_file_and_key(self) -> None:
        data = load("messages/channels.json")
        cases: dict[str, tuple[Any, str]] = {}
        unknown_class = copy.deepcopy(data)
        unknown_class["channels"][2]["class"] = "kPortNone"
        cases["unknown class"] = (unknown_class, "channels.2.class: 'kPortNone'")
        no_url = copy.deepcopy(data)
        del no_url["default_url"]["value"]
        cases["no URL"] = (no_url, "default_url.value: None")
        bad_offset = copy.deepcopy(data)
        bad_offset["traffic_classes"][1]["offset"] = "1"
        cases["offset not a number"] = (bad_offset, "traffic_classes.1.offset: '1' (expected int)")
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "channels.json")
            for name, (content, expected) in cases.items():
                with self.subTest(name):
                    with open(path, "w", encoding="utf-8") as f:
                        json.dump(content, f)
                    with self.assertRaises(RuntimeError) as e:
                        paths.load_channels(path)
                    self.assertIn(path, str(e.exception))
                    self.assertIn(expected, str(e.exception))

    def test_check_docs_catches_a_class_the_page_does_not_have(self) -> None:
        """The traffic classes table of docs/reference/processes.md agrees with the file; moving a
        channel to another class in a copy of the file is reported."""
        docs = check_docs()
        with tempfile.TemporaryDirectory() as root:
            os.makedirs(os.path.join(root, "docs", "reference"))
            os.makedirs(os.path.join(root, "messages"))
            shutil.copy(
                os.path.join(paths.REPO, "docs", "reference", "processes.md"), os.path.join(root, "docs", "reference")
            )
            shutil.copy(paths.CHANNELS_FILE, os.path.join(root, "messages"))
            self.assertEqual(docs.channel_table(root), [])
            data = load("messages/channels.json")
            moved = next(c for c in data["channels"] if c["name"] == "ARM_STATE")
            moved["class"] = "kPortCommand"
            with open(os.path.join(root, "messages", "channels.json"), "w", encoding="utf-8") as f:
                json.dump(data, f)
            self.assertEqual(
                docs.channel_table(root),
                [
                    "docs/reference/processes.md: the traffic classes table puts ARM_STATE on +1, "
                    "messages/channels.json on +2"
                ],
            )


class SweepColumnsTest(unittest.TestCase):
    def test_python_reads_the_file(self) -> None:
        data = load("sweep/report_columns.json")
        cols = sweep.report_columns()
        self.assertEqual(list(cols.rows_always), data["rows"]["always"])
        self.assertEqual(list(cols.rows_per_limit_rate), data["rows"]["per_limit_rate"])
        self.assertEqual(
            (cols.rows_spatial, cols.rows_target_axis, cols.rows_last),
            (data["rows"]["spatial"], data["rows"]["target_axis"], data["rows"]["last"]),
        )
        self.assertEqual(list(cols.conditions), data["conditions"])
        self.assertEqual(cols.rows_always[0], "item")  # read_row_files sorts by column 0, the item

    def test_bad_file_names_file_and_key(self) -> None:
        data = load("sweep/report_columns.json")
        data["rows"]["always"] = []
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "report_columns.json")
            with open(path, "w", encoding="utf-8") as f:
                json.dump(data, f)
            with self.assertRaises(ValueError) as e:
                sweep.load_report_columns(path)
        self.assertIn(f"{path}: key rows.always: []", str(e.exception))

    def test_rows_file_without_a_column_is_refused(self) -> None:
        cols = sweep.report_columns()
        header = [c for c in cols.rows_always if c != "delay_s"] + [cols.rows_last]
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "rows.csv")
            with open(path, "w", newline="", encoding="utf-8") as f:
                csv.writer(f, lineterminator="\n").writerows([header, ["0"] * len(header)])
            with self.assertRaises(ValueError) as e:
                sweep.read_row_files([path])
            self.assertIn(f"{path}: header lacks the columns delay_s", str(e.exception))
            with open(path, "w", newline="", encoding="utf-8") as f:
                csv.writer(f, lineterminator="\n").writerows([[*cols.rows_always, cols.rows_last]])
            self.assertEqual(sweep.read_row_files([path]), ([*cols.rows_always, cols.rows_last], []))

    def test_check_docs_catches_a_column_the_page_does_not_describe(self) -> None:
        docs = check_docs()
        with tempfile.TemporaryDirectory() as root:
            os.makedirs(os.path.join(root, "docs", "reference"))
            os.makedirs(os.path.join(root, "sweep"))
            page = os.path.join(paths.REPO, "docs", "reference", "sweep-report.md")
            shutil.copy(page, os.path.join(root, "docs", "reference"))
            shutil.copy(sweep.COLUMNS_FILE, os.path.join(root, "sweep"))
            self.assertEqual(docs.sweep_columns(root), [])
            data = load("sweep/report_columns.json")
            data["rows"]["always"].append("new_column_s")
            data["conditions"].append("new_statistic_ms")
            with open(os.path.join(root, "sweep", "report_columns.json"), "w", encoding="utf-8") as f:
                json.dump(data, f)
            self.assertEqual(
                docs.sweep_columns(root),
                [
                    "docs/reference/sweep-report.md: does not describe the column `new_column_s`",
                    "docs/reference/sweep-report.md: does not describe the column `new_statistic_ms`",
                ],
            )


def generate(tmp: str, function: str, data: Any, *extra: str) -> "subprocess.CompletedProcess[str]":
    """Runs cmake/SharedData.cmake's `function` on `data` (written to tmp/data.json) in `cmake -P`."""
    cmake = shutil.which("cmake")
    assert cmake is not None, "cmake not on PATH"
    json_path, script = os.path.join(tmp, "data.json"), os.path.join(tmp, "generate.cmake")
    with open(json_path, "w", encoding="utf-8") as f:
        json.dump(data, f)
    with open(script, "w", encoding="utf-8") as f:
        f.write("cmake_minimum_required(VERSION 3.22)\n")  # the project's policies (IN_LIST)
        f.write(f'include("{os.path.join(paths.REPO, "cmake", "SharedData.cmake")}")\n')
        f.write(f'{function}("{json_path}" {" ".join(extra)} "{os.path.join(tmp, "out.h")}")\n')
    return subprocess.run([cmake, "-P", script], capture_output=True, text=True, timeout=60)


class CMakeGeneratorTest(unittest.TestCase):
    """The header generator refuses what Python refuses, naming the file and the key."""

    def test_the_files_generate_the_builds_headers(self) -> None:
        template = os.path.join(paths.REPO, "messages", "channels.h.in")
        built = {
            "cdi_generate_channels": (
                "messages/channels.json",
                os.path.join(paths.BUILD, "generated", "messages", "include", "cdi", "messages", "channels.h"),
                [f'"{template}"'],
            ),
            "cdi_generate_sweep_columns": (
                "sweep/report_columns.json",
                os.path.join(paths.BUILD, "generated", "sweep", "sweep_columns.h"),
                [],
            ),
        }
        for function, (source, header, extra) in built.items():
            with self.subTest(function), tempfile.TemporaryDirectory() as tmp:
                r = generate(tmp, function, load(source), *extra)
                self.assertEqual(r.returncode, 0, r.stderr)
                with open(os.path.join(tmp, "out.h"), encoding="utf-8") as f, open(header, encoding="utf-8") as g:
                    self.assertEqual(f.read(), g.read())

    def test_bad_items_are_named(self) -> None:
        template = os.path.join(paths.REPO, "messages", "channels.h.in")
        columns = load("sweep/report_columns.json")
        bad_name = copy.deepcopy(columns)
        bad_name["rows"]["always"][2] = "bad name"
        empty = copy.deepcopy(columns)
        empty["rows"]["per_limit_rate"] = []
        channels = load("messages/channels.json")
        two_lines = copy.deepcopy(channels)
        two_lines["default_url"]["doc"].append("two\nlines")
        cases = {
            "a column name with a space": (
                "cdi_generate_sweep_columns",
                bad_name,
                [],
                'key rows.always.2: "bad name" is not a column name',
            ),
            "no per-rate column": (
                "cdi_generate_sweep_columns",
                empty,
                [],
                "key rows.per_limit_rate: [] (expected an array of at least one item",
            ),
            "a doc line with a line break": (
                "cdi_generate_channels",
                two_lines,
                [f'"{template}"'],
                f"key default_url.doc.{len(channels['default_url']['doc'])}: ",
            ),
        }
        for name, (function, data, extra, message) in cases.items():
            with self.subTest(name), tempfile.TemporaryDirectory() as tmp:
                r = generate(tmp, function, data, *extra)
                self.assertNotEqual(r.returncode, 0, name)
                text = " ".join(r.stderr.split())  # CMake folds long messages
                self.assertIn(f"{os.path.join(tmp, 'data.json')}: {message}", text)
                self.assertFalse(os.path.exists(os.path.join(tmp, "out.h")))


if __name__ == "__main__":
    unittest.main()
