"""A plain-text progress bar on stderr (no dependency): ``[#####.....]  42%  12/45 stage``.

On a terminal it redraws one line; into a log or a pipe it writes one plain line per stage
instead (no carriage-return frames). A run that stops on an error or Ctrl-C is drawn where it
stopped, not as 100 %."""

from __future__ import annotations

import sys
import time


class ProgressBar:
    """One bar over a whole run made of weighted units of work.

    Parameters
    ----------
    total : float
        Units of work in the run.
    width : int
        Characters of the bar.
    stream : file, default sys.stderr
    enabled : bool
        False prints nothing (for ``--json`` runs that want a quiet stderr, or tests).
    """

    def __init__(self, total: float, width: int = 30, stream=None, enabled: bool = True):
        self.total = max(float(total), 1e-9)
        self.done = 0.0
        self.width = width
        self.stream = stream or sys.stderr
        self.enabled = enabled
        self.stage = ""
        self.start = time.perf_counter()
        self._last = -1
        isatty = getattr(self.stream, "isatty", None)
        self.tty = bool(isatty and isatty())

    def advance(self, units: float = 1.0, stage: str | None = None) -> None:
        self.done = min(self.total, self.done + units)
        if stage is not None:
            self.stage = stage
        self._draw()

    def set_stage(self, stage: str) -> None:
        self.stage = stage
        self._draw(force=True)

    def _draw(self, force: bool = False) -> None:
        if not self.enabled:
            return
        frac = self.done / self.total
        filled = int(round(frac * self.width))
        key = (filled, int(frac * 100), self.stage)
        if key == self._last and not force:
            return
        self._last = key
        elapsed = time.perf_counter() - self.start
        if not self.tty:
            if force or key[2] != getattr(self, "_logged_stage", None):  # one line per stage in a log
                self._logged_stage = key[2]
                self.stream.write(f"{frac * 100:3.0f}% {elapsed:5.1f} s  {self.stage}\n")
                self.stream.flush()
            return
        bar = "#" * filled + "." * (self.width - filled)
        self.stream.write(f"\r[{bar}] {frac * 100:3.0f}% {elapsed:5.1f} s  {self.stage:<40.40}")
        self.stream.flush()

    def close(self) -> None:
        """End the bar: at 100 % when the run finished, where it was when an exception (an error,
        Ctrl-C) is propagating through the caller's ``finally``."""
        if not self.enabled:
            return
        if sys.exc_info()[0] is None:
            self.done = self.total
        else:
            self.stage = f"stopped ({sys.exc_info()[0].__name__})"
        self._draw(force=True)
        if self.tty:
            self.stream.write("\n")
        self.stream.flush()
