"""The managed robot's hardware side over DDS, every part its own process: the simulator and
the driver and relay components. A device senses and draws its power only while its driver
is active and alive; a failed device takes its driver offline; perturbations are answered on
perturbation_events; the building's light feed reports dark edges; and the running graph's
topics are the architectural style's."""

from __future__ import annotations

import functools
import importlib.util
import threading
import time
from collections.abc import Callable
from typing import Any

import pytest
from coadapt_msgs.msg import LightingStatus, Perturbation, PerturbationEvent
from rclpy.context import Context
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import BatteryState

from coadapt.graph_spec import COMPONENT_MODULES
from robot_sim.components.relaying import MESSAGE_TYPES
from robot_sim.devices import DEVICE_TOPICS
from robot_sim.lighting import dark_edges
from robot_sim.mission import lights_on_edges
from robot_sim.params import CameraParams
from robot_sim.ros_conversions import NOMINAL_VOLTAGE_V, time_ns
from ros_interfaces import qos as ros_qos
from tests.integration.robot_parts import Lifecycle, start_component, start_sim
from tests.integration.ros_env import RosTest, Spinner, wait_until
from world_description import load_map
from world_description.architecture_topics import load_architecture_topics
from world_description.power import load_power_figures
from world_description.resources import default_map_path

TIMEOUT_S = 30.0
RTF = "4.0"
POWER = load_power_figures()
STYLE = load_architecture_topics()
WINDOW_S = 4.0  # simulated seconds a drain rate is measured over
LATE_MARGIN_S = 1.0  # simulated seconds a message stamped before a switch-off may seem to follow it


class Recorder:
    """Messages of one topic with their receipt time (wall, monotonic), filled by the spinner."""

    def __init__(self, node: Any, kind: Any, topic: str, qos: Any) -> None:
        self.items: list[tuple[float, Any]] = []
        self.lock = threading.Lock()
        node.create_subscription(kind, topic, self._store, qos)

    def _store(self, msg: Any) -> None:
        with self.lock:
            self.items.append((time.monotonic(), msg))

    def messages(self) -> list[Any]:
        with self.lock:
            return [msg for _, msg in self.items]

    def received(self) -> list[float]:
        with self.lock:
            return [at for at, _ in self.items]

    def count(self) -> int:
        with self.lock:
            return len(self.items)

    def last(self) -> Any:
        with self.lock:
            return self.items[-1][1]


def stamp_s(msg: Any) -> float:
    return time_ns(msg.clock if isinstance(msg, Clock) else msg.header.stamp) / 1e9


class Robot:
    """The test's view of the robot: clock, battery, and whatever topics a test records."""

    def __init__(self, node: Any) -> None:
        self.node = node
        self.clock = Recorder(node, Clock, "/clock", ros_qos.clock_qos())
        self.battery = Recorder(node, BatteryState, "/battery_state", ros_qos.state_qos())

    def now(self) -> float:
        return stamp_s(self.clock.last()) if self.clock.count() else 0.0

    def wait_sim(self, seconds: float) -> float:
        """Wait until `seconds` of simulated time have passed; the time then."""
        until = self.now() + seconds
        assert wait_until(lambda: self.now() >= until, TIMEOUT_S), "the simulation stopped"
        return self.now()

    def drain_mwh_per_h(self, after_s: float) -> float:
        """The battery's drain over WINDOW_S of simulated time from the first reading after `after_s`."""
        def window() -> tuple[Any, Any] | None:
            readings = [m for m in self.battery.messages() if stamp_s(m) >= after_s]
            later = [m for m in readings if readings and stamp_s(m) >= stamp_s(readings[0]) + WINDOW_S]
            return (readings[0], later[0]) if later else None

        assert wait_until(lambda: window() is not None, TIMEOUT_S), "no battery readings"
        first, second = window()  # type: ignore[misc]
        used_mwh = float(first.charge - second.charge) * NOMINAL_VOLTAGE_V * 1000.0
        return used_mwh / (stamp_s(second) - stamp_s(first)) * 3600.0


def expected_drain(enabled: set[str]) -> float:
    return POWER.draw_mwh_per_h(enabled, 0.0)


