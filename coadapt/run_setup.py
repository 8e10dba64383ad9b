"""`coadapt run`'s inputs, checked before any process starts: the mission (from the options and
the scenario file), the perturbation schedule (the scenario's standing perturbations at T=0,
its timed ones, and every --perturb), the instruction graph of --instructions, the domain id.

Pure (no rclpy): each problem is an InvalidInputError naming the option or file, the field and
the value, so the command exits 2 with one line and nothing has been started.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from adaptation_manager.errors import InvalidInputError
from adaptation_manager.execution.graph_files import load_graph_file
from adaptation_manager.knowledge.architecture import ArchitecturalStyle, Configuration, find_configuration
from coadapt.graph_spec import COMPONENT_MODULES, EXECUTOR, MANAGER, NAVIGATION, PLANNER
from coadapt.perturbation_syntax import (
    EDGE_SEPARATOR,
    SENSORS,
    PerturbationSpec,
    PerturbationSyntaxError,
    ScheduledPerturbation,
    parse_scheduled,
)
from coadapt.scenario import Scenario
from world_description import WorldMap
from world_description.input_files import quoted

MAX_DOMAIN_ID = 232  # ROS 2's limit for Fast DDS (ports stay valid); 0..101 avoids ephemeral ports
PREFERENCES = ("timeliness", "efficiency", "safety")
MAX_INSTRUCTIONS_BYTES = 1_000_000
# The nodes `kill NODE` may name: each runs alone in its process. The simulator is the world
# (killing it ends the run, it is not a failure of the robot's software) and the probes share one
# process, so neither is offered.
KILLABLE = (*COMPONENT_MODULES, NAVIGATION, PLANNER, EXECUTOR, MANAGER)


def domain_id(option: int | None, environ: Mapping[str, str] | None = None) -> int:
    """--domain-id, else $ROS_DOMAIN_ID, else 0; InvalidInputError when out of range."""
    env = os.environ if environ is None else environ
    if option is not None:
        value, where = option, "--domain-id"
    else:
        text = env.get("ROS_DOMAIN_ID", "").strip()
        if not text:
            return 0
        where = "ROS_DOMAIN_ID"
        try:
            value = int(text)
        except ValueError:
            raise InvalidInputError(f"{where}: not an integer: {quoted(text)}") from None
    if not 0 <= value <= MAX_DOMAIN_ID:
        raise InvalidInputError(f"{where}: must be within 0..{MAX_DOMAIN_ID}, got {value}")
    return value


def preference_name(text: str) -> str:
    """'timeliness' or 'favor-timeliness' -> 'favor-timeliness' (PlanMission's spelling)."""
    short = text.removeprefix("favor-")
    if short not in PREFERENCES:
        raise InvalidInputError(f"--preference: unknown preference {quoted(text)} (known: {', '.join(PREFERENCES)})")
    return f"favor-{short}"


def standing_perturbations(scenario: Scenario, style: ArchitecturalStyle) -> list[ScheduledPerturbation]:
    """The scenario's perturbations in force from the start, as perturbations at T=0: an offline
    sensor fails, any other offline component's process is killed, dark edges and lights go
    off, obstacles are placed on their edges."""
    found: list[PerturbationSpec] = []
    for component in style.check_components(list(scenario.offline), "scenario offline"):
        found.append(PerturbationSpec("sensor_fail", component) if component in SENSORS
                     else PerturbationSpec("node_kill", component))
    found += [PerturbationSpec("lights_off", f"{a}{EDGE_SEPARATOR}{b}") for a, b in scenario.dark]
    found += [PerturbationSpec("lights_off", light) for light in scenario.lights_off]
    found += [PerturbationSpec("obstacle_place", f"{a}{EDGE_SEPARATOR}{b}") for a, b in scenario.obstacles]
    # sorted so that a scenario's offline set gives the same run whatever order it lists them in
    return [ScheduledPerturbation(0.0, spec) for spec in sorted(found, key=lambda s: (s.kind, s.target))]


def check_perturbation(spec: PerturbationSpec, world: WorldMap, where: str) -> None:
    """What the schedule can check against the map and the stack before anything runs; the
    simulator checks the rest (light ids, battery capacity) and answers with an event."""
    if spec.kind == "node_kill" and spec.target not in KILLABLE:
        raise InvalidInputError(f"{where}: kill {spec.target!r}: not a node the runner can kill "
                                f"(known: {', '.join(KILLABLE)})")
    if EDGE_SEPARATOR in spec.target and spec.kind in ("lights_off", "lights_on", "obstacle_place"):
        a, b = spec.target.split(EDGE_SEPARATOR)
        for waypoint in (a, b):
            if waypoint not in world.waypoints:
                raise InvalidInputError(f"{where}: unknown waypoint {waypoint!r} in map {world.name!r}")
        if not any({e.a, e.b} == {a, b} for e in world.edges):
            raise InvalidInputError(f"{where}: {a}-{b} is not an edge of map {world.name!r}")


def schedule(options: Sequence[str], scenario: Scenario, style: ArchitecturalStyle,
             world: WorldMap) -> list[ScheduledPerturbation]:
    """Every perturbation of the run: the scenario's standing ones (T=0), its timed ones, then
    each --perturb, all checked."""
    found = standing_perturbations(scenario, style)
    for item in found:
        check_perturbation(item.perturbation, world, f"scenario {item.perturbation.describe()!r}")
    for item in scenario.perturbations:
        check_perturbation(item.perturbation, world, f"scenario perturbation {item.describe()!r}")
        found.append(item)
    for text in options:
        try:
            item = parse_scheduled(text)
        except PerturbationSyntaxError as exc:
            raise InvalidInputError(f"--perturb: {exc}") from None
        check_perturbation(item.perturbation, world, f"--perturb {text!r}")
        found.append(item)
    return found


@dataclass(frozen=True)
class InstructionPlan:
    """An instruction graph the runner hands the executor itself (`coadapt run --instructions`):
    first `bring_up` (our vertices: enable the start configuration), then the file's graph, as
    CP3 text or as our vertices."""

    bring_up: tuple[tuple[str, tuple[str, ...]], ...]  # (action, args) run in order
    cp3_text: str = ""
    vertices: tuple[tuple[int, str, tuple[str, ...], int], ...] = ()  # (id, action, args, next)


@dataclass(frozen=True)
class Mission:
    start: str
    target: str
    configuration: Configuration
    preference: str  # favor-...


def mission(start: str | None, target: str | None, config: str | None, preference: str | None,
            scenario: Scenario, world: WorldMap, configurations: Sequence[Configuration],
            style: ArchitecturalStyle) -> Mission:
    start = start or scenario.start
    target = target or scenario.target
    for value, option in ((start, "--start"), (target, "--target")):
        if value is None:
            raise InvalidInputError(f"{option}: required (or give it in the scenario)")
        if value not in world.waypoints:
            raise InvalidInputError(f"{option}: unknown waypoint {quoted(value)} in map {world.name!r}")
    assert start is not None and target is not None
    if start == target:
        raise InvalidInputError(f"--target: the robot already is at {start!r}; give another waypoint")
    config_id = config or scenario.configuration or style.default_configuration
    configuration = find_configuration(configurations, config_id, "--config")
    return Mission(start, target, configuration, preference_name(preference or scenario.preference or "timeliness"))


def start_pose(world: WorldMap, start: str) -> tuple[float, float, float]:
    """Where the robot starts: at `start`, facing its first neighbour (as robot_sim.node places
    it), so the localizations start from where the robot really is."""
    here = world.waypoints[start].position
    neighbours = [e.b if e.a == start else e.a for e in world.edges if start in (e.a, e.b)]
    if not neighbours:
        return here.x, here.y, 0.0
    there = world.waypoints[neighbours[0]].position
    return here.x, here.y, math.atan2(there.y - here.y, there.x - here.x)


def bring_up(configuration: Configuration, style: ArchitecturalStyle) -> tuple[tuple[str, tuple[str, ...]], ...]:
    """The instructions that start navigation, then `configuration` (producers first), and set
    its speed."""
    steps: list[tuple[str, tuple[str, ...]]] = [("Enable", (NAVIGATION,))]
    steps += [("Enable", (name,)) for name in style.enable_order if name in configuration.components]
    steps.append(("SetSpeed", (f"{configuration.speed_mps:g}",)))
    return tuple(steps)


def read_instructions(path: Path, configuration: Configuration, style: ArchitecturalStyle) -> InstructionPlan:
    """--instructions FILE: the CP3 executor's text (`P(V(1, do ... then 2)::...::nil)`), our JSON
    vertices, or a `coadapt plan --json` output, parsed and checked whole before anything starts
    (adaptation_manager.execution.graph_files), so a malformed graph or an action the executor
    cannot perform exits 2 naming the vertex and the action."""
    loaded = load_graph_file(path, style)
    vertices = tuple((v.id, v.action, tuple(str(a) for a in v.args), v.next or 0) for v in loaded.goal.instructions)
    return InstructionPlan(bring_up=bring_up(configuration, style), cp3_text=loaded.goal.cp3_text, vertices=vertices)
