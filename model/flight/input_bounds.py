"""Untrusted input within bounds: files read up to a size, user text echoed in messages at a capped length.

Every reader of a user's file (flight logs, parameter and fit JSON) reads through
:func:`read_bounded`, so a device (``/dev/zero``), a pipe or a file growing while it is read can never
take more than its limit in memory: the size a file system reports (``st_size``) is 0 for devices and
pipes, so it cannot be the check. Every message that quotes a user's value or lists a user's names
goes through :func:`shown` or :func:`listing`, so a 5 MB cell or 20,000 column names still give a
one-line message of a few hundred characters.
"""

from __future__ import annotations

import os
from typing import Any, Iterable

__all__ = ["read_bounded", "shown", "listing", "MAX_SHOWN_CHARS", "MAX_LISTED"]

#: Longest quotation of a user's value in a message [characters].
MAX_SHOWN_CHARS = 60
#: Most names a message lists before it says how many more there are.
MAX_LISTED = 12

_CHUNK = 1 << 20


def read_bounded(path: str | os.PathLike, max_bytes: int) -> bytes:
    """At most ``max_bytes + 1`` bytes of the file at ``path``.

    More than ``max_bytes`` bytes in the result means the file is over the limit (the caller words
    the error). Reads in chunks, so memory follows what was read, not the limit.

    Raises
    ------
    OSError
        As :func:`open` and :meth:`io.RawIOBase.read` do (not found, a directory, no permission).
    """
    parts: list[bytes] = []
    left = max_bytes + 1
    with open(path, "rb") as f:
        while left > 0:
            part = f.read(min(_CHUNK, left))
            if not part:
                break
            parts.append(part)
            left -= len(part)
    return b"".join(parts)


def shown(value: Any, limit: int = MAX_SHOWN_CHARS) -> str:
    """``repr(value)`` cut to about ``limit`` characters, on one line (``'abc'... (5000000 characters)``)."""
    if isinstance(value, (str, bytes)) and len(value) > limit:
        return f"{value[:limit]!r}... ({len(value)} characters)"
    try:
        text = repr(value)
    except (RecursionError, ValueError):  # a deeply nested list; an int too long to print
        return f"<{type(value).__name__}>"
    return _cut(text, limit)


def listing(names: Iterable[Any], limit: int = MAX_LISTED, quote: bool = True) -> str:
    """``'a', 'b', 'c'`` for at most ``limit`` names, then ``(and 19988 more)``; each name cut as by :func:`shown`."""
    names = list(names)
    head = [shown(n) if quote else _cut(str(n), MAX_SHOWN_CHARS) for n in names[:limit]]
    more = len(names) - len(head)
    return ", ".join(head) + (f" (and {more} more)" if more > 0 else "")


def _cut(text: str, limit: int) -> str:
    text = text.replace("\n", "\\n").replace("\r", "\\r")
    return text if len(text) <= limit else text[:limit] + "..."
