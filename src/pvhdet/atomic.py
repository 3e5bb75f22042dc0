"""Files that are either complete or absent, for every writer of datasets and masks, and the
lock that keeps a second writer of the same folder out.

A file is written under a temporary name in its own folder, then renamed into place
(``os.replace`` is atomic within a file system), so a reader or a resumed run never sees half a
file. Temporaries are named ``.<name>.<pid>.<random>.tmp``: readers never take them for data,
and :func:`remove_temporaries` deletes what a killed writer left. They are created like any
other file (mode from the umask, not ``mkstemp``'s owner-only 0600), so the renamed file is
readable wherever an ordinary one would be.
"""

from __future__ import annotations

import os
import secrets
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

TMP_SUFFIX = ".tmp"


@contextmanager
def atomic_path(path: Path | str, durable: bool = False) -> Iterator[Path]:
    """A fresh temporary path beside ``path`` for the block to write; renamed to ``path`` when
    the block ends normally, deleted when it raises. ``durable``: fsync before the rename, so
    the file also survives a power loss."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.{secrets.token_hex(4)}{TMP_SUFFIX}")
    try:
        yield tmp
        if durable:
            with open(tmp, "rb") as f:
                os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_bytes_atomic(path: Path | str, data: bytes, durable: bool = False) -> None:
    """Write ``data`` to ``path`` through :func:`atomic_path`."""
    with atomic_path(path, durable) as tmp, open(tmp, "xb") as f:  # "x": never write into a file another writer made
        f.write(data)


def remove_temporaries(folder: Path, recursive: bool = False) -> None:
    """Delete the temporary files writers left in ``folder`` (and below, if ``recursive``)."""
    if folder.is_dir():
        for p in folder.rglob(f".*{TMP_SUFFIX}") if recursive else folder.glob(f".*{TMP_SUFFIX}"):
            if p.is_file():
                p.unlink(missing_ok=True)


@contextmanager
def exclusive_lock(path: Path | str, wait: bool = True) -> Iterator[bool]:
    """Hold an exclusive ``flock`` on the file ``path`` for the block (POSIX; elsewhere no lock is
    taken and the block always gets it). ``wait=False``: do not wait for another holder; the
    block then gets False and must leave the locked work alone. Yields whether it holds the lock."""
    try:
        import fcntl
    except ImportError:  # Windows: one writer is assumed
        yield True
        return
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "a") as handle:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | (0 if wait else fcntl.LOCK_NB))
        except BlockingIOError:
            yield False
            return
        try:
            yield True
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)
