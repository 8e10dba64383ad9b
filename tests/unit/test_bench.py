"""The benchmark runs end to end and reports real figures (its speed is not asserted here)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from adaptation_manager.errors import InvalidInputError
from coadapt import bench
from coadapt.bench import STAGES, random_missions, run_benchmark
from evaluation.machine import cpu_model


def test_benchmark_json_holds_real_numbers(capsys: pytest.CaptureFixture[str]) -> None:
    code = run_benchmark(missions=2, paths=2, seed=3, monolithic=0, as_json=True, cold=1)
    result = json.loads(capsys.readouterr().out)
    assert code == 0
    assert result["errors"] == 0
    assert result["machine"]["cpu_count"] >= 1
    assert result["machine"]["cpu_model"] == cpu_model() and result["machine"]["cpu_model"]
    assert result["settings"] == {"missions": 2, "paths": 2, "seed": 3, "monolithic": 0, "cold": 1,
                                  "low_battery_mwh": bench.LOW_BATTERY_MWH}
    assert result["targets"]["warm_median_total_s"] == 0.05 and result["targets"]["cold_median_s"] == 0.25
    assert result["monolithic"] is None
    assert result["maps"], "the default map is always benchmarked"
    for report in result["maps"]:
        assert report["ok"] + report["no_solution"] == report["missions"] == 2
        assert 2 <= report["connected_waypoints"] <= report["waypoints"]
        assert set(report["stages"]) == set(STAGES)
        for stats in report["stages"].values():
            assert 0 <= stats["median_ms"] <= stats["p95_ms"]
        total_s = report["stages"]["total"]["median_ms"] / 1000
        assert total_s > 0
        assert report["total_fraction_of_paper"] == pytest.approx(total_s / bench.PAPER_S["total"])
        assert report["warm_ratio"] == pytest.approx(total_s / bench.TARGET_WARM_MEDIAN_S)
        assert report["target_pass"] is (total_s <= bench.TARGET_WARM_MEDIAN_S)
        for stage, speedup in report["speedup_vs_paper"].items():
            assert speedup == pytest.approx(bench.PAPER_S[stage] * 1000 / report["stages"][stage]["median_ms"])
    cold = result["cold"]
    assert cold["runs"] == 1 and not cold["errors"]
    assert cold["median_s"] >= total_s, "a whole process takes longer than a warm plan"
    assert cold["target_pass"] is (cold["median_s"] <= bench.TARGET_COLD_S)
    assert 0 < cold["startup_s"] < cold["imports_s"], "importing the command line costs more than nothing"


def test_random_missions_are_seeded_and_distinct() -> None:
    def draw() -> list[tuple[str, str, str | None, str]]:
        rng = np.random.default_rng(5)
        return [(r.start, r.target, r.configuration, r.preference)
                for r in random_missions(rng, ["a", "b", "c", "d"], ["x", "y"], 10, "coadapt", 3)]

    missions = draw()
    assert missions == draw()
    assert all(start != target for start, target, _, _ in missions)


def test_benchmark_rejects_bad_settings() -> None:
    with pytest.raises(InvalidInputError):
        run_benchmark(missions=0, paths=2, seed=1, monolithic=0, as_json=True)
    with pytest.raises(InvalidInputError):
        run_benchmark(missions=1, paths=2, seed=1, monolithic=0, as_json=True, cold=-1)


def test_benchmark_without_cp3_data_skips_it(capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch,
                                             tmp_path: Path) -> None:
    monkeypatch.setattr(bench, "shared_cp3_dir", lambda: tmp_path)
    code = run_benchmark(missions=1, paths=1, seed=1, monolithic=1, as_json=False, cold=0)
    out = capsys.readouterr().out
    assert code == 0
    assert "CP3 reference data not found" in out
    assert "map default-building" in out
    assert "target: warm median total <= 50 ms with k = 10" in out
    assert cpu_model() in out
    assert "monolithic whole-map" not in out
