"""The sweep table DIR/sweep.csv: one row per finished point, appended durably, read back on a
rerun to skip what is done.

Only the parent process writes it, under an exclusive lock on DIR/.sweep.lock (a second sweep in
the same folder is refused). Each row is one write, then flush and fsync, so a kill leaves at
worst a torn last line without its newline: :meth:`SweepTable.open` cuts it off and says so.
With pyarrow installed, DIR/sweep.parquet is rewritten (atomically) after each row.
Values: empty = null; floats are written with repr, so they read back exactly.
"""
from __future__ import annotations

import csv
import io
import math
import os
import sys
from pathlib import Path

from pushbelt.schema import CaseError
from postproc.loading import TEXT_COLUMNS, parse_cell  # noqa: F401 - the reader

try:  # POSIX advisory locks; elsewhere the lock is skipped
    import fcntl
except ImportError:  # pragma: no cover
    fcntl = None

CSV_NAME = "sweep.csv"
PARQUET_NAME = "sweep.parquet"


def format_value(value) -> str:
    """One cell: None/NaN -> '', bool -> true/false, float -> repr, a list (the summary's
    warnings) -> its items joined by '; ' ('' when empty), others str (one line)."""
    if value is None:
        return ""
    if isinstance(value, (list, tuple)):
        return "; ".join(format_value(v) for v in value)
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return "" if math.isnan(value) else repr(value)
    return " | ".join(str(value).splitlines())



def _line(values) -> bytes:
    buffer = io.StringIO()
    csv.writer(buffer, lineterminator="\n").writerow(values)
    return buffer.getvalue().encode("utf-8")


def _is_older_header(header, columns, added) -> bool:
    """The header of a table an older version started: ``columns`` in their order with some
    of the ``added`` ones (those later versions added) left out."""
    if set(header) - set(columns) or len(set(header)) != len(header):
        return False
    if not set(columns) - set(header) <= set(added):
        return False
    return header == [c for c in columns if c in set(header)]


