"""The `coadapt` command line. Exit 0 with a result, 1 when no legal plan exists, 2 on bad input
(one line naming the problem), 3 when planning ran out of its --timeout budget, 4 on an
internal error, 130 when interrupted. `run`: 0 when the robot reached its target, 1 when not,
4 when the node stack could not run. `perturb`: 0 accepted, 1 rejected, 3 nobody answered."""

from __future__ import annotations

import argparse
import contextlib
import gc
import json
import math
import os
import sys
import threading
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NoReturn, TypeVar

# The imports below allocate a few hundred thousand objects that live as long as the process;
# the cyclic collector would scan them again and again while they load (and in every full
# collection after). Paused while they load, then frozen: a cold `plan` runs ~10% faster.
gc.disable()
try:  # Storm, clingo and networkx take ~0.3 s to import: a Ctrl-C then is no traceback either
    from adaptation_manager.errors import InvalidInputError
    from adaptation_manager.knowledge.architecture import ArchitecturalStyle, load_style
    from adaptation_manager.knowledge.environment import EnvironmentModel, load_derived_model
    from adaptation_manager.knowledge.power import load_power_model
    from adaptation_manager.planning.budget import PlanningBudgetExceeded, start_worker_server
    from adaptation_manager.planning.configuration_synthesis import synthesize
    from adaptation_manager.planning.plan import MODES, Plan
    from adaptation_manager.planning.planner import Planner, PlanRequest, reconfigurations_ahead
    from coadapt.perturbation_syntax import PerturbationSyntaxError
    from coadapt.scenario import Scenario, load_scenario
    from world_description import MapError, WorldMap, load_map
    from world_description.input_files import InputFileError
    from world_description.output_files import OutputPathError, check_output_dir
    from world_description.resources import default_map_path
except KeyboardInterrupt:
    print("coadapt: interrupted", file=sys.stderr)
    sys.exit(130)
finally:
    gc.freeze()
    gc.enable()

Result = TypeVar("Result")
EXIT_OK, EXIT_NO_SOLUTION, EXIT_INVALID, EXIT_BUDGET, EXIT_INTERNAL = 0, 1, 2, 3, 4
EXIT_INTERRUPTED = 130  # 128 + SIGINT, as a shell reports a program stopped by Ctrl-C
EXIT_BROKEN_PIPE = 141  # 128 + SIGPIPE: the reader of stdout went away
INPUT_ERRORS = (InvalidInputError, MapError, InputFileError, OutputPathError, PerturbationSyntaxError)
MAX_PATHS = 1000
MAX_MISSIONS = 10_000
MAX_SEED = 2**32 - 1
MAX_RTF = 1000.0  # the simulator's limit (robot_sim.ros_parameters.MAX_REAL_TIME_FACTOR)
MAX_SIM_SEED = 2**31 - 1  # the simulator's seed parameter is a ROS integer within this
DEFAULT_TIME_LIMIT_S = 900.0
MAX_MESSAGE_CHARS = 500  # values are quoted short where raised; this bounds whatever slips through


def shorten(message: str) -> str:
    """An error message cut to MAX_MESSAGE_CHARS, saying how long it was."""
    if len(message) <= MAX_MESSAGE_CHARS:
        return message
    return f"{message[:MAX_MESSAGE_CHARS]}... ({len(message)} characters)"


