"""Fault injection of the Python writer (python/cdi_tools/atomic.py,
docs/reference/safety.md, "The overwrite rule"): an error at each step of
open_atomic (create, write, fsync, close, rename) raises OutputError naming
the path, the step and the system's reason, leaves the previous target as
it was and no temporary file beside it.

The write error is the kernel's own: RLIMIT_FSIZE makes write(2) fail with
EFBIG once the file would pass the limit (SIGXFSZ ignored). The errors at
create, fsync, close and rename, which a test cannot make the kernel give
on a healthy file system, are injected at that one call (the step's
function raises the errno a failing disk or a full NFS server gives); the
rest of the writer runs for real on a real folder."""

import contextlib
import errno
import os
import resource
import shutil
import signal
import stat
import tempfile
import unittest
from collections.abc import Callable, Iterator
from typing import IO, Any
from unittest import mock

from cdi_tools import atomic

OLD = "the previous file\n"
REAL_OPEN, REAL_FDOPEN = os.open, os.fdopen  # before any test replaces them
NEW = "x" * 1000  # less than one buffer: it reaches the file at the writer's flush, its "write" step


def fail_with(code: int, what: str) -> Callable[..., Any]:
    """A replacement for one system call that fails as the kernel would, with `code`."""

    def failing(*_args: Any, **_kw: Any) -> Any:
        raise OSError(code, os.strerror(code), what)

    return failing


@contextlib.contextmanager
def file_size_limit(limit: int) -> Iterator[None]:
    """RLIMIT_FSIZE (soft) at `limit` bytes with SIGXFSZ ignored: a write past it fails with EFBIG."""
    soft, hard = resource.getrlimit(resource.RLIMIT_FSIZE)
    previous = signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    resource.setrlimit(resource.RLIMIT_FSIZE, (limit, hard))
    try:
        yield
    finally:
        resource.setrlimit(resource.RLIMIT_FSIZE, (soft, hard))
        signal.signal(signal.SIGXFSZ, previous)


class ClosingFails:
    """The file open_atomic writes, whose close does close the descriptor and
    then reports `code` (as close(2) on NFS reports a write-back error)."""

    def __init__(self, f: IO[Any], code: int) -> None:
        self._f, self._code = f, code

    def __getattr__(self, name: str) -> Any:
        return getattr(self._f, name)

    def close(self) -> None:
        self._f.close()
        raise OSError(self._code, os.strerror(self._code))


