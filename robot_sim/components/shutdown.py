"""Last words of a node that is being stopped: best effort.

On SIGINT rclpy shuts the context down from its own signal-handling thread, so a node saying
goodbye (its dying heartbeats, a last zero cmd_vel, the final state of an action goal) may find
its publishers invalid half-way: rcl raises RCLError. Then there is nobody left to tell, and the
process should still exit 0; while the context is still up, the error is real and is raised.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

from rclpy._rclpy_pybind11 import RCLError  # where rclpy 7.1.6 defines it (no public alias)
from rclpy.node import Node


@contextmanager
def shutting_down(node: Node) -> Iterator[None]:
    """Run the block; swallow an RCLError raised because the context went down meanwhile."""
    try:
        yield
    except RCLError:
        if node.context.ok():
            raise
