"""Which lifecycle transition the executor asks a component for, from the state it reports."""

from __future__ import annotations

import pytest

from adaptation_manager.execution.lifecycle import DONE, OFFLINE, WAIT, next_transition


@pytest.mark.parametrize(("state", "activate", "expected"), [
    ("unconfigured", True, "configure"),
    ("inactive", True, "activate"),
    ("active", True, DONE),
    ("finalized", True, OFFLINE),
    ("activating", True, WAIT),
    ("configuring", True, WAIT),
    ("unknown", True, OFFLINE),
    ("active", False, "deactivate"),
    ("inactive", False, DONE),
    ("unconfigured", False, DONE),
    ("finalized", False, DONE),  # offline: there is nothing left running to stop
    ("deactivating", False, WAIT),
    ("unknown", False, OFFLINE),
])
def test_the_next_transition_toward_the_state_a_step_wants(state: str, activate: bool, expected: str) -> None:
    assert next_transition(state, activate) == expected
