"""robot_sim as an rclpy node: a thin wrapper that steps the pure simulation faster than real
time and publishes its readings. Conversions are in robot_sim.ros_conversions, parameter rules
in robot_sim.ros_parameters, QoS profiles in ros_interfaces.qos; the README's "The simulator as a
ROS 2 node" lists the topics, frames, QoS and parameters.

What runs follows the components themselves, as hardware follows its drivers: a device senses
(and every component draws its enabled power) only while the component is active and alive, as
robot_sim.component_states judges it from `<component>/transition_event` and `heartbeat`.

Topic and service names are relative (so `-r __ns:=/robot1` namespaces a robot), except /clock,
/tf and /tf_static, which are global as ROS tools expect them.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path
from typing import Any

import rclpy
from builtin_interfaces.msg import Time
from coadapt_msgs.msg import Collision as CollisionMsg
from coadapt_msgs.msg import Heartbeat, LightingStatus, MarkerDetectionArray, Perturbation, PerturbationEvent
from coadapt_msgs.srv import InjectPerturbation
from geometry_msgs.msg import PoseStamped, Twist
from lifecycle_msgs.msg import TransitionEvent
from nav_msgs.msg import Odometry as OdometryMsg
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, ParameterType, SetParametersResult
from rclpy.exceptions import InvalidParameterTypeException, ParameterException
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import BatteryState, LaserScan
from tf2_msgs.msg import TFMessage

from robot_sim.component_states import ComponentStates
from robot_sim.devices import DEVICE_TOPICS
from robot_sim.lighting import dark_edges
from robot_sim.mission import start_pose
from robot_sim.observations import Pose
from robot_sim.perturbations import PerturbationError, apply_perturbation
from robot_sim.ros_conversions import (
    SENSOR_MOUNTS,
    Frames,
    battery_message,
    collision_message,
    lighting_message,
    markers_message,
    odom_transform,
    odometry_message,
    pose_message,
    scan_message,
    sensor_transforms,
    time_msg,
)
from robot_sim.ros_covariance import OdometryCovariance
from robot_sim.ros_parameters import FULL_BATTERY, ParameterKind, ParameterSpec, parameter_problem, parameter_specs
from robot_sim.simulation import Simulation
from ros_interfaces import qos as ros_qos
from ros_interfaces.heartbeat import HeartbeatPublisher, heartbeat_topic
from ros_interfaces.node_main import ros_environment_defaults
from world_description import MapError, load_map
from world_description.power import load_power_figures
from world_description.resources import default_map_path

TIMER_PERIOD_S = 0.01
# /clock, odometry, tf and ground truth every this much sim time (10 Hz), not every physics step:
# every node of the stack takes /clock, and at 5x real time 20 Hz would be 100 messages a wall
# second to each of them.
STATE_PERIOD_NS = 100_000_000
MAX_STEPS_PER_TICK = 40
BATTERY_PERIOD_NS = 1_000_000_000
LIGHTS_PERIOD_NS = 1_000_000_000
PERTURBATION_FRAMES = ("", "map")  # x, y of a perturbation are map coordinates
HANDLED_BY = "robot_sim"
# rcl_lifecycle publishes ~/transition_event with rcl's default publisher options (measured: reliable,
# volatile, keep the last 10): a subscriber asking for the same matches it.
TRANSITION_EVENT_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.RELIABLE,
                                  durability=DurabilityPolicy.VOLATILE)

_TYPES = {ParameterKind.STRING: ParameterType.PARAMETER_STRING, ParameterKind.INTEGER: ParameterType.PARAMETER_INTEGER,
          ParameterKind.DOUBLE: ParameterType.PARAMETER_DOUBLE, ParameterKind.BOOL: ParameterType.PARAMETER_BOOL}


class ParameterError(ValueError):
    """A parameter value the node cannot run with (reported as one line, exit 2)."""


def _descriptor(spec: ParameterSpec) -> ParameterDescriptor:
    descriptor = ParameterDescriptor(name=spec.name, type=_TYPES[spec.kind], description=spec.description,
                                     read_only=spec.read_only)
    if spec.kind is ParameterKind.DOUBLE and spec.low is not None and spec.high is not None:
        descriptor.floating_point_range = [FloatingPointRange(from_value=float(spec.low), to_value=float(spec.high))]
    if spec.kind is ParameterKind.INTEGER and spec.low is not None and spec.high is not None:
        descriptor.integer_range = [IntegerRange(from_value=int(spec.low), to_value=int(spec.high), step=1)]
    return descriptor


class SimulatorNode(Node):  # type: ignore[misc]  # rclpy is untyped here
    def __init__(self, **node_options: Any) -> None:
        super().__init__("robot_sim", **node_options)
        power = load_power_figures()
        self.specs = {s.name: s for s in parameter_specs(power.battery_capacity_mwh)}
        values = self._declare_parameters()
        self.frames = Frames(prefix=values["frame_prefix"])
        world = load_map(Path(values["map"]))
        start_name = values["start_waypoint"] or next(iter(world.waypoints))
        if start_name not in world.waypoints:
            raise ParameterError(f"start_waypoint: unknown waypoint {start_name!r} in map {world.name!r}")
        neighbours = [e.b if e.a == start_name else e.a for e in world.edges if start_name in (e.a, e.b)]
        start = start_pose(world, [start_name, neighbours[0]]) if neighbours else Pose(
            world.waypoints[start_name].position.x, world.waypoints[start_name].position.y, 0.0)
        battery = values["battery_mwh"]
        self.sim = Simulation(world, start, seed=values["seed"], power=power,
                              battery_mwh=None if battery == FULL_BATTERY else battery)
        self.rtf = values["real_time_factor"]
        self.perturbations_enabled = values["perturbations_enabled"]
        robot = self.sim.params.robot
        self.covariance = OdometryCovariance(robot.odometry_alphas, robot.odometry_turn_scale_std,
                                             robot.odometry_curvature_bias_std)
        self.add_on_set_parameters_callback(self._on_parameters)

        self.clock_pub = self.create_publisher(Clock, "/clock", ros_qos.clock_qos())
        self.tf_pub = self.create_publisher(TFMessage, "/tf", ros_qos.tf_qos())
        self.tf_static_pub = self.create_publisher(TFMessage, "/tf_static", ros_qos.tf_static_qos())
        self.odom_pub = self.create_publisher(OdometryMsg, "odom", ros_qos.state_qos())
        self.battery_pub = self.create_publisher(BatteryState, "battery_state", ros_qos.state_qos())
        self.truth_pub = self.create_publisher(PoseStamped, "ground_truth/pose", ros_qos.sensor_data_qos())
        self.lidar_pub = self.create_publisher(LaserScan, DEVICE_TOPICS["lidar"], ros_qos.sensor_data_qos())
        self.kinect_pub = self.create_publisher(LaserScan, DEVICE_TOPICS["kinect"], ros_qos.sensor_data_qos())
        self.camera_pub = self.create_publisher(MarkerDetectionArray, DEVICE_TOPICS["camera"],
                                                ros_qos.sensor_data_qos())
        self.collision_pub = self.create_publisher(CollisionMsg, "collisions", ros_qos.event_qos())
        self.lights_pub = self.create_publisher(LightingStatus, "building/lights", ros_qos.latched_qos())
        self.events_pub = self.create_publisher(PerturbationEvent, "perturbation_events", ros_qos.event_qos())
        self.create_subscription(Twist, "cmd_vel", self._on_cmd_vel, ros_qos.command_qos())
        if self.perturbations_enabled:
            self.create_subscription(Perturbation, "perturbation", self._on_perturbation, ros_qos.command_qos())
        self.create_service(InjectPerturbation, "inject_perturbation", self._on_inject)
        self.tf_static_pub.publish(sensor_transforms(SENSOR_MOUNTS, self.sim.time_ns, self.frames))

        self.components = ComponentStates(self.sim.components)
        namespace = self.get_namespace().rstrip("/")
        self._component_of_node = {f"{namespace}/{name}": name for name in self.components.names}
        for name in self.components.names:
            self.create_subscription(TransitionEvent, f"{name}/transition_event", self._on_transition(name),
                                     TRANSITION_EVENT_QOS)
            self.create_subscription(Heartbeat, heartbeat_topic(name), self._on_heartbeat, ros_qos.heartbeat_qos())
        self.heartbeat = HeartbeatPublisher(self)

        self._published: dict[str, float] = {}
        self._collisions_sent = 0
        self._next_battery_ns = 0
        self._next_state_ns = 0
        self._next_lights_ns = 0
        self._wall_start = time.monotonic()
        self._sim_start = self.sim.time_s
        self.create_timer(TIMER_PERIOD_S, self._tick)
        self.get_logger().info(
            f"simulating {world.name} from {start_name} at {self.rtf:g}x real time; following the components "
            f"{', '.join(self.components.names)}")

    # ---- parameters, commands, perturbations ------------------------------------------------

    def _declare_parameters(self) -> dict[str, Any]:
        """Declare every parameter with its descriptor and check the initial values by the same
        rules as run-time changes; the values, or ParameterError naming the first bad one."""
        defaults: dict[str, Any] = {"map": str(default_map_path()), "seed": 0, "real_time_factor": 10.0,
                                    "start_waypoint": "", "battery_mwh": FULL_BATTERY,
                                    "perturbations_enabled": False, "frame_prefix": ""}
        values: dict[str, Any] = {}
        for name, spec in self.specs.items():
            try:
                value = self.declare_parameter(name, defaults[name], _descriptor(spec)).value
            except InvalidParameterTypeException:
                raise ParameterError(self._type_problem(spec)) from None
            except ParameterException:  # out of the descriptor's range: say it our way
                given = self._override(name)
                problem = parameter_problem(spec, given) if given is not None else None
                raise ParameterError(problem or f"{name}: value not accepted") from None
            if spec.kind is ParameterKind.DOUBLE and isinstance(value, int) and not isinstance(value, bool):
                value = float(value)
            problem = parameter_problem(spec, value)
            if problem is not None:
                raise ParameterError(problem)
            values[name] = value
        return values

    def _override(self, name: str) -> Any:
        """The value given for `name` on the command line or in a params file, if any."""
        override = getattr(self, "_parameter_overrides", {}).get(name)  # rclpy keeps them here
        return None if override is None else override.value

    def _type_problem(self, spec: ParameterSpec) -> str:
        given = self._override(spec.name)
        hint = " (write it with a decimal point, e.g. 10.0)" if spec.kind is ParameterKind.DOUBLE else ""
        return f"{spec.name}: must be {spec.kind.value}{hint}, got {given!r}"

    def _on_parameters(self, parameters: list[Parameter]) -> SetParametersResult:
        for p in parameters:
            spec = self.specs.get(p.name)
            if spec is None:
                continue  # use_sim_time and the like are rclpy's
            problem = parameter_problem(spec, p.value)
            if problem is not None:
                return SetParametersResult(successful=False, reason=problem)
        for p in parameters:
            if p.name == "real_time_factor":
                self.rtf = float(p.value)
                self._wall_start, self._sim_start = time.monotonic(), self.sim.time_s
        return SetParametersResult(successful=True)

    def _on_cmd_vel(self, msg: Twist) -> None:
        v, w = msg.linear.x, msg.angular.z
        if not (math.isfinite(v) and math.isfinite(w)):
            self.get_logger().warning(f"rejected cmd_vel with non-finite velocity ({v}, {w})")
            return
        self.sim.command(v, w)

    def _perturb(self, msg: Perturbation) -> tuple[bool, str]:
        if not self.perturbations_enabled:
            return False, "perturbations are disabled (set perturbations_enabled to true to test)"
        if msg.header.frame_id not in PERTURBATION_FRAMES:
            return False, f"header.frame_id: must be 'map' (or empty), got {msg.header.frame_id!r}"
        try:
            done = apply_perturbation(self.sim, msg.kind, msg.target, msg.x, msg.y, msg.value)
        except PerturbationError as exc:
            return False, str(exc)
        self.get_logger().info(f"perturbation at t={self.sim.time_s:.2f} s: {done}")
        if msg.kind in (Perturbation.LIGHTS_OFF, Perturbation.LIGHTS_ON):
            self._publish_lights()
        return True, done

    def _answer(self, msg: Perturbation) -> tuple[bool, str]:
        """Apply or reject one perturbation, log a rejection, and say so on perturbation_events
        (except for node_kill, which the runner answers for)."""
        accepted, message = self._perturb(msg)
        if not accepted:
            self.get_logger().warning(f"rejected perturbation {msg.kind!r}: {message}")
        if msg.kind == Perturbation.NODE_KILL:
            return accepted, message
        event = PerturbationEvent(perturbation=msg, accepted=accepted, message=message, handled_by=HANDLED_BY)
        event.header.stamp = time_msg(self.sim.time_ns)
        self.events_pub.publish(event)
        return accepted, message

    def _on_perturbation(self, msg: Perturbation) -> None:
        if msg.kind == Perturbation.NODE_KILL:
            return  # the runner's: it answers for it
        self._answer(msg)

    def _on_inject(self, request: Any, response: Any) -> Any:
        response.accepted, response.message = self._answer(request.perturbation)
        response.applied_at = time_msg(self.sim.time_ns) if response.accepted else Time()
        return response

    # ---- the components' states -----------------------------------------------------------------

    def _on_transition(self, component: str) -> Any:
        def callback(msg: TransitionEvent) -> None:
            self.components.transition(component, msg.goal_state.label, time.time())
        return callback

    def _on_heartbeat(self, msg: Heartbeat) -> None:
        component = self._component_of_node.get(msg.node)
        if component is not None:
            sent = msg.wall_stamp.sec + msg.wall_stamp.nanosec * 1e-9
            self.components.beat(component, msg.instance_id, msg.state_label, msg.dying, sent, time.time())

    def _follow_components(self) -> None:
        enabled = self.components.enabled(time.time())
        if enabled != self.sim.enabled:
            self.sim.set_enabled(enabled)
            self.get_logger().info(f"t={self.sim.time_s:.2f} s: running {', '.join(sorted(enabled)) or 'nothing'}")

    def say_goodbye(self) -> None:
        """The dying beats of a clean stop. rclpy's signal thread shuts the context down on
        SIGINT and may overtake us between the check and the beats: then they cannot be sent,
        and the monitors' beat timeout tells instead."""
        try:
            self.heartbeat.say_goodbye()
        except RuntimeError:  # rclpy's RCLError: "publisher's context is invalid"
            if self.context.ok():
                raise

    # ---- stepping and publishing --------------------------------------------------------------

    def _tick(self) -> None:
        if self.rtf > 0:
            target = self._sim_start + self.rtf * (time.monotonic() - self._wall_start)
            steps = min(MAX_STEPS_PER_TICK, int((target - self.sim.time_s) / self.sim.params.dt_s))
        else:
            steps = MAX_STEPS_PER_TICK
        self._follow_components()
        for _ in range(max(0, steps)):
            if not self.context.ok():
                return  # shutting down (SIGINT/SIGTERM): publishers are gone
            self.sim.step()
            try:
                self._publish()
            except Exception:
                if self.context.ok():
                    raise
                return

    def _publish(self) -> None:
        sim, frames = self.sim, self.frames
        now = sim.time_ns
        odom = sim.robot.odometry()
        dt = sim.params.dt_s
        self.covariance.advance(odom.v * dt, odom.omega * dt, odom.pose.theta, dt)
        if now >= self._next_state_ns:
            self._next_state_ns = now + STATE_PERIOD_NS
            self.clock_pub.publish(Clock(clock=time_msg(now)))
            self.odom_pub.publish(odometry_message(odom, now, frames, self.covariance.pose_covariance(),
                                                   self.covariance.twist_covariance()))
            self.tf_pub.publish(odom_transform(odom, now, frames))
            self.truth_pub.publish(pose_message(sim.robot.pose, now, frames.map))
        readings, params = sim.readings, sim.params
        for name, reading, pub, rate in (("lidar", readings.lidar, self.lidar_pub, params.lidar.rate_hz),
                                         ("kinect", readings.kinect, self.kinect_pub, params.kinect.rate_hz)):
            if reading is not None and self._published.get(name) != reading.stamp_s:
                self._published[name] = reading.stamp_s
                pub.publish(scan_message(reading, frames.sensor(name), rate))
        if readings.markers is not None and self._published.get("camera") != readings.markers.stamp_s:
            self._published["camera"] = readings.markers.stamp_s
            self.camera_pub.publish(markers_message(readings.markers, frames.sensor("camera")))
        while self._collisions_sent < len(sim.collisions):
            self.collision_pub.publish(collision_message(sim.collisions[self._collisions_sent], frames.map))
            self._collisions_sent += 1
        if now >= self._next_battery_ns:
            self._next_battery_ns = now + BATTERY_PERIOD_NS
            battery = sim.battery
            self.battery_pub.publish(battery_message(battery.charge_mwh, battery.figures.battery_capacity_mwh, now))
        if now >= self._next_lights_ns:
            self._publish_lights()

    def _publish_lights(self) -> None:
        """The building's light feed: at once when it changes, and once a second of sim time."""
        now = self.sim.time_ns
        self._next_lights_ns = now + LIGHTS_PERIOD_NS
        off = self.sim.world.lighting.off()
        self.lights_pub.publish(lighting_message(off, dark_edges(self.sim.world.map, off), now, self.frames.map))


def main(argv: list[str] | None = None) -> int:
    ros_environment_defaults()  # DDS stays on this machine
    rclpy.init(args=argv if argv is not None else sys.argv)
    node: SimulatorNode | None = None
    try:
        node = SimulatorNode()
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (MapError, ValueError) as exc:
        print(f"robot_sim: error: {exc}", file=sys.stderr)
        return 2
    finally:
        if node is not None:
            if rclpy.ok():
                node.say_goodbye()
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
