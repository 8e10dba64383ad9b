"""The run space: missions x start configurations x preferences x perturbations x modes.

A task is one mission in its start configurations (per configuration three preferences, eight
perturbations and two modes: 48 runs), the unit handed to a worker: the runs of one mission
share many planner queries, which a worker answers once. Every run has
a key made of its coordinates, the same whichever worker ran it, so that a result file can be
resumed and two executors compared.
"""

from __future__ import annotations

import random
from dataclasses import dataclass

from evaluation.planner_sweep.missions import Mission

SENSORS = ("lidar", "kinect", "camera")
LOCALIZATIONS = ("amcl", "mrpt", "aruco")
# lights off on the edge the robot is about to take, each sensor failing, each localization
# node killed, a low obstacle on that edge
PERTURBATIONS = ("lights-off", *(f"sensor-fail:{s}" for s in SENSORS), *(f"kill:{n}" for n in LOCALIZATIONS),
                 "obstacle")
SWEEP_MODES = ("coadapt", "arch-only")
PREFERENCES = ("timeliness", "safety", "efficiency")


@dataclass(frozen=True)
class Task:
    """One mission in its start configurations; `strike` in [0, 1) says where on the initial
    path the perturbations strike (drawn per mission from the seed)."""

    index: int  # the mission's place in the sweep
    mission: Mission
    configurations: tuple[str, ...]
    strike: float

    def run_keys(self) -> list[str]:
        return [run_key(self.mission, c, p, q, m) for c in self.configurations
                for p in PREFERENCES for q in PERTURBATIONS for m in SWEEP_MODES]


def run_key(mission: Mission, configuration: str, preference: str, perturbation: str, mode: str) -> str:
    """A run's coordinates as one string (its row's `key` column)."""
    return "|".join((mission.start, mission.target, configuration, preference, perturbation, mode))


def strike_points(missions: list[Mission], seed: int) -> list[float]:
    """Per mission, where on its initial path the perturbations strike (a fraction of its
    edges), from a stream of its own so that it does not depend on the mission count."""
    rng = random.Random(f"strike:{seed}")
    return [rng.random() for _ in missions]


def tasks(missions: list[Mission], configurations: list[str], seed: int) -> list[Task]:
    strikes = strike_points(missions, seed)
    return [Task(i, mission, tuple(configurations), strike)
            for i, (mission, strike) in enumerate(zip(missions, strikes, strict=True))]


def runs_per_condition() -> int:
    """Runs per mission and start configuration."""
    return len(PREFERENCES) * len(PERTURBATIONS) * len(SWEEP_MODES)


def count_runs(missions: int, configurations: int) -> int:
    """Runs of a sweep: missions x start configurations x preferences x perturbations x modes."""
    return missions * configurations * runs_per_condition()