class SweepTable:
    """Append-only CSV table of one sweep folder; use as a context manager (holds the lock).

    ``added``: columns of ``columns`` that later versions of pushbelt added (the summary's
    step_size and warnings, the shift and spiral keys): a folder whose table was started
    without some of them keeps its header, and its new rows leave those out, so an existing
    sweep still resumes."""

    def __init__(self, directory, columns, added=()):
        self.directory = Path(directory)
        self.columns = list(columns)
        self.added = frozenset(added)
        self.path = self.directory / CSV_NAME
        self.rows: list[dict] = []          # parsed rows, in file order
        self.repaired = False
        self._lock_fh = None
        self._fh = None

    # -- opening and reading -------------------------------------------------------------------
    def __enter__(self):
        self.open()
        return self

    def __exit__(self, *exc):
        self.close()

    def open(self):
        self.directory.mkdir(parents=True, exist_ok=True)
        self._lock_fh = open(self.directory / ".sweep.lock", "a+")
        if fcntl is not None:
            try:
                fcntl.flock(self._lock_fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                self._lock_fh.close()
                self._lock_fh = None
                raise CaseError("--out", str(self.directory),
                                "another sweep is writing to this folder") from None
        self.rows = self._read_and_repair()
        self._fh = open(self.path, "ab")
        if not self.rows and self._fh.tell() == 0:
            self._write(_line(self.columns))

    def _read_and_repair(self) -> list[dict]:
        if not self.path.exists():
            return []
        data = self.path.read_bytes()
        if data and not data.endswith(b"\n"):
            keep = data.rfind(b"\n") + 1  # a kill mid-write: drop the torn last line
            with open(self.path, "r+b") as fh:
                fh.truncate(keep)
                fh.flush()
                os.fsync(fh.fileno())
            data = data[:keep]
            self.repaired = True
            print(f"pushbelt sweep: {self.path}: dropped a torn last row (an interrupted write); "
                  f"its point runs again", file=sys.stderr)
        if not data:
            return []
        reader = csv.reader(io.StringIO(data.decode("utf-8")))
        header = next(reader)
        if header != self.columns and _is_older_header(header, self.columns, self.added):
            self.columns = header  # an older table: keep its columns
        if header != self.columns:
            raise CaseError("--out", str(self.directory),
                            f"{CSV_NAME} there belongs to a different sweep (columns "
                            f"{', '.join(header)}); choose another folder")
        rows, seen = [], set()
        for n, cells in enumerate(reader, start=2):
            if len(cells) != len(self.columns):
                raise CaseError("--out", str(self.directory),
                                f"{CSV_NAME} line {n} has {len(cells)} cells, expected "
                                f"{len(self.columns)}: the table is damaged")
            row = {k: parse_cell(c, k) for k, c in zip(self.columns, cells)}
            if row["point_id"] in seen:
                print(f"pushbelt sweep: {self.path}: point {row['point_id']} appears twice; the "
                      f"first row is kept", file=sys.stderr)
                continue
            seen.add(row["point_id"])
            rows.append(row)
        return rows

    @property
    def done_ids(self) -> set:
        return {row["point_id"] for row in self.rows}

    # -- writing ---------------------------------------------------------------------------------
    def _write(self, line: bytes):
        self._fh.write(line)
        self._fh.flush()
        os.fsync(self._fh.fileno())

    def append(self, row: dict):
        """Append one finished point durably (then refresh the Parquet copy)."""
        self._write(_line(format_value(row.get(c)) for c in self.columns))
        self.rows.append({c: parse_cell(format_value(row.get(c)), c) for c in self.columns})
        self.write_parquet()

    def drop(self, point_ids):
        """Rewrite the table without these points (to run them again), atomically."""
        from pushbelt.store import atomic_write_bytes

        point_ids = set(point_ids)
        if not point_ids & self.done_ids:
            return
        self.rows = [r for r in self.rows if r["point_id"] not in point_ids]
        body = b"".join([_line(self.columns)]
                        + [_line(format_value(r[c]) for c in self.columns) for r in self.rows])
        self._fh.close()
        atomic_write_bytes(self.path, body)
        self._fh = open(self.path, "ab")
        self.write_parquet()

    def write_parquet(self):
        """DIR/sweep.parquet from all rows, if pyarrow is installed (typed columns)."""
        try:
            import pyarrow as pa
            import pyarrow.parquet as pq
        except ImportError:
            return
        from pushbelt.store import atomic_write_bytes

        arrays = {}
        for c in self.columns:
            values = [r[c] for r in self.rows]
            present = [v for v in values if v is not None]
            if c in TEXT_COLUMNS:
                kind = pa.string()
            elif present and all(isinstance(v, bool) for v in present):
                kind = pa.bool_()
            elif present and all(type(v) is int for v in present):
                kind = pa.int64()
            elif all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in present):
                kind = pa.float64()  # numbers, or no value yet (a summary key left null)
                values = [None if v is None else float(v) for v in values]
            else:
                kind = pa.string()
                values = [None if v is None else str(v) for v in values]
            arrays[c] = pa.array(values, type=kind)
        buffer = pa.BufferOutputStream()
        pq.write_table(pa.table(arrays), buffer)
        atomic_write_bytes(self.directory / PARQUET_NAME, buffer.getvalue().to_pybytes())

    def close(self):
        if self._fh is not None:
            self._fh.close()
            self._fh = None
        if self._lock_fh is not None:
            self._lock_fh.close()  # releases the lock
            self._lock_fh = None


def read_table(directory) -> list[dict]:
    """All rows of DIR/sweep.csv as dicts of parsed values (a torn last line is ignored)."""
    path = Path(directory) / CSV_NAME
    data = path.read_bytes()
    if data and not data.endswith(b"\n"):
        data = data[:data.rfind(b"\n") + 1]
    reader = csv.reader(io.StringIO(data.decode("utf-8")))
    header = next(reader, None)
    if header is None:
        return []
    return [{k: parse_cell(c, k) for k, c in zip(header, cells)} for cells in reader]
