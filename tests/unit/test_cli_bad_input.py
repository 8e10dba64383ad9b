"""The command-line contract under bad input, as a table: every bad input exits 2 with one line
naming the problem, never a traceback, and leaves no output file behind. The process-level
cases (Ctrl-C, a closed stdout, exit codes of the real executable) run `coadapt` as a child."""

from __future__ import annotations

import contextlib
import copy
import json
import os
import shutil
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from coadapt.cli import main
from tests.unit.processes import interrupt_group
from world_description.resources import default_map_path, shared_cp3_dir

COADAPT = Path(sys.executable).with_name("coadapt")
CP3_MAP = shared_cp3_dir() / "cp3_base_cp3.json"
PLAN = ["plan", "--start", "w28", "--target", "w33", "--paths", "2"]
# a kinect robot, which sees the boxes on w4-w5 and goes round them (a lidar one is stuck against them)
TRAVERSE = ["traverse", "--from", "w4", "--to", "w5", "--config", "amcl-kinect-35", "--trials", "1"]
CP3_PLAN = ["--start", "l1", "--target", "l5", "--paths", "2"]

Maker = Callable[[Path], list[str]]


def project_map(change: Callable[[dict[str, Any]], object]) -> Callable[[Path], str]:
    def write(tmp: Path) -> str:
        data = json.loads(default_map_path().read_text())
        change(data)
        path = tmp / "map.json"
        path.write_text(json.dumps(data))
        return str(path)
    return write


def cp3_map(change: Callable[[dict[str, Any]], object]) -> Callable[[Path], str]:
    def write(tmp: Path) -> str:
        if not CP3_MAP.exists():
            pytest.skip("CP3 reference data not present")
        data = copy.deepcopy(json.loads(CP3_MAP.read_text()))
        change(data)
        path = tmp / "cp3.json"
        path.write_text(json.dumps(data))
        return str(path)
    return write


def raw_file(content: bytes | str, name: str = "input.json") -> Callable[[Path], str]:
    def write(tmp: Path) -> str:
        path = tmp / name
        path.write_bytes(content.encode() if isinstance(content, str) else content)
        return str(path)
    return write


def scenario(fields: dict[str, Any] | str) -> Callable[[Path], str]:
    return raw_file(fields if isinstance(fields, str) else json.dumps(fields), "scenario.json")


def with_map(make: Callable[[Path], str], *rest: str) -> Maker:
    return lambda tmp: ["plan", "--map", make(tmp), *rest]


def with_scenario(make: Callable[[Path], str]) -> Maker:
    return lambda tmp: ["plan", "--scenario", make(tmp)]


def argv(*items: str) -> Maker:
    return lambda tmp: list(items)


def sets(key: str, value: object) -> Callable[[dict[str, Any]], object]:
    return lambda d: d.__setitem__(key, value)


def first(listing: str, key: str, value: object) -> Callable[[dict[str, Any]], object]:
    return lambda d: d[listing][0].__setitem__(key, value)


def cp3_time(config: str, key: str, value: object) -> Callable[[dict[str, Any]], object]:
    return lambda d: d["time"][0][config].__setitem__(key, value)


def text_map(old: str, new: str) -> Callable[[Path], str]:
    def write(tmp: Path) -> str:
        text = default_map_path().read_text()
        assert old in text
        path = tmp / "map.json"
        path.write_text(text.replace(old, new, 1))
        return str(path)
    return write


def a_file(tmp: Path) -> Path:
    path = tmp / "plain.txt"
    path.write_text("x")
    return path


def a_fifo(tmp: Path) -> Path:
    path = tmp / "pipe"
    os.mkfifo(path)
    return path


W28_W33 = {"start": "w28", "target": "w33"}
NESTED = "[" * 100_000 + "]" * 100_000

