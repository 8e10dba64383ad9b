"""A progress line on stderr for long campaigns: done/total, rate and time left. Redrawn in
place on a terminal; on a pipe or file, a plain line every tenth of the work or every minute,
so a log stays readable."""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from typing import TextIO

REDRAW_S = 0.5
PLAIN_LINE_S = 60.0


def _duration(seconds: float) -> str:
    seconds = max(0, round(seconds))
    hours, rest = divmod(seconds, 3600)
    return f"{hours}h{rest // 60:02d}m" if hours else f"{rest // 60}m{rest % 60:02d}s"


class ProgressBar:
    def __init__(self, total: int, done: int = 0, label: str = "progress", unit: str = "cells",
                 stream: TextIO | None = None, clock: Callable[[], float] = time.monotonic) -> None:
        self.total, self.done, self.label, self.unit = total, done, label, unit
        self._stream = stream if stream is not None else sys.stderr
        self._clock = clock
        self._started = clock()
        self._done_at_start = done
        self._tty = self._stream.isatty()
        self._drawn_at = -1e9
        self._plain_step = max(1, total // 10)
        self._next_plain = done + self._plain_step

    def line(self) -> str:
        elapsed = self._clock() - self._started
        measured = self.done - self._done_at_start
        text = f"{self.label}: {self.done}/{self.total} {self.unit} ({100 * self.done / max(1, self.total):.0f}%)"
        if measured > 0 and elapsed > 0:
            rate = measured / elapsed
            text += f", {rate * 60:.1f} {self.unit}/min, {_duration((self.total - self.done) / rate)} left"
        return text + f", {_duration(elapsed)} elapsed"

    def advance(self, count: int = 1) -> None:
        self.done += count
        if not self._tty and self.done >= min(self._next_plain, self.total):
            self._next_plain = self.done + self._plain_step
            self._write(self.line() + "\n")
        else:
            self.tick(force=self.done >= self.total)

    def tick(self, force: bool = False) -> None:
        """Redraw if due (on a terminal), or write a plain line after a minute of silence."""
        now = self._clock()
        if self._tty and (force or now - self._drawn_at >= REDRAW_S):
            self._write("\r\033[K" + self.line())
        elif not self._tty and now - self._drawn_at >= PLAIN_LINE_S:
            self._write(self.line() + "\n")

    def close(self) -> None:
        if self._tty:
            self._write("\r\033[K" + self.line() + "\n")

    def _write(self, text: str) -> None:
        self._drawn_at = self._clock()
        try:
            self._stream.write(text)
            self._stream.flush()
        except OSError:  # a closed stderr stops the bar, never the campaign
            pass
