"""The runtime model: what the adaptation manager believes about the running robot, kept current
from the probes' observations through named operations (Rainbow's rule: models change only
through operations), each of which returns a record the manager logs.

Observations arrive as plain records with the kinds and states of coadapt_msgs/Observation; the
probes repeat the current state once a second, so an operation that would change nothing is not
applied (and not logged) again. A malformed observation raises ObservationError and changes
nothing.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field

from adaptation_manager.knowledge.architecture import ArchitecturalStyle
from world_description.model import WorldMap

COMPONENT, SENSOR, BATTERY, LOCALIZATION = "component", "sensor", "battery", "localization"
LIGHTING, COLLISION, PROGRESS = "lighting", "collision", "progress"
STATES: dict[str, frozenset[str]] = {
    COMPONENT: frozenset({"unconfigured", "inactive", "active", "finalized", "offline"}),
    SENSOR: frozenset({"ok", "silent", "error"}),
    BATTERY: frozenset({"ok", "low"}),
    LOCALIZATION: frozenset({"ok", "degraded", "lost"}),
    LIGHTING: frozenset({"changed", "unchanged"}),
    COLLISION: frozenset({"harmful", "harmless"}),
    PROGRESS: frozenset({"reached", "stalled"}),
}
OFFLINE_STATES = frozenset({"offline", "finalized"})
EDGE_SEPARATOR = "|"


class ObservationError(ValueError):
    """An observation the model cannot take (unknown kind or state, unknown edge, bad value)."""


@dataclass(frozen=True)
class Observation:
    """One probe observation, as coadapt_msgs/Observation carries it; stamp_s is sim time."""

    kind: str
    subject: str = ""
    state: str = ""
    value: float = 0.0
    items: tuple[str, ...] = ()
    stamp_s: float = 0.0
    probe: str = ""
    detail: str = ""


@dataclass(frozen=True)
class ModelOperation:
    """One named change to the model, e.g. `mark_component_offline amcl`; stamp_s is the sim time
    of the observation that caused it."""

    name: str
    argument: str
    stamp_s: float

    def __str__(self) -> str:
        return f"{self.name} {self.argument}".rstrip()


def edge_text(edge: frozenset[str]) -> str:
    """An undirected edge as the probes write it, `a|b` with the names in order."""
    return EDGE_SEPARATOR.join(sorted(edge))


def edges_text(edges: Iterable[frozenset[str]]) -> str:
    return " ".join(sorted(edge_text(e) for e in edges)) or "(none)"


def component_name(subject: str) -> str:
    """`/amcl` or `/robot1/amcl` → `amcl` (the liveness probe names nodes fully qualified)."""
    return subject.rstrip("/").rpartition("/")[2]


@dataclass
class RuntimeModel:
    """The architecture (component states, running configuration), environment (dark and blocked
    edges), power (charge) and task (location, history) models as observed."""

    style: ArchitecturalStyle
    world: WorldMap
    location: str
    configuration: str
    battery_mwh: float | None = None
    component_states: dict[str, str] = field(default_factory=dict)
    offline_since: dict[str, float] = field(default_factory=dict)  # style component -> stamp
    dark: dict[frozenset[str], float] = field(default_factory=dict)  # edge -> stamp it went dark
    blocked: dict[frozenset[str], float] = field(default_factory=dict)  # edge -> stamp of the hit
    localization: str = "ok"
    localization_since: float = 0.0
    lost_episodes: int = 0  # how many times localization was lost (each loss is a new fact)
    sensors: dict[str, str] = field(default_factory=dict)
    battery_low: bool = False
    battery_stamp_s: float = 0.0
    history: list[str] = field(default_factory=list)

    # ---- the named operations ----------------------------------------------------------------

    def _record(self, name: str, argument: str, stamp_s: float) -> ModelOperation:
        operation = ModelOperation(name, argument, stamp_s)
        self.history.append(str(operation))
        return operation

    def mark_component_offline(self, component: str, state: str, stamp_s: float) -> ModelOperation:
        self.component_states[component] = state
        if component in self.style.component_names:
            self.offline_since.setdefault(component, stamp_s)
        return self._record("mark_component_offline", component, stamp_s)

    def mark_component_online(self, component: str, state: str, stamp_s: float) -> ModelOperation:
        self.component_states[component] = state
        self.offline_since.pop(component, None)
        return self._record("mark_component_online", f"{component} {state}", stamp_s)

    def set_component_state(self, component: str, state: str, stamp_s: float) -> ModelOperation:
        self.component_states[component] = state
        return self._record("set_component_state", f"{component} {state}", stamp_s)

    def set_dark_edges(self, edges: frozenset[frozenset[str]], stamp_s: float) -> ModelOperation:
        self.dark = {e: self.dark.get(e, stamp_s) for e in edges}
        return self._record("set_dark_edges", edges_text(edges), stamp_s)

    def add_obstacle(self, edge: frozenset[str], stamp_s: float) -> ModelOperation:
        self.blocked.setdefault(edge, stamp_s)
        return self._record("add_obstacle", edge_text(edge), stamp_s)

    def set_battery(self, charge_mwh: float, low: bool, stamp_s: float) -> ModelOperation:
        self.battery_mwh = charge_mwh
        self.battery_low = low
        self.battery_stamp_s = stamp_s
        return self._record("set_battery", f"{charge_mwh:.0f}" + (" low" if low else ""), stamp_s)

    def set_localization(self, state: str, subject: str, stamp_s: float) -> ModelOperation:
        if state == "lost" and self.localization != "lost":
            self.lost_episodes += 1
        self.localization = state
        self.localization_since = stamp_s
        return self._record("set_localization", f"{state} {subject}".rstrip(), stamp_s)

    def set_sensor_state(self, sensor: str, state: str, stamp_s: float) -> ModelOperation:
        self.sensors[sensor] = state
        return self._record("set_sensor_state", f"{sensor} {state}", stamp_s)

    def set_location(self, waypoint: str, stamp_s: float) -> ModelOperation:
        self._check_waypoint(waypoint, "location")
        self.location = waypoint
        return self._record("set_location", waypoint, stamp_s)

    def set_configuration(self, configuration: str, stamp_s: float) -> ModelOperation:
        self.configuration = configuration
        return self._record("set_configuration", configuration, stamp_s)

    def note(self, what: str, stamp_s: float) -> ModelOperation:
        """Something seen that changes no belief (progress, a harmless bump): kept in the history."""
        return self._record("note", what, stamp_s)

    # ---- views ------------------------------------------------------------------------------

    @property
    def offline(self) -> frozenset[str]:
        """The style's components that are offline (what the planner must plan without)."""
        return frozenset(self.offline_since)

    @property
    def localization_lost(self) -> bool:
        return self.localization == "lost"

    # ---- observations -----------------------------------------------------------------------

    def apply(self, observation: Observation, current_edge: tuple[str, str] | None = None) -> list[ModelOperation]:
        """The operations `observation` calls for, applied; `current_edge` is the edge the robot
        is driving along (a harmful collision blocks it). ObservationError if it is malformed."""
        kind, state = observation.kind, observation.state
        if kind not in STATES:
            raise ObservationError(f"kind: unknown observation kind {kind!r} (known: {', '.join(STATES)})")
        if state not in STATES[kind]:
            raise ObservationError(
                f"state: unknown {kind} state {state!r} (known: {', '.join(sorted(STATES[kind]))})")
        if not math.isfinite(observation.stamp_s):
            raise ObservationError(f"stamp: not a time: {observation.stamp_s!r}")
        stamp = observation.stamp_s
        if kind == COMPONENT:
            return self._component(observation, stamp)
        if kind == SENSOR:
            sensor = observation.subject
            if not sensor:
                raise ObservationError("subject: a sensor observation names its sensor")
            return [] if self.sensors.get(sensor) == state else [self.set_sensor_state(sensor, state, stamp)]
        if kind == BATTERY:
            return self._battery(observation, stamp)
        if kind == LOCALIZATION:
            if state == self.localization:
                return []
            return [self.set_localization(state, observation.subject, stamp)]
        if kind == LIGHTING:
            edges = frozenset(self._edge(item, "items") for item in observation.items)
            return [] if edges == frozenset(self.dark) else [self.set_dark_edges(edges, stamp)]
        if kind == COLLISION:
            return self._collision(observation, current_edge, stamp)
        subject = observation.subject
        if subject:
            self._check_waypoint(subject, "subject")
        return [self.note(f"progress {state} {subject}".rstrip(), stamp)]

    def _component(self, observation: Observation, stamp: float) -> list[ModelOperation]:
        name = component_name(observation.subject)
        if not name:
            raise ObservationError("subject: a component observation names its node")
        state, known = observation.state, self.component_states.get(name)
        if state == known:
            return []
        if state in OFFLINE_STATES:
            return [self.mark_component_offline(name, state, stamp)]
        if known in OFFLINE_STATES:
            return [self.mark_component_online(name, state, stamp)]
        return [self.set_component_state(name, state, stamp)]

    def _battery(self, observation: Observation, stamp: float) -> list[ModelOperation]:
        value = observation.value
        if not math.isfinite(value) or value < 0:
            raise ObservationError(f"value: a battery charge is a non-negative number of mWh, got {value!r}")
        low = observation.state == "low"
        if self.battery_mwh is not None and round(value) == round(self.battery_mwh) and low == self.battery_low:
            return []
        return [self.set_battery(float(round(value)), low, stamp)]

    def _collision(self, observation: Observation, current_edge: tuple[str, str] | None,
                   stamp: float) -> list[ModelOperation]:
        what = observation.subject or "something"
        if observation.state == "harmless":
            return [self.note(f"harmless collision with {what}", stamp)]
        if current_edge is None:
            return [self.note(f"harmful collision with {what} off any edge", stamp)]
        edge = frozenset(current_edge)
        if edge in self.blocked:
            return []
        return [self.add_obstacle(edge, stamp)]

    def _edge(self, text: str, field_name: str) -> frozenset[str]:
        a, sep, b = text.partition(EDGE_SEPARATOR)
        if not sep or not a or not b:
            raise ObservationError(f"{field_name}: an edge is written 'a|b', got {text!r}")
        try:
            return self.world.edge(a, b).key
        except KeyError:
            raise ObservationError(f"{field_name}: no edge {text!r} in map {self.world.name!r}") from None

    def _check_waypoint(self, name: str, field_name: str) -> None:
        if name not in self.world.waypoints:
            raise ObservationError(f"{field_name}: unknown waypoint {name!r} in map {self.world.name!r}")
