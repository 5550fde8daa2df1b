"""Reading a CSV flight log: text, table, columns, numbers, rows, checks, then the uniform time base.

:func:`read_csv` runs the steps below in order; each either returns what the next one needs or
raises :class:`LogError` naming the file, the column and the row (data rows count from 1; ``line``
is the line in the file):

1. :func:`_read_text`: the bytes (size limit) decoded as text;
2. :func:`_read_table`: comments skipped, the separator sniffed, the cells as strings;
3. :func:`model.logs.schema.resolve_columns`: which column holds which field, in which unit;
4. :func:`_parse_numbers`: cells -> SI numbers (text is an error, an empty cell a missing sample);
5. rows: blank and untimed ones dropped (:func:`_drop_untimed`), time that decreases refused
   (:func:`_check_time_order`), rows sharing a time stamp merged (:func:`_merge_same_time`), gaps
   refused (:func:`model.logs.rows.check_time_gaps`);
6. :func:`model.logs.rows.check_values`: impossible values (negative throttle, |pitch| > 90 deg, ...);
7. :func:`model.logs.rows.drop_outside_common_span`, :func:`model.logs.rows.check_column_gaps`: the
   span every column covers;
8. :func:`model.logs.resample.build_flight_log`: the uniform time base.

Rows dropped (blank lines, exact duplicates, rows outside the span every column covers) are counted
in :attr:`FlightLog.rows_dropped`, never dropped silently.
"""

from __future__ import annotations

import io
import os
import re
from collections import Counter
from dataclasses import dataclass

import numpy as np
import pandas as pd

from model.flight.input_bounds import listing, shown
from model.logs.flight_log import FlightLog, LogError
from model.logs.resample import build_flight_log
from model.logs.rows import Rows, check_column_gaps, check_time_gaps, check_values, drop_outside_common_span
from model.logs.schema import FIELDS, UNITS, Column, resolve_columns
from model.logs.source import read_source_bytes

__all__ = ["read_csv"]


def read_csv(
    source: str | os.PathLike | bytes,
    *,
    columns: dict[str, str],
    units: dict[str, str],
    name: str | None,
    max_bytes: int,
    max_gap_s: float,
    rate_hz: float | None,
    progress: object = None,
) -> FlightLog:
    """Read and check one CSV flight log (the arguments of :func:`model.logs.load.load_log`, checked).

    ``columns`` and ``units`` are already parsed (:func:`model.logs.schema.parse_mapping`,
    :func:`model.logs.schema.parse_units`); ``progress`` is not called (a CSV is read at once).

    Raises
    ------
    LogError
        For anything that makes the log unusable, naming the file, column and row.
    """
    label, text = _read_text(source, name, max_bytes)
    table = _read_table(label, text)
    resolved = resolve_columns(label, table.header, columns, units)
    values, resolved = _parse_numbers(label, table, resolved, units)
    rows = Rows(label, values, table.line_of, resolved, _row_ref)
    _drop_untimed(rows)
    _check_time_order(rows)
    _merge_same_time(rows)
    check_time_gaps(rows, max_gap_s)
    check_values(rows)
    drop_outside_common_span(rows)
    check_column_gaps(rows, max_gap_s)
    log = build_flight_log(label, rows.values, resolved, table.n_rows, rows.dropped, rate_hz)
    used = {c.source for c in resolved.values()}
    unused = [h for h in table.header if h not in used]
    if unused:
        log.notes.append(f"columns not used: {', '.join(unused)}")
    return log


# --------------------------------------------------------------------------------------------------
# text and table


def _read_text(source: str | os.PathLike | bytes | bytearray, name: str | None, max_bytes: int) -> tuple[str, str]:
    """The log's label (``name``, the file name or ``<upload>``) and its content as text."""
    label, blob = _read_bytes(source, name, max_bytes)
    if b"\x00" in blob[:65536]:
        raise LogError(f"{label}: not a CSV file (binary content); export the log as CSV text")
    try:
        text = blob.decode("utf-8-sig")
    except UnicodeDecodeError:
        try:
            text = blob.decode("latin-1")
        except UnicodeDecodeError:  # pragma: no cover - latin-1 decodes every byte
            raise LogError(f"{label}: not a CSV text file") from None
    return label, text


