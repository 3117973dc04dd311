"""The evaluation archive: every drop an optimization runs, in one SQLite file.

One row per (design, drop case, model settings, evaluation model), keyed by a SHA-256
hash of their canonical JSON: an identical design is never simulated twice, and an
interrupted run resumes from what is there. Each row holds the design parameters, the
case, the metrics, the status (``ok`` or ``failed`` with the message), the wall time
and the mjgear version. Every write is one transaction (SQLite's journal makes it atomic):
a crash or Ctrl-C leaves the archive as it was after the last finished evaluation.

Only the process that runs the optimization writes; workers return their results.
"""

from __future__ import annotations

import hashlib
import json
import math
import sqlite3
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterator

from mjgear.errors import ArchiveError

SCHEMA = """
CREATE TABLE IF NOT EXISTS evaluations (
    key TEXT PRIMARY KEY,
    model TEXT NOT NULL,
    design TEXT NOT NULL,
    drop_case TEXT NOT NULL,
    settings TEXT NOT NULL,
    status TEXT NOT NULL CHECK (status IN ('ok', 'failed')),
    message TEXT NOT NULL,
    metrics TEXT,
    wall_time REAL NOT NULL,
    version TEXT NOT NULL,
    created REAL NOT NULL,
    sequence INTEGER NOT NULL
);
"""


def _canonical(value: Any) -> str:
    return json.dumps(value, sort_keys=True, separators=(",", ":"), allow_nan=True)


def evaluation_key(model: str, design: dict, case: dict, settings: dict) -> str:
    """SHA-256 of the canonical JSON of everything that determines a result."""
    text = _canonical({"model": model, "design": design, "case": case, "settings": settings})
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


@dataclass(frozen=True)
class Evaluation:
    """One archived evaluation.

    Attributes
    ----------
    key : str
    status : {"ok", "failed"}
    message : str
        Why it failed ('' when ok).
    metrics : dict or None
        DropMetrics.to_dict() plus the load-factor trace (``trace_time``, ``trace_load_factor``).
    wall_time : float
        Seconds the evaluation took [s].
    design, case : dict
    version : str
    sequence : int
        Order in which it was archived.
    """

    key: str
    status: str
    message: str
    metrics: dict | None
    wall_time: float
    design: dict
    case: dict
    version: str = ""
    sequence: int = 0

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def value(self, metric: str) -> float:
        """A scalar metric (nan if failed or missing)."""
        if not self.ok or self.metrics is None:
            return math.nan
        v = self.metrics.get(metric)
        if v is None:  # a registered metric (mjgear.simulation.metrics.register_metric)
            v = (self.metrics.get("derived") or {}).get(metric)
        return math.nan if v is None else float(v)


_SQLITE_HEADER = b"SQLite format 3\x00"


def _unreadable(path: Path, reason: str) -> str:
    return (f"{path}: the archive cannot be read ({reason}); nothing was written. Restore it from a copy, or move "
            "it away to start the run afresh (its drops would be run again).")


def _check_readable(path: Path) -> None:
    """Raise ArchiveError if ``path`` is not an SQLite file: SQLite would take an empty
    (truncated) file as a new archive, and the run would start over silently."""
    with path.open("rb") as handle:
        header = handle.read(len(_SQLITE_HEADER))
    if not header:
        raise ArchiveError(_unreadable(path, "it is empty: 0 bytes"))
    if header != _SQLITE_HEADER:
        raise ArchiveError(_unreadable(path, "not an SQLite file"))


