"""Planning on big maps stays bounded and interruptible.

k shortest paths no longer hang on big grids and keep networkx's order on small maps; a
budget (PlanRequest.timeout_s, `coadapt plan --timeout`) stops planning with its own error
and exit 3; Ctrl-C, or killing the planner, stops Storm's builder in the workers.
"""

from __future__ import annotations

import itertools
import json
import math
import multiprocessing
import os
import signal
import subprocess
import sys
import threading
import time
from itertools import islice
from pathlib import Path

import networkx as nx
import pytest

from adaptation_manager.errors import InvalidInputError
from adaptation_manager.planning.budget import Deadline, PlanningBudgetExceeded, solve_in_worker
from adaptation_manager.planning.paths import EXACT_UP_TO, k_shortest_paths, yen_astar
from adaptation_manager.planning.planner import Planner, PlanRequest
from coadapt.cli import main
from world_description import load_map
from world_description.resources import default_map_path
from world_description.synthetic import chain_map_data, synthetic_map

COADAPT = Path(sys.executable).with_name("coadapt")
BIG_CHAIN = 3000  # waypoints: Storm's PRISM builder takes far more than 10 s on its whole-map model


def _graph(path: Path) -> nx.Graph:
    planner = Planner(load_map(path))
    return planner.environment(PlanRequest("x", "y")).graph


def _length(graph: nx.Graph, path: list[str]) -> float:
    return float(sum(graph.edges[u, v]["distance"] for u, v in itertools.pairwise(path)))


def _networkx(graph: nx.Graph, a: str, b: str, k: int) -> list[list[str]]:
    return [list(p) for p in islice(nx.shortest_simple_paths(graph, a, b, weight="distance"), k)]


def test_small_maps_keep_networkx_order_exactly() -> None:
    graph = _graph(default_map_path())
    assert graph.number_of_nodes() <= EXACT_UP_TO
    for a, b in itertools.islice(itertools.permutations(sorted(graph.nodes), 2), 0, None, 7):
        assert k_shortest_paths(graph, a, b, 10) == _networkx(graph, a, b, 10)


def test_astar_yen_finds_the_same_lengths_as_networkx(cp3_map_path: Path) -> None:
    """The A* variant is a correct Yen: the same k shortest lengths from every start to every
    target (equal-length paths may come in another order)."""
    for path in (default_map_path(), cp3_map_path):
        graph = _graph(path)
        for a, b in itertools.permutations(sorted(graph.nodes), 2):
            try:
                want = _networkx(graph, a, b, 10)
            except nx.NetworkXNoPath:
                want = []
            got = yen_astar(graph, a, b, 10)
            assert [round(_length(graph, p), 9) for p in got] == [round(_length(graph, p), 9) for p in want]
            assert all(len(set(p)) == len(p) and p[0] == a and p[-1] == b for p in got)
            assert len({tuple(p) for p in got}) == len(got)


def test_astar_yen_on_a_grid_matches_networkx_lengths_and_is_loop_free() -> None:
    world = synthetic_map("grid", 400)
    graph = nx.Graph()
    for edge in world.edges:
        graph.add_edge(edge.a, edge.b, distance=edge.distance_m)
    got = yen_astar(graph, "w0", "w399", 10)
    want = _networkx(graph, "w0", "w399", 10)
    assert [_length(graph, p) for p in got] == pytest.approx([_length(graph, p) for p in want])
    assert len({tuple(p) for p in got}) == 10 and all(len(set(p)) == len(p) for p in got)


def test_k_shortest_paths_stops_at_the_deadline() -> None:
    world = synthetic_map("grid", 5000)
    graph = nx.Graph()
    for edge in world.edges:
        graph.add_edge(edge.a, edge.b, distance=edge.distance_m)
    with pytest.raises(PlanningBudgetExceeded, match=r"budget \(timeout\) during k shortest paths"):
        k_shortest_paths(graph, "w0", "w4999", 10, Deadline(1e-6))


def test_a_budget_stops_storm_and_leaves_no_worker(tmp_path: Path) -> None:
    with Planner(synthetic_map("chain", BIG_CHAIN)) as planner:
        started = time.perf_counter()
        with pytest.raises(PlanningBudgetExceeded, match=r"exceeded its 1 s budget"):
            planner.plan(PlanRequest("w0", f"w{BIG_CHAIN - 1}", mode="monolithic", timeout_s=1.0))
        assert time.perf_counter() - started < 15  # bounded (the build alone takes far longer)
        assert multiprocessing.active_children() == []
        # the planner is still usable: a small mission on the same map plans normally
        plan = planner.plan(PlanRequest("w0", "w3", timeout_s=60))
        assert plan.status == "ok" and plan.path == ("w0", "w1", "w2", "w3")


@pytest.mark.parametrize("value", [0.0, -1.0, math.nan, math.inf])
def test_a_budget_must_be_a_positive_number(value: float) -> None:
    with Planner(synthetic_map("chain", 4)) as planner, \
            pytest.raises(InvalidInputError, match="timeout: must be a positive number of seconds"):
        planner.plan(PlanRequest("w0", "w3", timeout_s=value))


