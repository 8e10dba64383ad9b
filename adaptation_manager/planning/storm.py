"""The only module that imports stormpy: build a PRISM model, check it, read policies back.

Results come back as the project's own types: values, and a policy read as the sequence of
action labels and variable valuations along a run of the model. stormpy is imported when a
model is first checked, not with this module: a cold `coadapt plan` imports it (~70 ms) in a
helper process meanwhile and sends the sparse checks there (background, storm_helper).
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

from adaptation_manager.errors import ModelCheckingError
from adaptation_manager.planning.background import in_background

Valuation = dict[str, Any]


def import_storm() -> Any:
    """stormpy, imported on first use."""
    import stormpy
    import stormpy.developer  # the subsystem builder, storage
    return stormpy


@dataclass(frozen=True)
class Step:
    """One step of a run: the state's valuation, the action the policy takes there, and what
    that action earns in each reward structure."""

    valuation: Valuation
    action: str
    rewards: dict[str, float]


def _parse_program(text: str) -> Any:
    """PRISM text to a Storm program without touching the disk (stormpy parses paths only)."""
    stormpy = import_storm()
    fd = os.memfd_create("coadapt-model.prism")
    try:
        os.write(fd, text.encode())
        return stormpy.parse_prism_program(f"/proc/self/fd/{fd}")
    finally:
        os.close(fd)


class CheckedModel:
    """A built MDP with its named properties; check once, then evaluate under that policy."""

    def __init__(self, program: Any, properties: dict[str, Any], model: Any, initial_values: dict[str, Any]) -> None:
        self.program = program
        self.properties = properties
        self.model = model
        self.initial_values = initial_values
        self.initial = int(model.initial_states[0])

    @classmethod
    def build(cls, text: str, properties: Mapping[str, str],
              initial_values: Mapping[str, Any] | None = None) -> CheckedModel:
        """Parse and build PRISM text with its named properties. `initial_values` fill in
        variables Storm leaves out of a state's valuation, which it does for variables no
        transition ever changes."""
        stormpy = import_storm()
        try:
            program = _parse_program(text)
            parsed = stormpy.parse_properties(";".join(properties.values()), program)
            options = stormpy.BuilderOptions([p.get_raw_formula() for p in parsed])
            options.set_build_state_valuations()
            options.set_build_choice_labels()
            options.set_build_all_reward_models()
            options.set_build_all_labels()
            model = stormpy.build_model(program, options=options)
        except RuntimeError as exc:
            raise ModelCheckingError(f"Storm could not build the model: {exc}") from None
        return cls(program, dict(zip(properties, parsed, strict=True)), model, dict(initial_values or {}))

    @property
    def states(self) -> int:
        return int(self.model.nr_states)

    @property
    def transitions(self) -> int:
        return int(self.model.nr_transitions)

    def optimal_choices(self, name: str, values: Sequence[float], tolerance: float = 1e-6) -> Any:
        """Rows (choices) that attain each state's optimum of property `name`: reward of the
        choice plus the expected value of its successors equals the state's value."""
        reward = self._reward_model_of(name)
        matrix = self.model.transition_matrix
        bit_vector = import_storm().developer.storage.BitVector
        keep = bit_vector(matrix.nr_rows, False)
        for state in range(self.states):
            target = values[state]
            first, last = matrix.get_row_group_start(state), matrix.get_row_group_end(state)
            for row in range(first, last):
                if math.isinf(target):
                    keep.set(row, True)
                    continue
                q = reward[row] if reward is not None else 0.0
                for entry in matrix.get_row(row):
                    q += float(entry.value) * values[entry.column]
                if abs(q - target) <= tolerance * max(1.0, abs(target)):
                    keep.set(row, True)
        return keep

    def restricted(self, choices: Any) -> CheckedModel:
        """The same model with only the given choices (every state kept, numbering unchanged)."""
        developer = import_storm().developer
        options = developer.SubsystemBuilderOptions()
        result = developer.build_subsystem(
            self.model, developer.storage.BitVector(self.states, True), choices, True, options)
        mapping = list(result.new_to_old_state_index_mapping)
        if mapping != list(range(self.states)):
            raise ModelCheckingError("restricting the model renumbered its states")
        return CheckedModel(self.program, self.properties, result.model, self.initial_values)

    def lexicographic(self, names: Sequence[str]) -> tuple[list[float], Any, CheckedModel]:
        """Optimise `names[0]`; among the choices optimal for it, `names[1]`; and so on. Ties
        are common (many routes are perfectly safe) and an arbitrary tie-break sends a robot
        the long way round. Returns the first property's values from every state, and the
        final policy with the restricted model it applies to."""
        model: CheckedModel = self
        first: list[float] | None = None
        scheduler: Any = None
        for i, name in enumerate(names):
            values, scheduler = model.optimise_all(name)
            if first is None:
                first = values
            if i + 1 < len(names):
                choices = model.optimal_choices(name, values)
                if choices.get_number_of_set_bits() == model.states:
                    break  # one optimal choice per state: nothing left to break ties between
                model = model.restricted(choices)
        assert first is not None
        return first, scheduler, model

    @property
    def action_rewards(self) -> dict[str, list[float]]:
        """Each reward structure as one number per choice (read from Storm once)."""
        cached: dict[str, list[float]] | None = getattr(self, "_action_rewards", None)
        if cached is None:
            cached = {
                name: [float(r) for r in rm.state_action_rewards] if rm.has_state_action_rewards
                else [0.0] * self.model.transition_matrix.nr_rows
                for name, rm in self.model.reward_models.items()
            }
            self._action_rewards = cached
        return cached

    def _reward_model_of(self, name: str) -> list[float] | None:
        formula = self.properties[name].get_raw_formula()
        if not formula.is_reward_operator_formula:
            return None
        return self.action_rewards[formula.reward_name]

    def optimise(self, name: str) -> tuple[float, Any]:
        """Value of an optimising property at the initial state, and the policy achieving it."""
        values, scheduler = self.optimise_all(name)
        return values[self.initial], scheduler

    def optimise_all(self, name: str) -> tuple[list[float], Any]:
        """The optimal value of an optimising property from every state, and the policy."""
        result = import_storm().model_checking(self.model, self.properties[name], extract_scheduler=True)
        return [_finite_or_inf(v) for v in result.get_value_vector()], result.get_scheduler()

    def successor_by_label(self, state: int, label: str) -> int:
        """The (deterministic) successor of `state` through the choice labelled `label`."""
        matrix = self.model.transition_matrix
        start = matrix.get_row_group_start(state)
        for row in range(start, matrix.get_row_group_end(state)):
            if label in self.model.choice_labeling.get_labels_of_choice(row):
                return int(next(iter(matrix.get_row(row))).column)
        raise ModelCheckingError(f"state {state} has no choice labelled {label!r}")

    def valuation(self, state: int) -> Valuation:
        data: Valuation = {**self.initial_values, **json.loads(str(self.model.state_valuations.to_json(state)))}
        return data

    def run(self, scheduler: Any, prefer: Callable[[Valuation, Valuation, float], float],
            stop: Callable[[Valuation], bool], start: int | None = None,
            max_steps: int = 10_000) -> list[Step]:
        """Follow the policy from `start` (the initial state by default), taking at each step
        the successor that `prefer(current, successor, probability)` ranks highest (never a
        self-loop)."""
        steps: list[Step] = []
        state = self.initial if start is None else start
        matrix = self.model.transition_matrix
        for _ in range(max_steps):
            current = self.valuation(state)
            if stop(current):
                break
            choice = scheduler.get_choice(state).get_deterministic_choice()
            row = matrix.get_row_group_start(state) + choice
            labels = self.model.choice_labeling.get_labels_of_choice(row)
            earned = {name: vector[row] for name, vector in self.action_rewards.items()}
            steps.append(Step(current, ",".join(sorted(labels)), earned))
            successors = [
                (entry.column, float(entry.value)) for entry in matrix.get_row(row)
                if entry.column != state and float(entry.value) > 0.0
            ]
            if not successors:
                break
            if len(successors) == 1:
                state = successors[0][0]
            else:
                state = max(successors, key=lambda s: prefer(current, self.valuation(s[0]), s[1]))[0]
        return steps


