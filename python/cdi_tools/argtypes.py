"""argparse types that range-check numbers, their errors worded as the YAML
validation words them (value, what was expected)."""

import argparse
import math
import sys
from typing import Callable, NoReturn

from cdi_tools.exit_codes import ExitCode


class Parser(argparse.ArgumentParser):
    """argparse with cdi's exit code for an unusable command line (64, not 2:
    2 means "peers not in time", exit_codes.py)."""

    def error(self, message: str) -> NoReturn:
        self.print_usage(sys.stderr)
        print(f"{self.prog}: {message}", file=sys.stderr)
        sys.exit(ExitCode.USAGE)


def integer_in(lo: int, hi: int) -> Callable[[str], int]:
    """An argparse type: an integer in [lo, hi], errors as the YAML validation words them."""

    def parse(text: str) -> int:
        try:
            v = int(text, 10)
        except ValueError:
            v = None
        if v is None or not lo <= v <= hi:
            raise argparse.ArgumentTypeError(f"value '{text}': expected an integer in [{lo}, {hi}]")
        return v

    return parse


def number_in(lo: float, hi: float) -> Callable[[str], float]:
    """An argparse type: a finite number in [lo, hi]."""

    def parse(text: str) -> float:
        try:
            v = float(text)
        except ValueError:
            v = math.nan
        if not (math.isfinite(v) and lo <= v <= hi):
            raise argparse.ArgumentTypeError(f"value '{text}': expected a finite number in [{lo:g}, {hi:g}]")
        return v

    return parse
