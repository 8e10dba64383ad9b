"""Which of the robot's components are running, as the simulator learns it from the components
themselves: their lifecycle transitions and their heartbeats.

A component counts as enabled (its device senses, it draws its enabled power) while its last
known lifecycle state is `active` and it is alive: a beat arrived within the timeout (1 s of
wall time, as the liveness probe judges it). A SIGKILLed process stops beating and so goes off
after the timeout; a clean stop sends `dying` beats and goes off at once. The state comes from
`<component>/transition_event` (at once) and from each beat's state label (so a simulator
started after the components still learns it). A beat sent before the latest transition event
arrived is not taken for the state, as the two topics are not ordered; that compares the beat's
own wall stamp with the receipt time, one clock as long as the stack runs on one machine (DDS
discovery is LOCALHOST). Pure: the node converts messages and passes the wall-clock times in
seconds.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

ACTIVE = "active"
DEFAULT_TIMEOUT_S = 1.0
_FORGOTTEN_INSTANCES = 16  # dead process instances remembered per component (their late beats are ignored)


@dataclass
class _Component:
    state: str = ""
    state_known_at_s: float = float("-inf")  # wall time the state last came from a transition event
    instance_id: str = ""
    last_beat_s: float = float("-inf")  # wall time the last beat of a live instance was received
    dead_instances: list[str] = field(default_factory=list)


class ComponentStates:
    """The last known state and liveness of each named component."""

    def __init__(self, components: Iterable[str], timeout_s: float = DEFAULT_TIMEOUT_S) -> None:
        if not timeout_s > 0:
            raise ValueError(f"timeout_s: must be positive, got {timeout_s!r}")
        self.timeout_s = timeout_s
        self._components = {name: _Component() for name in components}

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(self._components)

    def transition(self, component: str, goal_state: str, received_s: float) -> bool:
        """A transition event of `component` reached `goal_state` (a lifecycle label, transitional
        ones such as `deactivating` included). False for a component not followed."""
        entry = self._components.get(component)
        if entry is None:
            return False
        entry.state, entry.state_known_at_s = goal_state, received_s
        return True

    def beat(self, component: str, instance_id: str, state: str, dying: bool, sent_s: float,
             received_s: float) -> bool:
        """A heartbeat of `component`, sent at wall time `sent_s`, received at `received_s`.
        False for a component not followed, or a late beat of an instance that has gone."""
        entry = self._components.get(component)
        if entry is None or instance_id in entry.dead_instances:
            return False
        if dying:
            entry.dead_instances = [*entry.dead_instances[-(_FORGOTTEN_INSTANCES - 1):], instance_id]
            if entry.instance_id == instance_id:
                entry.instance_id, entry.last_beat_s = "", float("-inf")
            return True
        entry.instance_id = instance_id  # a restarted process is a new instance, beating from now
        entry.last_beat_s = received_s
        # A beat sent before the latest transition event arrived may still carry the state from
        # before it (the two topics are not ordered); the event's state is the newer one.
        if sent_s >= entry.state_known_at_s:
            entry.state = state
        return True

    def alive(self, component: str, now_s: float) -> bool:
        entry = self._components[component]
        return now_s - entry.last_beat_s <= self.timeout_s

    def state(self, component: str) -> str:
        """The last known lifecycle label ("" until something was heard)."""
        return self._components[component].state

    def enabled(self, now_s: float) -> frozenset[str]:
        """The components active and alive at wall time `now_s`."""
        return frozenset(name for name, entry in self._components.items()
                         if entry.state == ACTIVE and now_s - entry.last_beat_s <= self.timeout_s)