def finite_float(text: str) -> float:
    """argparse type: a finite number (float() alone accepts 'nan' and 'inf')."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {shorten(repr(text))}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be a finite number, got {text!r}")
    return value


def name(text: str) -> str:
    """argparse type: a non-empty name (an empty --config would silently mean the default)."""
    if not text:
        raise argparse.ArgumentTypeError("must not be empty")
    return text


def integer(text: str) -> int:
    """argparse type: an integer (int() also refuses more than 4,300 digits); the command
    checks its range, so that 10**30 is a range error rather than an overflow deep inside."""
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {shorten(repr(text))}") from None


def int_between(low: int, high: int) -> Callable[[str], int]:
    """argparse type: an integer in [low, high]."""
    def parse(text: str) -> int:
        value = integer(text)
        if value < low:
            raise argparse.ArgumentTypeError(f"must be at least {low}, got {value}")
        if value > high:
            raise argparse.ArgumentTypeError(f"must be at most {high}, got {value}")
        return value
    parse.__name__ = "integer"
    return parse


class _Parser(argparse.ArgumentParser):
    """argparse with messages cut short (it quotes a bad value in full otherwise)."""

    def error(self, message: str) -> NoReturn:
        super().error(shorten(message))


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The whole command line, or (given `command`) every command listed but only that one's
    options added: argparse builds a hundred options in ~10 ms of a cold `plan` otherwise."""
    parser = _Parser(prog="coadapt", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    for each, (options, summary) in COMMANDS.items():
        subparser = sub.add_parser(each, help=summary, usage=USAGES.get(each))
        if command is None or command == each:
            options(subparser)
    return parser


def _configs_options(configs: argparse.ArgumentParser) -> None:
    _world_options(configs)
    configs.add_argument("--json", action="store_true", help="print JSON")


def _plan_options(plan: argparse.ArgumentParser) -> None:
    plan.add_argument("--scenario", type=Path, help="scenario file (command-line options override it)")
    _world_options(plan)
    plan.add_argument("--start", type=name, help="waypoint the robot is at")
    plan.add_argument("--target", type=name, help="waypoint to reach")
    plan.add_argument("--config", type=name, help="current configuration id, e.g. amcl-kinect-35")
    plan.add_argument("--preference", choices=("timeliness", "efficiency", "safety"))
    plan.add_argument("--battery", type=finite_float, metavar="MWH", help="charge left (default: full)")
    plan.add_argument("--lights-off", nargs="+", default=[], metavar="LIGHT", help="lights switched off")
    plan.add_argument("--obstacle", nargs=2, action="append", default=[], metavar=("A", "B"),
                      help="a low obstacle placed on edge A-B (repeatable)")
    plan.add_argument("--mode", choices=MODES, default="coadapt")
    plan.add_argument("--paths", type=int_between(1, MAX_PATHS), default=10, metavar="K",
                      help=f"candidate paths (default 10, at most {MAX_PATHS})")
    plan.add_argument("--export-prism", type=Path, metavar="DIR",
                      help="write the generated PRISM models, properties and Storm's values")
    plan.add_argument("--json", action="store_true", help="print the plan as one JSON object")
    plan.add_argument("--timeout", type=finite_float, metavar="S",
                      help="planning budget in seconds; exit 3 when it runs out (default: none)")


def _traverse_options(trav: argparse.ArgumentParser) -> None:
    trav.add_argument("--map", type=Path, help="map file; default: the shipped building")
    trav.add_argument("--from", dest="source", type=name, required=True, metavar="W", help="start waypoint")
    trav.add_argument("--to", dest="target", type=name, required=True, metavar="W", help="end waypoint (shortest path)")
    trav.add_argument("--config", type=name, required=True, help="configuration id, e.g. amcl-kinect-35")
    trav.add_argument("--trials", type=integer, default=10)
    trav.add_argument("--seed", type=integer, default=0)
    trav.add_argument("--dark", nargs=2, action="append", default=[], metavar=("A", "B"),
                      help="switch off the lights of edge A-B (repeatable)")
    trav.add_argument("--lights-off", nargs="+", default=[], metavar="LIGHT")
    trav.add_argument("--battery", type=finite_float, metavar="MWH", help="initial charge (default: full)")
    trav.add_argument("--render", type=Path, metavar="PNG", help="draw the map and every trial's trajectory")
    trav.add_argument("--export-statistics", type=Path, metavar="FILE",
                      help="write the edge's measured statistics as a map 'statistics' entry (JSON)")
    trav.add_argument("--json", action="store_true")


def _calibrate_options(calibrate: argparse.ArgumentParser) -> None:
    from coadapt.calibrate_options import add_arguments
    add_arguments(calibrate, integer)


def _demo_options(demo: argparse.ArgumentParser) -> None:
    demo.add_argument("--out", type=Path, metavar="DIR",
                      help="where both runs' summaries, trajectory PNGs and logs go (default: ./coadapt-demo-<time>)")
    demo.add_argument("--rtf", type=finite_float, default=5.0, metavar="X", help="real-time factor (default 5)")
    demo.add_argument("--domain-id", type=integer, metavar="N", help="ROS_DOMAIN_ID (default: $ROS_DOMAIN_ID or 0)")

def _plan_demo_options(plan_demo: argparse.ArgumentParser) -> None:
    plan_demo.add_argument("--scenario", type=Path,
                           help="scenario file (default: config/scenarios/kinect_failure.json)")

def _run_options(run: argparse.ArgumentParser) -> None:
    run.add_argument("--scenario", type=Path, help="scenario file (command-line options override it)")
    run.add_argument("--map", type=Path, help="map file; default: the scenario's, else the shipped building")
    run.add_argument("--start", type=name, help="waypoint the robot starts at")
    run.add_argument("--target", type=name, help="waypoint to reach")
    run.add_argument("--config", type=name, help="start configuration, e.g. amcl-kinect-35 (default: the style's)")
    run.add_argument("--preference", type=name, help="timeliness | efficiency | safety")
    run.add_argument("--adaptation", choices=("none", "arch-only", "coadapt"),
                     help="what the manager may change when a perturbation strikes (default coadapt)")
    run.add_argument("--perturb", action="append", default=[], metavar='"T KIND ARGS"',
                     help="perturbation T simulated seconds into the mission (counted from the initial plan, "
                          "when the robot sets off), e.g. \"30 sensor-fail kinect\" (repeatable)")
    run.add_argument("--instructions", type=Path, metavar="FILE",
                     help="run this instruction graph (CP3 .ig text or JSON vertices) instead of planning")
    run.add_argument("--rtf", type=finite_float, default=5.0, metavar="X",
                     help="simulated seconds per wall second (default 5: on two cores the whole graph keeps up, "
                          "and a message delay costs the control loop little)")
    run.add_argument("--seed", type=int_between(0, MAX_SIM_SEED), default=0)
    run.add_argument("--domain-id", type=integer, metavar="N", help="ROS_DOMAIN_ID (default: $ROS_DOMAIN_ID or 0)")
    run.add_argument("--time-limit", type=finite_float, default=DEFAULT_TIME_LIMIT_S, metavar="S",
                     help=f"stop after S simulated seconds (default {DEFAULT_TIME_LIMIT_S:g})")
    run.add_argument("--out", type=Path, metavar="DIR",
                     help="where the summary, trajectory PNG and logs go (default: ./coadapt-run-<time>)")
    run.add_argument("--json", action="store_true", help="print the outcome as one JSON object")

def _perturb_options(perturb: argparse.ArgumentParser) -> None:
    perturb.add_argument("words", nargs="+", metavar="KIND [ARGS ...]",
                         help="lights-off A B | lights-on A B | sensor-fail lidar|kinect|camera | kill NODE | "
                              "obstacle A B | obstacle X Y | battery MWH")
    perturb.add_argument("--domain-id", type=integer, metavar="N", help="ROS_DOMAIN_ID (default: $ROS_DOMAIN_ID or 0)")


def _graph_options(graph: argparse.ArgumentParser) -> None:
    graph.add_argument("file", type=Path, metavar="FILE", help="a CP3 .ig file, or JSON vertices or a plan")
    graph.add_argument("--json", action="store_true", help="print the checked program as JSON")


def _bench_options(bench: argparse.ArgumentParser) -> None:
    bench.add_argument("--missions", type=int_between(1, MAX_MISSIONS), default=30)
    bench.add_argument("--paths", type=int_between(1, MAX_PATHS), default=10)
    bench.add_argument("--seed", type=int_between(0, MAX_SEED), default=1)
    bench.add_argument("--monolithic", type=int_between(0, MAX_MISSIONS), default=3, metavar="N",
                       help="monolithic missions on the CP3 map (0 to skip)")
    bench.add_argument("--json", action="store_true")


def _evaluate_options(evaluate: argparse.ArgumentParser) -> None:
    from coadapt.evaluate_command import add_arguments
    experiments = evaluate.add_subparsers(dest="experiment", required=True)
    add_arguments(experiments.add_parser("planner", help="the planner sweep (Figure 5, Table 3), planner alone"))


def _world_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--map", type=Path, help="map file (project or CP3 format); default: the shipped building")
    parser.add_argument("--offline", nargs="+", default=[], metavar="C", help="components that are offline")
    parser.add_argument("--dark", nargs=2, action="append", default=[], metavar=("A", "B"),
                        help="edge A-B is dark (repeatable)")



Options = Callable[[argparse.ArgumentParser], None]
# each command: what adds its options, and its help as `coadapt -h` lists it
COMMANDS: dict[str, tuple[Options, str]] = {
    "configs": (_configs_options, "list the legal configurations"),
    "plan": (_plan_options, "plan a co-adapted configuration and path"),
    "traverse": (_traverse_options, "drive the simulated robot along an edge or path (no ROS)"),
    "calibrate": (_calibrate_options, "learn the map's edge statistics from the simulator "
                                      "(every edge and configuration, N trials)"),
    "demo": (_demo_options, "the main job: a mission over DDS whose corridor goes dark, with "
                            "co-adaptation and with adaptation off, side by side"),
    "plan-demo": (_plan_demo_options, "the planner alone: plan a mission, perturb it, re-plan "
                                      "(co-adaptation vs baseline) and simulate each plan headless"),
    "run": (_run_options, "run a mission on the whole node stack (simulator, components, manager)"),
    "perturb": (_perturb_options, "inject one perturbation into a running `coadapt run`"),
    "ig": (_graph_options, "parse and check an instruction graph (CP3 text or JSON vertices) "
                           "without running it"),
    "bench": (_bench_options, "benchmark the planner (see scripts/bench_planner.py)"),
    "evaluate": (_evaluate_options, "the paper's experiments at scale"),
}
USAGES = {"perturb": "coadapt perturb [-h] [--domain-id N] KIND [ARGS ...]"}


def main(argv: Sequence[str] | None = None) -> int:
    """Run one command; every way out is an exit status with at most one line on stderr."""
    words = sys.argv[1:] if argv is None else list(argv)
    try:
        args = build_parser(words[0] if words and words[0] in COMMANDS else None).parse_args(words)
    except SystemExit as exc:  # --help, or a usage error argparse has already printed
        return exc.code if isinstance(exc.code, int) else EXIT_INVALID
    name = f"coadapt {args.command}"
    try:
        return _run(args)
    except INPUT_ERRORS as exc:
        _say(f"{name}: error: {shorten(str(exc))}")
        return EXIT_INVALID
    except PlanningBudgetExceeded as exc:
        _say(f"{name}: error: {shorten(str(exc))}")
        return EXIT_BUDGET
    except KeyboardInterrupt:
        _say(f"{name}: interrupted")
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        _silence_stdout()
        return EXIT_BROKEN_PIPE
    except Exception as exc:  # a bug: say so in one line rather than as a traceback
        _say(f"{name}: internal error (please report it): {type(exc).__name__}: {shorten(str(exc))}")
        if os.environ.get("COADAPT_TRACEBACK"):
            raise
        return EXIT_INTERNAL


def _stack_demo(args: argparse.Namespace) -> int:
    import datetime

    from coadapt.stack_demo import run_stack_demo

    out = args.out or Path(f"coadapt-demo-{datetime.datetime.now():%Y%m%d-%H%M%S}")
    check_output_dir(out, "--out")
    return run_stack_demo(out, args.rtf, args.domain_id)


def _run(args: argparse.Namespace) -> int:
    if args.command == "configs":
        return _configs(args)
    if args.command == "plan":
        return _plan(args)
    if args.command == "traverse":
        return _traverse(args)
    if args.command == "ig":
        return _instruction_graph(args)
    if args.command == "calibrate":
        from coadapt.calibrate_command import run_calibrate
        return run_calibrate(args)
    if args.command == "plan-demo":
        from coadapt.demo import run_demo
        return run_demo(args.scenario)
    if args.command == "demo":
        return _stack_demo(args)
    if args.command == "run":
        return _run_stack(args)
    if args.command == "perturb":
        return _perturb(args)
    if args.command == "evaluate":
        from coadapt.evaluate_command import run_evaluate
        return run_evaluate(args)
    from coadapt.bench import run_benchmark
    return run_benchmark(args.missions, args.paths, args.seed, args.monolithic, args.json)


def _say(line: str) -> None:
    with contextlib.suppress(OSError):
        print(line, file=sys.stderr, flush=True)


def _silence_stdout() -> None:
    """After the reader of stdout left, send what is still buffered nowhere, so that Python's
    own flush at exit does not fail again with a second BrokenPipeError."""
    with contextlib.suppress(OSError, ValueError):
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)


