"""Writing MAVLink telemetry logs (``.tlog``) with pymavlink's own MAVLink encoder.

A telemetry log is what a ground station records off the radio link: every packet as it arrived,
each preceded by the time it arrived, 8 bytes big-endian in microseconds of Unix time. The packets
here are made by pymavlink's generated ArduPilot dialect (MAVLink 2 by default, MAVLink 1 on
request), so they are the bytes a vehicle sends; the tests read them back through
:mod:`model.logs.tlog_reader`.
"""

from __future__ import annotations

import importlib
import struct
from typing import Any, BinaryIO

__all__ = ["TlogWriter"]


class TlogWriter:
    """Writes time-stamped MAVLink packets to a binary stream.

    Parameters
    ----------
    stream : binary file
        Where the log goes.
    mavlink2 : bool
        MAVLink 2 framing (start byte ``FD``); False: MAVLink 1 (``FE``).

    Examples
    --------
    >>> import io
    >>> out = io.BytesIO()
    >>> w = TlogWriter(out)
    >>> msg = w.encoder(1, 1).attitude_encode(1000, 0.0, 0.05, 1.2, 0.0, 0.0, 0.0)
    >>> w.write(1.7e9, 1, 1, msg)
    >>> out.getvalue()[8] == 0xFD
    True
    """

    def __init__(self, stream: BinaryIO, mavlink2: bool = True) -> None:
        self._stream = stream
        self.dialect = importlib.import_module(f"pymavlink.dialects.{'v20' if mavlink2 else 'v10'}.ardupilotmega")
        self._links: dict[tuple[int, int], Any] = {}

    def encoder(self, system: int, component: int) -> Any:
        """The dialect's ``MAVLink`` object of a sender: its ``*_encode`` methods make the messages."""
        key = (system, component)
        if key not in self._links:
            self._links[key] = self.dialect.MAVLink(None, srcSystem=system, srcComponent=component)
        return self._links[key]

    def write(self, t_unix_s: float, system: int, component: int, msg: Any) -> None:
        """Append ``msg`` (an encoded message) as sent by ``system``/``component`` and received at ``t_unix_s`` [s]."""
        mav = self.encoder(system, component)
        buf = msg.pack(mav)
        mav.seq = (mav.seq + 1) % 256  # what MAVLink.send does after packing
        self._stream.write(struct.pack(">Q", int(round(t_unix_s * 1e6))) + buf)
