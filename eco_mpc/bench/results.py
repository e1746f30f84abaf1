"""Results that survive a kill: an append-only journal plus a sorted CSV rewritten atomically.

Each finished case is appended to ``<name>.jsonl`` as one complete JSON line, flushed and fsync'ed, so a
kill loses at most the cases in flight; a torn last line (killed mid-write) is ignored on reading.
After every row the CSV ``<name>.csv`` is rewritten to a temporary file and renamed over the old one,
rows sorted by the case's sort key, so that it is always complete and two sweeps over the same cases
give the same file whatever the order in which the cases finished.
"""

from __future__ import annotations

import csv
import io
import json
import os
from pathlib import Path

from eco_mpc.provenance import to_jsonable


class ResultsExist(ValueError):
    """The output folder already holds results and neither resume nor overwrite was asked for."""


def _cell(v) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, (dict, list, tuple)):
        return json.dumps(to_jsonable(v), sort_keys=True, separators=(",", ":"))
    return str(v)


def _fsync_dir(path: Path) -> None:
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def atomic_write_text(path: Path, text: str) -> None:
    """Write ``text`` to a temporary file beside ``path``, fsync it and rename it over ``path``."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp")
    with open(tmp, "w", newline="") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)
    _fsync_dir(path.parent)


class ResultStore:
    """Rows keyed by ``case_id``; ``columns`` fixes the CSV header, ``sort_key(row)`` the row order."""

    def __init__(self, out_dir, name: str, columns: list[str], sort_key, resume: bool = False,
                 overwrite: bool = False):
        self.out = Path(out_dir)
        self.out.mkdir(parents=True, exist_ok=True)
        self.journal = self.out / f"{name}.jsonl"
        self.csv_path = self.out / f"{name}.csv"
        self.columns = list(columns)
        self.sort_key = sort_key
        if self.journal.exists() and not resume:
            if not overwrite:
                raise ResultsExist(f"{self.journal} already holds results: pass --resume to continue that "
                                   "sweep or --overwrite to start again")
            self.journal.unlink()
            if self.csv_path.exists():
                self.csv_path.unlink()
        self.rows: dict[str, dict] = self._read_journal() if resume else {}

    def _read_journal(self) -> dict:
        rows = {}
        if not self.journal.exists():
            return rows
        with open(self.journal) as f:
            for line in f:
                if not line.endswith("\n"):
                    break  # torn by a kill mid-write
                try:
                    row = json.loads(line)
                except json.JSONDecodeError:
                    continue
                rows[row["case_id"]] = row
        return rows

    def done(self, case_id: str, retry_failed: bool = False) -> bool:
        row = self.rows.get(case_id)
        if row is None:
            return False
        return not (retry_failed and row.get("status") != "ok")

    def add(self, row: dict) -> None:
        row = to_jsonable(row)
        line = json.dumps(row, sort_keys=True, allow_nan=True) + "\n"
        with open(self.journal, "a") as f:
            f.write(line)
            f.flush()
            os.fsync(f.fileno())
        self.rows[row["case_id"]] = row
        self.write_csv()

    def sorted_rows(self) -> list[dict]:
        return sorted(self.rows.values(), key=self.sort_key)

    def write_csv(self) -> Path:
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(self.columns)
        for row in self.sorted_rows():
            w.writerow([_cell(row.get(c)) for c in self.columns])
        atomic_write_text(self.csv_path, buf.getvalue())
        return self.csv_path


def read_csv(path) -> list[dict]:
    """Rows of a results CSV as dicts of strings."""
    with open(path, newline="") as f:
        return list(csv.DictReader(f))
