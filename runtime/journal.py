"""The journal: a run's events, operator commands and memory in SQLite, to audit and resume.

One file per run (resumed runs continue it). WAL mode with `synchronous = NORMAL`: a commit
is a write to the WAL file without an fsync, so it costs microseconds, and a committed
transaction survives a crash of the process (the operating system has it); after a power
loss the transactions since the last checkpoint may be lost (SQLite's guarantee for WAL
with NORMAL). `FULL` would fsync every commit, milliseconds each on most disks, against
the engine's 1 ms reaction target.

What is journaled:
- `events`: every event, in order, as JSON (the operator's commands are the `command`
  events: who, when, what, why, and the answer: the audit record);
- `memory`: what a resumed run needs and the plant cannot tell it: the estimated, decision
  and goal values, the intentions' instances, the operations' states, failed effects,
  holds, a pause; and the last measured values (for a simulated plant, which died with the
  process). It is rewritten where it changed, in the same transaction as the events;
- `meta`: the model file, its hash and the options the run was started with.

The engine commits (`Journal.commit`) before it sends goal values that depend on what it
just decided, at the end of every tick and after each command: "acknowledged" means
committed, and nothing acknowledged is lost when the process dies.
"""

from __future__ import annotations

import json
import sqlite3
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from seqplan.domains import Value
from seqplan.runtime import events as ev

SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS events (
    seq INTEGER PRIMARY KEY,
    run INTEGER NOT NULL,
    at REAL NOT NULL,
    kind TEXT NOT NULL,
    data TEXT NOT NULL
);
CREATE INDEX IF NOT EXISTS events_kind ON events (kind, seq);
CREATE TABLE IF NOT EXISTS memory (key TEXT PRIMARY KEY, value TEXT NOT NULL);
"""


@dataclass(frozen=True)
class IntentionMemory:
    number: int
    name: str
    state: str
    reason: str
    completed: tuple[str, ...] = ()


@dataclass(frozen=True)
class FailedMemory:
    name: str
    failed_at: float
    state: Mapping[str, Value]
    """The state it failed in (it stays failed until its guard has been false)."""


@dataclass(frozen=True)
class Memory:
    """What the engine knows that the plant cannot tell it again."""

    values: Mapping[str, Value] = field(default_factory=dict)
    """Estimated, decision and goal variables."""
    measured: Mapping[str, Value] = field(default_factory=dict)
    """The last measured values (only a simulated plant restores them)."""
    intentions: tuple[IntentionMemory, ...] = ()
    operations: Mapping[str, str] = field(default_factory=dict)
    failed: tuple[FailedMemory, ...] = ()
    held: Mapping[str, str] = field(default_factory=dict)
    paused: str | None = None

    def items(self) -> dict[str, Any]:
        """The rows of the `memory` table (key → JSON-ready value): one per value,
        intention, operation, failure, hold; so a commit rewrites only what changed."""
        rows: dict[str, Any] = {f"value:{k}": v for k, v in self.values.items()}
        rows |= {f"measured:{k}": v for k, v in self.measured.items()}
        for i in self.intentions:
            rows[f"intention:{i.number}"] = (i.name, i.state, i.reason, i.completed)
        rows |= {f"operation:{k}": v for k, v in self.operations.items()}
        for f in self.failed:
            rows[f"failed:{f.name}"] = (f.failed_at, tuple(sorted(f.state.items())))
        rows |= {f"held:{k}": v for k, v in self.held.items()}
        if self.paused is not None:
            rows["paused"] = self.paused
        return rows

    @classmethod
    def from_items(cls, rows: Mapping[str, str]) -> Memory:
        values: dict[str, Value] = {}
        measured: dict[str, Value] = {}
        intentions = []
        operations: dict[str, str] = {}
        failed = []
        held: dict[str, str] = {}
        paused = None
        for key, text in rows.items():
            kind, _, name = key.partition(":")
            data = json.loads(text)
            if kind == "value":
                values[name] = data
            elif kind == "measured":
                measured[name] = data
            elif kind == "intention":
                label, state, reason, completed = data
                intentions.append(
                    IntentionMemory(int(name), label, state, reason, tuple(completed))
                )
            elif kind == "operation":
                operations[name] = data
            elif kind == "failed":
                failed.append(FailedMemory(name, float(data[0]), dict(data[1])))
            elif kind == "held":
                held[name] = data
            elif kind == "paused":
                paused = data
        intentions.sort(key=lambda i: i.number)
        return cls(values, measured, tuple(intentions), operations, tuple(failed), held, paused)


_NONE = object()


class JournalError(Exception):
    """A journal that cannot be opened or read (not SQLite, not a journal, locked)."""


class Journal:
    """A run's journal file, open for writing. Not thread-safe: the engine's loop uses it."""

    def __init__(self, path: str | Path, meta: Mapping[str, str] | None = None) -> None:
        self.path = Path(path)
        try:
            self._db = sqlite3.connect(self.path, isolation_level=None)
            self._db.execute("PRAGMA journal_mode = WAL")
            self._db.execute("PRAGMA synchronous = NORMAL")
            self._db.executescript(SCHEMA)
        except sqlite3.DatabaseError as error:
            raise JournalError(f"{self.path}: not a journal ({error})") from None
        self._written: dict[str, Any] = {}
        """What the memory table holds, as written (compared before anything is encoded)."""
        stale = [k for (k,) in self._db.execute("SELECT key FROM memory")]
        runs = self._db.execute("SELECT value FROM meta WHERE key = 'runs'").fetchone()
        self.run = 1 + (int(runs[0]) if runs else 0)
        """This run's number in the file: 1, then 2 for its first resume, ..."""
        self._db.execute("BEGIN")
        self._set_meta({**(meta or {}), "runs": str(self.run)})
        self.dirty = True
        """Something was recorded since the last commit (the engine's memory changes only
        with an event, so a commit without one has nothing to write)."""
        self._db.executemany("DELETE FROM memory WHERE key = ?", [(k,) for k in stale])
        self._open = True

    def _set_meta(self, meta: Mapping[str, str]) -> None:
        self._db.executemany(
            "INSERT INTO meta (key, value) VALUES (?, ?) "
            "ON CONFLICT (key) DO UPDATE SET value = excluded.value",
            list(meta.items()),
        )

    def record(self, event: ev.Event) -> None:
        """An event, into the open transaction (a bus listener)."""
        if not self._open:
            return
        data = event.data()
        self.dirty = True
        self._db.execute(
            "INSERT INTO events (run, at, kind, data) VALUES (?, ?, ?, ?)",
            (self.run, event.at, event.kind, json.dumps(data, default=str)),
        )

    def commit(self, memory: Memory) -> None:
        """Write what changed in `memory`, and commit with the events recorded since the
        last commit."""
        if not self._open:
            return
        rows = memory.items()
        written = self._written
        changed = [(k, json.dumps(v)) for k, v in rows.items() if written.get(k, _NONE) != v]
        gone = [(k,) for k in written if k not in rows]
        if changed:
            self._db.executemany(
                "INSERT INTO memory (key, value) VALUES (?, ?) "
                "ON CONFLICT (key) DO UPDATE SET value = excluded.value",
                changed,
            )
        if gone:
            self._db.executemany("DELETE FROM memory WHERE key = ?", gone)
        self._written = rows
        self._db.execute("COMMIT")
        self._db.execute("BEGIN")
        self.dirty = False

    def close(self, memory: Memory | None = None) -> None:
        if not self._open:
            return
        if memory is not None:
            self.commit(memory)
        self._db.execute("COMMIT")
        self._open = False
        self._db.close()