def interruptible(work: Callable[[], Result]) -> Result:
    """Run `work` in a thread while this (main) thread waits in short, interruptible steps: a
    main thread blocked on the worker pool's results never sees Ctrl-C (it hung there). On
    Ctrl-C the planner's worker processes are ended before KeyboardInterrupt propagates."""
    result: list[Result] = []
    failure: list[BaseException] = []

    def run() -> None:
        try:
            result.append(work())
        except BaseException as exc:  # handed to the main thread, which raises it
            failure.append(exc)

    thread = threading.Thread(target=run, name="planner", daemon=True)
    thread.start()
    try:
        while thread.is_alive():
            thread.join(0.05)
    except KeyboardInterrupt:
        _stop_workers()
        raise
    if failure:
        raise failure[0]
    return result[0]


def _stop_workers() -> None:
    """End the planner's worker processes rather than wait for the work they hold (the pool's
    shutdown would otherwise wait for it, or hang on a worker the signal killed)."""
    multiprocessing = sys.modules.get("multiprocessing")  # not imported: no worker was started
    for worker in multiprocessing.active_children() if multiprocessing is not None else ():
        worker.terminate()


def _emit(text: str) -> None:
    print(text, flush=True)


def _traverse(args: argparse.Namespace) -> int:
    from coadapt.traverse import TraverseRequest, print_report, run_trials, statistics_row
    from world_description.output_files import write_atomically
    world = _load_world(args.map, load_style())
    request = TraverseRequest(
        source=args.source, target=args.target, configuration=args.config, trials=args.trials, seed=args.seed,
        dark=tuple((a, b) for a, b in args.dark), lights_off=tuple(args.lights_off), battery_mwh=args.battery,
        render=args.render, export_statistics=args.export_statistics,
    )
    report = run_trials(world, request)
    if args.export_statistics is not None:
        row = statistics_row(report)
        write_atomically(args.export_statistics, (json.dumps(row, indent=1) + "\n").encode(), "--export-statistics")
    print_report(report, args.json)
    return EXIT_OK


