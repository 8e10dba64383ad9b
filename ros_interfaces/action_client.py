"""An action client whose requests and replies cannot cross on a multithreaded executor.

rclpy 7.1.6's ActionClient sends a goal, cancel or result request and only then records its
sequence number, without a lock; a reply taken by another executor thread in between is
dropped with "Ignoring unexpected goal response" and the caller waits forever. Here sending
and recording are one step under a lock that the reply handling also takes, so a reply is
always handled after its request was recorded.
"""

from __future__ import annotations

import threading
from typing import Any

from rclpy.action import ActionClient

_REPLIES = ("goal", "cancel", "result")


class OrderedActionClient(ActionClient):  # type: ignore[misc]
    """ActionClient whose requests are recorded before any reply to them is handled."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        # before the base class registers the client with the node, whose executor may run it
        self._ordering = threading.RLock()  # re-entrant: a reply's done callbacks may send again
        super().__init__(*args, **kwargs)

    def send_goal_async(self, *args: Any, **kwargs: Any) -> Any:
        with self._ordering:
            return super().send_goal_async(*args, **kwargs)

    def _cancel_goal_async(self, goal_handle: Any) -> Any:
        with self._ordering:
            return super()._cancel_goal_async(goal_handle)

    def _get_result_async(self, goal_handle: Any) -> Any:
        with self._ordering:
            return super()._get_result_async(goal_handle)

    async def execute(self, taken_data: Any) -> None:
        replies = {key: taken_data[key] for key in _REPLIES if key in taken_data}
        if replies:
            with self._ordering:  # handling replies never suspends: the lock is not held across a wait
                await super().execute(replies)
        rest = {key: value for key, value in taken_data.items() if key not in _REPLIES}
        if rest:  # feedback and status, whose user callbacks may be coroutines
            await super().execute(rest)
