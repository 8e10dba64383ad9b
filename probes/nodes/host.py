"""The probes' process: all seven probe nodes in one executor.

    python -m probes.nodes.host --ros-args -p use_sim_time:=true [-p name:=value ...]

One process keeps the probes cheap (one interpreter, one DDS participant's worth of threads
per node instead of seven processes). It starts and stops through
ros_interfaces.node_main.run_nodes: LOCALHOST discovery by default, SIGINT/SIGTERM end the spin,
every node says goodbye and is destroyed before rclpy shuts down, and a parameter a node cannot
run with is one line on stderr naming the node, with exit code 2. Parameters given with `-p`
reach every node; each probe declares only its own, and their names do not overlap.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence

from probes.nodes.battery_probe import BatteryProbe
from probes.nodes.collision_probe import CollisionProbe
from probes.nodes.common import ProbeNode
from probes.nodes.light_probe import LightProbe
from probes.nodes.liveness_probe import LivenessProbe
from probes.nodes.localization_probe import LocalizationProbe
from probes.nodes.progress_probe import ProgressProbe
from probes.nodes.sensor_probe import SensorProbe
from ros_interfaces.node_main import run_nodes

PROBES: tuple[tuple[str, Callable[[], ProbeNode]], ...] = (
    ("liveness_probe", LivenessProbe),
    ("sensor_probe", SensorProbe),
    ("battery_probe", BatteryProbe),
    ("localization_probe", LocalizationProbe),
    ("light_probe", LightProbe),
    ("collision_probe", CollisionProbe),
    ("progress_probe", ProgressProbe),
)


def main(argv: Sequence[str] | None = None) -> int:
    return run_nodes(PROBES, argv)


if __name__ == "__main__":
    sys.exit(main())
