"""Storm's sparse MDP keeps every state even when all transitions lead into state 0 (found by
the planner sweep: arch-only on a one-edge route, l6 -> l4 on CP3 with the lidar offline, was
an internal error, "Invalid item count (2) of state labeling (states: 1)")."""

from __future__ import annotations

import pytest

from adaptation_manager.planning.storm import SparseMdp


def test_a_model_whose_transitions_all_enter_state_0_keeps_its_states() -> None:
    mdp = SparseMdp(("time",))
    goal = mdp.add_state()
    mdp.add_choice(goal, [(goal, 1.0)], (0.0,))
    mdp.label_goal(goal)
    start = mdp.add_state()
    mdp.add_choice(start, [(goal, 1.0)], (3.0,))
    assert mdp.minimum_to_goal("time") == [0.0, pytest.approx(3.0)]


def test_a_state_without_choices_can_never_reach_the_goal() -> None:
    mdp = SparseMdp(("time",))
    goal = mdp.add_state()
    mdp.add_choice(goal, [(goal, 1.0)], (0.0,))
    mdp.label_goal(goal)
    mdp.add_state()  # no choice: a zero-reward self-loop
    values = mdp.minimum_to_goal("time")
    assert values[0] == 0.0 and values[1] == float("inf")