class AtomicWriterFaults(unittest.TestCase):
    def setUp(self) -> None:
        self.dir = tempfile.mkdtemp(prefix="cdi-atomic-")
        self.addCleanup(shutil.rmtree, self.dir, True)
        self.target = os.path.join(self.dir, "out.txt")
        atomic.write_atomic(self.target, OLD)

    def assert_untouched(self, e: atomic.OutputError, step: str, code: int) -> None:
        """The error names the target, the step and the reason; the old file stands alone in its folder."""
        self.assertEqual(e.errno, code)
        self.assertIn(f"{self.target}: {step}", str(e))
        self.assertIn(os.strerror(code), str(e))
        self.assertIn("the existing file is untouched", str(e))
        with open(self.target) as f:
            self.assertEqual(f.read(), OLD)
        self.assertEqual(os.listdir(self.dir), ["out.txt"])

    def write(self) -> atomic.OutputError:
        with self.assertRaises(atomic.OutputError) as cm:
            with atomic.open_atomic(self.target, tool="") as f:
                f.write(NEW)
        return cm.exception

    def test_create(self) -> None:
        for code in (errno.EACCES, errno.ENOSPC, errno.EIO):
            with self.subTest(errno=errno.errorcode[code]):

                def create(path: str, flags: int, *args: Any, code: int = code) -> int:
                    if ".tmp-" in path:
                        raise OSError(code, os.strerror(code), path)
                    return REAL_OPEN(path, flags, *args)

                with mock.patch.object(atomic.os, "open", create):
                    e = self.write()
                self.assert_untouched(e, "cannot create the temporary file", code)

    def test_create_in_a_missing_folder(self) -> None:
        with self.assertRaises(atomic.OutputError) as cm:
            atomic.write_atomic(os.path.join(self.dir, "no", "such.txt"), NEW)
        self.assertEqual(cm.exception.errno, errno.ENOENT)
        self.assertIn("nothing written", str(cm.exception))
        self.assertEqual(os.listdir(self.dir), ["out.txt"])

    def test_write_past_the_file_size_limit(self) -> None:
        # The kernel's EFBIG from write(2) at the flush: the first 100 bytes fit, the rest does not.
        with file_size_limit(100):
            e = self.write()
        self.assert_untouched(e, "write", errno.EFBIG)

    def test_write_that_fails_in_the_block(self) -> None:
        # A write that fails inside the caller's block (the text layer passes a
        # write larger than its buffer on at once, as savefig and a full disk
        # do): the error names the output and the step, not a bare
        # "[Errno 27]", and the target stays.
        with file_size_limit(4096), self.assertRaises(atomic.OutputError) as cm:
            with atomic.open_atomic(self.target, tool="") as f:
                f.write("y" * 1000000)
        self.assertEqual(cm.exception.errno, errno.EFBIG)
        self.assertIn(f"{self.target}: write: ", str(cm.exception))
        self.assertIn("the existing file is untouched", str(cm.exception))
        with open(self.target) as f:
            self.assertEqual(f.read(), OLD)
        self.assertEqual(os.listdir(self.dir), ["out.txt"])

    def test_fsync(self) -> None:
        for code in (errno.EIO, errno.ENOSPC):
            with self.subTest(errno=errno.errorcode[code]):
                with mock.patch.object(atomic.os, "fsync", fail_with(code, "fsync")):
                    e = self.write()
                self.assert_untouched(e, "fsync", code)

    def test_close(self) -> None:
        for code in (errno.EIO, errno.ENOSPC):
            with self.subTest(errno=errno.errorcode[code]):
                with mock.patch.object(
                    atomic.os, "fdopen", lambda *a, code=code, **kw: ClosingFails(REAL_FDOPEN(*a, **kw), code)
                ):
                    e = self.write()
                self.assert_untouched(e, "close", code)

    def test_rename(self) -> None:
        for code in (errno.EACCES, errno.ENOSPC, errno.EIO, errno.EXDEV):
            with self.subTest(errno=errno.errorcode[code]):
                with mock.patch.object(atomic.os, "replace", fail_with(code, "rename")):
                    e = self.write()
                self.assert_untouched(e, "rename of ", code)

    def test_a_write_that_succeeds_replaces_the_file(self) -> None:
        # The same writer without a fault (what the faults above are measured against).
        with atomic.open_atomic(self.target, tool="") as f:
            f.write(NEW)
        with open(self.target) as f:
            self.assertEqual(f.read(), NEW)
        self.assertEqual(os.listdir(self.dir), ["out.txt"])

    def test_a_replacement_keeps_the_targets_mode_and_a_hard_link_the_old_content(self) -> None:
        link = os.path.join(self.dir, "link.txt")
        os.link(self.target, link)
        for mode in (0o600, 0o640, 0o664):
            os.chmod(self.target, mode)
            # The mode holds from the first byte: no reader outside it sees the temporary file's content.
            with atomic.open_atomic(self.target, tool="") as f:
                temp = [n for n in os.listdir(self.dir) if n.startswith(".out.txt.tmp-")]
                self.assertEqual(len(temp), 1)
                self.assertEqual(stat.S_IMODE(os.stat(os.path.join(self.dir, temp[0])).st_mode), mode)
                f.write(NEW)
            self.assertEqual(stat.S_IMODE(os.stat(self.target).st_mode), mode)
        with open(link) as f:
            self.assertEqual(f.read(), OLD)  # the rename gave the path a new file
        # An fchmod that fails is an error naming the step; the file stays as it was.
        os.remove(link)
        atomic.write_atomic(self.target, OLD, tool="")
        with mock.patch("os.fchmod", side_effect=OSError(errno.EPERM, os.strerror(errno.EPERM))):
            self.assert_untouched(self.write(), "keeping the mode of the file it replaces", errno.EPERM)


if __name__ == "__main__":
    unittest.main()
