"""The one way cdi's Python tools write an output file (the twin of
common/include/cdi/common/atomic_file.h): into a temporary file beside the
target, every write and the close checked, fsync, then rename over the
target and fsync of the directory. On any error the temporary file is
removed, the target is untouched and an OutputError names the path and the
system's reason. Overwrite rule: an existing target is replaced atomically
and the writer says `<tool>: replacing PATH` on stderr. The replacement
keeps the target's permission bits, and its owner and group where the
system allows it; a hard link to the old target keeps the old content (the
rename gives the path a new file).
"""

import contextlib
import errno
import itertools
import os
import stat
import sys
from collections.abc import Iterator, Sequence
from typing import IO, Any

_counter = itertools.count()


class OutputError(OSError):
    """An output file could not be written; str() names the path and the reason."""


def temporary_path_beside(path: str) -> str:
    """A fresh name in the target's directory: <dir>/.<name>.tmp-<pid>-<n>."""
    d, name = os.path.split(path)
    return os.path.join(d, f".{name}.tmp-{os.getpid()}-{next(_counter)}")


def _check_target(path: str) -> None:
    if not path:
        raise OutputError(errno.EINVAL, "output path is empty: expected a file name")
    try:
        st = os.stat(path)
    except FileNotFoundError:
        return
    except OSError as e:
        raise OutputError(e.errno, f"{path}: {e.strerror}") from None
    if not stat.S_ISREG(st.st_mode):
        raise OutputError(errno.EINVAL, f"{path}: not a regular file: expected a regular file to write or replace")


def _sync_directory(path: str) -> None:
    d = os.path.dirname(path) or "."
    try:
        fd = os.open(d, os.O_RDONLY | os.O_DIRECTORY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError as e:
        if e.errno not in (errno.EINVAL, errno.EROFS):
            raise OutputError(e.errno, f"{path}: fsync of the directory {d} after the rename: {e.strerror}") from None
    finally:
        os.close(fd)


def _keep_mode_of(path: str, fd: int) -> None:
    """Gives the temporary file `fd` the permission bits of an existing regular
    file at `path`, and its owner and group where the system allows it."""
    try:
        st = os.stat(path)
    except FileNotFoundError:
        return
    if not stat.S_ISREG(st.st_mode):
        return
    try:
        os.fchown(fd, st.st_uid, st.st_gid)
    except PermissionError:
        with contextlib.suppress(PermissionError):
            os.fchown(fd, -1, st.st_gid)
    os.fchmod(fd, stat.S_IMODE(st.st_mode))


def _fail(path: str, step: str, e: OSError) -> OutputError:
    kept = "the existing file is untouched" if os.path.exists(path) else "nothing written"
    return OutputError(e.errno, f"{path}: {step}: {e.strerror or e} ({kept})")


@contextlib.contextmanager
def open_atomic(path: str, mode: str = "w", tool: str = "cdi-run", **kwargs: Any) -> Iterator[IO[Any]]:
    """Opens a temporary file for `path` ('w' or 'wb', open()'s keyword
    arguments) and, when the block ends without an exception, completes it
    (flush, fsync, close, rename). Raises OutputError naming the path."""
    if mode not in ("w", "wb"):
        raise ValueError(f"open_atomic: mode {mode!r}: expected 'w' or 'wb'")
    path = os.fspath(path)
    _check_target(path)
    temp = temporary_path_beside(path)
    try:
        fd = os.open(temp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_CLOEXEC, 0o666)
    except OSError as e:
        raise _fail(path, f"cannot create the temporary file {temp}", e) from None
    f = os.fdopen(fd, mode, **kwargs)
    done = False
    try:
        try:  # the target's mode before the first byte is written (and again after the last)
            _keep_mode_of(path, f.fileno())
        except OSError as e:
            raise _fail(path, "keeping the mode of the file it replaces", e) from None
        try:
            yield f
        except OSError as e:
            # A write in the block (savefig, copyfileobj, csv) that fails names no file: name the output.
            if isinstance(e, OutputError) or e.filename is not None:
                raise
            raise _fail(path, "write", e) from None
        step = "write"
        try:
            f.flush()
            step = "keeping the mode of the file it replaces"
            _keep_mode_of(path, f.fileno())
            step = "fsync"
            os.fsync(f.fileno())
            step = "close"
            f.close()
        except OSError as e:
            raise _fail(path, step, e) from None
        commit_temporary(temp, path, tool)
        done = True
    finally:
        if not done:
            with contextlib.suppress(OSError):
                f.close()
            with contextlib.suppress(OSError):
                os.unlink(temp)


def commit_temporary(temp: str, path: str, tool: str = "cdi-run") -> None:
    """Renames the complete, synced file `temp` (beside `path`) over `path`,
    says `<tool>: replacing PATH` when it existed, and fsyncs the directory.
    Raises OutputError naming the path; `temp` is then left for the caller."""
    _check_target(path)
    replaced = os.path.exists(path)
    try:
        os.replace(temp, path)
    except OSError as e:
        raise _fail(path, f"rename of {temp}", e) from None
    if replaced and tool:
        print(f"{tool}: replacing {path}", file=sys.stderr)
    _sync_directory(path)


def write_atomic(path: str, data: str | bytes, tool: str = "cdi-run") -> None:
    """Writes `data` (text or bytes) to `path` with open_atomic."""
    with open_atomic(path, "wb" if isinstance(data, bytes) else "w", tool=tool) as f:
        f.write(data)


def same_file(a: str, b: str) -> bool:
    """True if both paths exist and name one file (st_dev and st_ino)."""
    try:
        sa, sb = os.stat(a), os.stat(b)
    except OSError:
        return False
    return (sa.st_dev, sa.st_ino) == (sb.st_dev, sb.st_ino)


def refuse_same_files(output: str, inputs: Sequence[str | None]) -> None:
    """Refuses an output that is one of the files a run reads (same_file: by
    device and inode, so another spelling or a hard link too), before anything
    is written; None entries are skipped. The twin of RefuseSameFiles.
    Raises OutputError "OUT: is the same file as the input IN: ..." """
    for i in inputs:
        if i and same_file(output, i):
            raise OutputError(
                errno.EEXIST,
                f"{output}: is the same file as the input {i}: expected a different output "
                "(writing it would destroy the input)",
            )
