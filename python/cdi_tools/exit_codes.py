"""The exit codes of every cdi program, mirroring
common/include/cdi/common/exit_codes.h (docs/reference/safety.md)."""

import enum


class ExitCode(enum.IntEnum):
    OK = 0  # done; every output written whole
    ERROR = 1  # bad input (config, option value, file, identity mismatch) or I/O error; no output changed
    NO_PEERS = 2  # peers or the first state did not come within the start-up timeout
    SAFE_STATE_FAULT = 3  # a fault after the start: the safe state was taken
    DAMAGED_LOG = 4  # a replayed log is truncated or corrupt
    REJECTED = 5  # nothing accepted, or more than the stated fraction rejected
    CHECK_FAILED = 6  # the job ran, but a result failed its check (cdi-run faults); the report says which
    USAGE = 64  # the command line cannot be parsed
    INTERRUPTED = 130  # stopped by SIGINT/SIGTERM


HELP = (
    "exit codes: 0 ok; 1 bad input or I/O error (no output changed); 2 peers or first state not in time; "
    "3 fault after the start (safe state); 4 damaged replay log; 5 input rejected (nothing accepted, or more "
    "than the stated fraction rejected); 6 a result failed its check; 64 unusable command line; 130 interrupted. "
    "See docs/reference/safety.md."
)
