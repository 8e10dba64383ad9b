"""The base of every managed component: a lifecycle node that configures itself at start-up and
waits inactive until the executor activates it, beats its heart with its lifecycle state, and
goes offline (finalized) when it meets an error it cannot recover from.

Enable = activate and disable = deactivate, through the standard lifecycle_msgs services that
rclpy's lifecycle node serves (`~/change_state`, `~/get_state`, `~/transition_event`).
Publishers made with `create_lifecycle_publisher` publish only while the node is active;
subclasses that override on_activate/on_deactivate must return the super() call.
"""

from __future__ import annotations

from typing import Any

from rclpy.lifecycle import Node as LifecycleNode
from rclpy.lifecycle import State, TransitionCallbackReturn

from ros_interfaces.heartbeat import HeartbeatPublisher

ACTIVE = "active"
FINALIZED = "finalized"


class ManagedComponent(LifecycleNode):  # type: ignore[misc]  # rclpy is untyped here
    def __init__(self, name: str, **node_options: Any) -> None:
        super().__init__(name, **node_options)
        self.heartbeat = HeartbeatPublisher(self, lambda: self._state_machine.current_state)
        self.offline_reason = ""

    def start(self) -> None:
        """Configure (the node is then inactive, ready to be enabled). Call at the end of the
        subclass's __init__, once its publishers and subscriptions exist."""
        self.trigger_configure()

    @property
    def state_label(self) -> str:
        return str(self._state_machine.current_state[1])

    @property
    def is_active(self) -> bool:
        return self.state_label == ACTIVE

    def go_offline(self, reason: str) -> None:
        """An unrecoverable error (its device stopped answering, say): log it and shut down to
        `finalized`, which the liveness probe reports as offline. The process stays up."""
        if self.state_label == FINALIZED:
            return
        self.offline_reason = reason
        self.get_logger().error(f"going offline: {reason}")
        self.trigger_shutdown()
        self.heartbeat.beat()  # say it at once, not at the next tick

    def on_shutdown(self, state: State) -> TransitionCallbackReturn:
        """Shut down from active: rclpy leaves lifecycle publishers enabled then, so a finalized
        (offline) component would go on publishing; disable them as a deactivation does."""
        if state.label == ACTIVE:
            for entity in self._managed_entities:
                entity.on_deactivate(state)
        return super().on_shutdown(state)

    def say_goodbye(self) -> None:
        self.heartbeat.say_goodbye()
