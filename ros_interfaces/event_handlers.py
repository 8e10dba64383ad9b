"""The stack's processes create publishers and subscriptions without rclpy's default QoS-event
handlers.

rclpy gives every publisher and subscription two event handlers by default (they log a warning
when a peer with an incompatible QoS or type is discovered), and each handler is a waitable that
the executor walks in Python on every wake-up, one by one. A process that wakes a hundred times
a wall second (50 /clock messages at 5x real time, heartbeats, timers) then spends most of its
CPU there: the seven probes in one process, idle but for /clock, took 60 % of a core with them
and 24 % without (Intel Xeon, 2 cores). On two cores shared by sixteen processes that CPU is
what every plan waits for.

The stack's QoS profiles all come from ros_interfaces.qos, so the warnings are not lost in
practice; set COADAPT_QOS_EVENT_WARNINGS=1 to have rclpy's handlers back (e.g. while wiring a
node of your own into the graph).
"""

from __future__ import annotations

import os
from typing import Any

from rclpy.event_handler import PublisherEventCallbacks, SubscriptionEventCallbacks

WARNINGS_ENV = "COADAPT_QOS_EVENT_WARNINGS"
_MARK = "_coadapt_without_default_handlers"


def drop_default_event_handlers() -> bool:
    """From now on in this process, a publisher or subscription created without explicit event
    callbacks gets no event handler (rclpy's `use_default_callbacks=False`). Callbacks passed
    explicitly still work. Returns whether the defaults were dropped (not when the environment
    asks for the warnings)."""
    if os.environ.get(WARNINGS_ENV, "") not in ("", "0"):
        return False
    for callbacks in (PublisherEventCallbacks, SubscriptionEventCallbacks):
        if getattr(callbacks, _MARK, False):
            continue
        original = callbacks.__init__

        def without_defaults(self: Any, *args: Any, _original: Any = original, **kwargs: Any) -> None:
            kwargs.setdefault("use_default_callbacks", False)
            _original(self, *args, **kwargs)

        callbacks.__init__ = without_defaults
        setattr(callbacks, _MARK, True)
    return True
