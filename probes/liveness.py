"""Liveness and lifecycle state of the watched nodes, from their heartbeats and lifecycle
transition events: `unconfigured|inactive|active|finalized|offline` per node.

- A node is `offline` when no beat came for `timeout_s` of steady wall time (a SIGKILLed
  process sends nothing more; DDS itself would notice only after its 20 s lease), when it says
  goodbye (`dying` beats of a clean stop), or when it was never heard from within
  `startup_grace_s` of the monitor's start (it did not come up). `finalized` is reported as
  its own state and counts as offline too (`is_offline`): a lifecycle node that shut down
  after an unrecoverable error stays up as a process but does no work.
- Every process start is a new `instance_id`: a beat with a new one is the node come back (or
  restarted faster than the timeout), which is news even when its state equals the old one, so
  the instance id is the observation's item. A replaced instance never comes back: its late
  beats are ignored, as are those of an instance that said goodbye.
- A plain node (no lifecycle: planner, executor, manager) beats state 0 and "" and counts as
  `active` while it beats.
- Transition events tell a state change at once; a beat sent before the change but received
  after its event would report the old state, so a beat's state counts only when the beat was
  sent (its `wall_stamp`, the sender's system clock) after the last transition event arrived
  (this machine's system clock: the same clock for processes on one host).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

from probes.observation import COMPONENT, CurrentObservations, Observation

UNCONFIGURED = "unconfigured"
INACTIVE = "inactive"
ACTIVE = "active"
FINALIZED = "finalized"
OFFLINE = "offline"

# lifecycle_msgs/State PRIMARY_STATE_* ids and their labels; transition states (configuring,
# activating, …) are passing and leave the reported state as it was.
PRIMARY_STATES = {1: UNCONFIGURED, 2: INACTIVE, 3: ACTIVE, 4: FINALIZED}
PLAIN_NODE_STATE_ID = 0

DEFAULT_TIMEOUT_S = 1.0
DEFAULT_STARTUP_GRACE_S = 20.0


def is_offline(state: str) -> bool:
    """Whether a component in `state` is unavailable to the architecture."""
    return state in (OFFLINE, FINALIZED)


def node_name(fully_qualified: str) -> str:
    """'amcl' from '/amcl' (the runner starts every node in the root namespace)."""
    return fully_qualified.removeprefix("/")


@dataclass(frozen=True)
class Beat:
    """The fields of one coadapt_msgs/Heartbeat, as plain values."""

    node: str
    instance_id: str
    state_id: int
    state_label: str
    dying: bool
    wall_stamp_ns: int


@dataclass(frozen=True)
class Instant:
    """When an input arrived or a check runs, on the three clocks the monitor needs: steady wall
    seconds (timeouts), system wall nanoseconds (to order beats after transition events) and
    simulation nanoseconds (the observations' stamps)."""

    steady_s: float
    system_ns: int
    sim_ns: int


@dataclass
class _Watched:
    name: str
    state: str = ""  # "" until first judged
    instance_id: str = ""
    last_heard_s: float | None = None
    last_event_ns: int = 0  # system time the last transition event arrived
    retired: set[str] = field(default_factory=set)  # instances that said goodbye or were replaced


class LivenessMonitor:
    """Judges each watched node from what it sends; observations on every change of state or
    instance, and `current()` for the periodic re-emission."""

    def __init__(self, watched: Iterable[str], started_s: float, timeout_s: float = DEFAULT_TIMEOUT_S,
                 startup_grace_s: float = DEFAULT_STARTUP_GRACE_S) -> None:
        names = [node_name(w) for w in watched]
        if not names or any(not n for n in names):
            raise ValueError(f"watched: need one or more node names, got {list(watched)!r}")
        if not timeout_s > 0:
            raise ValueError(f"timeout_s: must be positive, got {timeout_s}")
        if startup_grace_s < 0:
            raise ValueError(f"startup_grace_s: must not be negative, got {startup_grace_s}")
        self._nodes = {n: _Watched(n) for n in names}
        self._started_s = started_s
        self.timeout_s = timeout_s
        self.startup_grace_s = startup_grace_s
        self._current = CurrentObservations()

    @property
    def watched(self) -> list[str]:
        return list(self._nodes)

    def state_of(self, name: str) -> str:
        """The node's judged state ("" while not yet judged)."""
        return self._nodes[node_name(name)].state

    def on_beat(self, beat: Beat, at: Instant) -> list[Observation]:
        node = self._nodes.get(node_name(beat.node))
        if node is None or not beat.instance_id:
            return []
        if beat.instance_id in node.retired:
            return []  # a late beat of an instance that said goodbye or has been replaced
        new_instance = beat.instance_id != node.instance_id
        came_back = new_instance or node.state == OFFLINE
        node.last_heard_s = at.steady_s
        if new_instance and node.instance_id:
            node.retired.add(node.instance_id)
        if beat.dying:
            node.retired.add(beat.instance_id)
            node.instance_id = beat.instance_id
            return self._judge(node, OFFLINE, at, "stopped (said goodbye)")
        state = self._state_in(beat, node, new_instance, trust=came_back or beat.wall_stamp_ns > node.last_event_ns)
        old_instance = node.instance_id
        node.instance_id = beat.instance_id
        if new_instance and old_instance:
            detail = f"restarted (new instance {beat.instance_id})"
        elif new_instance:
            detail = "first heartbeat"
        elif came_back:
            detail = "heartbeats resumed"
        else:
            detail = f"heartbeat, {state}"
        return self._judge(node, state, at, detail)

    @staticmethod
    def _state_in(beat: Beat, node: _Watched, new_instance: bool, trust: bool) -> str:
        """The state a beat tells, or what the node was in when the beat cannot tell."""
        if beat.state_id == PLAIN_NODE_STATE_ID and not beat.state_label:
            return ACTIVE
        label = PRIMARY_STATES.get(beat.state_id)
        known = node.state if node.state and not (new_instance or is_offline(node.state)) else ""
        if label is None:  # a transition state: the node is passing between two states
            return known or UNCONFIGURED
        return label if trust or not known else known

    def on_transition(self, node_fully_qualified: str, goal_state_id: int, at: Instant) -> list[Observation]:
        """A `<node>/transition_event`: the node reached (or is passing to) `goal_state_id`."""
        node = self._nodes.get(node_name(node_fully_qualified))
        if node is None:
            return []
        node.last_event_ns = at.system_ns
        label = PRIMARY_STATES.get(goal_state_id)
        if label is None or not node.state or node.state == OFFLINE:
            return []  # passing, or a node not (yet, or no longer) heard beating: its beats will tell
        return self._judge(node, label, at, f"transition to {label}")

    def check(self, at: Instant) -> list[Observation]:
        """Run on a steady timer: nodes silent for the timeout, or never heard, go offline."""
        found: list[Observation] = []
        for node in self._nodes.values():
            if node.state == OFFLINE:
                continue
            if node.last_heard_s is None:
                waited = at.steady_s - self._started_s
                if waited >= self.startup_grace_s:
                    found += self._judge(node, OFFLINE, at, f"never heard from in {waited:.1f} s", value=waited)
                continue
            silent = at.steady_s - node.last_heard_s
            if silent >= self.timeout_s:
                found += self._judge(node, OFFLINE, at, f"no heartbeat for {silent:.2f} s", value=silent)
        return found

    def current(self) -> list[Observation]:
        return self._current.current()

    def _judge(self, node: _Watched, state: str, at: Instant, detail: str, value: float = 0.0) -> list[Observation]:
        node.state = state
        items = (node.instance_id,) if node.instance_id else ()
        observation = Observation(COMPONENT, node.name, state, value, items, detail, at.sim_ns)
        return self._current.update(observation)
