"""`coadapt perturb KIND ARGS`: publish one perturbation on `perturbation` to a running graph
and print what became of it (the PerturbationEvent of whoever handled it: the simulator for the
world, the runner for `kill`).

Exit 0 accepted, 1 rejected, 3 nobody answered (no `coadapt run` in that domain, or its
perturbation interface is off). The input was parsed (exit 2 when malformed) before this runs.
"""

from __future__ import annotations

import os
import sys
import time

from coadapt.perturbation_syntax import PerturbationSpec

EXIT_ACCEPTED, EXIT_REJECTED, EXIT_NO_ANSWER = 0, 1, 3
DISCOVERY_TIMEOUT_S = 5.0  # wall: for the runner's and the simulator's endpoints to match ours
ANSWER_TIMEOUT_S = 5.0  # wall: for the answer, once published
# Wall seconds to spin once our endpoints have matched theirs: we see their writer of events before
# their writer necessarily sees our reader (discovery runs on both sides), and an event sent to an
# unmatched reader is lost, so the perturbation, which cannot be sent twice, waits this long.
MATCH_SETTLE_S = 0.5


def _same(a: PerturbationSpec, b: PerturbationSpec) -> bool:
    return (a.kind, a.target, a.x, a.y, a.value) == (b.kind, b.target, b.x, b.y, b.value)


def publish_perturbation(spec: PerturbationSpec, domain_id: int) -> int:
    """Publish `spec` in `domain_id`, wait for its event, print it; the exit status."""
    import rclpy
    from coadapt_msgs.msg import Perturbation, PerturbationEvent
    from rclpy.context import Context
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions

    from coadapt.mission_recorder import perturbation_message, seconds, spec_of
    from ros_interfaces import qos

    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    context = Context()
    rclpy.init(context=context, domain_id=domain_id, signal_handler_options=SignalHandlerOptions.NO)
    executor = SingleThreadedExecutor(context=context)
    node = rclpy.create_node(f"coadapt_perturb_{os.getpid()}", context=context)
    answers: list[PerturbationEvent] = []
    try:
        executor.add_node(node)
        publisher = node.create_publisher(Perturbation, "perturbation", qos.command_qos())
        events = node.create_subscription(
            PerturbationEvent, "perturbation_events",
            lambda msg: answers.append(msg) if _same(spec_of(msg.perturbation), spec) else None, qos.event_qos())
        deadline = time.monotonic() + DISCOVERY_TIMEOUT_S
        while time.monotonic() < deadline and not (publisher.get_subscription_count() > 0
                                                    and events.get_publisher_count() > 0):
            executor.spin_once(timeout_sec=0.05)
        settled = time.monotonic() + MATCH_SETTLE_S
        while time.monotonic() < settled:
            executor.spin_once(timeout_sec=0.05)
        if publisher.get_subscription_count() == 0:
            print(f"coadapt perturb: nobody answered: nothing subscribes to 'perturbation' in ROS domain {domain_id} "
                  "(is `coadapt run` running there?)", file=sys.stderr)
            return EXIT_NO_ANSWER
        message = perturbation_message(spec, 0.0)  # stamp zero: "when requested" is unknown here
        publisher.publish(message)
        deadline = time.monotonic() + ANSWER_TIMEOUT_S
        while time.monotonic() < deadline and not answers:
            executor.spin_once(timeout_sec=0.05)
        if not answers:
            print(f"coadapt perturb: nobody answered {spec.describe()!r} within {ANSWER_TIMEOUT_S:g} s "
                  f"in ROS domain {domain_id}", file=sys.stderr)
            return EXIT_NO_ANSWER
        event = answers[0]
        verdict = "accepted" if event.accepted else "rejected"
        when = seconds(event.header.stamp)
        print(f"{spec.describe()}: {verdict} by {event.handled_by or 'unknown'} at t={when:.2f} s"
              + (f": {event.message}" if event.message else ""))
        return EXIT_ACCEPTED if event.accepted else EXIT_REJECTED
    finally:
        executor.shutdown(timeout_sec=2.0)
        node.destroy_node()
        context.try_shutdown()
