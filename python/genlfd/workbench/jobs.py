"""One background job at a time (training, or running a test in the workcell), with the state the
page polls to show its progress."""

from __future__ import annotations

import threading
import time
import traceback
from typing import Any, Callable, Optional

from genlfd.errors import GenlfdError, InvalidInput


class Busy(InvalidInput):
    """Another job is running (HTTP 409)."""


class Jobs:
    """Runs ``work(report)`` in a thread; ``report(stage)`` updates the stage text the page shows.

    The state is ``idle``, ``running``, ``done`` or ``failed``; a failure keeps the message of a
    genlfd error (what the person can fix) or, for anything else, the exception's name and text.
    """

    def __init__(self):
        self._lock = threading.Lock()
        self._thread: Optional[threading.Thread] = None
        self.state: dict[str, Any] = {"kind": None, "state": "idle", "stage": "", "message": "", "started": None,
                                      "finished": None, "id": 0}

    def start(self, kind: str, work: Callable[[Callable[[str], None]], Any],
              on_done: Optional[Callable[[Any], None]] = None) -> dict:
        with self._lock:
            if self.state["state"] == "running":
                raise Busy(f"the workbench is busy {self.state['stage'] or self.state['kind']}; wait for it to finish")
            self.state = {"kind": kind, "state": "running", "stage": f"{kind}: starting", "message": "",
                          "started": time.time(), "finished": None, "id": self.state["id"] + 1}
            job_id = self.state["id"]

        def report(stage: str) -> None:
            with self._lock:
                if self.state["id"] == job_id:
                    self.state["stage"] = stage

        def run() -> None:
            try:
                result = work(report)
                if on_done is not None:
                    on_done(result)
                outcome = {"state": "done", "message": ""}
            except GenlfdError as error:
                outcome = {"state": "failed", "message": f"{type(error).__name__}: {error}"}
            except Exception as error:  # shown on the page rather than lost in a thread
                traceback.print_exc()
                outcome = {"state": "failed", "message": f"unexpected {type(error).__name__}: {error}"}
            with self._lock:
                self.state.update(outcome, finished=time.time())

        self._thread = threading.Thread(target=run, name=f"workbench-{kind}", daemon=True)
        self._thread.start()
        return self.snapshot()

    def snapshot(self) -> dict:
        with self._lock:
            s = dict(self.state)
        end = s["finished"] or time.time()
        s["elapsed_s"] = round(end - s["started"], 1) if s["started"] else 0.0
        return s

    def wait(self, timeout: float = 600.0) -> dict:
        """Block until the current job ends (tests, shutdown)."""
        t = self._thread
        if t is not None:
            t.join(timeout)
        return self.snapshot()


__all__ = ["Jobs", "Busy"]