def _read_bytes(source: str | os.PathLike | bytes | bytearray, name: str | None, max_bytes: int) -> tuple[str, bytes]:
    """The label and the bytes of a file or an upload, refused above ``max_bytes``."""
    return read_source_bytes(source, name, max_bytes, "CSV")


@dataclass(frozen=True)
class _Table:
    """The CSV as read: distinct column names, every cell a string, and each data row's file line."""

    header: list[str]
    cells: pd.DataFrame  # one column per header name, dtype str
    line_of: np.ndarray  # shape (n_rows,), line in the file of each data row (from 1)

    @property
    def n_rows(self) -> int:
        """Data rows in the file (blank ones included)."""
        return int(self.cells.shape[0])


def _read_table(label: str, text: str) -> _Table:
    """The table below the leading blank and ``#`` comment lines, separated by ``,``, ``;`` or tab."""
    lines = text.splitlines()
    n_lead = 0
    while n_lead < len(lines) and (not lines[n_lead].strip() or lines[n_lead].lstrip().startswith("#")):
        n_lead += 1
    if n_lead >= len(lines):
        raise LogError(f"{label}: empty file (no header, no data)")
    sep = _sniff_sep(label, lines[n_lead])
    body = "\n".join(lines[n_lead:])
    try:
        df = pd.read_csv(io.StringIO(body), sep=sep, dtype=str, skip_blank_lines=False, keep_default_na=False,
                         skipinitialspace=True, comment=None)
    except pd.errors.ParserError as exc:
        msg = str(exc).strip().splitlines()[-1]
        lm = re.search(r"line (\d+)", msg)
        where = f" at line {int(lm.group(1)) + n_lead}" if lm else ""
        raise LogError(f"{label}: not a valid CSV table{where} ({msg})") from None
    except pd.errors.EmptyDataError:
        raise LogError(f"{label}: empty file (no header, no data)") from None
    header = [str(c).strip() for c in df.columns]
    df.columns = header
    dupes = sorted(h for h, n in Counter(header).items() if n > 1)  # counted once each: 30,000 columns took 26 s
    if dupes:
        raise LogError(f"{label}: column name(s) {listing(dupes)} appear more than once in the header")
    line_of = np.arange(df.shape[0]) + n_lead + 2  # the header is line n_lead + 1
    return _Table(header, df, line_of)


def _sniff_sep(label: str, header_line: str) -> str:
    """The separator the header line uses most."""
    counts = {sep: header_line.count(sep) for sep in (",", ";", "\t")}
    sep = max(counts, key=counts.get)
    if counts[sep] == 0:
        raise LogError(f"{label}: does not look like CSV: no ',', ';' or tab in the header line {shown(header_line)}")
    return sep


# --------------------------------------------------------------------------------------------------
# cells -> numbers


_MISSING = ["nan", "na", "n/a", "null", "none"]  # cells that mean "no sample", compared in lower case


def _parse_numbers(label: str, table: _Table, resolved: dict[str, Column], units: dict[str, str]
                   ) -> tuple[dict[str, np.ndarray], dict[str, Column]]:
    """Field key -> SI values, shape (n_rows,), NaN for an empty cell; text in a cell is an error.

    A time column of date strings is read as time stamps unless ``units`` gives it a unit; the
    returned columns then say ``datetime``.
    """
    resolved = dict(resolved)
    values: dict[str, np.ndarray] = {}
    for k, col in resolved.items():
        s = table.cells[col.source].astype(str).str.strip()
        empty = (s == "") | s.str.lower().isin(_MISSING)
        is_time = FIELDS[k].kind == "time"
        if is_time and col.unit == "datetime":
            parsed = pd.to_datetime(s.where(~empty), errors="coerce", utc=True)
            bad = parsed.isna() & ~empty
            num = (parsed - parsed[~parsed.isna()].min()).dt.total_seconds().to_numpy() if (~parsed.isna()).any() else np.full(len(s), np.nan)
        else:
            num = pd.to_numeric(s.where(~empty), errors="coerce").to_numpy(dtype=float)
            bad = np.isnan(num) & ~empty.to_numpy()
            if is_time and bad.all() and (~empty).any() and k not in units:
                parsed = pd.to_datetime(s.where(~empty), errors="coerce", utc=True)
                if parsed.notna().sum() == (~empty).sum():
                    resolved[k] = col = col._replace(unit="datetime")
                    num = (parsed - parsed.min()).dt.total_seconds().to_numpy()
                    bad = np.zeros(len(s), dtype=bool)
        bad = np.asarray(bad)
        if bad.any():
            first = int(np.flatnonzero(bad)[0])
            more = int(bad.sum()) - 1
            raise LogError(f"{label}: column {shown(col.source)} {_row_ref(first, table.line_of)}: not a number: {shown(s.iloc[first])}"
                           + (f" (and {more} more such cells)" if more else ""))
        if np.isinf(num).any():
            first = int(np.flatnonzero(np.isinf(num))[0])
            raise LogError(f"{label}: column {shown(col.source)} {_row_ref(first, table.line_of)}: not a finite number: {shown(s.iloc[first])}")
        factor = UNITS[FIELDS[k].kind][col.unit]
        values[k] = num * (factor if factor is not None else 1.0)
    return values, resolved