def _finite_or_inf(value: Any) -> float:
    number = float(value)
    return math.inf if math.isinf(number) or number > 1e300 else number


Transitions = list[tuple[int, float]]


class SparseModel(NamedTuple):
    """An MDP as plain data (so that it pickles to a helper process): each state's choices, each
    its (successor, probability) pairs and its reward in each named structure; the states each
    label holds in."""

    reward_names: tuple[str, ...]
    choices: list[list[tuple[Transitions, tuple[float, ...]]]]
    labels: dict[str, list[int]]


class Optimum(NamedTuple):
    """`R{reward}min=? [F "label"]`: the value from every state, or from one start state with
    the optimal policy's run from there (each step a (state, choice index) pair)."""

    values: list[float]
    run: list[tuple[int, int]]


class SparseMdp:
    """An MDP given directly as states, choices and per-choice rewards, checked by Storm's sparse
    engine without a PRISM parse or build (the planner's hot path; the PRISM text of the same
    model stays the exported form). States without a choice get a zero-reward self-loop."""

    def __init__(self, reward_names: Sequence[str]) -> None:
        self.model = SparseModel(tuple(reward_names), [], {"goal": []})

    def add_state(self) -> int:
        self.model.choices.append([])
        return len(self.model.choices) - 1

    def add_choice(self, state: int, transitions: Sequence[tuple[int, float]], rewards: Sequence[float]) -> None:
        self.model.choices[state].append((sorted(transitions), tuple(rewards)))

    def label_goal(self, state: int) -> None:
        self.label(state, "goal")

    def label(self, state: int, name: str) -> None:
        """Give `state` the label `name` (a property's target, `F "name"`)."""
        self.model.labels.setdefault(name, []).append(state)

    @property
    def states(self) -> int:
        return len(self.model.choices)

    def minimum_to_goal(self, reward: str) -> list[float]:
        """`R{reward}min=? [F "goal"]` from every state (infinite where the goal cannot be
        reached with certainty)."""
        return self._solve(reward, ["goal"], None)[0].values

    def minimum_runs(self, reward: str, labels: Sequence[str], start: int) -> list[tuple[float, list[tuple[int, int]]]]:
        """For each label, `R{reward}min=? [F "label"]` from `start` and the optimal policy's run
        from there until the label holds: (state, index of the choice taken, in the order the
        choices were added) per step. Every choice must have one successor."""
        return [(optimum.values[0], optimum.run) for optimum in self._solve(reward, labels, start)]

    def _solve(self, reward: str, labels: Sequence[str], start: int | None) -> list[Optimum]:
        return in_background(solve_sparse, self.model, reward, list(labels), start).result()


