"""The progress file beside a calibration's output: cells appended as they finish, a torn last
line discarded on --resume, and the cells it holds not measured again."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import pytest

from coadapt.cli import main
from evaluation.calibration.campaign import Cell, CellResult
from evaluation.calibration.progress_file import (
    ProgressFileError,
    make_header,
    open_progress,
    progress_path,
    simulator_fingerprint,
)
from evaluation.calibration.statistics_entry import TrialOutcome

HEADER = make_header("0" * 64, 2, 7)


def result(a: str, b: str, config: str, time_s: float) -> CellResult:
    return CellResult(Cell(a, b, config), (TrialOutcome(True, time_s, False), TrialOutcome(False, 99.0, True)), 1.5)


def test_resume_discards_a_torn_last_line_and_appends_after_the_good_ones(tmp_path: Path) -> None:
    path = progress_path(tmp_path / "out.json")
    writer, finished = open_progress(path, HEADER, resume=False)
    assert finished == {}
    writer.append(result("w1", "w2", "amcl-kinect-35", 20.0))
    writer.close()
    with path.open("a") as stream:
        stream.write('{"from": "w2", "to": "w3", "configuration": "amc')  # killed mid-write
    writer, finished = open_progress(path, HEADER, resume=True)
    assert finished == {Cell("w1", "w2", "amcl-kinect-35"): result("w1", "w2", "amcl-kinect-35", 20.0)}
    writer.append(result("w2", "w3", "amcl-lidar-35", 30.0))
    writer.close()
    lines = path.read_text().splitlines()
    assert len(lines) == 3 and all(json.loads(line) for line in lines)
    _, finished = open_progress(path, HEADER, resume=True)
    assert set(finished) == {Cell("w1", "w2", "amcl-kinect-35"), Cell("w2", "w3", "amcl-lidar-35")}


def test_a_progress_file_of_another_calibration_is_refused(tmp_path: Path) -> None:
    path = progress_path(tmp_path / "out.json")
    open_progress(path, HEADER, resume=False)[0].close()
    with pytest.raises(ProgressFileError, match="pass --resume"):
        open_progress(path, HEADER, resume=False)
    with pytest.raises(ProgressFileError, match="different trials"):
        open_progress(path, make_header("0" * 64, 3, 7), resume=True)
    with pytest.raises(ProgressFileError, match="different contents of the map's files"):
        open_progress(path, make_header("1" * 64, 2, 7), resume=True)
    with pytest.raises(ProgressFileError, match="different simulator code"):
        open_progress(path, make_header("0" * 64, 2, 7, simulator_fingerprint()), resume=True)
    path.write_text(json.dumps(HEADER) + "\nnot json\n" + json.dumps(result("w1", "w2", "x", 1.0).to_json()) + "\n")
    with pytest.raises(ProgressFileError, match="line 2 is not a finished cell"):
        open_progress(path, HEADER, resume=True)


def test_calibrate_resume_keeps_the_recorded_cells_and_measures_the_rest(
        capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    """The recorded cell's made-up numbers reach the output: it was not driven again."""
    out = tmp_path / "cal.json"
    argv = ["calibrate", "--edges", "w28-w8", "--configs", "amcl-lidar-68", "mrpt-lidar-68", "--trials", "2",
            "--seed", "7", "--jobs", "1", "--out", str(out)]
    assert main(argv) == 0
    first = {s["configuration"]: s for s in json.loads(out.read_text())["statistics"]}
    capsys.readouterr()
    # an interrupted run of the same calibration: one cell recorded, the next torn mid-write
    from world_description.resources import default_map_path
    header = make_header(hashlib.sha256(default_map_path().read_bytes()).hexdigest(), 2, 7, simulator_fingerprint())
    recorded = CellResult(Cell("w8", "w28", "amcl-lidar-68"),
                          (TrialOutcome(True, 123.0, True), TrialOutcome(False, 50.0, False)), 9.0)
    progress_path(out).write_text(json.dumps(header) + "\n" + json.dumps(recorded.to_json()) + "\n"
                                  + '{"from": "w8", "to": "w2')
    assert main(argv) == 2
    assert "pass --resume" in capsys.readouterr().err
    assert main([*argv, "--resume"]) == 0
    printed = capsys.readouterr().out
    assert "(1 resumed)" in printed
    second = {s["configuration"]: s for s in json.loads(out.read_text())["statistics"]}
    assert second["amcl-lidar-68"] == {"from": "w8", "to": "w28", "configuration": "amcl-lidar-68",
                                       "time_mean_s": 123.0, "time_stdev_s": 0.0, "success_rate": 0.5,
                                       "hit_rate": 0.5}
    assert second["mrpt-lidar-68"] == first["mrpt-lidar-68"]  # measured again, the same seeds: the same
    assert not progress_path(out).exists()


class FakeStream:
    def __init__(self, tty: bool) -> None:
        self.tty, self.text = tty, ""

    def isatty(self) -> bool:
        return self.tty

    def write(self, text: str) -> int:
        self.text += text
        return len(text)

    def flush(self) -> None:
        pass


def test_the_progress_bar_shows_rate_and_time_left_in_place_or_as_plain_lines() -> None:
    from evaluation.progress_bar import ProgressBar
    now = [0.0]
    plain = FakeStream(tty=False)
    bar = ProgressBar(20, done=0, label="calibrate", stream=plain, clock=lambda: now[0])  # type: ignore[arg-type]
    bar.tick()
    for _ in range(4):
        now[0] += 30.0
        bar.advance()
    lines = plain.text.splitlines()
    assert lines == ["calibrate: 0/20 cells (0%), 0m00s elapsed",
                     "calibrate: 2/20 cells (10%), 2.0 cells/min, 9m00s left, 1m00s elapsed",
                     "calibrate: 4/20 cells (20%), 2.0 cells/min, 8m00s left, 2m00s elapsed"]
    terminal = FakeStream(tty=True)
    bar = ProgressBar(20, done=10, stream=terminal, clock=lambda: now[0])  # type: ignore[arg-type]
    now[0] += 60.0
    bar.advance(5)
    bar.close()
    assert "\n" not in terminal.text[:-1] and terminal.text.endswith("15/20 cells (75%), 5.0 cells/min, 1m00s left, "
                                                                    "1m00s elapsed\n")
    assert terminal.text.startswith("\r\033[K")


def test_the_map_digest_covers_cp3s_light_state_beside_the_map(tmp_path: Path) -> None:
    """Cells measured with other lights off by default must not resume into this run: the
    digest changes with the light state file the loader reads beside a CP3 map."""
    from coadapt.calibrate_command import _map_digest
    from world_description.loader import CP3_LIGHT_STATE_FILE, files_read_for

    map_path = tmp_path / "cp3.json"
    map_path.write_text('{"map": [], "walls": []}')
    alone = _map_digest(map_path)
    assert alone == hashlib.sha256(map_path.read_bytes()).hexdigest()  # a map alone: as it always was
    (tmp_path / CP3_LIGHT_STATE_FILE).write_text('{"default_off_lights": ["light2"]}')
    assert files_read_for(map_path) == (map_path, tmp_path / CP3_LIGHT_STATE_FILE)
    with_lights = _map_digest(map_path)
    (tmp_path / CP3_LIGHT_STATE_FILE).write_text('{"default_off_lights": ["light3"]}')
    assert len({alone, with_lights, _map_digest(map_path)}) == 3