CASES: list[tuple[str, Maker, str]] = [
    # files that are not usable JSON
    ("non-UTF-8 map", with_map(raw_file(b'{"a": "\xff"}'), "--start", "a", "--target", "b"), "not UTF-8 text"),
    ("non-UTF-8 scenario", with_scenario(raw_file(b"\xff\xfe", "scenario.json")), "scenario is not UTF-8 text"),
    ("deeply nested scenario", with_scenario(scenario(NESTED)), "scenario nests deeper than 64 levels"),
    ("deeply nested map", with_map(raw_file(NESTED), *PLAN[1:]), "nests deeper than 64 levels"),
    ("empty map", with_map(raw_file(""), *PLAN[1:]), "not valid JSON"),
    ("empty scenario", with_scenario(scenario("")), "scenario is not valid JSON"),
    ("map is a directory", lambda tmp: ["plan", "--map", str(tmp), *PLAN[1:]], "cannot read map file: Is a dir"),
    ("scenario is a directory", lambda tmp: ["plan", "--scenario", str(tmp)], "cannot read scenario: Is a dir"),
    ("scenario is /dev/zero", argv("plan", "--scenario", "/dev/zero"), "scenario is larger than the 4 MiB limit"),
    ("demo scenario not UTF-8", lambda tmp: ["plan-demo", "--scenario", raw_file(b"\xff")(tmp)], "is not UTF-8 text"),
    # numbers a float cannot hold, or no number at all
    ("400-digit coordinate", with_map(text_map('"x": 6.0', '"x": ' + "9" * 400), *PLAN[1:]),
     "integer with 400 digits is out of range"),
    ("5,000-digit coordinate", with_map(text_map('"x": 6.0', '"x": ' + "9" * 5000), *PLAN[1:]),
     "integer with 5000 digits is out of range"),
    ("1e400 light radius", with_map(text_map('"light_radius_m": 2.0', '"light_radius_m": 1e400'), *PLAN[1:]),
     "number '1e400' is out of range"),
    ("NaN light radius", with_map(text_map('"light_radius_m": 2.0', '"light_radius_m": NaN'), *PLAN[1:]),
     "NaN is not a JSON number"),
    ("infinite light radius", with_map(text_map('"light_radius_m": 2.0', '"light_radius_m": -Infinity'), *PLAN[1:]),
     "-Infinity is not a JSON number"),
    ("5,000-digit battery in a scenario", with_scenario(scenario('{"battery_mwh": ' + "9" * 5000 + "}")),
     "integer with 5000 digits"),
    ("400-digit battery in a scenario", with_scenario(scenario('{"battery_mwh": ' + "9" * 400 + "}")),
     "integer with 400 digits"),
    ("distance_m 1e300", with_map(project_map(lambda d: d["edges"][0].__setitem__("distance_m", 1e300)),
                                  "--start", "w1", "--target", "w2", "--json"),
     "edges[0].distance_m: must be between -100000 and 100000, got 1e+300"),
    ("coordinate 1e300", with_map(project_map(first("waypoints", "x", 1e300)), *PLAN[1:]),
     "waypoints[0].x: must be between -10000 and 10000"),
    ("light radius 1e300", with_map(project_map(sets("light_radius_m", 1e300)), *PLAN[1:]),
     "light_radius_m: must be between"),
    ("marker id 1e300", with_map(project_map(first("markers", "id", 1e300)), *PLAN[1:]), "markers[0].id: must be"),
    ("negative distance", with_map(project_map(lambda d: d["edges"][0].__setitem__("distance_m", -3)), *PLAN[1:]),
     "edges[0].distance_m: must be positive"),
    # map structure
    ("map name not a string", with_map(project_map(sets("name", 5)), *PLAN[1:]), "name: must be a non-empty string"),
    ("duplicate waypoint", with_map(project_map(lambda d: d["waypoints"].append(dict(d["waypoints"][0]))),
                                    *PLAN[1:]), "duplicate waypoint id 'w1'"),
    ("self-loop edge", with_map(project_map(lambda d: d["edges"].append({"from": "w1", "to": "w1"})), *PLAN[1:]),
     "an edge must join two different waypoints"),
    ("statistics for an unknown configuration",
     with_map(project_map(sets("statistics", [{"from": "w1", "to": "w2", "configuration": "amcl-sonar-35",
                                              "time_mean_s": 3, "success_rate": 1, "hit_rate": 0}])), *PLAN[1:]),
     "statistics[0].configuration: unknown configuration 'amcl-sonar-35'"),
    # CP3 maps
    ("CP3 wall as a string", with_map(cp3_map(lambda d: d["walls"].__setitem__(0, "wall")), *CP3_PLAN),
     "walls[0]: must be an object, got 'wall'"),
    ("CP3 stdev as a string", with_map(cp3_map(cp3_time("amcl-lidar-68", "stdev", "x")), *CP3_PLAN),
     "time[0].amcl-lidar-68.stdev: must be a finite number, got 'x'"),
    ("CP3 negative stdev", with_map(cp3_map(cp3_time("amcl-lidar-68", "stdev", -1.0)), *CP3_PLAN),
     "time[0].amcl-lidar-68.stdev: must not be negative"),
    ("CP3 time 1e300", with_map(cp3_map(cp3_time("amcl-lidar-68", "mean", 1e300)), *CP3_PLAN),
     "time[0].amcl-lidar-68.mean: must be between"),
    ("CP3 unknown configuration", with_map(cp3_map(lambda d: d["time"][0].__setitem__(
        "amcl-sonar-35", {"mean": 3.0, "stdev": 0.0})), *CP3_PLAN), "unknown configuration 'amcl-sonar-35'"),
    ("CP3 self-loop", with_map(cp3_map(lambda d: d["map"][0]["connected-to"].append("l1")), *CP3_PLAN),
     "map[0].connected-to: 'l1' is connected to itself"),
    # scenario fields of the wrong type
    ("scenario start a number", with_scenario(scenario({"start": 3, "target": "w33"})), "start: must be a non-empty"),
    ("scenario battery a string", with_scenario(scenario({**W28_W33, "battery_mwh": "full"})),
     "battery_mwh: must be a number"),
    ("scenario battery negative", with_scenario(scenario({**W28_W33, "battery_mwh": -4})),
     "battery: must be between 0 and"),
    ("scenario offline not a list", with_scenario(scenario({**W28_W33, "offline": "kinect"})),
     "offline: must be a list of strings"),
    ("scenario offline twice", with_scenario(scenario({**W28_W33, "offline": ["kinect", "kinect"]})),
     "offline: lists 'kinect' more than once"),
    ("scenario dark edge a loop", with_scenario(scenario({**W28_W33, "dark": [["w1", "w1"]]})),
     "dark: no edge between 'w1' and 'w1'"),
    ("scenario map with NUL", with_scenario(scenario({**W28_W33, "map": "a\u0000b"})),
     "map: must be a non-empty string without NUL"),
    ("scenario unknown field", with_scenario(scenario({**W28_W33, "darkness": []})), "unknown field(s) darkness"),
    ("scenario a list", with_scenario(scenario("[1]")), "a scenario must be a JSON object, got list"),
    # options
    ("--seed -1", argv(*TRAVERSE, "--seed", "-1"), "seed: must be between 0 and"),
    ("empty --config", argv(*PLAN, "--config", ""), "argument --config: must not be empty"),
    ("empty --from", argv("traverse", "--from", "", "--to", "w5", "--config", "amcl-lidar-35"),
     "argument --from: must not be empty"),
    ("--paths 10**30", argv(*PLAN[:-1], str(10**30)), "argument --paths: must be at most 1000"),
    ("--paths with 5,000 digits", argv(*PLAN[:-1], "9" * 5000), "argument --paths: not an integer"),
    ("--trials 10**30", argv(*TRAVERSE[:-1], str(10**30)), "trials: must be at least 1 and at most 1000"),
    ("plan --battery nan", argv(*PLAN, "--battery", "nan"), "argument --battery: must be a finite number"),
    ("traverse --battery nan", argv(*TRAVERSE, "--battery", "nan"), "argument --battery: must be a finite number"),
    ("traverse --battery inf", argv(*TRAVERSE, "--battery", "inf"), "argument --battery: must be a finite number"),
    ("traverse --battery above capacity", argv(*TRAVERSE, "--battery", "1e9"), "battery: must be between 0 and"),
    ("bench --seed -5", argv("bench", "--missions", "1", "--seed", "-5"), "argument --seed: must be at least 0"),
    ("bench --paths 10**30", argv("bench", "--missions", "1", "--paths", str(10**30)), "must be at most 1000"),
    # outputs, checked before the work
    ("--export-prism into a file", lambda tmp: [*PLAN, "--export-prism", str(a_file(tmp))],
     "--export-prism: " + "{tmp}/plain.txt exists and is not a directory"),
    ("--export-prism under a file", lambda tmp: [*PLAN, "--export-prism", str(a_file(tmp) / "sub")],
     "plain.txt is not a directory"),
    ("--render under a file", lambda tmp: [*TRAVERSE, "--render", str(a_file(tmp) / "a.png")],
     "--render: cannot write"),
    ("--render into a directory", lambda tmp: [*TRAVERSE, "--render", str(tmp)], "must name a .png file"),
    ("--render without .png", lambda tmp: [*TRAVERSE, "--render", str(tmp / "picture")], "must name a .png file"),
    ("--export-statistics into a directory", lambda tmp: [*TRAVERSE, "--export-statistics", str(tmp)],
     "is a directory; give a file name"),
    ("--export-statistics under a file",
     lambda tmp: [*TRAVERSE, "--export-statistics", str(a_file(tmp) / "s.json")], "plain.txt is not a directory"),
    ("--export-statistics into a FIFO", lambda tmp: [*TRAVERSE, "--export-statistics", str(a_fifo(tmp))],
     "is not a regular file"),
    ("--export-statistics of a path", lambda tmp: ["traverse", "--from", "w2", "--to", "w4", "--config",
                                                   "amcl-lidar-68", "--export-statistics", str(tmp / "s.json")],
     "--export-statistics: needs a single edge"),
    # values quoted short
    ("a 3 MB waypoint name", with_scenario(scenario({"start": "w" * 3_000_000, "target": "w33"})),
     "start: unknown waypoint 'wwww"),
]


