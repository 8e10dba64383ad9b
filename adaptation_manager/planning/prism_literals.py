"""Numbers as PRISM text reads them back exactly: what the sparse models name speeds with, and
what every rendered model writes (its own module, so that the planner's hot path formats a
number without importing the model classes of `prism`, which load only when a model is
rendered for export)."""

from __future__ import annotations

import math
import sys


def number(value: float) -> str:
    """A PRISM numeric literal that reads back as exactly `value`.

    Integral values below 2**31 become integer literals (PRISM reads those with Java's
    `Integer.parseInt`); every other value is Python's shortest round-trip form, `repr`,
    which always matches the double literal of PRISM's grammar, digits with an optional
    point and exponent such as `0.30000000000000004`, `3e-18` or `1e+300` (PRISM manual,
    "The PRISM Language / Expressions"; `REG_DOUBLE` in PRISM's parser). PRISM has no
    literal for infinity or NaN, and Storm cannot read a subnormal value back (its
    expression evaluator rejects the text it prints for one), so those are refused rather
    than silently rounded."""
    if not math.isfinite(value):
        raise ValueError(f"PRISM has no literal for {value!r}")
    if value != 0 and abs(value) < sys.float_info.min:
        raise ValueError(f"{value!r} is below the smallest normal double; Storm cannot read it")
    if float(value).is_integer() and abs(value) < 2**31:
        return str(int(value))
    return repr(float(value))
