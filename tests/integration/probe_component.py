"""A real managed component for the probes' tests: a lifecycle node that beats with its state
(robot_sim's ManagedComponent) and does nothing else, run as a child process under any name."""

from __future__ import annotations

from typing import Any

from robot_sim.components.managed_component import ManagedComponent
from ros_interfaces.node_main import run_node


class IdleComponent(ManagedComponent):
    def __init__(self, name: str, **node_options: Any) -> None:
        super().__init__(name, **node_options)
        self.start()


def main(node_name: str) -> int:
    return run_node(lambda: IdleComponent(node_name), argv=[node_name, "--ros-args"])
