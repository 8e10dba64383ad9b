"""Atomic output files: written whole or not at all, with the mode a plain open would give."""

from __future__ import annotations

import os
import stat
from pathlib import Path

from world_description.output_files import write_atomically


def test_an_atomic_write_leaves_the_file_readable_as_the_umask_says(tmp_path: Path) -> None:
    previous = os.umask(0o022)
    try:
        write_atomically(tmp_path / "report.md", b"# figures\n", "--out")
    finally:
        os.umask(previous)
    target = tmp_path / "report.md"
    assert target.read_bytes() == b"# figures\n"
    assert stat.S_IMODE(target.stat().st_mode) == 0o644
    assert [p.name for p in tmp_path.iterdir()] == ["report.md"]  # no temporary left
