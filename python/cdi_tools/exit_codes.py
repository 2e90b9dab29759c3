"""The exit codes of every cdi program, mirroring
common/include/cdi/common/exit_codes.h (docs/reference/safety.md)."""

import enum
import signal
import sys
from collections.abc import Callable
from types import FrameType


class ExitCode(enum.IntEnum):
    OK = 0  # done; every output written whole
    ERROR = 1  # bad input (config, option value, file, identity mismatch) or I/O error; no output changed
    NO_PEERS = 2  # peers or the first state did not come within the start-up timeout
    SAFE_STATE_FAULT = 3  # a fault after the start: the safe state was taken
    DAMAGED_LOG = 4  # a replayed log is truncated or corrupt
    REJECTED = 5  # nothing accepted, or more than the stated fraction rejected
    CHECK_FAILED = 6  # the job ran, but a result failed its check (cdi-run faults); the report says which
    NOT_ARMED = 7  # a replay or calibration ran, but a detector was armed on less than the stated fraction of it
    USAGE = 64  # the command line cannot be parsed
    INTERRUPTED = 130  # stopped by SIGINT/SIGTERM


HELP = (
    "exit codes: 0 ok; 1 bad input or I/O error (no output changed); 2 peers or first state not in time; "
    "3 fault after the start (safe state); 4 damaged replay log; 5 input rejected (nothing accepted, or more "
    "than the stated fraction rejected); 6 a result failed its check; 7 a detector armed on too little of the "
    "input; 64 unusable command line; 130 interrupted. "
    "See docs/reference/safety.md."
)


def run_interruptible(program: str, main: Callable[[], int]) -> int:
    """Runs a tool's main() with SIGINT and SIGTERM as an interruption: the
    signal unwinds the tool (open_atomic removes its temporary file, the
    target stays as it was), which says "<program>: interrupted by SIGx" and
    returns INTERRUPTED (130), as the C++ apps do."""
    received: list[int] = []

    def on_signal(signo: int, frame: FrameType | None) -> None:
        received.append(signo)
        raise KeyboardInterrupt

    previous = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        return main()
    except KeyboardInterrupt:
        name = signal.Signals(received[0]).name if received else "SIGINT"
        print(f"{program}: interrupted by {name}", file=sys.stderr)
        return ExitCode.INTERRUPTED
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
