"""Every numeric option of every cdi program is finite and in its documented
range (docs/reference/safety.md, "Every app (command line)").

The table is generated from the programs themselves, so that a new option
joins it without an edit here:
- the C++ apps (every apps/*/main.cc): each option of their --help whose
  CLI11 type is numeric (INT, UINT, FLOAT, ...) with the range its cdi
  validator documents ("in [min, max] unit", "0 or in [min, max] unit");
- the Python tools (every cdi_tools module with a parser()): each argparse
  option, of every subcommand, whose type is integer_in or number_in.
A numeric option without a documented range fails the test. Each option is
given NaN, inf, -inf, 0, -1 and 1e308 (as --option=value) with --check-options (parse and
check, then exit 0 without running): a value outside the range or not
finite is refused with exit 64 and a message naming the option, any other
is accepted. Then the watchdog timeouts of cdi-plant and cdi-reaction are
refused at NaN, inf and 0 on a command line that would run, and a real-time
plant is refused without its controller."""

import argparse
import contextlib
import glob
import importlib
import io
import math
import os
import re
import subprocess
import tempfile
import unittest
from collections.abc import Callable
from dataclasses import dataclass

from cdi_tools import paths
from cdi_tools.argtypes import CHECK_OPTIONS, IntegerIn, NumberIn

USAGE = 64  # ExitCode::kUsage (common/include/cdi/common/exit_codes.h)
VALUES = ("nan", "inf", "-inf", "0", "-1", "1e308")
# Any existing file for a required FILE option (--check-options reads none).
SOME_FILE = paths.config("config/arms/rigid_2link.yaml")
WATCHDOGS = {
    "cdi-plant": ("--command-timeout", "--startup-timeout"),
    "cdi-reaction": ("--state-timeout", "--observer-timeout", "--startup-timeout"),
}


@dataclass(frozen=True)
class Numeric:
    """A numeric option and the range its help documents."""

    program: str
    option: str
    integer: bool
    lo: float
    hi: float
    zero_ok: bool  # "0 or in [lo, hi]": 0 is the option's documented "off"
    is_list: bool  # takes several values (each checked)

    def accepts(self, text: str) -> bool:
        if self.integer and not re.fullmatch(r"-?[0-9]+", text):
            return False
        v = float(text)
        return math.isfinite(v) and (self.lo <= v <= self.hi or (self.zero_ok and v == 0.0))


def cpp_apps() -> list[str]:
    return sorted(os.path.basename(os.path.dirname(p)) for p in glob.glob(os.path.join(paths.REPO, "apps/*/main.cc")))


# "  --rate FLOAT:in [10, 100000] Hz   control rate [Hz]", "  csv TEXT REQUIRED ...".
OPTION_LINE = re.compile(r"^  (?:-\w, )?(?P<name>--[\w-]+|\w+) (?P<type>[A-Z]+)(?P<rest>.*)$")
RANGE = re.compile(r"^:(?P<zero>0 or )?in \[(?P<lo>[^,\]]+), (?P<hi>[^\]]+)\]")
NUMERIC_TYPES = ("INT", "UINT", "FLOAT", "NUMBER", "COMPLEX")


@dataclass(frozen=True)
class CppHelp:
    numeric: list[Numeric]
    undocumented: list[str]  # numeric options without a range in the help
    required: list[str]  # the arguments the command line needs besides the one tested


def cpp_help(app: str) -> CppHelp:
    r = subprocess.run([paths.app(app), "--help"], capture_output=True, text=True, timeout=30)
    assert r.returncode == 0, f"{app} --help: exit {r.returncode}: {r.stderr}"
    numeric: list[Numeric] = []
    undocumented: list[str] = []
    required: list[str] = []
    for line in r.stdout.splitlines():
        m = OPTION_LINE.match(line)
        if m is None:
            continue
        name, type_, rest = m["name"], m["type"], m["rest"]
        if " REQUIRED" in rest:
            value = SOME_FILE if ":FILE" in rest else os.path.join(tempfile.gettempdir(), "cdi-options-unused")
            required += [value] if not name.startswith("-") else [name, value]
        if type_ not in NUMERIC_TYPES:
            continue
        rng = RANGE.match(rest)
        if rng is None:
            undocumented.append(f"{app} {name}")
            continue
        numeric.append(
            Numeric(
                app,
                name,
                type_ in ("INT", "UINT"),
                float(rng["lo"]),
                float(rng["hi"]),
                rng["zero"] is not None,
                " ..." in rest or re.search(r"\] \S* ?x \d", rest) is not None,
            )
        )
    return CppHelp(numeric, undocumented, required)


