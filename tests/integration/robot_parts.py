"""Starting the managed robot's parts in integration tests: the simulator and the component
processes as children of the test, component nodes hosted in the test process (where a test
needs devices on but not their processes), and a lifecycle client that changes states by label
(rclpy 7.1.6 kills a node's spin on an invalid transition by id)."""

from __future__ import annotations

import threading
import time
from collections.abc import Iterable
from typing import Any

from coadapt.graph_spec import COMPONENT_MODULES  # which process module hosts which component
from tests.integration.ros_env import ChildProcess, RosTest, Spinner, wait_until

TIMEOUT_S = 30.0
ATTEMPT_S = 3.0  # one service call's wait before it is asked again
GOAL_OF = {"configure": "inactive", "activate": "active", "deactivate": "inactive", "cleanup": "unconfigured",
           "shutdown": "finalized"}



def start_sim(ros: RosTest, *params: str, rtf: str = "5.0", remaps: tuple[str, ...] = (),
              start_waypoint: str = "w11", perturbations: bool = True) -> ChildProcess:
    argv = ["robot_sim", "--ros-args", "-p", f"real_time_factor:={rtf}", "-p", f"start_waypoint:={start_waypoint}",
            "-p", f"perturbations_enabled:={'true' if perturbations else 'false'}"]
    for p in params:
        argv += ["-p", p]
    for r in remaps:
        argv += ["-r", r]
    return ros.start("robot_sim.node:main", name="robot_sim", argv=argv)


def start_component(ros: RosTest, component: str, *params: str) -> ChildProcess:
    """One component in its own process, as the runner starts it."""
    argv = [component, "--ros-args", "-r", f"__node:={component}", "-p", f"component:={component}",
            "-p", "use_sim_time:=true"]
    for p in params:
        argv += ["-p", p]
    return ros.start(f"{COMPONENT_MODULES[component]}:main", name=component, argv=argv)


def host_drivers(spinner: Spinner, names: Iterable[str], namespace: str = "", use_sim_time: bool = True) -> list[Any]:
    """Real driver nodes served by the test's spinner (configured, inactive): the simulator
    follows their transition events and heartbeats as it would separate processes'. Without
    `use_sim_time` they judge their device's silence on the wall clock and do not take /clock,
    for tests that run the simulation as fast as it goes."""
    from rclpy.parameter import Parameter

    from robot_sim.components.drivers import Driver

    drivers = []
    for name in names:
        drivers.append(spinner.add_node(Driver(
            name, context=spinner.context, namespace=namespace or "/",
            parameter_overrides=[Parameter("component", value=name), Parameter("use_sim_time", value=use_sim_time)])))
    return drivers


def activate(node: Any, names: Iterable[str], namespace: str = "") -> None:
    """Activate components through their change_state services, in order, as the executor does."""
    for name in names:
        lifecycle = Lifecycle(node, name, namespace)
        assert lifecycle.wait_ready(), f"{name}: no lifecycle services"
        assert lifecycle.transition("activate"), f"{name} did not activate"


class Lifecycle:
    """`<component>/change_state` (by label) and `<component>/get_state` from a test node."""

    def __init__(self, node: Any, component: str, namespace: str = "") -> None:
        from lifecycle_msgs.srv import ChangeState, GetState

        self.component = component
        self.change = node.create_client(ChangeState, f"{namespace}/{component}/change_state")
        self.get = node.create_client(GetState, f"{namespace}/{component}/get_state")

    def wait_ready(self, timeout: float = TIMEOUT_S) -> bool:
        return bool(self.change.wait_for_service(timeout_sec=timeout)
                    and self.get.wait_for_service(timeout_sec=timeout))

    @staticmethod
    def _call(client: Any, request: Any, timeout: float = TIMEOUT_S) -> Any:
        """The response, or None when none came within `timeout`."""
        done = threading.Event()
        future = client.call_async(request)
        future.add_done_callback(lambda _f: done.set())
        if not done.wait(timeout):
            client.remove_pending_request(future)
            return None
        return future.result()

    def _retried(self, client: Any, request: Any) -> Any:
        # Fast DDS may drop the very first responses to a new client ("failed to send response
        # (timeout)") when the server has not yet matched the client's response reader, though
        # wait_for_service said ready: ask again.
        deadline = time.monotonic() + TIMEOUT_S
        while time.monotonic() < deadline:
            response = self._call(client, request, ATTEMPT_S)
            if response is not None:
                return response
        raise AssertionError(f"no answer from {client.srv_name}")

    def transition(self, label: str) -> bool:
        """Change state by label; True when it succeeded. A transition is not idempotent, so an
        unanswered request is checked against the state reached before it is asked again: Fast
        DDS may drop the first replies to a new client, and a killed instance's service may take
        the request. On a loaded machine a reply may be late rather than lost, so any reply's
        success counts, and a resend refused after a late first request acted is read back."""
        from lifecycle_msgs.msg import Transition
        from lifecycle_msgs.srv import ChangeState

        futures: list[Any] = []
        deadline = time.monotonic() + TIMEOUT_S
        try:
            while time.monotonic() < deadline:
                futures.append(self.change.call_async(ChangeState.Request(transition=Transition(label=label))))
                wait_until(lambda: any(f.done() for f in futures), ATTEMPT_S)
                answers = [f.result() for f in futures if f.done()]
                if any(answer.success for answer in answers):
                    return True
                if answers:  # refused: by the one request, or a resend after a late first one acted
                    return len(futures) > 1 and self.state() == GOAL_OF[label]
                if self.state() == GOAL_OF[label]:
                    return True
            raise AssertionError(f"{self.component}/change_state did not answer {label!r}")
        finally:
            for future in futures:
                if not future.done():
                    self.change.remove_pending_request(future)

    def state(self) -> str:
        from lifecycle_msgs.srv import GetState

        return str(self._retried(self.get, GetState.Request()).current_state.label)