def output_of(chain: tuple[str, ...]) -> str:
    (topic,) = STYLE.of(chain[-1]).publishes
    return topic


@pytest.mark.parametrize("chain", [("lidar",), ("camera",), ("kinect", "laserscan_nodelet")],
                         ids=lambda chain: "-".join(chain))
def test_a_device_senses_and_draws_only_while_its_components_are_active(
        ros: RosTest, rclpy_context: Context, spinner: Spinner, chain: tuple[str, ...]) -> None:
    import rclpy

    node = spinner.add_node(rclpy.create_node("coadapt_test_probe", context=rclpy_context))
    robot = Robot(node)
    topic = output_of(chain)
    output = Recorder(node, MESSAGE_TYPES[topic], f"/{topic}", ros_qos.sensor_data_qos())
    device = Recorder(node, MESSAGE_TYPES[topic], f"/{DEVICE_TOPICS[chain[0]]}", ros_qos.sensor_data_qos())
    sim = start_sim(ros, rtf=RTF)
    processes = [start_component(ros, component) for component in chain]
    lifecycles = [Lifecycle(node, component) for component in chain]
    assert all(lc.wait_ready() for lc in lifecycles), ros.logs()
    assert wait_until(lambda: all(lc.state() == "inactive" for lc in lifecycles), TIMEOUT_S), ros.logs()
    assert wait_until(lambda: robot.now() > 0.0, TIMEOUT_S), ros.logs()

    # inactive: the device is off and draws its standby power only
    idle = robot.drain_mwh_per_h(after_s=robot.now())
    assert idle == pytest.approx(expected_drain(set()), rel=0.1)
    assert (output.count(), device.count()) == (0, 0), "nothing while the components are inactive"

    for lc in lifecycles:  # producers first, as the executor enables them
        assert lc.transition("activate"), ros.logs()
    assert wait_until(lambda: output.count() >= 5, TIMEOUT_S), ros.logs()
    assert all(lc.state() == "active" for lc in lifecycles)
    on = robot.drain_mwh_per_h(after_s=stamp_s(output.messages()[0]) + 0.5)
    assert on == pytest.approx(expected_drain(set(chain)), rel=0.1), (idle, on)
    assert on > idle

    for lc in reversed(lifecycles):
        assert lc.transition("deactivate"), ros.logs()
    off_at = robot.now()
    # what was stamped before the deactivation may still be on its way, and the test's own view
    # of the clock lags on a loaded machine: a second of margin, four of watching
    robot.wait_sim(4.0)
    late = [stamp_s(m) for m in output.messages() + device.messages() if stamp_s(m) > off_at + LATE_MARGIN_S]
    assert not late, f"output after the deactivation at {off_at:.2f} s: {late}"
    assert robot.drain_mwh_per_h(after_s=off_at + LATE_MARGIN_S) == pytest.approx(idle, rel=0.1)
    for child in [*reversed(processes), sim]:
        assert ros.stop(child) == 0, ros.logs()


def test_the_headlamp_lights_the_camera_while_active(ros: RosTest, rclpy_context: Context,
                                                     spinner: Spinner) -> None:
    """The headlamp has no topics: its lifecycle state switches the lamp (the lux at the lens)
    and its power."""
    import rclpy

    node = spinner.add_node(rclpy.create_node("coadapt_test_probe", context=rclpy_context))
    robot = Robot(node)
    images = Recorder(node, MESSAGE_TYPES["image"], "/image", ros_qos.sensor_data_qos())
    start_sim(ros, rtf=RTF)
    camera, headlamp = Lifecycle(node, "camera"), Lifecycle(node, "headlamp")
    for component in ("camera", "headlamp"):
        start_component(ros, component)
    assert camera.wait_ready() and headlamp.wait_ready(), ros.logs()
    assert wait_until(lambda: robot.now() > 0.0, TIMEOUT_S), ros.logs()
    assert camera.transition("activate"), ros.logs()
    assert wait_until(lambda: images.count() >= 3, TIMEOUT_S), ros.logs()
    dark_lux = images.last().illuminance_lux
    assert headlamp.transition("activate"), ros.logs()
    lamp = CameraParams().headlamp_lux
    assert wait_until(lambda: images.last().illuminance_lux == pytest.approx(dark_lux + lamp), TIMEOUT_S)
    lit_at = stamp_s(images.last())
    assert robot.drain_mwh_per_h(after_s=lit_at) == pytest.approx(expected_drain({"camera", "headlamp"}), rel=0.1)
    assert headlamp.transition("deactivate"), ros.logs()
    assert wait_until(lambda: images.last().illuminance_lux == pytest.approx(dark_lux), TIMEOUT_S)


