"""The one-line progress bar of a study on stderr: runs done / total, failures, ETA."""
from __future__ import annotations

import sys
import time

__all__ = ["StudyProgress"]


def _clock(seconds: float) -> str:
    s = int(round(max(seconds, 0.0)))
    return f"{s // 3600}:{s % 3600 // 60:02d}:{s % 60:02d}"


class StudyProgress:
    """``[#####-----] 5/12 runs  1 failed  2 pending  ETA 0:00:31`` (refreshed at most 4/s)."""

    def __init__(self, enabled: bool, stream=None, width: int = 30):
        self.enabled = enabled
        self.stream = stream or sys.stderr
        self.width = width
        self.start = time.perf_counter()
        self.last = 0.0
        self.done_here = 0          # runs finished by this call (for the ETA)
        self._shown = False

    def message(self, text: str) -> None:
        """A line of its own (e.g. the dashboard address), above the bar."""
        if self.enabled:
            if self._shown:
                self.stream.write("\n")
                self._shown = False
            self.stream.write(text + "\n")
            self.stream.flush()

    def update(self, done: int, total: int, failed: int, running: int, force: bool = False) -> None:
        if not self.enabled:
            return
        now = time.perf_counter()
        if not force and now - self.last < 0.25:
            return
        self.last = now
        total = max(total, done)
        frac = done / total if total else 1.0
        n = int(frac * self.width)
        bar = "#" * n + "-" * (self.width - n)
        eta = ""
        remaining = total - done
        if self.done_here and remaining:
            eta = f"  ETA {_clock((now - self.start) / self.done_here * remaining)}"
        elif not remaining:
            eta = f"  {_clock(now - self.start)}"
        self.stream.write(f"\r[{bar}] {done}/{total} runs  {failed} failed  {running} pending{eta}  ")
        self.stream.flush()
        self._shown = True

    def close(self) -> None:
        if self.enabled and self._shown:
            self.stream.write("\n")
            self.stream.flush()
            self._shown = False
