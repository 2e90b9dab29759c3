"""The one check every Python reader of an input file makes before it opens
it (the twin of cdi/common/input_file.h): the path must name a regular file.
Opening a FIFO blocks until a writer comes, a device such as /dev/zero has no
end, a directory is no file: each is refused by its type, from stat(2),
without opening it, naming the path, what it is and what was expected."""

import os
import stat


class NotARegularFile(ValueError):
    """An input path names something other than a regular file."""


def kind(mode: int) -> str:
    """What a stat(2) mode is, with its article ("a FIFO", "a directory", ...)."""
    for test, name in (
        (stat.S_ISREG, "a regular file"),
        (stat.S_ISDIR, "a directory"),
        (stat.S_ISFIFO, "a FIFO"),
        (stat.S_ISCHR, "a character device"),
        (stat.S_ISBLK, "a block device"),
        (stat.S_ISSOCK, "a socket"),
    ):
        if test(mode):
            return name
    return "not a file"


def require_regular_file(path: str, what: str) -> None:
    """Refuses `path` unless it is a regular file (symbolic links followed),
    without opening it. A path that does not exist passes: the caller's open
    names it.
    @param path the input file
    @param what what the file should hold, for the message (e.g. "an LCM log")
    @throws NotARegularFile "<path>: not a regular file (<kind>): expected a regular file (<what>)\""""
    try:
        mode = os.stat(path).st_mode
    except OSError:
        return
    if not stat.S_ISREG(mode):
        raise NotARegularFile(f"{path}: not a regular file ({kind(mode)}): expected a regular file ({what})")