def solve_sparse(model: SparseModel, reward: str, labels: Sequence[str], start: int | None) -> list[Optimum]:
    """SparseMdp's checks of `model`, built and checked by Storm (here or in a helper)."""
    return _check_all(model, _storm_model(model), reward, labels, start)


def _check_all(model: SparseModel, built: Any, reward: str, labels: Sequence[str],
               start: int | None) -> list[Optimum]:
    stormpy = import_storm()
    answers = []
    for label in labels:
        prop = stormpy.parse_properties(f'R{{"{reward}"}}min=? [F "{label}"]')[0]
        try:
            result = stormpy.model_checking(built, prop, extract_scheduler=start is not None)
        except RuntimeError as exc:
            raise ModelCheckingError(f"Storm could not check the model: {exc}") from None
        if start is None:
            answers.append(Optimum([_finite_or_inf(v) for v in result.get_value_vector()], []))
        else:
            value = _finite_or_inf(result.get_value(start))
            answers.append(Optimum([value], _policy_run(model, result.get_scheduler(), label, start)))
    return answers


def _policy_run(model: SparseModel, scheduler: Any, label: str, start: int) -> list[tuple[int, int]]:
    """The policy's choices from `start` until `label` holds, a self-loop or a repeat."""
    goal = set(model.labels.get(label, ()))
    run: list[tuple[int, int]] = []
    state = start
    for _ in range(len(model.choices)):
        if state in goal or not model.choices[state]:
            break
        choice = int(scheduler.get_choice(state).get_deterministic_choice())
        run.append((state, choice))
        transitions = model.choices[state][choice][0]
        if len(transitions) != 1:
            raise ModelCheckingError(f"state {state}: choice {choice} has {len(transitions)} successors, not one")
        successor = transitions[0][0]
        if successor == state:
            break
        state = successor
    return run


def _storm_model(model: SparseModel) -> Any:
    """`model` as Storm's sparse MDP."""
    storage = import_storm().developer.storage
    states = len(model.choices)
    # dimensions forced: inferred from the entries, a model whose every transition leads
    # to state 0 (a one-edge route into the goal) would have one column and lose states
    rows = sum(max(1, len(choices)) for choices in model.choices)
    entries = sum(len(t) for choices in model.choices for t, _ in choices or [([(0, 1.0)], ())])
    builder = storage.SparseMatrixBuilder(rows, states, entries, True, True, states)
    rewards: list[list[float]] = [[] for _ in model.reward_names]
    row = 0
    for state, choices in enumerate(model.choices):
        builder.new_row_group(row)
        for transitions, earned in choices or [([(state, 1.0)], (0.0,) * len(model.reward_names))]:
            for column, probability in transitions:
                builder.add_next_value(row, column, probability)
            for vector, value in zip(rewards, earned, strict=True):
                vector.append(value)
            row += 1
    labeling = storage.StateLabeling(states)
    for name, labelled in model.labels.items():
        labeling.add_label(name)
        for state in labelled:
            labeling.add_label_to_state(name, state)
    components = storage.SparseModelComponents(
        transition_matrix=builder.build(), state_labeling=labeling,
        reward_models={name: storage.SparseRewardModel(optional_state_action_reward_vector=vector)
                       for name, vector in zip(model.reward_names, rewards, strict=True)})
    return storage.SparseMdp(components)
