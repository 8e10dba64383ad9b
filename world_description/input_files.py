"""Reading the JSON files a user hands us (maps, scenarios, configuration) without trusting them.

One reader for every input file, so each gets the same limits: a size cap (a file, pipe or
device is read at most that far), UTF-8, strict JSON (no NaN or Infinity, no number a float
cannot hold, no 5,000-digit integer) and a nesting limit, each failure one sentence naming
the file. Values quoted in messages are shortened, so a 50 MB string is not echoed back.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

MIB = 1024 * 1024
MAX_MAP_BYTES = 64 * MIB  # a 5,000-waypoint map with all 18 configurations' statistics is ~40 MB
MAX_CONFIG_BYTES = 4 * MIB  # scenarios, the style, power, utility and statistics models
MAX_NESTING = 64  # the deepest shipped file nests 5 levels
MAX_INTEGER_DIGITS = 30  # anything longer is no count or measurement of a building
QUOTE_CHARS = 80


class InputFileError(ValueError):
    """An input file that cannot be used as JSON; the message names the file."""


def quoted(value: object, limit: int = QUOTE_CHARS) -> str:
    """`repr(value)` for an error message, cut to about `limit` characters."""
    text = repr(value)
    if len(text) <= limit:
        return text
    return f"{text[:limit]}... ({len(text)} characters)"


def read_json(path: Path, what: str, max_bytes: int = MAX_CONFIG_BYTES,
              error: Callable[[str], Exception] = InputFileError, subject: str | None = None) -> Any:
    """The JSON value in `path`, `what` saying what it should be ("map file", "scenario"). Every
    failure raises `error(message)` with one sentence naming the file; `subject` is how those
    about the content start (default: "<what> is", so "scenario is not valid JSON")."""
    subject = f"{what} is " if subject is None else subject
    text = read_text(path, what, max_bytes, error, subject)
    try:
        value = json.loads(text, parse_constant=_reject_constant, parse_float=_finite_float,
                           parse_int=_bounded_int)
    except json.JSONDecodeError as exc:
        raise error(f"{path}: {subject}not valid JSON: {exc.msg} (line {exc.lineno})") from None
    except _BadNumber as exc:
        raise error(f"{path}: {what}: {exc}") from None
    except RecursionError:
        raise error(f"{path}: {what} nests deeper than {MAX_NESTING} levels") from None
    if _depth(value) > MAX_NESTING:
        raise error(f"{path}: {what} nests deeper than {MAX_NESTING} levels")
    return value


def read_text(path: Path, what: str, max_bytes: int = MAX_CONFIG_BYTES,
              error: Callable[[str], Exception] = InputFileError, subject: str | None = None) -> str:
    """The UTF-8 text in `path`, read under the same size cap, each failure one sentence naming
    the file (for inputs that are not JSON, such as CP3 instruction graphs)."""
    subject = f"{what} is " if subject is None else subject
    data = _read_bytes(path, what, max_bytes, error)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise error(f"{path}: {subject}not UTF-8 text (byte {exc.start} is {data[exc.start]:#04x})") from None


def _read_bytes(path: Path, what: str, max_bytes: int, error: Callable[[str], Exception]) -> bytes:
    if "\0" in str(path):
        raise error(f"{quoted(str(path))}: cannot read {what}: a file name cannot contain a NUL character")
    try:
        with path.open("rb") as stream:
            data = stream.read(max_bytes + 1)
    except OSError as exc:
        raise error(f"{path}: cannot read {what}: {exc.strerror or exc}") from None
    if len(data) > max_bytes:
        raise error(f"{path}: {what} is larger than the {max_bytes // MIB} MiB limit for it")
    return data


class _BadNumber(ValueError):
    pass


def _reject_constant(name: str) -> float:
    raise _BadNumber(f"{name} is not a JSON number (every number must be finite)")


def _finite_float(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise _BadNumber(f"number {quoted(text, 40)} is out of range (every number must be finite)")
    return value


def _bounded_int(text: str) -> int:
    digits = len(text.lstrip("-"))
    if digits > MAX_INTEGER_DIGITS:
        raise _BadNumber(f"integer with {digits} digits is out of range (at most {MAX_INTEGER_DIGITS})")
    return int(text)


def _depth(value: object) -> int:
    """How deeply lists and objects nest, level by level without recursion (so no
    RecursionError); only containers are kept for the next level (a map is mostly numbers)."""
    level: list[Any] = [value] if isinstance(value, (dict, list)) else []
    depth = 0
    while level:
        depth += 1
        if depth > MAX_NESTING:
            return depth
        below: list[Any] = []
        for item in level:
            children = item.values() if isinstance(item, dict) else item
            below += [child for child in children if isinstance(child, (dict, list))]
        level = below
    return depth
