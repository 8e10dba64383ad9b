"""A progress bar on stderr: runs done of the total, rate, time left. On a terminal it
redraws one line; into a file or pipe it prints a plain line every few seconds."""

from __future__ import annotations

import time
from typing import TextIO

PLAIN_EVERY_S = 10.0
BAR = 30


class Progress:
    def __init__(self, total: int, done: int, stream: TextIO) -> None:
        self.total, self.done, self.stream = total, done, stream
        self._first = done
        self._started = time.monotonic()
        self._last = -PLAIN_EVERY_S
        self._tty = stream.isatty()
        self._shown = -1

    def advance(self, runs: int) -> None:
        self.done += runs
        now = time.monotonic()
        if self._tty or now - self._last >= PLAIN_EVERY_S or self.done >= self.total:
            self._last = now
            self._show(now)

    def line(self, now: float) -> str:
        elapsed = now - self._started
        rate = (self.done - self._first) / elapsed if elapsed > 0 else 0.0
        left = (self.total - self.done) / rate if rate > 0 else float("inf")
        share = self.done / self.total if self.total else 1.0
        filled = int(BAR * share)
        return (f"[{'#' * filled}{'-' * (BAR - filled)}] {self.done}/{self.total} runs {share:.1%}, "
                f"{rate:.1f} runs/s, ETA {_duration(left)}")

    def _show(self, now: float) -> None:
        self._shown = self.done
        text = self.line(now)
        if self._tty:
            self.stream.write(f"\r{text}\x1b[K")
        else:
            self.stream.write(text + "\n")
        self.stream.flush()

    def finish(self) -> None:
        if self._shown != self.done:
            self._show(time.monotonic())
        if self._tty:
            self.stream.write("\n")
            self.stream.flush()


def _duration(seconds: float) -> str:
    if seconds == float("inf"):
        return "?"
    s = round(seconds)
    return f"{s // 3600}h{s % 3600 // 60:02d}m{s % 60:02d}s" if s >= 3600 else f"{s // 60}m{s % 60:02d}s"
