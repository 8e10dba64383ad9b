"""The sidecar progress file of a calibration (`<out>.progress.jsonl` beside its output): a
header line naming what is measured (map contents, trials, seed), then one JSON line per
finished cell, appended and flushed as it finishes, so an interrupted campaign resumes without
redoing or losing cells. A torn last line (the process died mid-write) is discarded."""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import IO, Any

from adaptation_manager.errors import InvalidInputError
from evaluation.calibration.campaign import Cell, CellResult

FORMAT = "coadapt-calibration-progress"
VERSION = 1


class ProgressFileError(InvalidInputError):
    """A progress file that cannot be used; the message names the file and why."""


def progress_path(out: Path) -> Path:
    return out.with_name(f"{out.name}.progress.jsonl")


def make_header(map_sha256: str, trials: int, seed: int, simulator_sha256: str = "") -> dict[str, Any]:
    return {"format": FORMAT, "version": VERSION, "map_sha256": map_sha256, "trials": trials, "seed": seed,
            "simulator_sha256": simulator_sha256}


def simulator_fingerprint() -> str:
    """A digest of the simulator's code: cells measured before it changed must not be mixed
    with cells measured after (the outcomes come from it, not only from the map and seeds)."""
    import robot_sim
    digest = hashlib.sha256()
    root = Path(robot_sim.__file__).parent
    for source in sorted(root.rglob("*.py")):
        digest.update(source.relative_to(root).as_posix().encode() + b"\0" + source.read_bytes() + b"\0")
    return digest.hexdigest()


class ProgressWriter:
    """Appends finished cells to an open progress file."""

    def __init__(self, path: Path, stream: IO[str]) -> None:
        self.path = path
        self._stream = stream

    def append(self, result: CellResult) -> None:
        self._stream.write(json.dumps(result.to_json(), separators=(",", ":")) + "\n")
        self._stream.flush()
        os.fsync(self._stream.fileno())

    def close(self) -> None:
        self._stream.close()

    def remove(self) -> None:
        """The campaign's output is written: the progress file has served."""
        self.close()
        self.path.unlink(missing_ok=True)


def refuse_unfinished(path: Path) -> None:
    """An existing progress file holds work a fresh start would lose: refuse it without --resume."""
    if path.exists():
        raise ProgressFileError(f"--out: {path} holds an unfinished calibration: pass --resume to continue it, "
                                "or remove the file to start again")


def open_progress(path: Path, header: dict[str, Any], resume: bool) -> tuple[ProgressWriter, dict[Cell, CellResult]]:
    """The writer, and with `resume` the cells an earlier run finished. Without `resume` an
    existing file is refused (it holds work that would be lost)."""
    if not resume:
        refuse_unfinished(path)
    if not (resume and path.exists()):
        path.parent.mkdir(parents=True, exist_ok=True)
        stream = path.open("w", encoding="utf-8")
        stream.write(json.dumps(header) + "\n")
        stream.flush()
        return ProgressWriter(path, stream), {}
    finished, valid_bytes = read_progress(path, header)
    os.truncate(path, valid_bytes)  # drop a torn last line before appending after it
    return ProgressWriter(path, path.open("a", encoding="utf-8")), finished


def read_progress(path: Path, header: dict[str, Any]) -> tuple[dict[Cell, CellResult], int]:
    """The finished cells and the length of the file's valid part; ProgressFileError when the
    file is not a progress file of this calibration or a line before the last is broken."""
    data = path.read_bytes()
    lines = data.split(b"\n")
    complete, torn = lines[:-1], lines[-1]  # the part after the last newline was never finished
    if not complete:
        raise ProgressFileError(f"--resume: {path} has no header line; remove it to start again")
    try:
        found = json.loads(complete[0])
    except ValueError:
        found = None
    if not isinstance(found, dict) or found.get("format") != FORMAT:
        raise ProgressFileError(f"--resume: {path} is not a calibration progress file")
    for key in ("version", "map_sha256", "simulator_sha256", "trials", "seed"):
        if found.get(key) != header[key]:
            what = {"map_sha256": "contents of the map's files", "simulator_sha256": "simulator code"}.get(key, key)
            raise ProgressFileError(f"--resume: {path} was started with different {what} "
                                    f"({found.get(key)!r}, now {header[key]!r}); remove it to start again")
    finished: dict[Cell, CellResult] = {}
    valid = len(complete[0]) + 1
    for number, line in enumerate(complete[1:], start=2):
        try:
            result = CellResult.from_json(json.loads(line))
        except (ValueError, KeyError, TypeError):
            if number == len(complete) and not torn:  # the last line, torn by a crash mid-write
                break
            raise ProgressFileError(f"--resume: {path}: line {number} is not a finished cell; "
                                    "remove the file to start again") from None
        if len(result.trials) != header["trials"]:
            raise ProgressFileError(f"--resume: {path}: line {number} has {len(result.trials)} trials, "
                                    f"not {header['trials']}")
        finished[result.cell] = result
        valid += len(line) + 1
    return finished, valid
