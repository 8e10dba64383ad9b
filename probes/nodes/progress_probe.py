"""`progress_probe`: the estimated `pose` against the waypoints of the mission's path
(`mission/status`) as `progress` observations, `reached|stalled` (probes.progress).

Parameters: `map` ("" for the shipped building, "CP3" for the CP3 reference map beside the
checkout, or a map file), `reach_radius_m` (0.5), `stall_after_s` (30.0, simulation),
`min_progress_m` (0.5). Subscribes `pose` (state_qos) and `mission/status`
(coadapt_msgs/MissionStatus, latched_qos).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from coadapt_msgs.msg import MissionStatus
from geometry_msgs.msg import PoseWithCovarianceStamped

from probes.nodes.common import SIM_CHECK_PERIOD_S, ProbeNode, stamp_ns
from probes.observation import Observation
from probes.progress import (
    DEFAULT_MIN_PROGRESS_M,
    DEFAULT_REACH_RADIUS_M,
    DEFAULT_STALL_AFTER_S,
    MissionReading,
    ProgressMonitor,
)
from ros_interfaces.node_main import StartupError
from ros_interfaces.qos import latched_qos, state_qos
from world_description import MapError, load_map
from world_description.resources import default_map_path, shared_cp3_dir

NAME = "progress_probe"
POSE_TOPIC = "pose"
MISSION_TOPIC = "mission/status"
CP3_MAP = "CP3"
CP3_MAP_FILE = "cp3_base_cp3.json"


def map_file(name: str) -> Path:
    if not name:
        return default_map_path()
    if name == CP3_MAP:
        return shared_cp3_dir() / CP3_MAP_FILE
    return Path(name)


class ProgressProbe(ProbeNode):
    def __init__(self, **node_options: Any) -> None:
        super().__init__(NAME, **node_options)
        name = self.parameter("map", "", "the map: '' (shipped), 'CP3' or a map file")
        radius = self.parameter("reach_radius_m", DEFAULT_REACH_RADIUS_M, "how near a waypoint counts as reached")
        stall = self.parameter("stall_after_s", DEFAULT_STALL_AFTER_S, "simulation seconds without progress")
        step = self.parameter("min_progress_m", DEFAULT_MIN_PROGRESS_M, "how much nearer counts as progress")
        try:
            world = load_map(map_file(name))
        except MapError as exc:
            raise StartupError(f"map: {exc}") from None
        table = {w: (p.position.x, p.position.y) for w, p in world.waypoints.items()}
        try:
            self.monitor = ProgressMonitor(table, reach_radius_m=radius, stall_after_s=stall, min_progress_m=step)
        except ValueError as exc:
            raise StartupError(str(exc)) from None
        self.create_subscription(PoseWithCovarianceStamped, POSE_TOPIC, self._on_pose, state_qos())
        self.create_subscription(MissionStatus, MISSION_TOPIC, self._on_mission, latched_qos())
        self.create_timer(SIM_CHECK_PERIOD_S, self._check)
        self.get_logger().info(f"following missions on {world.name} ({len(table)} waypoints)")

    def _on_mission(self, msg: MissionStatus) -> None:
        reading = MissionReading(state=msg.state, path=tuple(msg.path), last_waypoint=msg.last_waypoint)
        try:
            self.publish(self.monitor.on_mission(reading, self.sim_now_ns()))
        except ValueError as exc:
            self.reject(MISSION_TOPIC, str(exc))

    def _on_pose(self, msg: PoseWithCovarianceStamped) -> None:
        position = msg.pose.pose.position
        try:
            self.publish(self.monitor.on_pose(position.x, position.y, self.sim_now_ns(), stamp_ns(msg.header.stamp)))
        except ValueError as exc:
            self.reject(POSE_TOPIC, str(exc))

    def _check(self) -> None:
        self.publish(self.monitor.check(self.sim_now_ns()))

    def current(self) -> list[Observation]:
        return self.monitor.current()
