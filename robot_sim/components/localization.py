"""amcl, mrpt and aruco as managed components: one process each, the localizer chosen by the
`component` parameter and the node named after it (`-r __node:=amcl -p component:=amcl`).

A thin wrapper round robot_sim.localization_runner: callbacks convert and store the latest
messages; a 5 Hz timer on the node clock (sim time) updates the filter and publishes.

Parameters (fixed once running):
- `component`: amcl | mrpt | aruco (must equal the node's name);
- `map`: the map file (our format or CP3's; default: the shipped building), the same the
  simulator runs;
- `seed`: seed of the filter's random draws;
- `initial_x`, `initial_y`, `initial_theta`: where to start when nothing better is known.

Topics (names from the architectural style, config/architecture/cp3_style.json):
- subscribes the observation (amcl, mrpt: `scan`, sensor_msgs/LaserScan; aruco: `markers`,
  coadapt_msgs/MarkerDetectionArray; sensor-data QoS) and `odom` (nav_msgs/Odometry, state QoS);
- publishes `pose` (geometry_msgs/PoseWithCovarianceStamped, frame `map`, state QoS) at 5 Hz of
  sim time while active; lost, its x and y variances are LOST_VARIANCE_M2;
- subscribes `pose` too, to remember the latest estimate of whichever localization ran, and
  `initialpose` (PoseWithCovarianceStamped, state QoS, as RViz sends it).

Where it starts on activation: the latest `pose` a localization published (its own last one
included), carried forward by the odometry since; else the latest `initialpose`, likewise
carried forward; else the initial_* parameters. An `initialpose` is news: it replaces the
estimates heard before it, and while active it restarts the filter there (as amcl does).
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, replace
from typing import Any

from coadapt_msgs.msg import MarkerDetectionArray
from geometry_msgs.msg import PoseWithCovarianceStamped
from nav_msgs.msg import Odometry
from rclpy.lifecycle import State, TransitionCallbackReturn
from sensor_msgs.msg import LaserScan as LaserScanMsg

from robot_sim.components.managed_component import ManagedComponent
from robot_sim.components.messages import (
    DroppedMessages,
    estimate_message,
    estimate_of,
    markers_of,
    odometry_pose,
    scan_of,
)
from robot_sim.components.parameters import as_number, as_seed, as_text, declare, declare_map
from robot_sim.components.relaying import style_topics
from robot_sim.components.shutdown import shutting_down
from robot_sim.localization_runner import (
    LOCALIZATION_RATE_HZ,
    LOCALIZATIONS,
    START_SPREAD_M,
    START_SPREAD_RAD,
    LocalizationRunner,
    make_localizer,
)
from robot_sim.observations import LaserScan, MarkerObservation, Pose
from robot_sim.pose_covariance import pose_covariance
from robot_sim.pose_fix import PoseFix
from robot_sim.ros_conversions import time_ns
from ros_interfaces import qos
from ros_interfaces.conventions import LOST_VARIANCE_M2
from ros_interfaces.node_main import StartupError, run_node
from world_description.errors import ConfigFileError

DEFAULT_NODE_NAME = "localization"
INITIALPOSE_TOPIC = "initialpose"
WARN_EVERY_S = 5.0  # "no odometry yet" is logged once in this long (wall time)

__all__ = ["LOST_VARIANCE_M2", "LocalizationComponent", "main"]


@dataclass(frozen=True)
class _Known:
    """A pose someone gave (a localization's estimate, an initialpose), with the odometry at the
    time it arrived (None when no odometry had arrived yet) and the spread to start around."""

    pose: Pose
    odom: Pose | None
    spread_m: float = START_SPREAD_M
    spread_rad: float = START_SPREAD_RAD

    def now(self, odom: Pose) -> Pose:
        return self.pose if self.odom is None else PoseFix(self.pose, self.odom).now(odom)


def _spread(variance: float, floor: float) -> float:
    return max(floor, math.sqrt(variance)) if math.isfinite(variance) and variance > 0.0 else floor


class LocalizationComponent(ManagedComponent):
    def __init__(self, **node_options: Any) -> None:
        super().__init__(DEFAULT_NODE_NAME, **node_options)
        component = as_text("component", declare(self, "component", "", "amcl | mrpt | aruco"))
        if component not in LOCALIZATIONS:
            raise StartupError(f"component: unknown localization {component!r} "
                               f"(known: {', '.join(sorted(LOCALIZATIONS))})")
        if component != self.get_name():
            raise StartupError(f"component: {component!r} runs as node {component!r}, not "
                               f"{self.get_name()!r} (start it with -r __node:={component})")
        self.component = component
        world = declare_map(self)
        seed = as_seed("seed", declare(self, "seed", 0, "seed of the filter's random draws"))
        self._initial = Pose(*(as_number(name, declare(self, name, 0.0, f"start {what} when nothing better is known"))
                               for name, what in (("initial_x", "x (m)"), ("initial_y", "y (m)"),
                                                  ("initial_theta", "heading (rad)"))))
        self.runner = LocalizationRunner(make_localizer(component, world, seed))
        self._odom: Pose | None = None
        self._scan: LaserScan | None = None
        self._markers: MarkerObservation | None = None
        self._latest: _Known | None = None  # the latest estimate of any localization
        self._hearing_others = False  # for saying once that it does
        self._initialpose: _Known | None = None
        self._own_last_stamp_ns = -1  # our own estimates come back on `pose`: not news
        self._started = False
        self._timer: Any = None

        topics = self._topics()
        self.pose_topic, observed = topics["pose"], topics["observation"]
        dropped = DroppedMessages(self.get_logger())
        self.create_subscription(Odometry, topics["odom"], dropped.guard(topics["odom"], self._on_odom),
                                 qos.state_qos())
        if self.runner.uses_scans:
            self.create_subscription(LaserScanMsg, observed, dropped.guard(observed, self._on_scan),
                                     qos.sensor_data_qos())
        else:
            self.create_subscription(MarkerDetectionArray, observed, dropped.guard(observed, self._on_markers),
                                     qos.sensor_data_qos())
        self.create_subscription(PoseWithCovarianceStamped, self.pose_topic,
                                 dropped.guard(self.pose_topic, self._on_pose), qos.state_qos())
        self.create_subscription(PoseWithCovarianceStamped, INITIALPOSE_TOPIC,
                                 dropped.guard(INITIALPOSE_TOPIC, self._on_initialpose), qos.state_qos())
        self.publisher: Any = None
        self.start()
        self.get_logger().info(f"{component} on {world.name}: {topics['observation']} + {topics['odom']} -> "
                               f"{self.pose_topic}; inactive until activated")

    def _topics(self) -> dict[str, str]:
        """The style's names for this component's odometry, observation and pose topics."""
        style = style_topics()
        try:
            topics = style.of(self.component)
        except ConfigFileError as exc:
            raise StartupError(str(exc)) from None
        odom = [t for t in topics.subscribes if t in style.external_topics]
        observed = [t for t in topics.subscribes if t not in style.external_topics]
        if len(odom) != 1 or len(observed) != 1 or len(topics.publishes) != 1:
            raise StartupError(f"style: {self.component} must subscribe one sensor topic and the odometry and "
                               f"publish one pose topic, got {topics}")
        return {"odom": odom[0], "observation": observed[0], "pose": topics.publishes[0]}

    # ---- lifecycle ------------------------------------------------------------------------------

    def on_configure(self, state: State) -> TransitionCallbackReturn:
        self.publisher = self.create_lifecycle_publisher(PoseWithCovarianceStamped, self.pose_topic,
                                                         qos.state_qos())
        return super().on_configure(state)

    def on_activate(self, state: State) -> TransitionCallbackReturn:
        self._started = False
        self._timer = self.create_timer(1.0 / LOCALIZATION_RATE_HZ, self._tick)
        return super().on_activate(state)

    def on_deactivate(self, state: State) -> TransitionCallbackReturn:
        self._stop()
        return super().on_deactivate(state)

    def on_cleanup(self, state: State) -> TransitionCallbackReturn:
        if self.publisher is not None:
            self.destroy_lifecycle_publisher(self.publisher)
            self.publisher = None
        return super().on_cleanup(state)

    def on_shutdown(self, state: State) -> TransitionCallbackReturn:
        self._stop()
        return super().on_shutdown(state)

    def say_goodbye(self) -> None:
        with shutting_down(self):
            super().say_goodbye()

    def _stop(self) -> None:
        """Stop updating; remember our last estimate for our next activation."""
        if self._timer is not None:
            self.destroy_timer(self._timer)
            self._timer = None
        fix = self.runner.fix
        if self._started and fix is not None:
            self._latest = _Known(fix.pose, fix.odom)
        self._started = False

    # ---- inputs -----------------------------------------------------------------------------------

    def _on_odom(self, msg: Odometry) -> None:
        first = self._odom is None
        self._odom = odometry_pose(msg)
        if first:
            # poses heard before any odometry are carried forward from here on
            self._latest = self._anchored(self._latest)
            self._initialpose = self._anchored(self._initialpose)
            self.get_logger().info("odometry heard: ready to localize")

    def _anchored(self, known: _Known | None) -> _Known | None:
        return replace(known, odom=self._odom) if known is not None and known.odom is None else known

    def _on_scan(self, msg: LaserScanMsg) -> None:
        self._scan = scan_of(msg)

    def _on_markers(self, msg: MarkerDetectionArray) -> None:
        self._markers = markers_of(msg)

    def _on_pose(self, msg: PoseWithCovarianceStamped) -> None:
        if self.is_active or time_ns(msg.header.stamp) <= self._own_last_stamp_ns:
            return  # ours (while we run, or on its way to us when we stopped)
        pose, _ = estimate_of(msg)
        if not self._hearing_others:
            self._hearing_others = True
            self.get_logger().info(f"hearing estimates on {self.pose_topic}: will start from the latest")
        self._latest = _Known(pose, self._odom)

    def _on_initialpose(self, msg: PoseWithCovarianceStamped) -> None:
        pose, cov = estimate_of(msg)
        given = _Known(pose, self._odom, _spread(max(cov[0], cov[7]), START_SPREAD_M),
                       _spread(cov[35], START_SPREAD_RAD))
        self._initialpose, self._latest = given, None  # newer than any estimate so far
        self.get_logger().info(f"initialpose ({pose.x:.2f}, {pose.y:.2f}, {pose.theta:.2f})")
        if self.is_active and self._odom is not None:
            self._restart(given, "initialpose")

    # ---- running ----------------------------------------------------------------------------------

    def _now_ns(self) -> int:
        return int(self.get_clock().now().nanoseconds)

    def _restart(self, known: _Known, source: str) -> None:
        assert self._odom is not None
        pose = known.now(self._odom)
        self.runner.start(pose, self._odom, self._now_ns() / 1e9, known.spread_m, known.spread_rad)
        self._started = True
        self.get_logger().info(f"started from {source} at ({pose.x:.2f}, {pose.y:.2f}, {pose.theta:.2f})")

    def _tick(self) -> None:
        if self._odom is None:
            self.get_logger().warning("no odometry yet: not localizing", throttle_duration_sec=WARN_EVERY_S)
            return
        if not self._started:
            if self._latest is not None:
                self._restart(self._latest, "the latest estimate")
            elif self._initialpose is not None:
                self._restart(self._initialpose, "initialpose")
            else:
                self._restart(_Known(self._initial, None), "the initial_* parameters")
        now_ns = self._now_ns()
        estimate = self.runner.update(now_ns / 1e9, self._odom, scan=self._scan, markers=self._markers)
        if self.publisher is not None:
            self._own_last_stamp_ns = now_ns
            self.publisher.publish(estimate_message(estimate.pose, pose_covariance(estimate.covariance, estimate.lost),
                                                    now_ns))


def main(argv: list[str] | None = None) -> int:
    return run_node(LocalizationComponent, argv)


if __name__ == "__main__":
    sys.exit(main())
