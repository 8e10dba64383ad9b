"""The node stack as processes, in one place (docs/node-stack.md): for each process its module,
node name, `--ros-args` (node name remapping, parameters) and whether the runner restarts it.

Start order: the simulator (it publishes /clock), the managed components, navigation, the
probes, then the managing system (planner, executor, manager), so every node finds what it
listens to; the supervisor stops them in the reverse order. Only planner, executor and manager
are restartable: a component that dies is a perturbation the managing system must notice and
adapt to, not something the harness hides. Pure (no rclpy).
"""

from __future__ import annotations

import json
import sys
from collections.abc import Mapping
from dataclasses import dataclass

from coadapt.supervisor import ProcessSpec

# Each managed component: its module (docs/node-stack.md § Processes); one process each, the node
# named after the component, which it also reads from its `component` parameter.
COMPONENT_MODULES: Mapping[str, str] = {
    "lidar": "robot_sim.components.drivers",
    "kinect": "robot_sim.components.drivers",
    "camera": "robot_sim.components.drivers",
    "headlamp": "robot_sim.components.drivers",
    "laserscan_nodelet": "robot_sim.components.relays",
    "marker_recognizer": "robot_sim.components.relays",
    "amcl": "robot_sim.components.localization",
    "mrpt": "robot_sim.components.localization",
    "aruco": "robot_sim.components.localization",
}
SIMULATOR = "robot_sim"
NAVIGATION = "navigation"
PROBES = "probes"  # the one process hosting every probe node (their names are the probes' own)
PLANNER = "planner"
EXECUTOR = "executor"
MANAGER = "adaptation_manager"
RESTARTABLE = frozenset({PLANNER, EXECUTOR, MANAGER})
ADAPTATION_MODES = ("none", "arch-only", "coadapt")
RUNNER_NODE = "mission_runner"


@dataclass(frozen=True)
class StackSettings:
    """What one run of the stack is started with."""

    map_path: str  # a map file, or "CP3"
    start: str
    target: str
    configuration: str  # "" = the style's default
    preference: str  # favor-timeliness | favor-safety | favor-efficiency
    adaptation: str  # none | arch-only | coadapt
    seed: int
    real_time_factor: float
    initial_pose: tuple[float, float, float]  # x, y, theta of the start (map frame)
    battery_mwh: float | None = None  # None: start full
    battery_planning: bool = True
    # False with --instructions: the runner hands the executor a given instruction graph, so the
    # planner and the adaptation manager are not started.
    managing: bool = True
    python: str = sys.executable


def ros_value(value: str | float | bool | int) -> str:
    """A parameter value as `-p name:=value` needs it (rcl reads it as YAML): strings quoted, so a
    waypoint called '12' stays a string; doubles always with a decimal point."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return f"{value:.9f}"
    return json.dumps(value)


def node_process(settings: StackSettings, name: str, module: str, parameters: Mapping[str, str | float | bool | int],
                 node: str | None = None, restartable: bool = False) -> ProcessSpec:
    """`python -m module --ros-args [-r __node:=node] -p k:=v ...` as a supervised process."""
    argv = [settings.python, "-m", module, "--ros-args"]
    if node is not None:
        argv += ["-r", f"__node:={node}"]
    for key, value in parameters.items():
        argv += ["-p", f"{key}:={ros_value(value)}"]
    return ProcessSpec(name, tuple(argv), restartable=restartable)


def stack_processes(settings: StackSettings) -> list[ProcessSpec]:
    """Every process of the stack, in start order."""
    sim_time: dict[str, str | float | bool | int] = {"use_sim_time": True}
    x, y, theta = settings.initial_pose
    simulator: dict[str, str | float | bool | int] = {
        "map": settings.map_path, "seed": settings.seed, "real_time_factor": settings.real_time_factor,
        "start_waypoint": settings.start, "perturbations_enabled": True}
    if settings.battery_mwh is not None:
        simulator["battery_mwh"] = float(settings.battery_mwh)
    processes = [node_process(settings, SIMULATOR, "robot_sim.node", simulator, node=SIMULATOR)]
    for component, module in COMPONENT_MODULES.items():
        parameters: dict[str, str | float | bool | int] = {**sim_time, "component": component}
        if module == "robot_sim.components.localization":
            parameters.update(initial_x=x, initial_y=y, initial_theta=theta, map=settings.map_path)
        processes.append(node_process(settings, component, module, parameters, node=component))
    processes.append(node_process(settings, NAVIGATION, "robot_sim.components.navigation", sim_time, node=NAVIGATION))
    processes.append(node_process(settings, PROBES, "probes.nodes.host", {**sim_time, "map": settings.map_path}))
    if settings.managing:
        # the planner reads no time: on sim time it would take /clock (50 messages a wall second at 5x)
        # for nothing, on two cores where every plan waits for CPU
        processes.append(node_process(settings, PLANNER, "adaptation_manager.nodes.planner",
                                      {"map": settings.map_path}, node=PLANNER, restartable=True))
    processes.append(node_process(settings, EXECUTOR, "adaptation_manager.nodes.executor", sim_time,
                                  node=EXECUTOR, restartable=True))
    if settings.managing:
        processes.append(node_process(settings, MANAGER, "adaptation_manager.nodes.manager", {
            **sim_time, "map": settings.map_path, "start": settings.start, "target": settings.target,
            "configuration": settings.configuration, "preference": settings.preference,
            "adaptation": settings.adaptation, "battery_planning": settings.battery_planning,
        }, node=MANAGER, restartable=True))
    return processes


def killable_nodes(processes: list[ProcessSpec]) -> dict[str, str]:
    """Node name -> the process that hosts it alone, for `kill NODE`. The probes' host carries
    several nodes, so killing one probe is not offered (it would kill them all)."""
    return {spec.name: spec.name for spec in processes if spec.name != PROBES}
