"""Which format a flight log is, from its first bytes (the file name's suffix is only a hint).

Each format opens in a way the others cannot: a binary DataFlash log with ``A3 95 80`` (the FMT
message describing FMT), a text DataFlash log with an ``FMT,`` line, a PX4 ULog with the magic
``ULog 01 12 35``, a MAVLink telemetry log with an 8-byte big-endian time stamp (microseconds of
Unix time) before each packet's start byte (``FE`` MAVLink 1, ``FD`` MAVLink 2). Anything else that
is text is taken for CSV; anything else that is binary is undecided (``None``: the suffix picks the
reader, which then says what it expected). Pure byte checks: nothing heavy is imported here.
"""

from __future__ import annotations

import struct

__all__ = ["detect_format", "FORMATS", "is_dataflash_binary", "is_dataflash_text", "is_ulog", "is_tlog"]

#: What :func:`detect_format` returns, with a name for messages.
FORMATS = {
    "dataflash": "ArduPilot DataFlash (binary)",
    "dataflash-text": "ArduPilot DataFlash (text)",
    "ulog": "PX4 ULog",
    "tlog": "MAVLink telemetry",
    "csv": "CSV text",
}

_DATAFLASH_MAGIC = b"\xa3\x95\x80"
_ULOG_MAGIC = b"ULog\x01\x12\x35"
_MAVLINK_START = {0xFE: 8, 0xFD: 12}  # start byte -> header + checksum bytes around the payload (unsigned)
# time stamps a telemetry log can carry: 2000-01-01 to 2100-01-01 in us of Unix time
_TLOG_TIME_US = (946_684_800 * 10**6, 4_102_444_800 * 10**6)


def is_dataflash_binary(head: bytes) -> bool:
    """Whether ``head`` (a file's first bytes) opens a binary DataFlash log."""
    return head[:3] == _DATAFLASH_MAGIC


def is_dataflash_text(head: bytes) -> bool:
    """Whether ``head`` opens a text DataFlash log: its first line is an ``FMT,`` message."""
    first = head.lstrip(b"\xef\xbb\xbf \t\r\n").split(b"\n", 1)[0]
    return first.startswith(b"FMT,") or first.startswith(b"FMT ,")


def is_ulog(head: bytes) -> bool:
    """Whether ``head`` opens a PX4 ULog file."""
    return head[:7] == _ULOG_MAGIC


def is_tlog(head: bytes) -> bool:
    """Whether ``head`` opens a MAVLink telemetry log: a plausible time stamp, a packet start, and
    (when ``head`` reaches it) the next record's start byte right after that packet."""
    if len(head) < 10 or head[8] not in _MAVLINK_START:
        return False
    (t_us,) = struct.unpack(">Q", head[:8])
    if not _TLOG_TIME_US[0] <= t_us <= _TLOG_TIME_US[1]:
        return False
    signed = head[8] == 0xFD and len(head) > 10 and head[10] & 0x01
    nxt = 8 + head[9] + _MAVLINK_START[head[8]] + (13 if signed else 0)
    return len(head) <= nxt + 8 or head[nxt + 8] in _MAVLINK_START


def detect_format(head: bytes) -> str | None:
    """The format (a key of :data:`FORMATS`) ``head`` opens, or None when the bytes do not say.

    Parameters
    ----------
    head : bytes
        The file's first bytes (4 kB is plenty).
    """
    if is_dataflash_binary(head):
        return "dataflash"
    if is_ulog(head):
        return "ulog"
    if is_tlog(head):
        return "tlog"
    if is_dataflash_text(head):
        return "dataflash-text"
    if head and b"\x00" not in head:
        try:
            head.decode("utf-8")
        except UnicodeDecodeError as exc:
            if exc.start < len(head) - 4:  # a multi-byte character cut at the end of head is still text
                return None
        return "csv"
    return None
