"""How every node process of the stack starts, spins and stops.

- DDS stays on this machine: ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST unless the user set it.
- SIGINT and SIGTERM end the spin through our own handlers (rclpy's are not installed: they
  shut the context down at once, and the nodes could no longer say goodbye). Then the nodes
  send their last words (dying heartbeats) while the context is still up, the executor is shut
  down and the nodes destroyed before rclpy, so no spin thread is left to abort the interpreter
  (exit 134).
- Should the context go down under the spin anyway (rclpy.shutdown from elsewhere), an RCLError
  or a failed message conversion half-way is a stop, not a crash (exit 0); while the context is
  up, an error is real and is raised.
- A node that cannot start with its parameters raises StartupError: one line on stderr naming
  the node, exit 2.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
from collections.abc import Callable, Sequence
from types import FrameType

import rclpy
from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from ros_interfaces.event_handlers import drop_default_event_handlers
from ros_interfaces.shared_clock import share_sim_clock

EXIT_BAD_PARAMETERS = 2
SPIN_SLICE_S = 0.1  # how soon a stop request is seen by the spin loop


class StartupError(ValueError):
    """A node cannot run with what it was given (a parameter, a map): reported in one line."""


def _remapped_node_name(argv: Sequence[str]) -> str:
    """`X` of `-r __node:=X` on the command line, else the program's file name."""
    for arg in argv:
        if arg.startswith("__node:="):
            return arg.split(":=", 1)[1]
    return os.path.basename(argv[0]) if argv else "node"


def ros_environment_defaults() -> None:
    """What every process of the stack sets before rclpy starts: DDS stays on this machine
    (unless the user set otherwise), and no default QoS-event handlers (their cost:
    ros_interfaces.event_handlers)."""
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    drop_default_event_handlers()


def run_node(make_node: Callable[[], Node], argv: Sequence[str] | None = None, threads: int = 1) -> int:
    """Initialise rclpy with `argv` (default sys.argv: `--ros-args` and remappings), build the node
    and spin it until shutdown; `threads` > 1 uses a MultiThreadedExecutor (for nodes whose
    callbacks wait on services or actions). Returns the process exit code."""
    args = list(argv) if argv is not None else sys.argv
    return run_nodes([(_remapped_node_name(args), make_node)], args, threads)


def run_nodes(makers: Sequence[tuple[str, Callable[[], Node]]], argv: Sequence[str] | None = None,
              threads: int = 1) -> int:
    """run_node for several (name, factory) nodes in one executor (the probes' host process);
    they take /clock once (ros_interfaces.shared_clock)."""
    ros_environment_defaults()
    stop = threading.Event()

    def request_stop(_signum: int, _frame: FrameType | None) -> None:
        stop.set()

    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, request_stop)
    rclpy.init(args=list(argv) if argv is not None else sys.argv, signal_handler_options=SignalHandlerOptions.NO)
    nodes: list[Node] = []
    executor = MultiThreadedExecutor(num_threads=threads) if threads > 1 else SingleThreadedExecutor()
    try:
        for name, make in makers:
            if stop.is_set():
                return 0
            try:
                nodes.append(make())
            except StartupError as exc:
                print(f"{name}: error: {exc}", file=sys.stderr)
                return EXIT_BAD_PARAMETERS
        share_sim_clock(nodes)
        for node in nodes:
            executor.add_node(node)
        while not stop.is_set() and rclpy.ok():
            executor.spin_once(timeout_sec=SPIN_SLICE_S)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Exception:
        if rclpy.ok():
            raise
    finally:
        for node in nodes:
            goodbye = getattr(node, "say_goodbye", None)
            if callable(goodbye) and rclpy.ok():
                goodbye()
        executor.shutdown()
        for node in nodes:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0
