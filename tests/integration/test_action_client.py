"""OrderedActionClient against rclpy's ActionClient, over DDS: a goal's reply taken by the
spinning thread while the sending thread has sent the request but not yet recorded it is
dropped by rclpy 7.1.6 (the caller would wait forever) and handled by OrderedActionClient."""

from __future__ import annotations

import threading
import time
from typing import Any

import pytest
from coadapt_msgs.action import GoToWaypoint
from rclpy.action import ActionClient, ActionServer
from rclpy.context import Context
from rclpy.node import Node

from ros_interfaces.action_client import OrderedActionClient
from tests.integration.ros_env import Spinner, wait_until

TIMEOUT_S = 10.0
LATE_S = 0.5  # how long the sender pauses between sending a request and recording it


class _SlowRecording:
    """The client's C handle, pausing after it sends a goal request: the reply arrives and is
    taken by the spinning thread in the gap, as it may on a loaded machine."""

    def __init__(self, handle: Any, replied: threading.Event) -> None:
        self._handle, self._replied = handle, replied

    def send_goal_request(self, request: Any) -> Any:
        sequence_number = self._handle.send_goal_request(request)
        self._replied.wait(LATE_S)  # set when the reply has been taken by the spinner
        time.sleep(0.05)  # ... and given a moment to be handled
        return sequence_number

    def take_goal_response(self, *args: Any) -> Any:
        taken = self._handle.take_goal_response(*args)
        if taken[0] is not None:
            self._replied.set()
        return taken

    def __getattr__(self, name: str) -> Any:
        return getattr(self._handle, name)

    def __enter__(self) -> Any:
        return self._handle.__enter__()

    def __exit__(self, *exc: Any) -> None:
        self._handle.__exit__(*exc)


def _serve(node: Node) -> ActionServer:
    def arrive(goal_handle: Any) -> Any:
        goal_handle.succeed()
        return GoToWaypoint.Result(arrived=True)
    return ActionServer(node, GoToWaypoint, "go", arrive)


@pytest.mark.parametrize("client_class, answered", [(OrderedActionClient, True), (ActionClient, False)])
def test_a_goal_reply_taken_before_the_request_is_recorded(rclpy_context: Context, client_class: type,
                                                           answered: bool) -> None:
    with Spinner(rclpy_context) as spinner:
        server_node = spinner.add_node(Node("server", context=rclpy_context))
        client_node = spinner.add_node(Node("client", context=rclpy_context))
        _serve(server_node)
        client = client_class(client_node, GoToWaypoint, "go")
        assert client.wait_for_server(timeout_sec=TIMEOUT_S)
        client._client_handle = _SlowRecording(client._client_handle, threading.Event())

        sent = client.send_goal_async(GoToWaypoint.Goal(waypoint="w1"))

        assert wait_until(sent.done, 3.0) is answered
        if answered:
            handle = sent.result()
            assert handle.accepted
            result = handle.get_result_async()
            assert wait_until(result.done, TIMEOUT_S) and result.result().result.arrived