def test_a_simulator_started_after_its_components_learns_their_states(
        ros: RosTest, rclpy_context: Context, spinner: Spinner) -> None:
    """No transition event reaches a simulator that was not there: the beats' state tells it."""
    import rclpy

    node = spinner.add_node(rclpy.create_node("coadapt_test_probe", context=rclpy_context))
    robot = Robot(node)
    scans = Recorder(node, MESSAGE_TYPES["scan"], "/scan", ros_qos.sensor_data_qos())
    start_component(ros, "lidar")
    lifecycle = Lifecycle(node, "lidar")
    assert lifecycle.wait_ready(), ros.logs()
    assert lifecycle.transition("activate"), ros.logs()
    start_sim(ros, rtf=RTF)
    assert wait_until(lambda: scans.count() >= 5, TIMEOUT_S), ros.logs()
    assert lifecycle.state() == "active", "the driver waited for its device rather than give it up"
    assert robot.drain_mwh_per_h(after_s=stamp_s(scans.last())) == pytest.approx(expected_drain({"lidar"}), rel=0.1)


def test_a_killed_driver_turns_its_device_off(ros: RosTest, rclpy_context: Context, spinner: Spinner) -> None:
    """SIGKILL sends no goodbye: the simulator notices the missing heartbeats (1 s) and stops the
    device's output and its power."""
    import rclpy

    node = spinner.add_node(rclpy.create_node("coadapt_test_probe", context=rclpy_context))
    robot = Robot(node)
    device = Recorder(node, MESSAGE_TYPES["scan"], f"/{DEVICE_TOPICS['lidar']}", ros_qos.sensor_data_qos())
    start_sim(ros, rtf=RTF)
    lidar = start_component(ros, "lidar")
    lifecycle = Lifecycle(node, "lidar")
    assert lifecycle.wait_ready(), ros.logs()
    assert wait_until(lambda: robot.now() > 0.0, TIMEOUT_S), ros.logs()
    assert lifecycle.transition("activate"), ros.logs()
    assert wait_until(lambda: device.count() >= 5, TIMEOUT_S), ros.logs()

    killed_at = time.monotonic()
    assert ros.kill(lidar) < 0
    assert wait_until(lambda: time.monotonic() - max(device.received()[-1], killed_at) > 1.0, TIMEOUT_S)
    assert device.received()[-1] - killed_at <= 1.5, "the device went on after its driver died"
    stopped_at = stamp_s(device.last())
    assert robot.drain_mwh_per_h(after_s=stopped_at + 0.5) == pytest.approx(expected_drain(set()), rel=0.1)


def test_a_driver_shut_down_from_active_relays_nothing(ros: RosTest, rclpy_context: Context,
                                                       spinner: Spinner) -> None:
    """rclpy leaves a lifecycle publisher enabled when its node shuts down from `active` (as
    go_offline does): the relay must not go on relaying."""
    import rclpy
    from rclpy.parameter import Parameter

    from robot_sim.components.drivers import Driver

    node = spinner.add_node(rclpy.create_node("coadapt_test_probe", context=rclpy_context))
    spinner.add_node(Driver("lidar", context=rclpy_context,
                            parameter_overrides=[Parameter("component", value="lidar")]))
    device = node.create_publisher(MESSAGE_TYPES["scan"], f"/{DEVICE_TOPICS['lidar']}", ros_qos.sensor_data_qos())
    scans = Recorder(node, MESSAGE_TYPES["scan"], "/scan", ros_qos.sensor_data_qos())
    lifecycle = Lifecycle(node, "lidar")
    assert lifecycle.wait_ready()
    assert lifecycle.transition("activate")

    def relayed(label: str) -> Callable[[], bool]:
        """Publish a reading marked `label` on the device; whether one so marked came out."""
        def publish_and_look() -> bool:
            reading = MESSAGE_TYPES["scan"]()
            reading.header.frame_id = label
            device.publish(reading)
            return any(m.header.frame_id == label for m in scans.messages())
        return publish_and_look

    assert wait_until(relayed("before"), TIMEOUT_S)
    assert lifecycle.transition("shutdown") and lifecycle.state() == "finalized"
    assert not wait_until(relayed("after"), 1.0), "relayed after the shutdown"


