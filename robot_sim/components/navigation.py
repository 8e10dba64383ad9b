"""The navigation component as a managed lifecycle node: the GoToWaypoint action server that
drives the robot on the estimated pose, a thin wrapper round robot_sim.waypoint_goal.

- Action server `navigate_to_waypoint` (coadapt_msgs/action/GoToWaypoint), one goal at a time:
  a new goal preempts the running one (which ends aborted, outcome `canceled`); cancel requests
  are accepted; a goal while inactive, or to a point that is not one (NaN), is rejected at once.
  Outcomes: arrived | lost | blocked | timeout | canceled (robot_sim.waypoint_goal). Feedback:
  the distance left and what it is doing.
- Subscribes `pose` (geometry_msgs/PoseWithCovarianceStamped, state QoS; a pose whose x/y
  variance says lost is not driven on), `odom` (nav_msgs/Odometry, state QoS; carries the pose
  forward between estimates) and `scan` (sensor_msgs/LaserScan, sensor-data QoS; obstacles).
- Logs "pose: usable" when it has a pose to drive on again, and when it has none any more.
- Publishes `cmd_vel` (geometry_msgs/Twist, command QoS) from a 10 Hz node-clock (sim time)
  timer while active: zero when idle or without a usable pose, and once more on deactivation.
- Parameter `speed` (m/s, 0 < speed <= 1), checked by the set-parameters callback; a change
  applies to the running goal at once.

Threads: run with a MultiThreadedExecutor. The execute callback waits (on wall time, never on
sim time) for the control timer to end its goal, holding one worker; the action server's
callbacks are reentrant and the control timer has its own group, so goals, cancels, /clock and
the timer keep flowing meanwhile.
"""

from __future__ import annotations

import sys
import threading
import time
from dataclasses import dataclass, field
from typing import Any

from coadapt_msgs.action import GoToWaypoint
from geometry_msgs.msg import PoseWithCovarianceStamped, Twist
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import SetParametersResult
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.action.server import ServerGoalHandle
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup, ReentrantCallbackGroup
from rclpy.lifecycle import State, TransitionCallbackReturn
from rclpy.parameter import Parameter
from sensor_msgs.msg import LaserScan as LaserScanMsg

from robot_sim.components.managed_component import ManagedComponent
from robot_sim.components.messages import DroppedMessages, estimate_of, odometry_pose, scan_of
from robot_sim.components.parameters import declare
from robot_sim.components.shutdown import shutting_down
from robot_sim.observations import LaserScan
from robot_sim.pose_covariance import says_lost
from robot_sim.waypoint_goal import EstimateTracker, GoalOutcome, GoalStep, WaypointGoal, speed_problem, target_problem
from ros_interfaces import qos
from ros_interfaces.node_main import StartupError, run_node

NODE_NAME = "navigation"
ACTION_NAME = "navigate_to_waypoint"
POSE_TOPIC, ODOM_TOPIC, SCAN_TOPIC, CMD_VEL_TOPIC = "pose", "odom", "scan", "cmd_vel"
DEFAULT_SPEED_MPS = 0.35  # the style's default configuration runs at 0.35 m/s
CONTROL_PERIOD_S = 0.1
SCAN_STALE_S = 0.5  # an older scan shows where obstacles were, not where they are
WAIT_SLICE_S = 0.1  # the execute callback re-checks shutdown this often (wall time)
EXECUTOR_THREADS = 4  # two execute callbacks (a goal and the one preempting it), timer, the rest


@dataclass
class _Running:
    """The goal being driven, and the event its execute callback waits on."""

    handle: ServerGoalHandle
    goal: WaypointGoal
    done: threading.Event = field(default_factory=threading.Event)
    why: str = ""


