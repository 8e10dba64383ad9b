"""The runner's `mission_runner` node over DDS: it publishes scheduled perturbations when the
simulated clock reaches them, performs `node_kill` (from its schedule and from `coadapt perturb`)
on a real supervised process, and answers every kill on `perturbation_events`."""

from __future__ import annotations

import subprocess
import sys
import threading
from pathlib import Path

from coadapt_msgs.msg import Perturbation, PerturbationEvent
from rclpy.context import Context
from rosgraph_msgs.msg import Clock

from coadapt.mission_outcome import PerturbationSchedule, RunRecord
from coadapt.mission_recorder import MissionRecorder, RecorderThread, stamp_of
from coadapt.perturbation_syntax import parse_scheduled
from coadapt.run_setup import InstructionPlan
from coadapt.supervisor import ProcessSpec, Supervisor, supervised_environment
from ros_interfaces import qos
from tests.integration.ros_env import REPO_ROOT, RosTest, Spinner, wait_until

TIMEOUT_S = 20.0
LOOP = "import time\nwhile True: time.sleep(0.05)"


def test_scheduled_perturbations_and_kills(ros: RosTest, rclpy_context: Context, spinner: Spinner,
                                           tmp_path: Path) -> None:
    supervisor = Supervisor(tmp_path / "logs", supervised_environment(ros.domain_id))
    supervisor.start(ProcessSpec("amcl", (sys.executable, "-c", LOOP)))
    supervisor.start(ProcessSpec("mrpt", (sys.executable, "-c", LOOP)))
    supervisor.start_monitor()

    def kill(node: str) -> tuple[bool, str]:
        if node not in supervisor.names():
            return False, f"no process runs node {node!r}"
        return (True, f"{node} killed") if supervisor.kill(node) else (False, f"{node} is not running")

    record = RunRecord(target="w1", target_xy=(0.0, 0.0))
    lock = threading.Lock()
    schedule = PerturbationSchedule([parse_scheduled("1 battery 500"), parse_scheduled("2 kill amcl")])
    recorder = RecorderThread(ros.domain_id, lambda context: MissionRecorder(
        context, record, lock, schedule, kill, tmp_path / "logs" / "mission_runner.log"))
    recorder.node.begin_mission()  # at sim time 0: the schedule counts from there
    try:
        import rclpy

        node = spinner.add_node(rclpy.create_node("fake_world", context=rclpy_context))
        seen: list[Perturbation] = []
        events: list[PerturbationEvent] = []
        node.create_subscription(Perturbation, "perturbation", seen.append, qos.command_qos())
        node.create_subscription(PerturbationEvent, "perturbation_events", events.append, qos.event_qos())
        clock = node.create_publisher(Clock, "/clock", qos.clock_qos())
        now = [0.0]

        def tick() -> None:
            if now[0] < 3.0:
                now[0] += 0.05
            clock.publish(Clock(clock=stamp_of(now[0])))

        node.create_timer(0.01, tick)
        assert wait_until(lambda: [p.kind for p in seen] == ["battery_set", "node_kill"], TIMEOUT_S), seen
        assert seen[0].value == 500.0 and seen[1].target == "amcl"
        assert wait_until(lambda: not supervisor.alive("amcl"), TIMEOUT_S)
        assert supervisor.alive("mrpt")
        assert wait_until(lambda: len(events) == 1, TIMEOUT_S)
        assert events[0].accepted and events[0].handled_by == "runner" and events[0].perturbation.target == "amcl"
        assert 2.0 <= events[0].header.stamp.sec + events[0].header.stamp.nanosec * 1e-9 < 3.1

        def perturb(*words: str) -> subprocess.CompletedProcess[str]:
            return subprocess.run([sys.executable, "-m", "coadapt.cli", "perturb", *words,
                                   "--domain-id", str(ros.domain_id)], cwd=REPO_ROOT, env=ros.env,
                                  capture_output=True, text=True, timeout=60)

        done = perturb("kill", "mrpt")
        assert done.returncode == 0, done
        assert done.stdout.startswith("kill mrpt: accepted by runner"), done.stdout
        assert wait_until(lambda: not supervisor.alive("mrpt"), TIMEOUT_S)
        again = perturb("kill", "mrpt")
        assert again.returncode == 1 and "kill mrpt: rejected by runner" in again.stdout, again
        assert "mrpt is not running" in again.stdout
        unknown = perturb("kill", "nobody")
        assert unknown.returncode == 1 and "no process runs node 'nobody'" in unknown.stdout, unknown
        with lock:
            answered = [(p.perturbation.target, p.accepted) for p in record.perturbations]
        assert answered == [("amcl", True), ("mrpt", True), ("mrpt", False), ("nobody", False)]
        assert recorder.error is None
    finally:
        recorder.close()
        supervisor.stop_all()


def test_a_given_instruction_graph_follows_the_bring_up(ros: RosTest, rclpy_context: Context, spinner: Spinner,
                                                        tmp_path: Path) -> None:
    """--instructions: once the executor's action server is there (and the clock runs), the runner
    sends the bring-up graph, then the file's; the executor's success is the mission's end."""
    import rclpy
    from coadapt_msgs.action import ExecuteInstructions
    from rclpy.action import ActionServer

    goals: list[ExecuteInstructions.Goal] = []

    def execute(handle: object) -> ExecuteInstructions.Result:
        goal = handle.request  # type: ignore[attr-defined]
        goals.append(goal)
        handle.succeed()  # type: ignore[attr-defined]
        return ExecuteInstructions.Result(outcome="succeeded", success=True,
                                          last_completed_vertex=len(goal.instructions))

    node = spinner.add_node(rclpy.create_node("fake_executor", context=rclpy_context))
    ActionServer(node, ExecuteInstructions, "execute_instructions", execute)
    clock = node.create_publisher(Clock, "/clock", qos.clock_qos())
    node.create_timer(0.05, lambda: clock.publish(Clock(clock=stamp_of(1.0))))
    plan = InstructionPlan(bring_up=(("Enable", ("lidar",)), ("Enable", ("amcl",)), ("SetSpeed", ("0.35",))),
                           cp3_text="P(V(1, do MoveAbsH(1.00, 2.00, 0.35, 0.0000) then 2)::\nV(2, end)::\nnil)")
    record = RunRecord(target="w1", target_xy=(0.0, 0.0))
    lock = threading.Lock()
    recorder = RecorderThread(ros.domain_id, lambda context: MissionRecorder(
        context, record, lock, PerturbationSchedule([]), lambda _node: (False, "none"),
        tmp_path / "mission_runner.log", plan))
    try:
        def ended() -> bool:
            with lock:
                return record.mission is not None
        assert wait_until(ended, TIMEOUT_S), (tmp_path / "mission_runner.log").read_text()
        assert record.mission is not None and record.mission.state == "reached", record.mission
        assert [g.plan_id for g in goals] == ["bring-up", "instructions"]
        bring_up = [(i.id, i.action, list(i.args), i.next) for i in goals[0].instructions]
        assert bring_up == [(1, "Enable", ["lidar"], 2), (2, "Enable", ["amcl"], 3), (3, "SetSpeed", ["0.35"], 4),
                            (4, "End", [], 0)]
        assert goals[1].cp3_text == plan.cp3_text and not goals[1].instructions
    finally:
        recorder.close()