def _lit_edge() -> tuple[str, str]:
    """An edge of the shipped building with lights, lit at the start."""
    building = load_map(default_map_path())
    dark = set(dark_edges(building, {light.id for light in building.lights if not light.on}))
    return next((e.a, e.b) for e in building.edges if lights_on_edges(building, [(e.a, e.b)]) and e not in dark)


def test_perturbations_are_answered_and_a_failed_sensor_takes_its_driver_offline(
        ros: RosTest, rclpy_context: Context, spinner: Spinner) -> None:
    import rclpy

    node = spinner.add_node(rclpy.create_node("coadapt_test_probe", context=rclpy_context))
    robot = Robot(node)
    events = Recorder(node, PerturbationEvent, "/perturbation_events", ros_qos.event_qos())
    lights = Recorder(node, LightingStatus, "/building/lights", ros_qos.latched_qos())
    scans = Recorder(node, MESSAGE_TYPES["scan"], "/scan", ros_qos.sensor_data_qos())
    perturb = node.create_publisher(Perturbation, "/perturbation", ros_qos.command_qos())
    sim = start_sim(ros, rtf=RTF)
    start_component(ros, "lidar")
    lifecycle = Lifecycle(node, "lidar")
    assert lifecycle.wait_ready(), ros.logs()
    assert wait_until(lambda: perturb.get_subscription_count() > 0 and lights.count() > 0, TIMEOUT_S), ros.logs()
    assert lifecycle.transition("activate"), ros.logs()
    assert wait_until(lambda: scans.count() >= 3, TIMEOUT_S), ros.logs()

    # node_kill is the runner's: no answer from the simulator; a malformed one is rejected by name
    perturb.publish(Perturbation(kind=Perturbation.NODE_KILL, target="lidar"))
    perturb.publish(Perturbation(kind=Perturbation.LIGHTS_OFF, target="w11|nowhere"))
    assert wait_until(lambda: events.count() >= 1, TIMEOUT_S), ros.logs()
    rejected = events.messages()[0]
    assert rejected.perturbation.kind == Perturbation.LIGHTS_OFF, "the node_kill was answered"
    assert not rejected.accepted and rejected.handled_by == "robot_sim"
    assert "target: no edge 'w11|nowhere'" in rejected.message
    robot.wait_sim(1.0)
    assert sim.alive()

    # lights off on an edge: the building's feed reports it dark, to late subscribers too
    a, b = _lit_edge()
    perturb.publish(Perturbation(kind=Perturbation.LIGHTS_OFF, target=f"{a}|{b}"))

    def dark(feed: Recorder) -> Callable[[], bool]:
        return lambda: feed.count() > 0 and {(e.a, e.b) for e in feed.last().dark_edges} & {(a, b), (b, a)} != set()

    assert wait_until(dark(lights), TIMEOUT_S), ros.logs()
    assert set(lights_on_edges(load_map(default_map_path()), [(a, b)])) <= set(lights.last().lights_off)
    late = Recorder(node, LightingStatus, "/building/lights", ros_qos.latched_qos())
    assert wait_until(dark(late), TIMEOUT_S), "the feed is latched"

    # a failed lidar: accepted, the device goes silent, its driver gives up (finalized)
    perturb.publish(Perturbation(kind=Perturbation.SENSOR_FAIL, target="lidar"))
    assert wait_until(lambda: events.count() >= 3, TIMEOUT_S), ros.logs()
    lights_event, failed = events.messages()[1:3]
    assert lights_event.accepted and f"of edge {a}|{b} off" in lights_event.message
    assert failed.accepted and failed.perturbation.target == "lidar", failed.message
    assert wait_until(lambda: lifecycle.state() == "finalized", TIMEOUT_S), ros.logs()
    assert events.count() == 3, [e.message for e in events.messages()]
    assert sim.alive()