def python_tools() -> list[str]:
    """The cdi_tools modules with a command line (a parser() function)."""
    found = []
    for p in sorted(glob.glob(os.path.join(paths.REPO, "python", "cdi_tools", "*.py"))):
        with open(p, encoding="utf-8") as f:
            if re.search(r"^def parser\(\)", f.read(), re.M):
                found.append(os.path.splitext(os.path.basename(p))[0])
    return found


@dataclass(frozen=True)
class PyOption:
    numeric: Numeric
    argv: list[str]  # the subcommand and the required arguments before the option


def required_argv(p: argparse.ArgumentParser) -> list[str]:
    argv: list[str] = []
    for a in p._actions:
        if isinstance(a, argparse._SubParsersAction) or not (a.required or not a.option_strings):
            continue
        value = str(a.choices[0]) if a.choices else "x"  # type: ignore[index]
        argv += [value] if not a.option_strings else [a.option_strings[0], value]
    return argv


def python_options(module: str) -> tuple[list[PyOption], list[str]]:
    """The numeric options of a tool's parser and subcommands, and the options
    whose type is no range-checked one."""
    top = importlib.import_module(f"cdi_tools.{module}").parser()
    found: list[PyOption] = []
    unchecked: list[str] = []

    def walk(p: argparse.ArgumentParser, prefix: list[str]) -> None:
        here = prefix + required_argv(p)
        for a in p._actions:
            if isinstance(a, argparse._SubParsersAction):
                for name, sub in a.choices.items():
                    walk(sub, here + [name])
            elif isinstance(a.type, (IntegerIn, NumberIn)):
                t = a.type
                found.append(
                    PyOption(
                        Numeric(
                            f"{module} {' '.join(prefix)}".strip(),
                            a.option_strings[0],
                            isinstance(t, IntegerIn),
                            float(t.lo),
                            float(t.hi),
                            False,
                            a.nargs in ("+", "*"),
                        ),
                        here,
                    )
                )
            elif a.type is not None:
                unchecked.append(f"{p.prog} {'/'.join(a.option_strings) or a.dest}: type {a.type!r}")

    walk(top, [])
    return found, unchecked


def run_python(module: str, argv: list[str]) -> tuple[int, str]:
    """The tool's parser on argv, in this process: its exit code and stderr."""
    err = io.StringIO()
    code: object = None
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            importlib.import_module(f"cdi_tools.{module}").parser().parse_args(argv)
        except SystemExit as e:
            code = e.code
    return (0 if code is None else int(code)), err.getvalue()  # type: ignore[call-overload]


