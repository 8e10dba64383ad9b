"""`coadapt ig FILE [--json]`: a graph checked as the executor would check it, shown, never run;
bad input exits 2 with one line naming the file, the vertex and the action."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from adaptation_manager.execution.graph_files import load_graph_file
from adaptation_manager.execution.instruction_graph import build_instruction_graph
from coadapt.cli import main
from world_description import Point
from world_description.resources import shared_cp3_dir

RAW = shared_cp3_dir() / "raw"
RAINBOW = ("P(V(1, do KillNodes(%laserscanNodelet%) then 2), V(2, do SetSensor (%KINECT%, %off%) then 3):: "
           "V(3, do SetSensor (%CAMERA%, %on%) then 4):: V(4, do StartNodes(%aruco%) then 5):: "
           "V(5, do MoveAbsH(-6.22, 0.00, 0.68, 1.5708) then 6):: V(6, end):: nil)")


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def write(tmp_path: Path, content: str | bytes, name: str = "plan.ig") -> Path:
    path = tmp_path / name
    path.write_bytes(content.encode() if isinstance(content, str) else content)
    return path


def test_a_cp3_graph_is_shown_with_its_components_and_moves(capsys: pytest.CaptureFixture[str],
                                                            tmp_path: Path) -> None:
    path = write(tmp_path, RAINBOW)
    code, out, err = run(capsys, "ig", str(path))
    assert (code, err) == (0, "")
    lines = out.splitlines()
    assert lines[0] == f"instruction graph {path}: ok"
    assert lines[1] == "6 vertices on the way from 1 to end 6, 5 steps (cp3-text)"
    assert "KillNodes(%laserscanNodelet%)" in lines[2] and lines[2].endswith("deactivate laserscan_nodelet")
    assert lines[5].endswith("activate marker_recognizer, aruco")
    assert "activates: camera, marker_recognizer, aruco; deactivates: laserscan_nodelet, kinect" in lines
    assert "moves: 1: (-6.22, 0)" in lines


def test_json_gives_the_steps_the_executor_would_run(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    code, out, _ = run(capsys, "ig", str(write(tmp_path, RAINBOW)), "--json")
    data = json.loads(out)
    assert code == 0 and data["plan_id"] == "plan" and data["source"] == "cp3-text"
    assert [s["do"] for s in data["steps"]] == ["deactivate", "deactivate", "activate", "activate", "move"]
    assert data["steps"][4] == {"vertex": 5, "action": "MoveAbsH", "text": "MoveAbsH(-6.22, 0.00, 0.68, 1.5708)",
                                "do": "move", "x": -6.22, "y": 0.0, "speed_mps": 0.68, "heading": 1.5708,
                                "waypoint": ""}


def test_our_json_graph_and_a_whole_plan_are_read_too(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    graph = build_instruction_graph(["a", "b"], {"a": Point(0, 0), "b": Point(3, 4)}, 0.35, "a",
                                    [("enable", "lidar")])
    for name, data in (("graph.json", graph.to_json()), ("plan.json", {"status": "ok", "instruction_graph":
                                                                        graph.to_json()})):
        code, out, _ = run(capsys, "ig", str(write(tmp_path, json.dumps(data), name)), "--json")
        program = json.loads(out)
        assert code == 0 and program["source"] == "vertices" and program["activates"] == ["lidar"]
        assert program["moves"][0]["waypoint"] == "b"


@pytest.mark.skipif(not RAW.is_dir(), reason="CP3 reference data (shared/data/cp3) not present")
def test_cp3s_files(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "ig", str(RAW / "ig_action_client_src_instructions_moveAbsHeading.ig"))
    assert code == 0 and "moves: 1: (19.8, 69)" in out
    code, out, err = run(capsys, "ig", str(RAW / "ig_action_client_src_instructions_complex-plan.ig"))
    assert (code, out) == (2, "") and len(err.splitlines()) == 1
    assert ": line 2, column 10: vertex 15: SetLocalizationFidelity(0): SetLocalizationFidelity is not an " \
           "action this robot can perform" in err


BAD = [
    ("missing", None, r"^coadapt ig: error: .*missing\.ig: cannot read instruction graph: No such file or directory$"),
    ("not UTF-8", b"P(V(1, \xff", r"^coadapt ig: error: .*: instruction graph is not UTF-8 text \(byte 7 is 0xff\)$"),
    ("empty", "", r"^coadapt ig: error: .*: line 1, column 1: a program starts with 'P\(', found the end of the text$"),
    ("malformed", "P(V(1, do MoveAbsH(1, 2, 0.3, 0) then 2)\nV(2, end)::nil)",
     r"^coadapt ig: error: .*: line 2, column 1: expected ',' after the first vertex"),
    ("unsupported", "P(V(1, do Say(%hello%) then 2),\n  V(2, end)::nil)",
     r"^coadapt ig: error: .*plan\.ig: line 1, column 11: vertex 1: Say\(%hello%\): Say is not an action this robot "
     r"can perform \(it performs MoveAbsH, "),
    ("dangling", "P(V(1, do SetSpeed(0.3) then 5), V(2, end)::nil)",
     r"^coadapt ig: error: .*: line 1, column 3: vertex 1: SetSpeed\(0.3\): jumps to vertex 5, which does not exist "
     r"\(and 2 more: vertex 2: end: cannot be reached from the start vertex 1; no 'end' can be reached from the "
     r"start vertex 1\)$"),
    ("bad JSON", "{\"vertices\": [", r"^coadapt ig: error: .*: instruction graph is not valid JSON: "),
    ("JSON without vertices", "{\"nodes\": []}",
     r"^coadapt ig: error: .*: a JSON instruction graph needs 'vertices' \(a list\)$"),
    ("JSON vertex without id", "{\"vertices\": [{\"action\": \"End\"}]}",
     r"^coadapt ig: error: .*: vertices\[0\]\.id must be an integer, got None$"),
    ("JSON bad argument", "[{\"id\": 1, \"action\": \"SetSpeed\", \"args\": [true], \"next\": 2}]",
     r"^coadapt ig: error: .*: vertex 1: SetSpeed: vertices\[0\]\.args: an argument must be a number or a string, "
     r"got True$"),
    ("JSON unsupported", "[{\"id\": 1, \"action\": \"Charge\", \"args\": [10], \"next\": 2}, "
                         "{\"id\": 2, \"action\": \"End\", \"args\": [], \"next\": null}]",
     r"^coadapt ig: error: .*: vertex 1: Charge\(10\): Charge is not an action this robot can perform"),
    ("a plan without a graph", "{\"status\": \"no_solution\", \"instruction_graph\": null}",
     r"^coadapt ig: error: .*: the plan has no instruction graph \(it found no solution\)$"),
]


@pytest.mark.parametrize(("case", "content", "message"), BAD, ids=[b[0] for b in BAD])
def test_bad_input_exits_2_with_one_line_naming_the_problem(
        capsys: pytest.CaptureFixture[str], tmp_path: Path, case: str, content: str | bytes | None,
        message: str) -> None:
    path = tmp_path / "missing.ig" if content is None else write(tmp_path, content)
    code, out, err = run(capsys, "ig", str(path))
    assert (code, out) == (2, "")
    assert len(err.splitlines()) == 1, err
    assert __import__("re").match(message, err.strip()), err


def test_the_goal_to_send_is_the_file_as_written(tmp_path: Path) -> None:
    """What `coadapt run --instructions` sends: the CP3 text untouched, or our vertices with
    their arguments as the Instruction message carries them (text)."""
    loaded = load_graph_file(write(tmp_path, RAINBOW, "rainbow.ig"))
    assert (loaded.goal.plan_id, loaded.goal.cp3_text, loaded.goal.instructions) == ("rainbow", RAINBOW, ())
    graph = build_instruction_graph(["a", "b"], {"a": Point(0, 0), "b": Point(3, 4)}, 0.35, None, [])
    loaded = load_graph_file(write(tmp_path, json.dumps(graph.to_json()), "g.json"), plan_id="p7")
    assert loaded.goal.plan_id == "p7" and loaded.goal.cp3_text == ""
    assert [(v.id, v.action, v.args, v.next) for v in loaded.goal.instructions] == [
        (1, "MoveAbsH", ("3", "4", "0.35", "0.9272952180016122", "b"), 2), (2, "End", (), None)]