def _files(tmp: Path) -> set[Path]:
    return {p for p in tmp.rglob("*")}


@pytest.mark.parametrize(("make", "message"), [(m, msg) for _, m, msg in CASES], ids=[c[0] for c in CASES])
def test_bad_input_exits_2_with_one_line(make: Maker, message: str, tmp_path: Path,
                                         capsys: pytest.CaptureFixture[str]) -> None:
    args = make(tmp_path)
    before = _files(tmp_path)
    code = main(args)
    out, err = capsys.readouterr()
    assert code == 2, err
    assert message.format(tmp=tmp_path) in err
    assert "Traceback" not in err
    lines = [line for line in err.splitlines() if not line.startswith(("usage:", " "))]
    assert len(lines) == 1 and len(err) < 1500, err[:2000]
    assert out == ""
    assert _files(tmp_path) == before, "nothing written, not even a temporary file"


def run_coadapt(*args: str, **kwargs: Any) -> subprocess.CompletedProcess[str]:
    return subprocess.run([str(COADAPT), *args], capture_output=True, text=True, timeout=120, **kwargs)


def test_the_executable_exits_2_on_a_traceback_case(tmp_path: Path) -> None:
    bad = tmp_path / "map.json"
    bad.write_bytes(b'{"format": "coadapt-map", "x": "\xff"}')
    result = run_coadapt("plan", "--map", str(bad), "--start", "a", "--target", "b")
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert result.stderr.strip() == f"coadapt plan: error: {bad}: not UTF-8 text (byte 32 is 0xff)"


