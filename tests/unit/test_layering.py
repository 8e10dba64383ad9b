"""The house has floors: dependencies point one way (DESIGN.md §2), checked on the sources."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
ROS_MODULES = ("rclpy", "rcl_interfaces", "rosgraph_msgs", "sensor_msgs", "geometry_msgs", "nav_msgs",
               "builtin_interfaces", "std_msgs", "lifecycle_msgs", "coadapt_msgs", "tf2_msgs", "action_msgs",
               "diagnostic_msgs", "unique_identifier_msgs")


def imports_of(package: str) -> dict[str, set[str]]:
    found: dict[str, set[str]] = {}
    for path in (ROOT / package).rglob("*.py"):
        names: set[str] = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                names.update(alias.name.split(".")[0] for alias in node.names)
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                names.add(node.module.split(".")[0])
        found[str(path.relative_to(ROOT))] = names
    return found


@pytest.mark.parametrize(
    ("package", "forbidden"),
    [
        ("world_description", {"adaptation_manager", "robot_sim", "probes", "coadapt", "stormpy", "clingo"}),
        ("robot_sim", {"adaptation_manager", "probes", "coadapt", "stormpy", "clingo"}),
        ("adaptation_manager", {"robot_sim", "coadapt", "probes"}),
        ("probes", {"robot_sim", "adaptation_manager", "coadapt", "stormpy", "clingo"}),
        ("ros_interfaces", {"world_description", "robot_sim", "adaptation_manager", "probes", "coadapt"}),
        ("evaluation", {"coadapt", "probes", "ros_interfaces", *ROS_MODULES}),
    ],
)
def test_lower_floors_do_not_import_upper_ones(package: str, forbidden: set[str]) -> None:
    offenders = {module: sorted(names & forbidden) for module, names in imports_of(package).items()
                 if names & forbidden}
    assert not offenders


@pytest.mark.parametrize(
    ("package", "ros_folders"),
    [
        # the simulator node, its message conversions, and the component nodes
        ("robot_sim", ("robot_sim/node.py", "robot_sim/ros_conversions.py", "robot_sim/components/")),
        # the manager, planner and executor nodes
        ("adaptation_manager", ("adaptation_manager/nodes/",)),
        ("probes", ("probes/nodes/",)),
    ],
)
def test_only_thin_node_wrappers_import_ros(package: str, ros_folders: tuple[str, ...]) -> None:
    """Pure logic (models, planning, physics, monitors, instruction graphs) runs without ROS;
    only the thin node modules convert messages and call it."""
    users = sorted(m for m, names in imports_of(package).items() if names & set(ROS_MODULES))
    assert [m for m in users if not m.startswith(ros_folders)] == []


def test_only_the_storm_adapter_imports_stormpy() -> None:
    users = sorted(m for m, names in imports_of("adaptation_manager").items() if "stormpy" in names)
    assert users == ["adaptation_manager/planning/storm.py"]
