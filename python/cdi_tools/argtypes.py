"""argparse types that range-check numbers, their errors worded as the YAML
validation words them (value, what was expected), and the parser every cdi
Python tool uses.

The rule the C++ apps follow too (docs/reference/safety.md, "Every app
(command line)"): every numeric option is finite and in its range
(`integer_in`, `number_in`), and a parser refuses to run with a bare
`type=int` or `type=float`. `--check-options` checks a command line, prints
"command line ok" and exits 0 without running."""

import argparse
import math
import re
import sys
from collections.abc import Iterator, Sequence
from typing import Any, NoReturn

from cdi_tools.exit_codes import ExitCode

CHECK_OPTIONS = "--check-options"


class IntegerIn:
    """An argparse type: an integer in [lo, hi] (a decimal literal: no
    exponent, no fraction), errors as the YAML validation words them."""

    def __init__(self, lo: int, hi: int, unit: str = "") -> None:
        self.lo, self.hi, self.unit = lo, hi, unit
        self.__name__ = "integer"  # argparse names the type in its messages

    def range_text(self) -> str:
        return f"[{self.lo}, {self.hi}]" + (f" {self.unit}" if self.unit else "")

    def __call__(self, text: str) -> int:
        # A plain decimal literal, as the C++ apps take it: no blank, '+', '_' or exponent.
        v: int | None = int(text, 10) if re.fullmatch(r"-?[0-9]+", text) else None
        if v is None or not self.lo <= v <= self.hi:
            raise argparse.ArgumentTypeError(f"value '{text}': expected an integer in {self.range_text()}")
        return v


class NumberIn:
    """An argparse type: a finite number in [lo, hi] (NaN and ±inf never pass)."""

    def __init__(self, lo: float, hi: float, unit: str = "") -> None:
        self.lo, self.hi, self.unit = lo, hi, unit
        self.__name__ = "number"

    def range_text(self) -> str:
        return f"[{self.lo:g}, {self.hi:g}]" + (f" {self.unit}" if self.unit else "")

    def __call__(self, text: str) -> float:
        try:
            v = float(text)
        except ValueError:
            v = math.nan
        if not (math.isfinite(v) and self.lo <= v <= self.hi):
            raise argparse.ArgumentTypeError(f"value '{text}': expected a finite number in {self.range_text()}")
        return v


def integer_in(lo: int, hi: int, unit: str = "") -> IntegerIn:
    """An argparse type: an integer in [lo, hi] (`unit` in the message, if any)."""
    return IntegerIn(lo, hi, unit)


def number_in(lo: float, hi: float, unit: str = "") -> NumberIn:
    """An argparse type: a finite number in [lo, hi] (`unit` in the message, if any)."""
    return NumberIn(lo, hi, unit)


def parsers(parser: argparse.ArgumentParser) -> Iterator[argparse.ArgumentParser]:
    """`parser` and every subcommand's parser under it."""
    yield parser
    for a in parser._actions:
        if isinstance(a, argparse._SubParsersAction):
            for sub in dict.fromkeys(a.choices.values()):
                yield from parsers(sub)


def unchecked_numeric_options(parser: argparse.ArgumentParser) -> list[str]:
    """The options of `parser` (and its subcommands) with a bare int or float
    type: each numeric option takes integer_in or number_in."""
    return [
        f"{p.prog} {'/'.join(a.option_strings) or a.dest}"
        for p in parsers(parser)
        for a in p._actions
        if a.type in (int, float)
    ]


class Parser(argparse.ArgumentParser):
    """argparse with cdi's exit code for an unusable command line (64, not 2:
    2 means "peers not in time", exit_codes.py), the range rule for numeric
    options and --check-options."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.add_argument(
            CHECK_OPTIONS,
            action="store_true",
            default=argparse.SUPPRESS,
            help='check the command line (every option\'s range), print "command line ok" and exit 0 without running',
        )

    def error(self, message: str) -> NoReturn:
        self.print_usage(sys.stderr)
        print(f"{self.prog}: {message}", file=sys.stderr)
        sys.exit(ExitCode.USAGE)

    def parse_args(  # type: ignore[override]
        self, args: Sequence[str] | None = None, namespace: argparse.Namespace | None = None
    ) -> argparse.Namespace:
        unchecked = unchecked_numeric_options(self)
        if unchecked:
            print(
                f"{self.prog}: numeric options without a range (cdi_tools.argtypes.integer_in or number_in): "
                + ", ".join(unchecked),
                file=sys.stderr,
            )
            sys.exit(ExitCode.ERROR)
        ns = super().parse_args(args, namespace)
        if getattr(ns, "check_options", False):
            print("command line ok")
            sys.exit(ExitCode.OK)
        return ns