def test_a_closed_stdout_ends_quietly() -> None:
    """`coadapt plan ... | head -c 50`: no BrokenPipeError traceback, the pipe's exit status."""
    reader = subprocess.Popen([str(COADAPT), *PLAN, "--json"], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert reader.stdout is not None and reader.stderr is not None
    reader.stdout.close()  # the reader goes away before the plan is printed
    err = reader.stderr.read().decode()
    assert reader.wait(timeout=120) == 141
    assert err == ""


@pytest.mark.skipif(not CP3_MAP.exists(), reason="CP3 reference data not present")
def test_ctrl_c_exits_130_with_one_line() -> None:
    """SIGINT to the whole process group, as a terminal sends it, while the planner's Storm
    worker is busy (a whole-map model with the battery as a state variable takes seconds):
    one line, exit 130, and no process left waiting for the others."""
    process = subprocess.Popen(
        [str(COADAPT), "plan", "--map", str(CP3_MAP), "--start", "l1", "--target", "l40",
         "--mode", "monolithic", "--battery", "3000"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    deadline = time.monotonic() + 60
    while process.poll() is None and time.monotonic() < deadline and not any(
            _children(child) for child in _children(process.pid)):
        time.sleep(0.02)  # until the worker (the forkserver's child) runs: Storm is building the model
    assert process.poll() is None, "the plan finished before it could be interrupted"
    time.sleep(0.3)
    out, err = interrupt_group(process, 30)
    assert process.returncode == 130, err
    assert err == "coadapt plan: interrupted\n"
    assert out == ""


def _children(pid: int) -> list[int]:
    """The processes `pid`'s threads started (none once it is gone)."""
    found = []
    for thread in Path(f"/proc/{pid}/task").glob("*"):
        with contextlib.suppress(OSError):
            found += [int(child) for child in (thread / "children").read_text().split()]
    return found


def test_configs_with_everything_offline_gives_the_reason(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["configs", "--offline", "amcl", "mrpt", "aruco", "--json"]) == 1
    data = json.loads(capsys.readouterr().out)
    assert data["count"] == 0 and "amcl, aruco, mrpt offline" in data["reason"]
    assert main(["configs", "--offline", "amcl", "mrpt", "aruco"]) == 1
    assert "NO SOLUTION: no legal configuration" in capsys.readouterr().out


def _in_namespace_with_tmpfs(options: str, script: str, tmp: Path) -> subprocess.CompletedProcess[str]:
    """Run `script` in a private mount namespace with a small tmpfs at tmp/mnt, so that a full
    or read-only file system is real without touching the machine's mounts."""
    if shutil.which("unshare") is None:
        pytest.skip("unshare not available")
    mnt = tmp / "mnt"
    mnt.mkdir()
    probe = subprocess.run(["unshare", "-rm", "sh", "-c", f"mount -t tmpfs -o {options} tmpfs {mnt}"],
                           capture_output=True, text=True)
    if probe.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs in a user namespace: {probe.stderr.strip()}")
    return subprocess.run(["unshare", "-rm", "sh", "-c", f"mount -t tmpfs -o {options} tmpfs {mnt} && {script}"],
                          capture_output=True, text=True, timeout=180)


def test_export_into_a_read_only_file_system_fails_before_planning(tmp_path: Path) -> None:
    target = tmp_path / "mnt" / "models"
    result = _in_namespace_with_tmpfs("ro,size=64k", f"{COADAPT} {' '.join(PLAN)} --export-prism {target}",
                                      tmp_path)
    assert result.returncode == 2, result.stderr
    assert result.stderr == f"coadapt plan: error: --export-prism: cannot write {target}: Read-only file system\n"


def test_a_full_disk_leaves_nothing_half_written(tmp_path: Path) -> None:
    """16 KB hold the probe but not the models: one line, exit 2, and the folder is left empty."""
    mnt = tmp_path / "mnt"
    script = (f"{COADAPT} {' '.join(PLAN)} --export-prism {mnt}/models; echo exit=$?; "
              f"{COADAPT} {' '.join(TRAVERSE)} --render {mnt}/runs.png; echo exit=$?; ls -A {mnt}")
    result = _in_namespace_with_tmpfs("size=16k", script, tmp_path)
    assert "Traceback" not in result.stderr
    assert result.stdout.split() == ["exit=2", "exit=2"], (result.stdout, result.stderr)
    assert "--export-prism: cannot write" in result.stderr and "No space left on device" in result.stderr
    assert "--render: cannot write" in result.stderr


def test_rendering_writes_a_png_and_nothing_beside_it(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    png = tmp_path / "out" / "runs.png"
    stats = tmp_path / "edge.json"
    assert main([*TRAVERSE, "--render", str(png), "--export-statistics", str(stats)]) == 0
    capsys.readouterr()
    assert png.read_bytes()[:4] == b"\x89PNG"
    assert json.loads(stats.read_text())["from"] == "w4"
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["edge.json", "out", "runs.png"]