class Archive:
    """The SQLite archive of a run directory (``DIR/archive.sqlite``)."""

    def __init__(self, path: str | Path, *, read_only: bool = False) -> None:
        """Open (or create) the archive at ``path``; ``read_only`` opens an existing one
        without writing anything, not even SQLite's journal files (a finished run in a
        read-only folder)."""
        self.path = Path(path)
        self.read_only = read_only
        existing = self.path.exists()
        if read_only and not existing:
            raise ArchiveError(f"{self.path}: no archive to read.")
        if not read_only:
            self.path.parent.mkdir(parents=True, exist_ok=True)
        if existing:
            _check_readable(self.path)  # never start afresh over an archive that can't be read
        if read_only:  # immutable: SQLite creates no -wal/-shm files and takes no locks
            self._connection = sqlite3.connect(f"{self.path.resolve().as_uri()}?mode=ro&immutable=1", uri=True)
        else:
            self._connection = sqlite3.connect(self.path, timeout=60.0, isolation_level=None)
        try:
            if existing:
                check = self._connection.execute("PRAGMA quick_check").fetchone()[0]
                if check != "ok":
                    raise sqlite3.DatabaseError(check)
                tables = {row[0] for row in self._connection.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
                if "evaluations" not in tables:  # never re-create it: the run would start over silently
                    raise sqlite3.DatabaseError("it has no evaluations table")
            if not read_only:
                self._connection.execute("PRAGMA journal_mode=WAL")
                self._connection.execute("PRAGMA synchronous=FULL")
                self._connection.execute(SCHEMA)
        except sqlite3.DatabaseError as error:
            self._connection.close()
            raise ArchiveError(_unreadable(self.path, str(error))) from error

    def close(self) -> None:
        self._connection.close()

    def __enter__(self) -> Archive:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __len__(self) -> int:
        return int(self._connection.execute("SELECT COUNT(*) FROM evaluations").fetchone()[0])

    def get(self, key: str) -> Evaluation | None:
        row = self._connection.execute(
            "SELECT key, status, message, metrics, wall_time, design, drop_case, version, sequence "
            "FROM evaluations WHERE key = ?", (key,)
        ).fetchone()
        return None if row is None else _evaluation(row, self.path)

    def put(self, *, key: str, model: str, design: dict, case: dict, settings: dict, status: str, message: str,
            metrics: dict | None, wall_time: float, version: str) -> Evaluation:
        """Store one evaluation (one transaction); an existing key is kept as it is."""
        if self.read_only:
            raise ArchiveError(f"{self.path}: opened read-only; it cannot take new evaluations.")
        with_sequence = len(self) + 1
        try:
            self._connection.execute("BEGIN IMMEDIATE")
            self._connection.execute(
                "INSERT OR IGNORE INTO evaluations (key, model, design, drop_case, settings, status, message, metrics, "
                "wall_time, version, created, sequence) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                (key, model, _canonical(design), _canonical(case), _canonical(settings), status, message,
                 None if metrics is None else _canonical(metrics), float(wall_time), version, time.time(), with_sequence),
            )
            self._connection.execute("COMMIT")
        except BaseException as error:
            if self._connection.in_transaction:  # SQLite may have rolled back already (a full disk)
                self._connection.execute("ROLLBACK")
            if isinstance(error, sqlite3.Error):
                raise ArchiveError(f"{self.path}: evaluation {with_sequence} could not be stored ({error}); the archive "
                                   f"keeps the {with_sequence - 1} before it. Make room (a full disk?) and resume the "
                                   "run: it goes on from there.") from error
            raise
        stored = self.get(key)
        assert stored is not None
        return stored

    def __iter__(self) -> Iterator[Evaluation]:
        rows = self._connection.execute(
            "SELECT key, status, message, metrics, wall_time, design, drop_case, version, sequence "
            "FROM evaluations ORDER BY sequence"
        ).fetchall()
        return iter([_evaluation(r, self.path) for r in rows])

    def rows(self) -> list[tuple]:
        """All rows in archive order (by ``sequence``), every column but the creation time
        and the wall time (for comparisons): ``(key, model, design, drop_case, settings,
        status, message, metrics, version, sequence)``. Two runs that archived the same
        evaluations in the same order give equal lists."""
        return self._connection.execute(
            "SELECT key, model, design, drop_case, settings, status, message, metrics, version, sequence "
            "FROM evaluations ORDER BY sequence"
        ).fetchall()


def _evaluation(row: tuple, path: Path | None = None) -> Evaluation:
    key, status, message, metrics, wall, design, case, version, sequence = row
    try:
        return Evaluation(
            key=key, status=status, message=message, metrics=None if metrics is None else json.loads(metrics),
            wall_time=float(wall), design=json.loads(design), case=json.loads(case), version=version,
            sequence=int(sequence),
        )
    except (TypeError, ValueError) as error:  # a row edited or damaged outside mjgear
        raise ArchiveError(f"{path or 'the archive'}: evaluation {sequence} (key {str(key)[:16]}…) cannot be read "
                           f"({error}); restore the archive from a copy, or move it away to run its drops again."
                           ) from error
