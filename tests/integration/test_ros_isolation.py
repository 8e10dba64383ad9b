"""What every integration test relies on: its own ROS domain with LOCALHOST discovery, and no
shared-memory files left behind when the simulator node is killed (as a crash would)."""

from __future__ import annotations

import os

from rclpy.context import Context

from tests.integration.ros_env import SHM_DIR, RosTest, shm_in_use, shm_stem, shm_users, wait_until

TIMEOUT_S = 30.0


def test_environment_is_isolated(ros: RosTest, rclpy_context: Context) -> None:
    assert 1 <= ros.domain_id <= 101
    assert os.environ["ROS_DOMAIN_ID"] == str(ros.domain_id) == ros.env["ROS_DOMAIN_ID"]
    assert os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST" == ros.env["ROS_AUTOMATIC_DISCOVERY_RANGE"]
    assert rclpy_context.get_domain_id() == ros.domain_id


def test_killed_node_leaves_no_shm_files(ros: RosTest) -> None:
    """A SIGKILLed participant leaves /dev/shm/fastrtps_* files; the cleanup removes those that no
    live process uses."""
    sim = ros.start("robot_sim.node:main", name="robot_sim", argv=["robot_sim"])
    assert sim.wait_for_output("simulating", TIMEOUT_S), ros.logs()
    assert wait_until(lambda: bool(shm_in_use(sim.pid)), TIMEOUT_S), "the node never used shared memory"
    used = shm_in_use(sim.pid)
    assert ros.kill(sim) < 0
    left = {name for name in used if (SHM_DIR / name).exists()}
    assert left, "expected a SIGKILLed participant to leave shm files"
    ros.shm.cleanup()
    # A segment may have been taken over by a participant of another test (an xdist worker) by
    # now: that one must stay.
    still_there = {name for name in left if (SHM_DIR / name).exists()}
    users = shm_users({shm_stem(name) for name in still_there})
    assert not {name for name in still_there if shm_stem(name) not in users}, (still_there, users)
