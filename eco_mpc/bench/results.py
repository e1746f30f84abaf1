"""Results that survive a kill: an append-only journal plus a sorted CSV rewritten atomically.

Each finished case is appended to ``<name>.jsonl`` as one complete JSON line, flushed and fsync'ed, so a
kill loses at most the cases in flight; a torn last line (killed mid-write) is ignored on reading.
After every row the CSV ``<name>.csv`` is rewritten to a temporary file and renamed over the old one,
rows sorted by the case's sort key, so that it is always complete and two sweeps over the same cases
give the same file whatever the order in which the cases finished.

A sweep's settings (everything but its grid axes) are kept beside the journal in
``<name>_settings.json``; ``--resume`` with other settings is refused and the error names each one
that differs, so that one table never mixes two settings. Lines of the journal that cannot be read
are skipped on resume, and the store says how many (they are cases that run again).
"""

from __future__ import annotations

import csv
import io
import json
import os
import sys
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


class SettingsDiffer(ValueError):
    """--resume was asked for with settings other than those the stored sweep ran with."""


class ResultStore:
    """Rows keyed by ``case_id``; ``columns`` fixes the CSV header, ``sort_key(row)`` the row order.

    ``settings`` (a JSON-ready dict) are the sweep's settings that every row depends on; with
    ``resume`` they must equal the stored ones (SettingsDiffer names those that differ).
    """

    def __init__(self, out_dir, name: str, columns: list[str], sort_key, resume: bool = False,
                 overwrite: bool = False, settings: dict | None = None):
        self.out = Path(out_dir)
        if self.out.exists() and not self.out.is_dir():
            raise ResultsExist(f"--out {self.out} is a file; it names the sweep's output folder")
        self.out.mkdir(parents=True, exist_ok=True)
        self.journal = self.out / f"{name}.jsonl"
        self.csv_path = self.out / f"{name}.csv"
        self.settings_path = self.out / f"{name}_settings.json"
        self.columns = list(columns)
        self.sort_key = sort_key
        self.skipped_lines = 0
        settings = None if settings is None else json.loads(json.dumps(to_jsonable(settings), sort_keys=True))
        if self.journal.exists() and not resume:
            if not overwrite:
                raise ResultsExist(f"{self.journal} already holds results: pass --resume to continue that "
                                   "sweep or --overwrite to start again")
            self.journal.unlink()
            for old in (self.csv_path, self.settings_path):
                if old.exists():
                    old.unlink()
        if resume and settings is not None and self.settings_path.exists():
            stored = json.loads(self.settings_path.read_text())
            differ = _differences(stored, settings)
            if differ:
                raise SettingsDiffer(f"--resume: {self.out} holds a sweep run with other settings: "
                                     + "; ".join(differ) + ". Resume with the stored settings, or start a new "
                                     "sweep in another --out (or with --overwrite)")
        if settings is not None:
            atomic_write_text(self.settings_path, json.dumps(settings, indent=2, sort_keys=True) + "\n")
        self.rows: dict[str, dict] = self._read_journal() if resume else {}

    def _read_journal(self) -> dict:
        rows = {}
        if not self.journal.exists():
            return rows
        bad = 0
        with open(self.journal) as f:
            for line in f:
                try:
                    row = json.loads(line) if line.endswith("\n") else None
                except json.JSONDecodeError:
                    row = None
                if not isinstance(row, dict) or "case_id" not in row:
                    bad += 1  # torn by a kill mid-write, or damaged
                    continue
                rows[row["case_id"]] = row
        self.skipped_lines = bad
        if bad:
            print(f"eco-mpc bench: {self.journal}: skipped {bad} unreadable line(s) (a line torn by a kill, or "
                  f"damaged); {len(rows)} cases read, the skipped ones run again", file=sys.stderr)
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


def _differences(stored: dict, new: dict, prefix: str = "") -> list[str]:
    """'key: stored X, now Y' for every leaf that differs between two settings dicts."""
    out = []
    for key in sorted(set(stored) | set(new)):
        a, b = stored.get(key), new.get(key)
        path = f"{prefix}{key}"
        if isinstance(a, dict) and isinstance(b, dict):
            out += _differences(a, b, path + ".")
        elif a != b:
            out.append(f"{path}: stored {json.dumps(a)}, now {json.dumps(b)}")
    return out


def read_csv(path) -> list[dict]:
    """Rows of a results CSV as dicts of strings."""
    with open(path, newline="") as f:
        return list(csv.DictReader(f))
