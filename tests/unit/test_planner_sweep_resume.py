"""An interrupted sweep resumes without redoing or losing runs: a torn last line is dropped,
the runs already written are kept, and the rest are run once."""

from __future__ import annotations

import csv
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from evaluation.planner_sweep.results import COLUMNS, RUNS_FILE, RunWriter, load_rows, row_line
from tests.unit.processes import interrupt_group

COADAPT = Path(sys.executable).with_name("coadapt")
SMALL = ["evaluate", "planner", "--missions", "2", "--configs", "amcl-lidar-35", "aruco-camera-35",
         "--jobs", "1", "--monolithic", "0", "--seed", "5"]
TIMING = {c for c in COLUMNS if c.startswith("t_")} | {"reused"}


def outcomes(folder: Path) -> dict[str, dict[str, str]]:
    """Each run's row without what depends on the machine (stage times, memo reuse)."""
    return {r["key"]: {k: v for k, v in r.items() if k not in TIMING} for r in load_rows(folder / RUNS_FILE)}


def test_a_torn_last_line_is_dropped_and_cut_from_the_file(tmp_path: Path) -> None:
    path = tmp_path / RUNS_FILE
    rows = [{"key": f"k{i}", "reason": 'has, a comma and "quotes"', "utility": 0.1 * i} for i in range(3)]
    with RunWriter(path) as writer:
        for r in rows:
            writer.write(r)
    whole = path.read_bytes()
    torn = row_line({"key": "k3", "utility": 0.5})
    path.write_bytes(whole + torn[:len(torn) // 2].encode())
    loaded = load_rows(path)
    assert [r["key"] for r in loaded] == ["k0", "k1", "k2"]
    assert loaded[1]["reason"] == 'has, a comma and "quotes"' and float(loaded[2]["utility"]) == 0.1 * 2
    assert path.read_bytes() == whole  # appending now continues after the last whole row
    # a torn line that happens to end in a newline (a field count short) goes too
    path.write_bytes(whole + b"k9,1\n")
    assert len(load_rows(path)) == 3 and path.read_bytes() == whole
    assert next(csv.reader([whole.decode().splitlines()[0]])) == list(COLUMNS)


def _sweep(args: list[str]) -> subprocess.Popen[str]:
    return subprocess.Popen([str(COADAPT), *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)


def _wait_for_rows(path: Path, rows: int, process: subprocess.Popen[str]) -> None:
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and process.poll() is None:
        if path.exists() and path.read_bytes().count(b"\n") > rows:
            return
        time.sleep(0.02)
    pytest.fail("the sweep wrote no rows in time")


@pytest.mark.skipif(not COADAPT.exists(), reason="the coadapt executable is not installed")
def test_a_killed_sweep_resumes_to_the_same_runs(tmp_path: Path) -> None:
    reference = tmp_path / "reference"
    assert subprocess.run([str(COADAPT), *SMALL, "--out", str(reference)], capture_output=True,
                          check=False).returncode == 0
    expected = outcomes(reference)
    assert len(expected) == 2 * 2 * 3 * 8 * 2

    folder = tmp_path / "killed"
    process = _sweep([*SMALL, "--out", str(folder)])
    _wait_for_rows(folder / RUNS_FILE, 10, process)
    os.killpg(process.pid, signal.SIGKILL)
    process.communicate()
    with (folder / RUNS_FILE).open("ab") as stream:  # as if killed in the middle of a write
        stream.write(b"l1|l2|torn")
    before = len(load_rows(folder / RUNS_FILE))
    assert 0 < before < len(expected)

    refused = subprocess.run([str(COADAPT), *SMALL, "--out", str(folder)], capture_output=True, text=True,
                             check=False)
    assert refused.returncode == 2 and len(refused.stderr.splitlines()) == 1
    assert "--resume" in refused.stderr

    done = subprocess.run([str(COADAPT), *SMALL, "--out", str(folder), "--resume"], capture_output=True,
                          text=True, check=False)
    assert done.returncode == 0, done.stderr
    assert f"{len(expected) - before} this time" in done.stdout  # nothing redone
    keys = [r["key"] for r in load_rows(folder / RUNS_FILE)]
    assert len(keys) == len(set(keys))  # nothing twice
    assert outcomes(folder) == expected  # nothing lost
    assert (folder / "figure5.csv").read_text() == (reference / "figure5.csv").read_text()


@pytest.mark.skipif(not COADAPT.exists(), reason="the coadapt executable is not installed")
def test_ctrl_c_exits_130_with_one_line_and_whole_rows(tmp_path: Path) -> None:
    folder = tmp_path / "out"
    process = _sweep([*SMALL[:-4], "--jobs", "2", "--seed", "5", "--out", str(folder)])
    _wait_for_rows(folder / RUNS_FILE, 1, process)
    _, err = interrupt_group(process, timeout_s=20)
    assert process.returncode == 130
    progress = ("planner sweep on", "coadapt evaluate planner:")
    lines = [line for line in err.splitlines() if not line.startswith(progress)]
    assert lines == ["coadapt evaluate: interrupted"]
    data = (folder / RUNS_FILE).read_bytes()
    assert data.endswith(b"\n") and len(load_rows(folder / RUNS_FILE)) == data.count(b"\n") - 1
