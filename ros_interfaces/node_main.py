"""How every node process of the stack starts, spins and stops.

- DDS stays on this machine: ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST unless the user set it.
- SIGINT and SIGTERM (rclpy handles both) end the spin; the executor is shut down and the node
  destroyed before rclpy, so no spin thread is left to abort the interpreter (exit 134).
- A node that cannot start with its parameters raises StartupError: one line on stderr, exit 2.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Sequence

import rclpy
from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor, SingleThreadedExecutor
from rclpy.node import Node

EXIT_BAD_PARAMETERS = 2


class StartupError(ValueError):
    """A node cannot run with what it was given (a parameter, a map): reported in one line."""


def _remapped_node_name(argv: Sequence[str]) -> str:
    """`X` of `-r __node:=X` on the command line, else the program's file name."""
    for arg in argv:
        if arg.startswith("__node:="):
            return arg.split(":=", 1)[1]
    return os.path.basename(argv[0]) if argv else "node"


def ros_environment_defaults() -> None:
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")


def run_node(make_node: Callable[[], Node], argv: Sequence[str] | None = None, threads: int = 1,
             prog: str = "") -> int:
    """Initialise rclpy with `argv` (default sys.argv: `--ros-args` and remappings), build the node
    and spin it until shutdown; `threads` > 1 uses a MultiThreadedExecutor (for nodes whose
    callbacks wait on services or actions). `prog` names the process in a start-up error (default:
    the node's name as remapped, else the program). Returns the process exit code."""
    ros_environment_defaults()
    rclpy.init(args=list(argv) if argv is not None else sys.argv)
    node: Node | None = None
    executor = MultiThreadedExecutor(num_threads=threads) if threads > 1 else SingleThreadedExecutor()
    try:
        node = make_node()
        executor.add_node(node)
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except StartupError as exc:
        name = prog or (node.get_name() if node is not None else _remapped_node_name(sys.argv))
        print(f"{name}: error: {exc}", file=sys.stderr)
        return EXIT_BAD_PARAMETERS
    finally:
        goodbye = getattr(node, "say_goodbye", None)
        if callable(goodbye) and rclpy.ok():
            goodbye()
        executor.shutdown()
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0
