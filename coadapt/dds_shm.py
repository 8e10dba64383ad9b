"""Fast DDS shared-memory files (/dev/shm/fastrtps_*) left behind by processes we started.

A SIGKILLed participant never removes its segment and lock files. Whoever starts ROS processes
(the runner, the integration tests) notes the segments its live processes use (`/proc/<pid>/maps`
and `/proc/<pid>/fd`) and, once they are gone, removes the files of those segments that appeared
meanwhile and that no live process still uses, so files of anybody else stay. Linux only; pure
(no rclpy).
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterable
from pathlib import Path

SHM_DIR = Path("/dev/shm")
_SHM_PREFIXES = ("fastrtps_", "sem.fastrtps_")


def _shm_files() -> dict[str, int]:
    """The fastrtps files in /dev/shm, by name, with their inode numbers."""
    files: dict[str, int] = {}
    with contextlib.suppress(FileNotFoundError):
        for entry in os.scandir(SHM_DIR):
            if entry.name.startswith(_SHM_PREFIXES):
                with contextlib.suppress(FileNotFoundError):
                    files[entry.name] = entry.inode()
    return files


def shm_in_use(pid: int | str) -> set[str]:
    """The fastrtps shm files `pid` has mapped or open."""
    found: set[str] = set()
    prefix = str(SHM_DIR) + "/"
    with contextlib.suppress(OSError):
        for line in Path(f"/proc/{pid}/maps").read_text().splitlines():
            _, sep, path = line.partition(prefix)
            if sep:
                found.add(path.split(" ")[0])
    with contextlib.suppress(OSError):
        for fd in Path(f"/proc/{pid}/fd").iterdir():
            with contextlib.suppress(OSError):
                target = os.readlink(fd)
                if target.startswith(prefix):
                    found.add(target[len(prefix):])
    return {name for name in found if name.startswith(_SHM_PREFIXES)}


def _pids() -> list[str]:
    return [proc.name for proc in Path("/proc").iterdir() if proc.name.isdigit()]


def _shm_in_use_by_anyone() -> set[str]:
    found: set[str] = set()
    for pid in _pids():
        found |= shm_in_use(pid)
    return found


def shm_users(stems: Iterable[str]) -> dict[str, list[int]]:
    """For each segment stem, the live processes that use it (stems no one uses are left out)."""
    wanted = set(stems)
    users: dict[str, list[int]] = {}
    for pid in _pids():
        for stem in {shm_stem(name) for name in shm_in_use(pid)} & wanted:
            users.setdefault(stem, []).append(int(pid))
    return users


def shm_stem(name: str) -> str:
    """The segment a Fast DDS shm file belongs to: 'fastrtps_port7000' for the segment itself,
    its lock files ('…_el', '…_sl') and its named mutex ('sem.…_mutex', only briefly mapped)."""
    stem = name.removeprefix("sem.")
    for suffix in ("_mutex", "_el", "_sl"):
        stem = stem.removesuffix(suffix)
    return stem


class ShmTracker:
    """Fast DDS shared-memory files of one group of processes: those of a segment one of the
    group's processes used, whether it made the file or found it there (a port segment left by a
    process killed earlier is taken over under the same name and inode). `cleanup` removes them
    unless some live process still uses that segment, so files other processes use stay, and
    files of segments the group never touched are not looked at."""

    def __init__(self) -> None:
        self.ours: set[str] = set()

    def note(self, pids: Iterable[int]) -> None:
        """Record the segments these live processes use (call before stopping them)."""
        for pid in pids:
            self.ours |= {shm_stem(name) for name in shm_in_use(pid)}

    def cleanup(self) -> list[str]:
        """Remove the group's leftover files; returns their names."""
        candidates = {name for name in _shm_files() if shm_stem(name) in self.ours}
        if not candidates:
            return []
        busy = {shm_stem(name) for name in _shm_in_use_by_anyone()}
        removed = []
        for name in sorted(candidates):
            if shm_stem(name) in busy:
                continue
            with contextlib.suppress(FileNotFoundError):
                (SHM_DIR / name).unlink()
                removed.append(name)
        return removed