@dataclass(frozen=True)
class JournalRecord:
    seq: int
    run: int
    at: float
    kind: str
    data: dict[str, Any]


class JournalReader:
    """A journal read back: its meta, its memory as last committed, its events."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        if not self.path.is_file():
            raise JournalError(f"{self.path}: no such journal")
        try:
            self._db = sqlite3.connect(f"file:{self.path}?mode=ro", uri=True)
            self.meta: dict[str, str] = dict(self._db.execute("SELECT key, value FROM meta"))
        except sqlite3.DatabaseError as error:
            raise JournalError(f"{self.path}: not a journal ({error})") from None

    def memory(self) -> Memory:
        return Memory.from_items(dict(self._db.execute("SELECT key, value FROM memory")))

    def events(
        self, kinds: tuple[str, ...] = (), since: float | None = None
    ) -> Iterator[JournalRecord]:
        """The events in order; only those of `kinds`, at `since` seconds or later (of
        their run's clock: a resumed run's starts at 0 again)."""
        query = "SELECT seq, run, at, kind, data FROM events"
        where: list[str] = []
        args: list[str | float] = []
        if kinds:
            where.append(f"kind IN ({', '.join('?' for _ in kinds)})")
            args += list(kinds)
        if since is not None:
            where.append("at >= ?")
            args.append(since)
        if where:
            query += " WHERE " + " AND ".join(where)
        for seq, run, at, kind, data in self._db.execute(query + " ORDER BY seq", args):
            yield JournalRecord(seq, run, at, kind, json.loads(data))

    def close(self) -> None:
        self._db.close()