class Options(unittest.TestCase):
    def check(self, n: Numeric, run: Callable[[str], tuple[int, str]]) -> None:
        for value in VALUES:
            with self.subTest(program=n.program, option=n.option, value=value):
                rc, err = run(value)
                if n.accepts(value):
                    self.assertEqual(rc, 0, f"{n.program} {n.option} {value}: expected accepted\n{err}")
                else:
                    self.assertEqual(rc, USAGE, f"{n.program} {n.option} {value}: expected refused (64)\n{err}")
                    self.assertIn(n.option, err)
                    if not n.is_list:  # a list's "-inf" may end the list instead ("expected at least 2")
                        self.assertIn(f"'{value}'", err)

    def test_cpp_apps(self) -> None:
        apps = cpp_apps()
        self.assertGreaterEqual(len(apps), 8, apps)  # cdi-plant, -reaction, -observer, ... (a wrong glob finds none)
        total = 0
        for app in apps:
            h = cpp_help(app)
            self.assertEqual(h.undocumented, [], "numeric options without a documented range")
            for n in h.numeric:
                total += 1
                values = 3 if n.is_list else 1  # a list option takes 2 to 3 values at least (--force-point)

                def run(
                    value: str, n: Numeric = n, h: CppHelp = h, values: int = values, app: str = app
                ) -> tuple[int, str]:
                    r = subprocess.run(
                        [paths.app(app), *h.required, f"{n.option}={value}", *[value] * (values - 1), CHECK_OPTIONS],
                        capture_output=True,
                        text=True,
                        timeout=60,
                        cwd=paths.REPO,
                    )
                    return r.returncode, r.stderr

                self.check(n, run)
        self.assertGreater(total, 40)  # the table is the apps' options, not an empty parse

    def test_python_tools(self) -> None:
        tools = python_tools()
        self.assertIn("cli", tools)
        total = 0
        for module in tools:
            found, unchecked = python_options(module)
            self.assertEqual(unchecked, [], "options with a type that is no integer_in / number_in")
            for o in found:
                total += 1

                def run(value: str, o: PyOption = o, module: str = module) -> tuple[int, str]:
                    return run_python(module, [*o.argv, f"{o.numeric.option}={value}", CHECK_OPTIONS])

                self.check(o.numeric, run)
        self.assertGreater(total, 8)

    def test_check_options_says_ok(self) -> None:
        r = subprocess.run([paths.app("cdi-plant"), CHECK_OPTIONS], capture_output=True, text=True, timeout=30)
        self.assertEqual((r.returncode, r.stdout), (0, "command line ok\n"), r.stderr)
        rc, _ = run_python("cli", ["faults", "--out", "x", CHECK_OPTIONS])
        self.assertEqual(rc, 0)

    def test_watchdogs_cannot_be_switched_off(self) -> None:
        # A command line that would run (no --check-options): refused at the
        # parse, before any peer is awaited (the timeout of 60 s would fail it).
        for app, options in WATCHDOGS.items():
            for option in options:
                for value in ("nan", "inf", "-inf", "0", "-1"):
                    with self.subTest(app=app, option=option, value=value):
                        r = subprocess.run(
                            [paths.app(app), option, value, "--lcm-url", "memq://"],
                            capture_output=True,
                            text=True,
                            timeout=60,
                            cwd=paths.REPO,
                        )
                        self.assertEqual(r.returncode, USAGE, r.stderr)
                        self.assertIn(option, r.stderr)
        for option, value in (("--brake-damping", "0"), ("--brake-damping", "nan"), ("--accuracy", "nan")):
            with self.subTest(option=option, value=value):
                r = subprocess.run([paths.app("cdi-plant"), option, value], capture_output=True, text=True, timeout=60)
                self.assertEqual(r.returncode, USAGE, r.stderr)
                self.assertIn(option, r.stderr)

    def test_realtime_plant_waits_for_its_controller(self) -> None:
        for wait_for in ([""], ["observer"]):
            with self.subTest(wait_for=wait_for):
                r = subprocess.run(
                    [paths.app("cdi-plant"), "--mode", "realtime", "--wait-for", *wait_for, CHECK_OPTIONS],
                    capture_output=True,
                    text=True,
                    timeout=60,
                )
                self.assertEqual(r.returncode, USAGE, r.stderr)
                self.assertIn("--wait-for", r.stderr)
                self.assertIn("'reaction'", r.stderr)
        r = subprocess.run(
            [paths.app("cdi-plant"), "--mode", "realtime", "--wait-for", "reaction", "observer", CHECK_OPTIONS],
            capture_output=True,
            text=True,
            timeout=60,
        )
        self.assertEqual(r.returncode, 0, r.stderr)

    def test_seed_does_not_wrap(self) -> None:
        for value in ("-1", "18446744073709551615", "1.5"):
            with self.subTest(value=value):
                r = subprocess.run(
                    [paths.app("cdi-plant"), "--seed", value, CHECK_OPTIONS], capture_output=True, text=True, timeout=60
                )
                self.assertEqual(r.returncode, USAGE, r.stderr)
                self.assertIn("--seed", r.stderr)


if __name__ == "__main__":
    unittest.main()