class NavigationComponent(ManagedComponent):
    def __init__(self, **node_options: Any) -> None:
        super().__init__(NODE_NAME, **node_options)
        speed = declare(self, "speed", DEFAULT_SPEED_MPS, "driving speed, m/s (0 < speed <= 1)", read_only=False)
        problem = speed_problem(speed)
        if problem is not None:
            raise StartupError(problem)
        self._speed = float(speed)  # type: ignore[arg-type]  # checked just above
        self.add_on_set_parameters_callback(self._check_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)

        self._lock = threading.Lock()
        self._tracker = EstimateTracker()
        self._scan: LaserScan | None = None
        self._running: _Running | None = None
        self._had_pose = False  # for logging when a usable pose comes and goes
        self.cmd_vel: Any = None
        dropped = DroppedMessages(self.get_logger())
        self.create_subscription(PoseWithCovarianceStamped, POSE_TOPIC, dropped.guard(POSE_TOPIC, self._on_pose),
                                 qos.state_qos())
        self.create_subscription(Odometry, ODOM_TOPIC, dropped.guard(ODOM_TOPIC, self._on_odom), qos.state_qos())
        self.create_subscription(LaserScanMsg, SCAN_TOPIC, dropped.guard(SCAN_TOPIC, self._on_scan),
                                 qos.sensor_data_qos())
        self._action = ActionServer(self, GoToWaypoint, ACTION_NAME, execute_callback=self._execute,
                                    goal_callback=self._on_goal, cancel_callback=self._on_cancel,
                                    callback_group=ReentrantCallbackGroup())
        self.create_timer(CONTROL_PERIOD_S, self._control, MutuallyExclusiveCallbackGroup())
        self.start()
        self.get_logger().info(f"navigation at {self._speed:g} m/s; inactive until activated")

    # ---- parameters -------------------------------------------------------------------------------

    def _check_parameters(self, parameters: list[Parameter]) -> SetParametersResult:
        for p in parameters:
            if p.name == "speed":
                problem = speed_problem(p.value)
                if problem is not None:
                    return SetParametersResult(successful=False, reason=problem)
        return SetParametersResult(successful=True)

    def _apply_parameters(self, parameters: list[Parameter]) -> None:
        for p in parameters:
            if p.name == "speed":
                with self._lock:
                    self._speed = float(p.value)
                    if self._running is not None:
                        self._running.goal.set_speed(self._speed, self._now_s())
                self.get_logger().info(f"speed {self._speed:g} m/s")

    # ---- lifecycle --------------------------------------------------------------------------------

    def on_configure(self, state: State) -> TransitionCallbackReturn:
        self.cmd_vel = self.create_lifecycle_publisher(Twist, CMD_VEL_TOPIC, qos.command_qos())
        return super().on_configure(state)

    def on_deactivate(self, state: State) -> TransitionCallbackReturn:
        self._end_running("navigation deactivated")
        self._command(0.0, 0.0)  # still active here: the last word is "stop"
        return super().on_deactivate(state)

    def on_cleanup(self, state: State) -> TransitionCallbackReturn:
        if self.cmd_vel is not None:
            self.destroy_lifecycle_publisher(self.cmd_vel)
            self.cmd_vel = None
        return super().on_cleanup(state)

    def on_shutdown(self, state: State) -> TransitionCallbackReturn:
        self._end_running("navigation shut down")
        self._command(0.0, 0.0)
        return super().on_shutdown(state)

    def say_goodbye(self) -> None:
        """Stop the robot, then say goodbye (both best effort: see `shutting_down`)."""
        with shutting_down(self):
            self._end_running("navigation stopped")
            self._command(0.0, 0.0)
            super().say_goodbye()

    # ---- inputs -----------------------------------------------------------------------------------

    def _on_pose(self, msg: PoseWithCovarianceStamped) -> None:
        pose, covariance = estimate_of(msg)
        with self._lock:
            self._tracker.on_estimate(pose, says_lost(covariance), self._now_s(), time.monotonic())

    def _on_odom(self, msg: Odometry) -> None:
        odom = odometry_pose(msg)
        with self._lock:
            self._tracker.on_odometry(odom)

    def _on_scan(self, msg: LaserScanMsg) -> None:
        scan = scan_of(msg)
        with self._lock:
            self._scan = scan

    # ---- the action -------------------------------------------------------------------------------

    def _on_goal(self, request: Any) -> GoalResponse:
        problem = None if self.is_active else f"navigation is {self.state_label}, not active"
        problem = problem or target_problem(request.x, request.y, request.heading)
        if problem is not None:
            self.get_logger().warning(f"rejected goal {request.waypoint!r}: {problem}")
            return GoalResponse.REJECT
        return GoalResponse.ACCEPT

    def _on_cancel(self, _handle: ServerGoalHandle) -> CancelResponse:
        return CancelResponse.ACCEPT

    def _execute(self, handle: ServerGoalHandle) -> Any:
        """Take the goal over from any running one and wait until the control loop ends it."""
        request = handle.request
        with self._lock:
            previous, self._running = self._running, None
            goal = WaypointGoal(request.waypoint, request.x, request.y, request.heading, self._speed, self._now_s())
            running = _Running(handle, goal)
            if self.is_active:
                self._running = running
            else:  # deactivated between acceptance and now
                goal.finish(GoalOutcome.CANCELED)
                running.why = "navigation is not active"
                running.done.set()
        if previous is not None:
            self._finish(previous, GoalOutcome.CANCELED, f"preempted by goal {request.waypoint!r}")
        self.get_logger().info(f"goal {request.waypoint!r} ({request.x:.2f}, {request.y:.2f}) "
                               f"at {goal.speed_mps:g} m/s")
        while not running.done.wait(WAIT_SLICE_S):
            if not self.context.ok():
                self._finish(running, GoalOutcome.CANCELED, "shutting down")
        outcome = goal.outcome or GoalOutcome.CANCELED
        self.get_logger().info(f"goal {request.waypoint!r}: {outcome.value}"
                               f"{' (' + running.why + ')' if running.why else ''}")
        result = GoToWaypoint.Result(outcome=outcome.value, arrived=outcome is GoalOutcome.ARRIVED,
                                     distance_left_m=float(goal.distance_left_m))
        with shutting_down(self):
            if outcome is GoalOutcome.ARRIVED:
                handle.succeed()
            elif outcome is GoalOutcome.CANCELED and handle.is_cancel_requested:
                handle.canceled()
            else:
                handle.abort()
        return result

    def _finish(self, running: _Running, outcome: GoalOutcome, why: str) -> None:
        with self._lock:
            if self._running is running:
                self._running = None
            running.goal.finish(outcome)
            running.why = running.why or why
        running.done.set()

    def _end_running(self, why: str) -> None:
        with self._lock:
            running = self._running
        if running is not None:
            self._finish(running, GoalOutcome.CANCELED, why)

    # ---- the control loop -------------------------------------------------------------------------

    def _control(self) -> None:
        if not self.is_active:
            return
        with self._lock:
            now, wall = self._now_s(), time.monotonic()
            pose = self._tracker.pose(now, wall)
            running = self._running
            if running is None:
                step: GoalStep | None = None
            elif running.handle.is_cancel_requested:
                step = running.goal.finish(GoalOutcome.CANCELED)
                running.why = "cancel requested"
            else:
                scan = self._scan if self._scan is not None and now - self._scan.stamp_s <= SCAN_STALE_S else None
                step = running.goal.step(now, pose, scan, wall)
            if step is not None and step.outcome is not None and self._running is running:
                self._running = None
        if (pose is not None) != self._had_pose:
            self._had_pose = pose is not None
            self.get_logger().info("pose: usable" if pose is not None else "pose: none usable (lost, stale or none)")
        if step is None:
            self._command(0.0, 0.0)
            return
        self._command(step.v, step.omega)
        assert running is not None
        if step.outcome is not None:
            running.done.set()
        else:
            running.handle.publish_feedback(GoToWaypoint.Feedback(distance_left_m=float(step.distance_left_m),
                                                                  status=step.status))

    def _command(self, v: float, omega: float) -> None:
        if self.cmd_vel is None:
            return
        twist = Twist()
        twist.linear.x, twist.angular.z = float(v), float(omega)
        self.cmd_vel.publish(twist)

    def _now_s(self) -> float:
        return float(self.get_clock().now().nanoseconds) / 1e9


def main(argv: list[str] | None = None) -> int:
    return run_node(NavigationComponent, argv, threads=EXECUTOR_THREADS)


if __name__ == "__main__":
    sys.exit(main())