def _instruction_graph(args: argparse.Namespace) -> int:
    """Parse and check a graph file as the executor would, and show what it would run."""
    from adaptation_manager.execution.graph_files import load_graph_file
    loaded = load_graph_file(args.file, load_style())
    if args.json:
        _emit(json.dumps({"file": str(args.file), "plan_id": loaded.goal.plan_id, **loaded.program.to_json()},
                         indent=1))
    else:
        _emit("\n".join([f"instruction graph {args.file}: ok", *loaded.program.describe()]))
    return EXIT_OK


def _load_world(path: Path | None, style: ArchitecturalStyle) -> WorldMap:
    """The map, its statistics checked against the configurations the style defines."""
    ids = [c.id for c in synthesize(style)]
    return load_map(path if path is not None else default_map_path(), configurations=ids)


def _configs(args: argparse.Namespace) -> int:
    style = load_style()
    world = _load_world(args.map, style)
    env = EnvironmentModel(world, style, load_derived_model())
    env.set_dark([tuple(p) for p in args.dark], "--dark")
    offline = style.check_components(args.offline, "--offline")
    legal = synthesize(style, offline)
    rows = [
        {
            "id": c.id,
            "components": sorted(c.components),
            "speed_mps": c.speed_mps,
            "light_sensitive": style.is_light_sensitive(c),
            "usable_on_dark_edges": not (env.dark and style.is_light_sensitive(c)),
        }
        for c in legal
    ]
    result: dict[str, Any] = {"map": world.name, "offline": sorted(offline),
                              "dark": sorted(sorted(k) for k in env.dark), "count": len(rows), "configurations": rows}
    if not rows:
        result["reason"] = (f"no legal configuration: with {', '.join(sorted(offline))} offline, the style "
                            "leaves no localization, sensing and speed that can run together")
    if args.json:
        _emit(json.dumps(result, indent=1))
    else:
        lines = [f"{len(rows)} legal configurations (offline: {', '.join(sorted(offline)) or 'none'})"]
        for c in legal:
            flag = "  (light-sensitive)" if style.is_light_sensitive(c) else ""
            lines.append(f"  {c.id:<28} {' '.join(sorted(c.components))}{flag}")
        if not rows:
            lines.append(f"NO SOLUTION: {result['reason']}")
        _emit("\n".join(lines))
    return EXIT_OK if rows else EXIT_NO_SOLUTION


