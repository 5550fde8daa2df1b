"""Writing ArduPilot DataFlash logs, binary (``.bin``) and text (``.log``): FMT messages, then messages.

For tests, the sample logs and the benchmarks: a log written here is read back by pymavlink's
DFReader through :mod:`model.logs.dataflash_reader`, so the tests check the reader against values
they wrote. The layout follows the DataFlash format itself, written out here rather than borrowed
from the reader (a shared table would hide a shared mistake):

* binary: every message is ``0xA3 0x95 <type id>`` and its fields packed little-endian, no padding;
  message type 128 (FMT, 89 bytes) describes each other type (id, length, 4-character name, format
  characters, comma-separated column names) before its first message;
* text: one line per message, ``NAME, value, value, ...``; FMT lines first; values as the reader
  shows them (centi-degrees already divided by 100, and so on).

Format characters: ``b B h H i I q Q`` integers of 1, 2, 4, 8 bytes (lower case signed), ``f`` float32,
``d`` float64, ``n N Z`` strings of 4, 16, 64 bytes, ``c C`` int16/uint16 x 100, ``e E``
int32/uint32 x 100, ``L`` int32 x 1e7 (latitude, longitude), ``M`` uint8 flight-mode number.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import BinaryIO, Mapping, Sequence, TextIO

import numpy as np

__all__ = ["MessageFormat", "DataFlashWriter", "HEADER", "FMT_TYPE"]

HEADER = b"\xa3\x95"  # the two bytes every binary DataFlash message starts with
FMT_TYPE = 128  # the FMT message's type id

# format character -> (numpy dtype of the stored value, factor the value is stored multiplied by)
_CHARS: dict[str, tuple[str, float | None]] = {
    "b": ("i1", None), "B": ("u1", None), "h": ("<i2", None), "H": ("<u2", None),
    "i": ("<i4", None), "I": ("<u4", None), "q": ("<i8", None), "Q": ("<u8", None),
    "f": ("<f4", None), "d": ("<f8", None),
    "n": ("S4", None), "N": ("S16", None), "Z": ("S64", None),
    "c": ("<i2", 100.0), "C": ("<u2", 100.0), "e": ("<i4", 100.0), "E": ("<u4", 100.0),
    "L": ("<i4", 1e7), "M": ("u1", None),
}


@dataclass(frozen=True)
class MessageFormat:
    """One message type: its id, name, format characters and column names.

    Attributes
    ----------
    type_id : int
        Message type id, 0..255 (128 is FMT itself).
    name : str
        Name, at most 4 ASCII characters (``ATT``, ``GPS``).
    format : str
        One format character per column (see the module docstring).
    columns : tuple of str
        Column names, one per format character.
    """

    type_id: int
    name: str
    format: str
    columns: tuple[str, ...]

    def __post_init__(self) -> None:
        if not 0 <= self.type_id <= 255 or (self.type_id == FMT_TYPE) != (self.name == "FMT"):
            raise ValueError(f"type_id: must be 0..255, and {FMT_TYPE} only for FMT itself, got {self.type_id!r} for {self.name!r}")
        if not (1 <= len(self.name) <= 4 and self.name.isascii()):
            raise ValueError(f"name: 1 to 4 ASCII characters, got {self.name!r}")
        bad = sorted(set(self.format) - set(_CHARS))
        if bad:
            raise ValueError(f"format: unknown format character(s) {''.join(bad)!r} in {self.name}")
        if len(self.format) != len(self.columns):
            raise ValueError(f"columns: {len(self.columns)} names for {len(self.format)} format characters in {self.name}")

    @property
    def dtype(self) -> np.dtype:
        """The packed record: the 3 header bytes, then one field per column, no padding."""
        return np.dtype([("_h1", "u1"), ("_h2", "u1"), ("_type", "u1")]
                        + [(c, _CHARS[f][0]) for c, f in zip(self.columns, self.format)])

    @property
    def length(self) -> int:
        """Bytes per message, header included."""
        return self.dtype.itemsize


_FMT = MessageFormat(FMT_TYPE, "FMT", "BBnNZ", ("Type", "Length", "Name", "Format", "Columns"))


class DataFlashWriter:
    """Writes one DataFlash log to a binary or text stream, batch by batch.

    Parameters
    ----------
    stream : binary or text file
        Where the log goes; a text stream writes the text format.
    formats : sequence of MessageFormat
        The message types; their FMT messages are written first.
    text : bool
        Write the text format (``.log``) instead of the binary one.

    Examples
    --------
    >>> import io
    >>> att = MessageFormat(1, "ATT", "Qcc", ("TimeUS", "Roll", "Pitch"))
    >>> out = io.BytesIO()
    >>> w = DataFlashWriter(out, [att])
    >>> w.write({"ATT": {"TimeUS": [1000, 2000], "Roll": [0.0, 0.0], "Pitch": [1.5, 1.6]}})
    >>> len(out.getvalue()) == 2 * 89 + 2 * att.length  # FMT of FMT, FMT of ATT, two ATT
    True
    """

    def __init__(self, stream: BinaryIO | TextIO, formats: Sequence[MessageFormat], text: bool = False) -> None:
        self._stream = stream
        self._text = text
        self._formats = {f.name: f for f in formats}
        if len(self._formats) != len(formats) or len({f.type_id for f in formats}) != len(formats):
            raise ValueError("formats: two formats share a name or a type id")
        if "FMT" in self._formats:
            raise ValueError("formats: FMT is written by the writer itself")
        for f in (_FMT, *formats):
            self._emit_fmt(f)

    def _emit_fmt(self, f: MessageFormat) -> None:
        """The FMT message describing ``f``."""
        type_id, length, name, fmt, cols = f.type_id, f.length, f.name, f.format, ",".join(f.columns)
        if self._text:
            self._stream.write(f"FMT, {type_id}, {length}, {name}, {fmt}, {cols}\n")
            return
        rec = np.zeros(1, dtype=_FMT.dtype)
        rec["_h1"], rec["_h2"], rec["_type"] = HEADER[0], HEADER[1], FMT_TYPE
        rec["Type"], rec["Length"] = type_id, length
        rec["Name"], rec["Format"], rec["Columns"] = name.encode(), fmt.encode(), cols.encode()
        self._stream.write(rec.tobytes())

    def write(self, batch: Mapping[str, Mapping[str, Sequence]]) -> None:
        """Write messages of several types, interleaved by their first column (the time stamp).

        Parameters
        ----------
        batch : dict
            Message name -> {column: values, shape (n,)}; every column of the format, values as the
            reader shows them (degrees, not centi-degrees). Messages of equal time keep the order of
            ``batch``.
        """
        names, times, blocks = [], [], []
        for name, cols in batch.items():
            f = self._formats.get(name)
            if f is None:
                raise ValueError(f"batch: no format for message {name!r}")
            missing = [c for c in f.columns if c not in cols]
            if missing:
                raise ValueError(f"batch: message {name} lacks column(s) {', '.join(missing)}")
            n = len(cols[f.columns[0]])
            names.append(name)
            times.append(np.asarray(cols[f.columns[0]], dtype=float))
            blocks.append((f, cols, n))
        if not blocks:
            return
        kind = np.concatenate([np.full(n, i) for i, (_, _, n) in enumerate(blocks)])
        index = np.concatenate([np.arange(n) for _, _, n in blocks])
        order = np.lexsort((kind, np.concatenate(times)))  # by time, then by the order of batch
        if self._text:
            self._write_text(blocks, kind[order], index[order])
        else:
            self._write_binary(blocks, kind[order], index[order])

    def _write_binary(self, blocks: list, kind: np.ndarray, index: np.ndarray) -> None:
        packed = [_pack(f, cols, n) for f, cols, n in blocks]
        lengths = np.array([f.length for f, _, _ in blocks])
        # gather the records in time order: byte j of the output comes from its record's block
        starts = np.concatenate([[0], np.cumsum([p.size for p in packed])])
        flat = np.concatenate(packed)
        rec_start = starts[kind] + index * lengths[kind]
        rec_len = lengths[kind]
        out_start = np.concatenate([[0], np.cumsum(rec_len)[:-1]])
        offset = np.repeat(rec_start - out_start, rec_len) + np.arange(int(rec_len.sum()))
        self._stream.write(flat[offset].tobytes())

    def _write_text(self, blocks: list, kind: np.ndarray, index: np.ndarray) -> None:
        cells = []
        for f, cols, n in blocks:
            per_col = [_text_cells(ch, cols[c]) for c, ch in zip(f.columns, f.format)]
            cells.append([f.name + ", " + ", ".join(row) for row in zip(*per_col)] if n else [])
        self._stream.write("".join(cells[k][i] + "\n" for k, i in zip(kind, index)))


def _stored(ch: str, values: Sequence) -> np.ndarray:
    """``values`` as the format character ``ch`` stores them: scaled, rounded and clipped to the type."""
    dtype, scale = _CHARS[ch]
    if dtype.startswith("S"):
        return np.array([v.encode() if isinstance(v, str) else bytes(v) for v in values], dtype=dtype)
    v = np.asarray(values, dtype=float)  # float64 holds every time stamp in us exactly (up to 2**53)
    if scale is not None:
        v = v * scale
    if np.dtype(dtype).kind in "iu":
        info = np.iinfo(dtype)
        v = np.clip(np.round(v), info.min, info.max)
    return v.astype(dtype)


def _pack(f: MessageFormat, cols: Mapping[str, Sequence], n: int) -> np.ndarray:
    """The ``n`` binary records of ``f`` as bytes, shape (n * f.length,)."""
    rec = np.zeros(n, dtype=f.dtype)
    rec["_h1"], rec["_h2"], rec["_type"] = HEADER[0], HEADER[1], f.type_id
    for c, ch in zip(f.columns, f.format):
        rec[c] = _stored(ch, cols[c])
    return rec.view(np.uint8).reshape(-1)


def _text_cells(ch: str, values: Sequence) -> list[str]:
    """The cells of one column in the text format: what the binary stores, shown as the reader would."""
    dtype, scale = _CHARS[ch]
    v = _stored(ch, values)
    if dtype.startswith("S"):
        return [b.decode(errors="replace") for b in v]
    if scale is not None:
        return [f"{x / scale:.7g}" for x in v.astype(float)]
    if v.dtype.kind == "f":
        return [f"{x:.9g}" for x in v.astype(float)]
    return [str(int(x)) for x in v]
