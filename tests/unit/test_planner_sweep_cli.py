"""`coadapt evaluate planner` end to end on a handful of runs, and its bad input: exit 2 with
one line naming the option and the value, before any planning, nothing written."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from coadapt.cli import main
from evaluation.planner_sweep.results import MANIFEST_FILE, RUNS_FILE, load_rows

TINY = ["evaluate", "planner", "--missions", "1", "--configs", "amcl-lidar-35", "--jobs", "1"]


def run(args: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    code = main(args)
    out, err = capsys.readouterr()
    return code, out, err


def test_a_tiny_sweep_writes_every_table(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "sweep"
    code, stdout, _ = run([*TINY, "--monolithic", "1", "--out", str(out)], capsys)
    assert code == 0
    rows = load_rows(out / RUNS_FILE)
    assert len(rows) == 3 * 8 * 2 and {r["mode"] for r in rows} == {"coadapt", "arch-only"}
    assert {r["start_configuration"] for r in rows} == {"amcl-lidar-35"}
    for name in ("figure5.csv", "figure5.md", "table3.csv", "table3.md", "monolithic_gap.csv", "monolithic_gap.md"):
        assert (out / name).stat().st_size > 0, name
    assert (out / "figure5.png").read_bytes().startswith(b"\x89PNG")
    assert len((out / "monolithic_gap.csv").read_text().splitlines()) == 1 + 1
    assert json.loads((out / MANIFEST_FILE).read_text())["missions"] == 1
    assert "48 runs" in stdout and "0 planner errors" in stdout


@pytest.mark.parametrize(("args", "message"), [
    (["--missions", "0"], "--missions: must be between 1 and"),
    (["--missions", "many"], "--missions: not an integer: 'many'"),
    (["--jobs", "0"], "--jobs: must be between 1 and 256, got 0"),
    (["--seed", "-1"], "--seed: must be between 0 and"),
    (["--cluster", "localhost:8786"], "--cluster: expected tcp://HOST:PORT, got 'localhost:8786'"),
    (["--cluster", "tcp://127.0.0.1:99999"], "--cluster: expected tcp://HOST:PORT"),
    (["--configs", "warp-drive-99"], "--configs: unknown configuration 'warp-drive-99'"),
    (["--monolithic-budget", "nan"], "--monolithic-budget: must be a positive number of seconds"),
    (["--map", "/nonexistent/map.json"], "/nonexistent/map.json"),
    (["--missions", "100000"], "--missions: the map has only"),
])
def test_bad_input_exits_2_with_one_line(args: list[str], message: str, tmp_path: Path,
                                         capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "sweep"
    code, stdout, err = run([*TINY, "--out", str(out), *args], capsys)
    assert (code, stdout) == (2, "")
    assert len(err.splitlines()) == 1 and message in err, err
    assert not (out / RUNS_FILE).exists()


def test_an_out_that_is_a_file_or_not_empty_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    a_file = tmp_path / "file"
    a_file.write_text("x")
    code, _, err = run([*TINY, "--out", str(a_file)], capsys)
    assert code == 2 and "--out:" in err and "not a directory" in err and len(err.splitlines()) == 1
    busy = tmp_path / "busy"
    busy.mkdir()
    (busy / "notes.txt").write_text("mine")
    code, _, err = run([*TINY, "--out", str(busy)], capsys)
    assert code == 2 and "is not empty" in err and "--resume" in err and len(err.splitlines()) == 1
    assert sorted(p.name for p in busy.iterdir()) == ["notes.txt"]


def test_resuming_another_sweep_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "sweep"
    assert run([*TINY, "--monolithic", "0", "--out", str(out)], capsys)[0] == 0
    code, _, err = run([*TINY, "--monolithic", "0", "--out", str(out), "--resume", "--seed", "2"], capsys)
    assert code == 2 and len(err.splitlines()) == 1 and "seed 1" in err and "has 2" in err
    code, _, err = run([*TINY, "--out", str(tmp_path / "none"), "--resume", "--monolithic", "0"], capsys)
    assert code == 0  # nothing to resume: a fresh sweep


def test_an_unreachable_scheduler_is_bad_input_before_any_work(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                                capsys: pytest.CaptureFixture[str]) -> None:
    pytest.importorskip("distributed")
    from evaluation.planner_sweep import executors
    monkeypatch.setattr(executors, "CONNECT_TIMEOUT_S", 1)
    out = tmp_path / "sweep"
    code, _, err = run([*TINY, "--out", str(out), "--cluster", "tcp://127.0.0.1:9"], capsys)  # loopback, closed
    assert code == 2 and len(err.splitlines()) == 1
    assert "--cluster: cannot reach a Dask scheduler at tcp://127.0.0.1:9" in err
    assert not out.exists()