def _request(args: argparse.Namespace, scenario: Scenario) -> PlanRequest:
    start = args.start or scenario.start
    target = args.target or scenario.target
    if start is None:
        raise InvalidInputError("--start: required (or give it in the scenario)")
    if target is None:
        raise InvalidInputError("--target: required (or give it in the scenario)")
    return PlanRequest(
        start=start,
        target=target,
        configuration=args.config or scenario.configuration,
        preference=args.preference or scenario.preference or "timeliness",
        battery_mwh=args.battery if args.battery is not None else scenario.battery_mwh,
        offline=tuple(args.offline) or scenario.offline,
        dark=tuple(tuple(p) for p in args.dark) or scenario.dark,
        obstacles=tuple(tuple(p) for p in args.obstacle) or scenario.obstacles,
        lights_off=tuple(args.lights_off) or scenario.lights_off,
        mode=args.mode,
        paths=args.paths,
        current_path=scenario.current_path,
        timeout_s=args.timeout,
    )


def _plan(args: argparse.Namespace) -> int:
    if args.export_prism:
        check_output_dir(args.export_prism, "--export-prism")
    if args.mode == "monolithic":  # its Storm worker's server imports Storm while the map loads
        start_worker_server()
    scenario = load_scenario(args.scenario) if args.scenario else Scenario()
    style, power = load_style(), load_power_model()  # read once, for the map's checks and the planner
    # a cold process plans the reconfigurations in its Storm helper while it reads the map
    early = reconfigurations_ahead(style, power, args.config or scenario.configuration,
                                   tuple(args.offline) or scenario.offline)
    world = _load_world(args.map or scenario.map, style)
    request = _request(args, scenario)
    planner = Planner(world, style=style, power=power, early_reconfigurations=early)
    try:
        plan = interruptible(lambda: planner.plan(request))
    finally:
        planner.close()
    if args.export_prism:
        _export_prism(plan, args.export_prism)
    data = plan.to_json()
    data["map"] = world.name
    _emit(json.dumps(data, indent=1) if args.json else _describe(plan, data, scenario))
    return EXIT_OK if plan.status == "ok" else EXIT_NO_SOLUTION


