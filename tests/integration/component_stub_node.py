"""A real managed component with no topics, standing in for a driver, relay or localization in
the executor's tests: a ManagedComponent (lifecycle services, heartbeats) run by run_node in
its own process. Every transition it goes through is printed with the system-wide monotonic
clock, so a test can put the transitions of several processes in the order they happened."""

from __future__ import annotations

import time
from typing import Any

from robot_sim.components.managed_component import ManagedComponent
from ros_interfaces.node_main import run_node

TRANSITION = "TRANSITION"


class StubComponent(ManagedComponent):
    def __init__(self, name: str, configure: bool, activate: bool) -> None:
        super().__init__(name)
        if configure or activate:
            self.start()
        if activate:
            self.trigger_activate()

    def _say(self, label: str) -> None:
        print(f"{TRANSITION} {self.get_name()} {label} {time.monotonic_ns()}", flush=True)

    def on_configure(self, state: Any) -> Any:
        self._say("configure")
        return super().on_configure(state)

    def on_activate(self, state: Any) -> Any:
        self._say("activate")
        return super().on_activate(state)

    def on_deactivate(self, state: Any) -> Any:
        self._say("deactivate")
        return super().on_deactivate(state)

    def on_shutdown(self, state: Any) -> Any:
        self._say("shutdown")
        return super().on_shutdown(state)


def main(component: str, configure: bool = True, activate: bool = False) -> int:
    """Run `component`: configured (inactive) by default, active or unconfigured if asked."""
    return run_node(lambda: StubComponent(component, configure, activate), [component])


def transitions(outputs: list[str], since_ns: int = 0) -> list[tuple[str, str]]:
    """(component, transition) from the printed lines of every stub, in the order they happened
    (those at or after `since_ns` of time.monotonic_ns(), the same clock in every process)."""
    events = []
    for output in outputs:
        for line in output.splitlines():
            parts = line.split()
            if len(parts) == 4 and parts[0] == TRANSITION and int(parts[3]) >= since_ns:
                events.append((int(parts[3]), parts[1], parts[2]))
    return [(name, label) for _, name, label in sorted(events)]