def _existing_components() -> list[str]:
    """The style's components whose process module exists (others join as they are written)."""
    return [c for c in STYLE.components
            if c in COMPONENT_MODULES and importlib.util.find_spec(COMPONENT_MODULES[c]) is not None]


def test_the_running_graph_is_the_styles(ros: RosTest, rclpy_context: Context, spinner: Spinner) -> None:
    """Each component node publishes and subscribes exactly the style's topics (among all the
    topics the style names; heartbeats, lifecycle events and device inputs are not the style's).
    A localization also hears its own output topic, `pose`, to start where the last one left off:
    that is a handover, not a data flow of the architecture, so a component's own outputs are not
    counted among its inputs."""
    import rclpy
    from rclpy.node import NodeNameNonExistentError

    node = spinner.add_node(rclpy.create_node("coadapt_test_probe", context=rclpy_context))
    components = _existing_components()
    assert {"lidar", "kinect", "camera", "headlamp", "laserscan_nodelet", "marker_recognizer"} <= set(components)
    for component in components:
        start_component(ros, component)
    style_topics = {f"/{t}" for t in STYLE.topics}

    def endpoints(component: str) -> tuple[set[str], set[str]]:
        try:
            publishes = node.get_publisher_names_and_types_by_node(component, "/")
            subscribes = node.get_subscriber_names_and_types_by_node(component, "/")
        except NodeNameNonExistentError:  # not discovered yet
            return set(), set()
        return {name for name, _ in publishes}, {name for name, _ in subscribes}

    def graph(component: str) -> tuple[set[str], set[str]]:
        publishes, subscribes = endpoints(component)
        return publishes & style_topics, (subscribes - publishes) & style_topics

    def expected(component: str) -> tuple[set[str], set[str]]:
        spec = STYLE.of(component)
        return {f"/{t}" for t in spec.publishes}, {f"/{t}" for t in spec.subscribes}

    def discovered(component: str) -> bool:
        """Its own endpoints are known, so a missing or extra style topic would show."""
        publishes, _ = endpoints(component)
        return {f"/{component}/heartbeat", f"/{component}/transition_event"} <= publishes

    for component in components:
        assert wait_until(functools.partial(discovered, component), TIMEOUT_S), \
            f"{component} never came up\n{ros.logs()}"
        assert wait_until(lambda: graph(component) == expected(component), TIMEOUT_S), (  # noqa: B023 (waited here)
            component, graph(component), expected(component))


@pytest.mark.parametrize(("module", "args", "says"), [
    ("robot_sim.components.drivers", ["-r", "__node:=sonar", "-p", "component:=sonar"],
     "component: must be one of lidar, kinect, camera, headlamp, got 'sonar'"),
    ("robot_sim.components.drivers", ["-r", "__node:=lidar", "-p", "component:=camera"],
     "component: 'camera' but the node is named 'lidar' (start it with -r __node:=camera)"),
    ("robot_sim.components.drivers", ["-r", "__node:=lidar", "-p", "component:=3"],
     "component: must be a string"),
    ("robot_sim.components.relays", ["-r", "__node:=lidar", "-p", "component:=lidar"],
     "component: must be one of laserscan_nodelet, marker_recognizer, got 'lidar'"),
])
def test_a_component_started_as_something_else_exits_2_with_one_line(ros: RosTest, module: str, args: list[str],
                                                                      says: str) -> None:
    child = ros.start(f"{module}:main", name="component", argv=["component", "--ros-args", *args])
    assert wait_until(lambda: not child.alive(), TIMEOUT_S)
    assert child.stop() == 2
    lines = [line for line in child.output().splitlines() if line.strip()]
    assert len(lines) == 1 and ": error: " in lines[0] and says in lines[0], lines