def _run_stack(args: argparse.Namespace) -> int:
    """`coadapt run`: every input checked (and the output folder probed) before any process starts."""
    from coadapt import run_setup
    from coadapt.graph_spec import StackSettings
    from coadapt.run import RunAborted, RunRequest, default_out_dir, run_mission

    if not 0 < args.rtf <= MAX_RTF:
        raise InvalidInputError(f"--rtf: must be within 0..{MAX_RTF:g} (exclusive of 0), got {args.rtf:g}")
    if args.time_limit <= 0:
        raise InvalidInputError(f"--time-limit: must be positive, got {args.time_limit:g}")
    if args.instructions is not None and args.adaptation is not None:
        raise InvalidInputError("--adaptation: not used with --instructions (the given graph runs, nothing is planned)")
    domain = run_setup.domain_id(args.domain_id)
    out = args.out if args.out is not None else default_out_dir()
    check_output_dir(out, "--out")
    scenario = load_scenario(args.scenario) if args.scenario else Scenario()
    style = load_style()
    map_path = Path(args.map or scenario.map or default_map_path()).resolve()
    world = _load_world(map_path, style)
    mission = run_setup.mission(args.start, args.target, args.config, args.preference, scenario, world,
                                synthesize(style), style)
    perturbations = run_setup.schedule(args.perturb, scenario, style, world)
    instructions = (run_setup.read_instructions(args.instructions, mission.configuration, style)
                    if args.instructions is not None else None)
    settings = StackSettings(
        map_path=str(map_path), start=mission.start, target=mission.target,
        configuration=mission.configuration.id, preference=mission.preference,
        adaptation=args.adaptation or "coadapt", seed=args.seed, real_time_factor=args.rtf,
        initial_pose=run_setup.start_pose(world, mission.start), battery_mwh=scenario.battery_mwh,
        managing=instructions is None)
    request = RunRequest(settings=settings, world=world, perturbations=perturbations, domain_id=domain, out_dir=out,
                         time_limit_s=args.time_limit, instructions=instructions, as_json=args.json,
                         title=scenario.name)
    try:
        return run_mission(request)
    except RunAborted as exc:
        _say(f"coadapt run: error: {shorten(str(exc))}")
        return EXIT_INTERNAL


