"""Copying the wanted message types out of a binary DataFlash log, in fixed-size pieces (compiled).

A DataFlash log is a run of messages ``A3 95 <type> <body>``, each type's length given by the FMT
message (type 128) that describes it, written before its first message. Most of a long log's bytes
are messages a flight model never reads (IMU samples at 400 Hz, every EKF state of every core).
pymavlink's DFReader indexes every message of the file (a Python integer per message) and maps the
whole file, about 1.8 times the file's size in memory; :func:`filter_dataflash` instead walks the
file in pieces of ``chunk_bytes`` and writes the FMT messages and the messages of the wanted types
to a smaller, still valid DataFlash file, which DFReader then reads. Memory stays at a few chunks
whatever the file's size.

The walk follows the format as pymavlink does: at a message start, the type's known length moves
to the next message; where the bytes are not a message start of a known type (corrupt data, a
block of zeros), it moves on by one byte and counts the byte as skipped.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import BinaryIO, Callable, Sequence

import numpy as np
from numba import njit

__all__ = ["FilterResult", "filter_dataflash"]

_HEAD1, _HEAD2, _FMT_TYPE, _FMT_LEN = 0xA3, 0x95, 128, 89


@dataclass
class FilterResult:
    """What the walk found.

    Attributes
    ----------
    counts : ndarray, shape (256,)
        Messages of each type id in the whole file.
    names : dict
        Type id -> name, from the FMT messages.
    columns : dict
        Message name -> its column names, from the FMT messages.
    bytes_read, bytes_kept, bytes_skipped : int
        Bytes of the file, written to the output, and not part of any message.
    cut_off : int
        Bytes of a last message the file ends inside of (0 when it ends on a message boundary).
    """

    counts: np.ndarray
    names: dict[int, str] = field(default_factory=dict)
    columns: dict[str, list[str]] = field(default_factory=dict)
    bytes_read: int = 0
    bytes_kept: int = 0
    bytes_skipped: int = 0
    cut_off: int = 0


@njit(cache=True, nogil=True)
def _walk(buf, n, at_eof, lengths, wanted, wanted_names, counts, names, cols, out):  # pragma: no cover - compiled
    """Walk the messages in ``buf[:n]``; copy FMT and wanted ones to ``out``.

    Returns (bytes consumed, bytes written to ``out``, bytes skipped, bytes of a cut-off last message).
    A message that runs past ``n`` is left for the next piece unless ``at_eof``.
    """
    i = 0
    o = 0
    skipped = 0
    cut = 0
    while i + 3 <= n:
        if buf[i] != 0xA3 or buf[i + 1] != 0x95 or lengths[buf[i + 2]] < 3:
            i += 1
            skipped += 1
            continue
        t = buf[i + 2]
        ln = lengths[t]
        if i + ln > n:
            if at_eof:
                cut = ln - (n - i)  # the last message's missing bytes; its bytes present are neither kept nor skipped
                i = n
            break
        if t == 0x80:
            described = buf[i + 3]
            dlen = buf[i + 4]
            if described != 0x80 and dlen >= 3:
                lengths[described] = dlen
                for k in range(4):
                    names[described, k] = buf[i + 5 + k]
                for k in range(64):  # the FMT body: Type, Length, Name[4], Format[16], Columns[64]
                    cols[described, k] = buf[i + 25 + k]
                hit = False
                for w in range(wanted_names.shape[0]):
                    same = True
                    for k in range(4):
                        if wanted_names[w, k] != buf[i + 5 + k]:
                            same = False
                            break
                    if same:
                        hit = True
                        break
                wanted[described] = hit
        counts[t] += 1
        if t == 0x80 or wanted[t]:
            out[o:o + ln] = buf[i:i + ln]
            o += ln
        i += ln
    if at_eof and i < n:
        skipped += n - i  # fewer than 3 bytes left: not a message
        i = n
    return i, o, skipped, cut


def _name_table(names: Sequence[str]) -> np.ndarray:
    """Message names as the FMT message stores them: 4 bytes, NUL-padded, shape (k, 4)."""
    table = np.zeros((max(len(names), 1), 4), dtype=np.uint8)
    for i, n in enumerate(names):
        b = n.encode("ascii")[:4]
        table[i, :len(b)] = np.frombuffer(b, dtype=np.uint8)
    if not names:
        table[0, :] = 0xFF  # matches no name
    return table


def filter_dataflash(src: BinaryIO, dst: BinaryIO, wanted: Sequence[str], size: int,
                     progress: Callable[[int, int], None] | None = None, chunk_bytes: int = 8 * 2**20) -> FilterResult:
    """Write the FMT messages and the messages of the ``wanted`` types of the log ``src`` to ``dst``.

    Parameters
    ----------
    src, dst : binary files
        The log (read from its current position) and where the smaller log goes.
    wanted : sequence of str
        Message names to keep (``ATT``, ``GPS``, ...); types the log does not have are ignored.
    size : int
        Bytes in ``src``, for ``progress``.
    progress : callable, optional
        ``progress(done_bytes, size)`` after every piece.
    chunk_bytes : int
        Bytes read at a time (the memory it takes is about three times that).

    Returns
    -------
    FilterResult
    """
    lengths = np.zeros(256, dtype=np.int64)
    lengths[_FMT_TYPE] = _FMT_LEN
    flags = np.zeros(256, dtype=np.bool_)
    counts = np.zeros(256, dtype=np.int64)
    raw_names = np.zeros((256, 4), dtype=np.uint8)
    raw_cols = np.zeros((256, 64), dtype=np.uint8)
    table = _name_table(list(wanted))
    buf = np.empty(chunk_bytes + 256, dtype=np.uint8)  # a piece, plus the start of a message carried over
    out = np.empty_like(buf)
    res = FilterResult(counts=counts)
    carry = 0
    while True:
        view = memoryview(buf)[carry:carry + chunk_bytes]
        got = src.readinto(view)
        n = carry + (got or 0)
        res.bytes_read += got or 0
        at_eof = not got
        used, o, skipped, cut = _walk(buf, n, at_eof, lengths, flags, table, counts, raw_names, raw_cols, out)
        if o:
            dst.write(out[:o].tobytes())
        res.bytes_kept += int(o)
        res.bytes_skipped += int(skipped)
        res.cut_off = int(cut)
        carry = n - used
        if carry:
            buf[:carry] = buf[used:n].copy()
        if progress is not None:
            progress(res.bytes_read, size)
        if at_eof:
            break
    res.names = {t: bytes(raw_names[t]).rstrip(b"\x00").decode("ascii", "replace") for t in range(256) if lengths[t] and t != _FMT_TYPE}
    res.columns = {res.names[t]: bytes(raw_cols[t]).split(b"\x00")[0].decode("ascii", "replace").split(",") for t in res.names}
    return res
