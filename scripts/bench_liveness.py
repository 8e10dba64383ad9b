"""Benchmark the liveness probe: how long after a component process is SIGKILLed the probes say
it is `offline`, over real processes and DDS. Starts the probes' process, then N component
processes one after the other (a real lifecycle node with a heartbeat); each is killed at a
random moment once the probe has seen it, and the wall time from the kill to the `offline`
observation arriving here is its detection latency. Target: every one within 2 s (the beat
timeout is 1 s). Exit 1 when the target is missed.

    .venv/bin/python scripts/bench_liveness.py [--count N] [--seed S] [--json]
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import random
import signal
import subprocess
import sys
import threading
import time
from typing import Any

from coadapt.dds_shm import ShmTracker
from evaluation.machine import cpu_model

TARGET_S = 2.0
COMPONENT = "bench_component"
STEP_TIMEOUT_S = 30.0



def run_component(name: str) -> int:
    """The child side: a managed component that only beats (configured, so inactive)."""
    from robot_sim.components.managed_component import ManagedComponent
    from ros_interfaces.node_main import run_node

    class IdleComponent(ManagedComponent):
        def __init__(self) -> None:
            super().__init__(name)
            self.start()

    return run_node(IdleComponent, argv=[name, "--ros-args"])


class Observer:
    """Our own node on `observations`: the component observations, with their arrival time."""

    def __init__(self) -> None:
        import rclpy
        from coadapt_msgs.msg import Observation
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.signals import SignalHandlerOptions

        from ros_interfaces.qos import state_qos

        self.context = Context()
        rclpy.init(context=self.context, signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node("bench_liveness", context=self.context)
        self.node.create_subscription(Observation, "observations", self._store, state_qos())
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.lock = threading.Lock()
        self.seen: list[tuple[float, str, str]] = []  # (arrived, state, instance)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _store(self, msg: Any) -> None:
        if msg.kind == "component" and msg.subject == COMPONENT:
            with self.lock:
                self.seen.append((time.monotonic(), msg.state, msg.items[0] if msg.items else ""))

    def _spin(self) -> None:
        while not self._stop.is_set():
            self.executor.spin_once(timeout_sec=0.05)

    def wait(self, after: float, state: str | None = None, new_instance_of: set[str] | None = None,
             timeout: float = STEP_TIMEOUT_S) -> tuple[float, str]:
        """The first observation after `after` in `state` (or, with `new_instance_of`, of an
        instance not in that set): its arrival time and instance."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            with self.lock:
                for arrived, seen_state, instance in self.seen:
                    if arrived < after:
                        continue
                    if state is not None and seen_state != state:
                        continue
                    if new_instance_of is not None and (not instance or instance in new_instance_of
                                                        or seen_state == "offline"):
                        continue
                    return arrived, instance
            time.sleep(0.005)
        raise TimeoutError(f"no {state or 'new'} observation of {COMPONENT} within {timeout:g} s")

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=5)
        self.executor.shutdown()
        self.node.destroy_node()
        self.context.try_shutdown()


def start(argv: list[str], env: dict[str, str]) -> subprocess.Popen[bytes]:
    return subprocess.Popen(argv, env=env, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)


def stop(process: subprocess.Popen[bytes]) -> None:
    for sig, wait_s in ((signal.SIGINT, 5.0), (signal.SIGKILL, 5.0)):
        if process.poll() is not None:
            return
        with contextlib.suppress(ProcessLookupError):
            os.killpg(process.pid, sig)
        with contextlib.suppress(subprocess.TimeoutExpired):
            process.wait(wait_s)


def percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    rank = q * (len(ordered) - 1)
    low = int(rank)
    high = min(low + 1, len(ordered) - 1)
    return ordered[low] + (ordered[high] - ordered[low]) * (rank - low)


def bench(count: int, seed: int) -> dict[str, Any]:
    env = dict(os.environ)
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    env.setdefault("ROS_DOMAIN_ID", str(1 + os.getpid() % 101))
    os.environ.update({k: env[k] for k in ("ROS_AUTOMATIC_DISCOVERY_RANGE", "ROS_DOMAIN_ID")})
    rng = random.Random(seed)
    shm = ShmTracker()
    probes = start([sys.executable, "-m", "probes.nodes.host", "--ros-args", "-p", "use_sim_time:=true",
                    "-p", f"watched:=[{COMPONENT}]"], env)
    observer = Observer()
    latencies: list[float] = []
    instances: set[str] = set()
    try:
        for _ in range(count):
            began = time.monotonic()
            child = start([sys.executable, __file__, "--as-component", COMPONENT], env)
            try:
                _, instance = observer.wait(began, new_instance_of=instances)
                instances.add(instance)
                time.sleep(rng.uniform(0.1, 0.4))  # kill at a random phase of the 0.1 s beat
                shm.note([child.pid])
                killed = time.monotonic()
                os.killpg(child.pid, signal.SIGKILL)
                arrived, _ = observer.wait(killed, state="offline", timeout=10.0)
                latencies.append(arrived - killed)
            finally:
                stop(child)
    finally:
        shm.note([probes.pid, os.getpid()])
        observer.close()
        stop(probes)
        removed = len(shm.cleanup())
    return {"kills": len(latencies), "target_s": TARGET_S, "p50_s": percentile(latencies, 0.5),
            "p95_s": percentile(latencies, 0.95), "max_s": max(latencies), "min_s": min(latencies),
            "cpu": cpu_model(), "cores": os.cpu_count(), "domain_id": int(env["ROS_DOMAIN_ID"]),
            "shm_files_removed": removed, "latencies_s": [round(x, 4) for x in latencies]}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--count", type=int, default=20, help="component processes to kill (default 20)")
    parser.add_argument("--seed", type=int, default=1, help="seed of the kill moments")
    parser.add_argument("--json", action="store_true", help="print the figures as JSON")
    parser.add_argument("--as-component", metavar="NAME", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.as_component:
        return run_component(args.as_component)
    if args.count < 1:
        parser.error(f"--count: must be at least 1, got {args.count}")
    result = bench(args.count, args.seed)
    met = result["max_s"] < TARGET_S
    if args.json:
        print(json.dumps(result, indent=1))
    else:
        print(f"liveness: {result['kills']} SIGKILLed components seen offline after "
              f"p50 {result['p50_s']:.3f} s, p95 {result['p95_s']:.3f} s, max {result['max_s']:.3f} s "
              f"(target < {TARGET_S:g} s: {'met' if met else 'MISSED'}) on {result['cpu']} ({result['cores']} cores)")
    return 0 if met else 1


if __name__ == "__main__":
    sys.exit(main())
