"""Atomic file writes: a reader sees the old file or the new one, never a half-written mix.

The usual recipe (``atomicwrites``, Python's ``tempfile`` docs): write a temporary file in
the target's folder, flush and ``os.fsync`` it, ``os.replace`` it over the target (atomic on
POSIX and Windows) and fsync the folder so the rename itself survives a power cut. On any
failure the temporary file is removed and the old file is left as it was.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

TEMP_PREFIX = ".tmp-"  # temporary files sit next to the target, hidden, and are cleaned up
NEW_FILE_MODE = 0o644  # a new file: readable by all, writable by its owner


@contextlib.contextmanager
def atomic_path(target: str | Path, suffix: str = ".tmp") -> Iterator[Path]:
    """A temporary path beside ``target`` to write (or have a library write) the new file to.

    When the block ends normally the file is fsynced, given the target's mode (or 0644) and
    renamed over ``target``; when it raises, the temporary file is removed and ``target`` is
    untouched. Check the new file inside the block to refuse it before it replaces anything.
    ``suffix``: the temporary file's (a library that picks the format by suffix needs it).
    """
    target = Path(target)
    folder = target.parent if str(target.parent) else Path(".")
    fd, name = tempfile.mkstemp(prefix=TEMP_PREFIX + target.name + ".", suffix=suffix, dir=folder)
    os.close(fd)
    tmp = Path(name)
    try:
        yield tmp
        mode = target.stat().st_mode & 0o777 if target.exists() else NEW_FILE_MODE
        os.chmod(tmp, mode)
        fd = os.open(tmp, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()
        raise
    fsync_folder(folder)


def atomic_write_text(target: str | Path, text: str) -> None:
    """Replace ``target`` with ``text`` (UTF-8) atomically."""
    with atomic_path(target) as tmp:
        tmp.write_text(text, encoding="utf-8")


def fsync_folder(folder: Path) -> None:
    """Make a rename in ``folder`` durable; some platforms cannot open a folder: skip there."""
    try:
        dfd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(dfd)
    except OSError:
        pass
    finally:
        os.close(dfd)