def test_cli_timeout_exits_3_with_one_line_naming_the_budget(tmp_path: Path,
                                                             capsys: pytest.CaptureFixture[str]) -> None:
    world = tmp_path / "chain.json"
    world.write_text(json.dumps(chain_map_data(BIG_CHAIN)))
    out = tmp_path / "export"
    code = main(["plan", "--map", str(world), "--start", "w0", "--target", f"w{BIG_CHAIN - 1}",
                 "--mode", "monolithic", "--timeout", "1", "--export-prism", str(out)])
    captured = capsys.readouterr()
    assert code == 3
    assert captured.out == ""
    assert captured.err.count("\n") == 1
    assert "exceeded its 1 s budget (timeout)" in captured.err
    assert not out.exists()


def _children(pid: int) -> list[int]:
    listing = subprocess.run(["ps", "--ppid", str(pid), "-o", "pid="], capture_output=True, text=True).stdout
    return [int(p) for p in listing.split()]


def _descendants(pid: int) -> list[int]:
    found, queue = [], [pid]
    while queue:
        children = _children(queue.pop())
        found += children
        queue += children
    return found


def _storm_worker(planner: int) -> int | None:
    """The worker running Storm: a child of the forkserver (a grandchild of the planner), or
    with spawn a child of the planner; not multiprocessing's resource tracker."""
    for child in _children(planner):
        if "resource_tracker" in _cmdline(child):
            continue
        grandchildren = _children(child)
        if "forkserver" in _cmdline(child):
            if grandchildren:
                return grandchildren[0]
        else:
            return child
    return None


def _cmdline(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
    except OSError:
        return ""


def _start_big_plan(tmp_path: Path) -> tuple[subprocess.Popen[str], list[int]]:
    """`coadapt plan` of the whole-map model of a big chain, in its own process group, once its
    Storm worker runs; with every process it started (forkserver, resource tracker, worker)."""
    world = tmp_path / "chain.json"
    world.write_text(json.dumps(chain_map_data(BIG_CHAIN)))
    process = subprocess.Popen(
        [str(COADAPT), "plan", "--map", str(world), "--start", "w0", "--target", f"w{BIG_CHAIN - 1}",
         "--mode", "monolithic"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    for _ in range(300):
        if _storm_worker(process.pid) is not None:
            time.sleep(1.0)  # let the worker enter Storm's builder
            return process, _descendants(process.pid)
        time.sleep(0.1)
    process.kill()
    pytest.fail("the planner started no worker")


def _gone(pids: list[int], within_s: float) -> bool:
    end = time.perf_counter() + within_s
    while time.perf_counter() < end:
        if not any(os.path.exists(f"/proc/{p}") and "zombie" not in _state(p) for p in pids):
            return True
        time.sleep(0.1)
    return False


def _state(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/status").read_text().split("State:")[1].split("\n")[0].lower()
    except (OSError, IndexError):
        return "zombie"


def test_ctrl_c_stops_storm_at_once(tmp_path: Path) -> None:
    process, workers = _start_big_plan(tmp_path)
    try:
        started = time.perf_counter()
        os.killpg(process.pid, signal.SIGINT)  # what the terminal does on Ctrl-C
        process.communicate(timeout=20)
        assert time.perf_counter() - started < 10
        assert process.returncode != 0
        assert _gone(workers, 5)
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)


def test_killing_the_planner_kills_its_storm_workers(tmp_path: Path) -> None:
    process, workers = _start_big_plan(tmp_path)
    try:
        process.kill()  # SIGKILL: the planner gets no chance to clean up
        process.communicate(timeout=20)
        assert _gone(workers, 5), "orphaned Storm workers kept running"
    finally:
        for pid in workers:
            if os.path.exists(f"/proc/{pid}"):
                os.kill(pid, signal.SIGKILL)


HELD_BY_ANOTHER_THREAD = threading.Lock()


def _pid_under_the_lock() -> int:
    with HELD_BY_ANOTHER_THREAD:
        return os.getpid()


def _fails() -> None:
    raise ValueError("from the worker")


def test_a_worker_started_while_another_thread_holds_a_lock_does_not_inherit_it() -> None:
    """What makes fork unsafe in a threaded caller (the planner node's rclpy executor): a forked
    child inherits every lock another thread holds, locked, with no thread to release it."""
    holding, release = threading.Event(), threading.Event()

    def hold() -> None:
        with HELD_BY_ANOTHER_THREAD:
            holding.set()
            release.wait(30)

    holder = threading.Thread(target=hold)
    holder.start()
    holding.wait(5)
    try:
        pid = solve_in_worker(_pid_under_the_lock, (), Deadline(20.0), "the lock test")
    finally:
        release.set()
        holder.join()
    assert pid != os.getpid()
    assert multiprocessing.active_children() == []


def test_a_worker_failure_is_raised_in_the_caller() -> None:
    with pytest.raises(ValueError, match="from the worker"):
        solve_in_worker(_fails, (), Deadline(None), "the failure test")
    assert multiprocessing.active_children() == []


def test_the_forkserver_preloads_storm() -> None:
    """A Storm worker forks from a server that has Storm imported already (storm.py itself
    imports it on first use only), so no worker pays the import."""
    from adaptation_manager.planning.budget import FORKSERVER_PRELOAD
    code = ("import importlib, json, sys\n"
            f"for name in {list(FORKSERVER_PRELOAD)!r}: importlib.import_module(name)\n"
            "print(json.dumps(sorted(m for m in ('stormpy', 'stormpy.developer') if m in sys.modules)))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120,
                          start_new_session=True)  # worker_server ignores SIGINT and dies with this child
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout) == ["stormpy", "stormpy.developer"]