def _row_ref(row: int, line_of: np.ndarray) -> str:
    """``row 3 (line 5)``: how messages point at data row ``row`` (0-based) whose file lines are ``line_of``."""
    return f"row {row + 1} (line {int(line_of[row])})"


# --------------------------------------------------------------------------------------------------
# rows


def _drop_untimed(rows: Rows) -> None:
    """Blank rows and rows without a time stamp are dropped; fewer than two rows left are refused."""
    label = rows.label
    if rows.time_s.size:
        rows.drop(np.all([np.isnan(v) for v in rows.values.values()], axis=0), "blank line")
    if rows.time_s.size == 0:
        raise LogError(f"{label}: no data rows (only a header)")
    rows.drop(np.isnan(rows.time_s), "no time stamp")
    n = rows.time_s.size
    if n == 0:
        raise LogError(f"{label}: no row has a time stamp in column {shown(rows.source('time'))}")
    if n == 1:
        raise LogError(f"{label}: a single data row; a log needs a time series")


def _check_time_order(rows: Rows) -> None:
    """Time that decreases is refused (repeats are for :func:`_merge_same_time`)."""
    t = rows.time_s
    dec = np.flatnonzero(np.diff(t) < 0)
    if dec.size:
        i = int(dec[0]) + 1
        raise LogError(f"{rows.label}: column {shown(rows.source('time'))} {rows.ref(i)}: time decreases "
                       f"({t[i]:.6g} s after {t[i - 1]:.6g} s); sort the log or check the time column and unit")


def _merge_same_time(rows: Rows) -> None:
    """Rows sharing a time stamp: exact duplicates are dropped, complementary ones (each filling
    cells the other left empty) merged into one; different values in one column are refused."""
    keys = list(rows.values)

    def same_time() -> np.ndarray:
        return np.concatenate([[False], np.diff(rows.time_s) == 0])

    stack = np.column_stack([rows.values[k] for k in keys])
    same_t = same_time()
    if same_t.any():
        prev_equal = np.concatenate([[False], np.all((stack[1:] == stack[:-1]) | (np.isnan(stack[1:]) & np.isnan(stack[:-1])), axis=1)])
        rows.drop(same_t & prev_equal, "duplicate row")
        stack = np.column_stack([rows.values[k] for k in keys])
        same_t = same_time()
    if same_t.any():
        t = rows.time_s
        group = np.cumsum(~same_t) - 1
        frame = pd.DataFrame(stack, columns=keys)
        conflict = frame.groupby(group).nunique(dropna=True).gt(1).to_numpy()
        if conflict.any():
            g, kcol = np.argwhere(conflict)[0]
            members = np.flatnonzero(group == g)
            raise LogError(f"{rows.label}: column {shown(rows.source('time'))} {rows.ref(int(members[1]))}: time {t[members[0]]:.6g} s is "
                           f"duplicated with different values in column {shown(rows.source(keys[kcol]))} "
                           f"(rows {members[0] + 1} and {members[1] + 1})")
        merged = frame.groupby(group).first()
        rows.dropped["merged into a row with the same time stamp"] = int(same_t.sum())
        rows.origin = rows.origin[~same_t]
        for k in keys:
            rows.values[k] = merged[k].to_numpy(dtype=float)
    if rows.time_s.size < 2:
        raise LogError(f"{rows.label}: a single distinct time stamp; a log needs a time series")
