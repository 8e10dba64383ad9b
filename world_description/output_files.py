"""Writing result files the user asked for: checked before the work, replaced atomically.

A command that plans or simulates for a while must not find out only afterwards that its
output cannot be written, and an interrupted or failed write must not leave half a file.
So `check_output_file`/`check_output_dir` run before the work (they create a probe file
where the output will go, the only test that is true for root and read-only file systems
alike), and `write_atomically` writes a temporary file in the same folder and renames it.
"""

from __future__ import annotations

import contextlib
import os
import stat
from pathlib import Path

from world_description.input_files import quoted


class OutputPathError(ValueError):
    """An output path that cannot be written; the message names the option and the path."""


def check_output_file(path: Path, option: str, suffix: str | None = None) -> None:
    """Raise OutputPathError unless `path` can be (re)written as a regular file; with
    `suffix` (".png") the name must end with it, so nothing is silently renamed."""
    _check_name(path, option)
    if suffix is not None and path.suffix.lower() != suffix:
        raise OutputPathError(f"{option}: {quoted(str(path))} must name a {suffix} file")
    if path.is_dir():
        raise OutputPathError(f"{option}: {path} is a directory; give a file name")
    if path.exists() and not stat.S_ISREG(path.stat().st_mode):
        raise OutputPathError(f"{option}: {path} is not a regular file")
    _probe(path.parent, option, path)


def check_output_dir(path: Path, option: str) -> None:
    """Raise OutputPathError unless `path` is, or can be made, a writable directory."""
    _check_name(path, option)
    if path.exists() and not path.is_dir():
        raise OutputPathError(f"{option}: {path} exists and is not a directory")
    _probe(path, option, path)


def write_atomically(path: Path, data: bytes, option: str) -> None:
    """Write `data` to `path` through a temporary file beside it, renamed into place; on any
    failure the temporary file is removed and OutputPathError names the path. The file gets the
    mode a plain `open` would give (0666 less the umask, applied by the kernel), not mkstemp's
    private 0600."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, temporary = _create_temporary(path)
    except OSError as exc:
        raise OutputPathError(f"{option}: cannot write {path}: {exc.strerror or exc}") from None
    try:
        with os.fdopen(fd, "wb") as stream:
            stream.write(data)
        os.replace(temporary, path)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            os.unlink(temporary)
        if isinstance(exc, OSError):
            raise OutputPathError(f"{option}: cannot write {path}: {exc.strerror or exc}") from None
        raise


def _create_temporary(path: Path) -> tuple[int, str]:
    """A new file beside `path` under a name no one else has, open for writing."""
    while True:
        temporary = str(path.parent / f".{path.name}.{os.urandom(6).hex()}.tmp")
        try:
            return os.open(temporary, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666), temporary
        except FileExistsError:
            continue


def _check_name(path: Path, option: str) -> None:
    if "\0" in str(path):
        raise OutputPathError(f"{option}: {quoted(str(path))}: a file name cannot contain a NUL character")
    if not path.name:
        raise OutputPathError(f"{option}: {quoted(str(path))} names no file")


def _probe(folder: Path, option: str, target: Path) -> None:
    """Create and remove a file in `folder`, or in its nearest existing ancestor when the
    folders are still to be made (they are made only when the output is written)."""
    existing = folder
    while not existing.exists():
        if existing.parent == existing:
            break
        existing = existing.parent
    if not existing.is_dir():
        raise OutputPathError(f"{option}: cannot write {target}: {existing} is not a directory")
    try:
        fd, probe = _create_temporary(existing / "coadapt-probe")
    except OSError as exc:
        raise OutputPathError(f"{option}: cannot write {target}: {exc.strerror or exc}") from None
    os.close(fd)
    with contextlib.suppress(OSError):
        os.unlink(probe)
