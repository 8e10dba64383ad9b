"""Which lifecycle transition (by label) brings a managed component one step toward active or
toward inactive, from the state its `get_state` reports.

Activating goes unconfigured → configure → inactive → activate → active; deactivating stops at
inactive (an unconfigured component does not run either). A finalized component is offline: it
cannot be activated, and deactivating it has nothing left to do. While a component is between
states (configuring, activating, ...) the executor asks again.
"""

from __future__ import annotations

DONE = ""  # already where the step wants it
WAIT = "wait"  # between states: ask again
OFFLINE = "offline"  # finalized (or a state no transition leaves): the step cannot succeed
TRANSITION_STATES = frozenset({"configuring", "cleaningup", "shuttingdown", "activating", "deactivating",
                               "errorprocessing"})


def next_transition(state: str, activate: bool) -> str:
    """DONE, WAIT, OFFLINE, or the label of the transition to request ('configure', 'activate',
    'deactivate')."""
    if state in TRANSITION_STATES:
        return WAIT
    if activate:
        return {"active": DONE, "inactive": "activate", "unconfigured": "configure"}.get(state, OFFLINE)
    return {"active": "deactivate", "inactive": DONE, "unconfigured": DONE, "finalized": DONE}.get(state, OFFLINE)