def _perturb(args: argparse.Namespace) -> int:
    from coadapt.perturb_command import publish_perturbation
    from coadapt.perturbation_syntax import parse_perturbation
    from coadapt.run_setup import domain_id

    spec = parse_perturbation(args.words)
    return publish_perturbation(spec, domain_id(args.domain_id))


def _export_prism(plan: Plan, directory: Path) -> None:
    """export_prism, its OSErrors as one line; a folder it made and left empty is removed."""
    existed = directory.exists()
    try:
        from coadapt.prism_export import export_prism  # ~4 ms of every cold `plan` otherwise
        export_prism(plan.artifacts, directory)
    except OSError as exc:
        if not existed:
            with contextlib.suppress(OSError):
                directory.rmdir()
        raise OutputPathError(f"--export-prism: cannot write {directory}: {exc.strerror or exc}") from None


def _describe(plan: Plan, data: dict[str, Any], scenario: Scenario) -> str:
    lines = []
    if scenario.name:
        lines.append(f"scenario {scenario.name}: {scenario.description}".rstrip(": "))
    lines.append(f"mission {plan.start} -> {plan.target} on map {data['map']}, from {plan.start_configuration}, "
                 f"preference {plan.preference}, mode {plan.mode}")
    lines.append(f"{plan.legal_configurations} legal configurations")
    for note in plan.notes:
        lines.append(f"note: {note}")
    if plan.status != "ok":
        lines.append(f"NO SOLUTION: {plan.reason}")
        return "\n".join(lines)
    assert plan.predicted is not None
    where = f" at {plan.reconfigure_at}" if plan.reconfigure_at else ""
    steps = ", ".join(str(p) for p in plan.reconfiguration) or "none"
    lines.append(f"plan: configuration {plan.configuration}; reconfigure{where}: {steps}")
    lines.append(f"path: {' -> '.join(plan.path)}")
    p = data["predicted"]
    time_text = f"{p['time_s']:.1f} s" if p["time_s"] is not None else "unbounded"
    lines.append(f"predicted: time {time_text}, energy left {p['energy_mwh']:.0f} mWh "
                 f"(uses {p['consumed_mwh']:.0f}), P(safe arrival) {p['safety']:.3f}, utility {plan.utility:.3f}")
    lines.append("candidates:")
    for c in data["candidates"]:
        mark = "*" if tuple(c["path"]) == plan.path and c["configuration"] == plan.configuration else " "
        cp = c["predicted"]
        t = f"{cp['time_s']:.1f}s" if cp["time_s"] is not None else "inf"
        lines.append(f" {mark} utility {c['utility']:.3f}  {c['configuration']:<26} time {t:>8}  "
                     f"safety {cp['safety']:.3f}  path {' '.join(c['path'])}")
    timing = ", ".join(f"{k} {v * 1000:.0f} ms" for k, v in plan.timing_s.items())
    lines.append(f"planning time: {timing}")
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(main())
