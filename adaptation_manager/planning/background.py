"""Planning work that may run in a helper process while the caller goes on.

A cold `coadapt plan` forks a helper first thing (storm_helper): it imports Storm, then plans
the reconfigurations while the command reads the map, and answers the sparse checks. Work is
handed over as `in_background(function, *args)`, a Pending whose `result()` waits for it.
Without a helper (the planner node, tests, sweeps) the function runs in this process when its
result is first asked for, so callers need not know which it was.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any, Generic, Protocol, TypeVar

Result = TypeVar("Result")


class HelperLost(RuntimeError):
    """The helper process the work was sent to is gone."""


class Pending(Generic[Result]):
    """A result computed once, when first asked for."""

    def __init__(self, compute: Callable[[], Result]) -> None:
        self._compute = compute
        self._values: list[Result] = []  # empty until computed (a Result may itself be None)

    def result(self) -> Result:
        if not self._values:
            self._values.append(self._compute())
        return self._values[0]


class Helper(Protocol):
    """A process that runs module-level functions on picklable arguments, in order."""

    def submit(self, function: Callable[..., Any], args: tuple[Any, ...]) -> int: ...

    def result(self, ticket: int) -> Any: ...


_helper: Helper | None = None


def use_helper(helper: Helper | None) -> None:
    """Send background work to `helper` from now on (None: run it in this process)."""
    global _helper
    _helper = helper


def in_background(function: Callable[..., Result], *args: Any) -> Pending[Result]:
    """`function(*args)`: in the helper when one is in use (here instead if it is lost)."""
    here = functools.partial(function, *args)
    helper = _helper
    if helper is None:
        return Pending(here)
    try:
        ticket = helper.submit(function, args)
    except HelperLost:
        use_helper(None)
        return Pending(here)

    def collect() -> Result:
        try:
            value: Result = helper.result(ticket)
        except HelperLost:  # killed from outside, say: this process does the work from now on
            use_helper(None)
            return here()
        return value
    return Pending(collect)
