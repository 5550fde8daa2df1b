"""Where a log's bytes come from: a file on disk or an upload in memory, refused when too big or absent.

Every reader starts here. A text reader takes the bytes (:func:`read_source_bytes`); a binary reader
that streams a file (pymavlink memory-maps it, pyulog reads it piece by piece) takes a path
(:func:`source_path`; an upload is written to a temporary file first). Either way the messages are
the same: ``file not found``, ``is a directory``, ``cannot read``, and the size limit naming
``max_bytes``; ``kind`` (``CSV``, ``DataFlash``, ...) says what the file should have been.
"""

from __future__ import annotations

import os
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator

from model.flight.input_bounds import read_bounded
from model.logs.flight_log import LogError

__all__ = ["source_label", "read_source_bytes", "source_path", "read_head"]


def source_label(source: str | os.PathLike | bytes | bytearray | memoryview, name: str | None) -> str:
    """The log's display name: ``name``, else the file name, else ``<upload>``."""
    if name:
        return name
    if isinstance(source, (bytes, bytearray, memoryview)):
        return "<upload>"
    return Path(source).name


def _check_size(label: str, size: int, max_bytes: int) -> None:
    if size > max_bytes:
        raise LogError(f"{label}: {size / 2**20:.1f} MB is over the limit of {max_bytes / 2**20:.1f} MB "
                       "(max_bytes); cut the log to the flight of interest")


def _file_size(path: Path, kind: str) -> int:
    """The size of ``path`` [bytes]; absent files, directories and unreadable ones are refused."""
    try:
        size = path.stat().st_size
    except FileNotFoundError:
        raise LogError(f"{path}: file not found") from None
    except OSError as exc:
        raise LogError(f"{path}: cannot read ({exc.strerror or exc})") from None
    if path.is_dir():
        raise LogError(f"{path}: is a directory, not a {kind} file")
    return size


def read_source_bytes(source: str | os.PathLike | bytes | bytearray | memoryview, name: str | None, max_bytes: int,
                      kind: str) -> tuple[str, bytes]:
    """The label and the bytes of a file or an upload, refused above ``max_bytes``.

    Parameters
    ----------
    source : path or bytes
        The file, or its content.
    name : str or None
        Display name (default: the file name, or ``<upload>``).
    max_bytes : int
        Size limit [bytes].
    kind : str
        What the file should be (``CSV``), for the message about a directory.

    Raises
    ------
    LogError
        For a file that is absent, a directory, unreadable or too big.
    """
    label = source_label(source, name)
    if isinstance(source, (bytes, bytearray, memoryview)):
        blob = bytes(source)
        _check_size(label, len(blob), max_bytes)
        return label, blob
    path = Path(source)
    _check_size(label, _file_size(path, kind), max_bytes)
    try:
        # st_size is 0 for devices and pipes (and a file may grow): the read itself stops at the limit
        blob = read_bounded(path, max_bytes)
    except OSError as exc:
        raise LogError(f"{path}: cannot read ({exc.strerror or exc})") from None
    if len(blob) > max_bytes:
        raise LogError(f"{label}: more than {max_bytes / 2**20:.1f} MB, the limit (max_bytes); "
                       "cut the log to the flight of interest")
    return label, blob


@contextmanager
def source_path(source: str | os.PathLike | bytes | bytearray | memoryview, name: str | None, max_bytes: int,
                kind: str) -> Iterator[tuple[str, Path, int]]:
    """The label, a path on disk holding the log, and its size [bytes], for readers that stream a file.

    An upload is written to a temporary file, removed on exit. Raises :class:`LogError` as
    :func:`read_source_bytes` does.
    """
    label = source_label(source, name)
    if not isinstance(source, (bytes, bytearray, memoryview)):
        path = Path(source)
        size = _file_size(path, kind)
        _check_size(label, size, max_bytes)
        yield label, path, size
        return
    _check_size(label, len(source), max_bytes)
    fd, tmp = tempfile.mkstemp(prefix="robird-upload-", suffix=Path(label).suffix)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(source)
        yield label, Path(tmp), len(source)
    finally:
        os.unlink(tmp)


def read_head(source: str | os.PathLike | bytes | bytearray | memoryview, n: int = 4096) -> bytes:
    """The first ``n`` bytes of a file or an upload; empty when the file cannot be read (the reader says why)."""
    if isinstance(source, (bytes, bytearray, memoryview)):
        return bytes(source[:n])
    try:
        if not Path(source).is_file():  # a pipe or a device is left whole for the reader
            return b""
        with open(source, "rb") as f:
            return f.read(n)
    except (OSError, ValueError):
        return b""
