"""Writing PX4 ULog files (``.ulg``): a minimal writer following the ULog format, for tests and samples.

The layout, as PX4's logger writes it and pyulog reads it:

* a 16-byte header: the magic ``ULog`` ``01 12 35``, the format version (1) and the start time
  [us, uint64];
* messages, each ``uint16 size`` (of the payload), ``uint8 type``, the payload:
  ``B`` flag bits (first; compatible and incompatible flags, appended-data offsets: all zero here),
  ``I`` information (``uint8 key length``, key ``"char[n] sys_name"``, value bytes),
  ``F`` a topic's format (``"name:type field;type[n] field;..."``, a ``uint64_t timestamp`` first),
  ``A`` a subscription (``uint8 multi_id``, ``uint16 msg_id``, topic name),
  ``D`` data (``uint16 msg_id``, the fields packed little-endian without padding).

All little-endian. Only what a flight log needs: no parameters, no logged strings, no appended data.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from typing import BinaryIO, Mapping, Sequence

import numpy as np

__all__ = ["Topic", "ULogWriter"]

_MAGIC = b"ULog\x01\x12\x35"
_TYPES = {"uint64_t": "<u8", "int64_t": "<i8", "uint32_t": "<u4", "int32_t": "<i4", "uint16_t": "<u2", "int16_t": "<i2",
          "uint8_t": "u1", "int8_t": "i1", "bool": "u1", "float": "<f4", "double": "<f8"}


@dataclass(frozen=True)
class Topic:
    """A topic's format: its name and fields ``(type, name)``; an array field is ``("float[4]", "q")``.

    The first field must be ``("uint64_t", "timestamp")``.
    """

    name: str
    fields: tuple[tuple[str, str], ...]

    def __post_init__(self) -> None:
        if not self.fields or self.fields[0] != ("uint64_t", "timestamp"):
            raise ValueError(f"fields: {self.name} must start with ('uint64_t', 'timestamp')")
        for typ, _ in self.fields:
            base = typ.split("[")[0]
            if base not in _TYPES:
                raise ValueError(f"fields: unknown type {typ!r} in {self.name}; expected one of {', '.join(_TYPES)}")

    @property
    def format_text(self) -> str:
        """The ``F`` message's text: ``name:type field;...``."""
        return self.name + ":" + "".join(f"{t} {n};" for t, n in self.fields)

    @property
    def dtype(self) -> np.dtype:
        """One sample, packed."""
        out = []
        for typ, name in self.fields:
            base, _, rest = typ.partition("[")
            shape = (int(rest.rstrip("]")),) if rest else ()
            out.append((name, _TYPES[base], shape))
        return np.dtype(out)


class ULogWriter:
    """Writes one ULog file: header, flag bits, information, formats and subscriptions, then data in time order.

    Parameters
    ----------
    stream : binary file
    topics : sequence of Topic
        The topics; topic ``i`` is subscribed as message id ``i``, instance 0.
    start_us : int
        Start time in the header [us since boot].
    info : dict
        Information strings (``sys_name``, ``ver_hw``).
    """

    def __init__(self, stream: BinaryIO, topics: Sequence[Topic], start_us: int = 0, info: Mapping[str, str] | None = None) -> None:
        self._stream = stream
        self._topics = {t.name: (i, t) for i, t in enumerate(topics)}
        stream.write(_MAGIC + b"\x01" + struct.pack("<Q", start_us))
        self._message(b"B", bytes(16) + bytes(24))
        for key, value in (info or {}).items():
            v = value.encode()
            k = f"char[{len(v)}] {key}".encode()
            self._message(b"I", struct.pack("<B", len(k)) + k + v)
        for t in topics:
            self._message(b"F", t.format_text.encode())
        for i, t in enumerate(topics):
            self._message(b"A", struct.pack("<BH", 0, i) + t.name.encode())

    def _message(self, kind: bytes, payload: bytes) -> None:
        self._stream.write(struct.pack("<H", len(payload)) + kind + payload)

    def write(self, data: Mapping[str, Mapping[str, Sequence]]) -> None:
        """Write samples of several topics, interleaved by time stamp.

        Parameters
        ----------
        data : dict
            Topic name -> {field: values, shape (n,) or (n, k) for an array field}; every field of the
            topic, ``timestamp`` [us] included.
        """
        records: list[tuple[int, int, bytes]] = []
        for name, cols in data.items():
            msg_id, topic = self._topics[name]
            n = len(cols["timestamp"])
            rec = np.zeros(n, dtype=topic.dtype)
            for _, fname in topic.fields:
                if fname not in cols:
                    raise ValueError(f"data: {name} lacks the field {fname!r}")
                rec[fname] = cols[fname]
            head = struct.pack("<HBH", topic.dtype.itemsize + 2, ord("D"), msg_id)
            raw = rec.tobytes()
            size = topic.dtype.itemsize
            records += [(int(rec["timestamp"][j]), msg_id, head + raw[j * size:(j + 1) * size]) for j in range(n)]
        records.sort(key=lambda r: (r[0], r[1]))
        self._stream.write(b"".join(r[2] for r in records))
