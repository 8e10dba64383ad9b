"""`coadapt calibrate` on bad input: exit 2 with one line naming the option and the value,
before anything is simulated or written."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from coadapt.cli import main
from world_description.resources import default_map_path

CELL = ["--edges", "w28-w8", "--configs", "amcl-lidar-68", "--trials", "1", "--jobs", "1"]


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--configs", "amcl-sonar-35"], "--configs: unknown configuration 'amcl-sonar-35'"),
        (["--edges", "w1-w28"], "--edges: no edge 'w1-w28' on map default-building"),
        (["--edges", "w1w2"], "--edges: no edge 'w1w2'"),
        (["--trials", "0"], "--trials: must be at least 1 and at most 1000, got 0"),
        (["--trials", "1001"], "--trials: must be at least 1 and at most 1000, got 1001"),
        (["--trials", "many"], "argument --trials: not an integer: 'many'"),
        (["--jobs", "0"], "--jobs: must be at least 1"),
        (["--seed", "-1"], "--seed: must be between 0 and 4294967295, got -1"),
        (["--map", "{tmp}/missing.json"], "missing.json"),
    ],
)
def test_bad_input_exits_2_with_one_line(capsys: pytest.CaptureFixture[str], tmp_path: Path,
                                         argv: list[str], message: str) -> None:
    out = tmp_path / "cal.json"
    code = main(["calibrate", *CELL, *[a.replace("{tmp}", str(tmp_path)) for a in argv], "--out", str(out)])
    captured = capsys.readouterr()
    assert code == 2
    lines = [line for line in captured.err.splitlines() if not line.startswith(("usage:", " "))]  # argparse's usage
    assert len(lines) == 1 and message in lines[0], captured.err
    assert captured.out == "" and list(tmp_path.iterdir()) == []


def test_a_report_needs_a_map_with_statistics(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    data = json.loads(default_map_path().read_text(encoding="utf-8"))
    del data["statistics"]
    bare = tmp_path / "maps" / "bare.json"
    bare.parent.mkdir()
    bare.write_text(json.dumps(data), encoding="utf-8")
    out = tmp_path / "cal.json"
    code = main(["calibrate", *CELL, "--map", str(bare), "--report", str(tmp_path), "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1, err
    assert "--report: map default-building has no statistics to compare with" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["maps"]


@pytest.mark.parametrize("make", ["directory", "file parent"])
def test_an_unwritable_out_is_refused_before_the_work(capsys: pytest.CaptureFixture[str], tmp_path: Path,
                                                       make: str) -> None:
    if make == "directory":
        out = tmp_path / "adir"
        out.mkdir()
        expected = "is a directory"
    else:
        (tmp_path / "plain.txt").write_text("x")
        out = tmp_path / "plain.txt" / "cal.json"
        expected = "plain.txt is not a directory"
    code = main(["calibrate", *CELL, "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and err.startswith("coadapt calibrate: error: --out: ") and expected in err
    assert err.count("\n") == 1
    assert not list(tmp_path.glob("*.progress.jsonl")) and not list(tmp_path.glob("*/*.progress.jsonl"))
