"""The result file: one CSV row per run, appended as runs finish, resumable.

A row is written with a single write of the whole line and flushed, so an interrupted sweep
(Ctrl-C or SIGKILL) leaves whole rows and at most one torn last line; `load_rows` drops that
line and cuts the file back to its last whole row, so a resumed sweep appends after it. The
manifest beside it (`sweep.json`) holds the sweep's coordinates: a resume with others is
refused rather than mixed in.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from pathlib import Path
from typing import TextIO

from evaluation.planner_sweep.run import STAGES

RUNS_FILE = "runs.csv"
MANIFEST_FILE = "sweep.json"
COLUMNS = ("key", "mission", "start", "target", "start_configuration", "preference", "perturbation", "mode",
           "initial_status", "initial_configuration", "initial_path", "strike_at", "perturbed_edge",
           "current_configuration", "status", "final_configuration", "path", "reconfigure_at",
           "time_s", "consumed_mwh", "safety", "utility", *(f"t_{s}" for s in STAGES), "reused", "reason")
Row = dict[str, str]


class ResumeError(ValueError):
    """A result folder that does not belong to this sweep; the message names what differs."""


def row_line(row: dict[str, object]) -> str:
    """One CSV line; floats in repr (read back exactly), NaN and missing fields empty."""
    out = io.StringIO()
    csv.writer(out, lineterminator="\n").writerow([_cell(row.get(c)) for c in COLUMNS])
    return out.getvalue()


def _cell(value: object) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return "" if math.isnan(value) else repr(value)
    return str(value).replace("\n", " ")


def load_rows(path: Path) -> list[Row]:
    """The whole rows of a result file; a torn last line (no newline, or the wrong number of
    fields) is dropped and the file cut back to the last whole row. A row is one physical
    line (row_line puts no newline inside a field)."""
    if not path.exists():
        return []
    data = path.read_bytes()
    lines = data.split(b"\n")[:-1]  # what follows the last newline is torn
    if not lines:
        path.write_bytes(b"")
        return []
    header = next(csv.reader([lines[0].decode("utf-8", errors="replace")]))
    if tuple(header) != COLUMNS:
        raise ResumeError(f"{path}: its columns are not those of this version's {RUNS_FILE}")
    rows: list[Row] = []
    good = len(lines[0]) + 1
    for line in lines[1:]:
        fields = next(csv.reader([line.decode("utf-8", errors="replace")]), [])
        if len(fields) != len(COLUMNS):
            break
        rows.append(dict(zip(COLUMNS, fields, strict=True)))
        good += len(line) + 1
    if good < len(data):
        with path.open("r+b") as stream:
            stream.truncate(good)
    return rows


class RunWriter:
    """Appends rows to runs.csv (the header first when the file is new), one flushed write each."""

    def __init__(self, path: Path) -> None:
        new = not path.exists() or path.stat().st_size == 0
        self._stream: TextIO = path.open("a", encoding="utf-8", newline="")
        if new:
            self._write(",".join(COLUMNS) + "\n")

    def _write(self, text: str) -> None:
        self._stream.write(text)
        self._stream.flush()

    def write(self, row: dict[str, object]) -> None:
        self._write(row_line(row))

    def close(self) -> None:
        self._stream.flush()
        os.fsync(self._stream.fileno())
        self._stream.close()

    def __enter__(self) -> RunWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def check_manifest(folder: Path, manifest: dict[str, object]) -> None:
    """Refuse to resume a folder written by another sweep (other map, seed or missions)."""
    path = folder / MANIFEST_FILE
    try:
        found = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ResumeError(f"--resume: {folder} holds no {MANIFEST_FILE}; it is not a sweep's folder") from None
    except (OSError, ValueError) as exc:
        raise ResumeError(f"--resume: cannot read {path}: {exc}") from None
    for name, value in manifest.items():
        if found.get(name) != value:
            raise ResumeError(f"--resume: {folder} was a sweep with {name} {found.get(name)!r}, "
                              f"this one has {value!r}")
