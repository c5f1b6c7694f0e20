"""How long a search may run: its own CPU-time budget and the request's wall-clock deadline.

The search's ``time_limit_s`` is counted in the CPU time of the thread that
runs it (:func:`time.thread_time`), so that the same case stops at the same
point of its work whatever else the machine (or the process's other threads)
does meanwhile: the same case gives the same status under any load. The
request's absolute ``deadline_monotonic_s`` (a :func:`time.monotonic` instant,
set by whoever received the request; ``CLOCK_MONOTONIC`` is shared by the
processes of one host) is the separate hard stop in wall time: past it the
answer is whatever was found so far, whatever the load.

Every phase of a sizing asks :meth:`SearchBudget.expired` before work that
costs an NLP or an integration: the bounds, each NLP, the diagnosis, the
free-length alternative, the robust search and its blame, the Pareto front.
Once expired, a budget stays expired.
"""

from __future__ import annotations

import math
import time


class SearchBudget:
    """The CPU-time limit [s] of one search and the wall-clock deadline of its request.

    Parameters
    ----------
    cpu_limit_s : float or None
        CPU seconds of the calling thread the search may use; None: no limit.
    deadline_monotonic_s : float or None
        :func:`time.monotonic` instant [s] past which the search stops; None: none.
    """

    def __init__(self, cpu_limit_s: float | None, deadline_monotonic_s: float | None = None):
        for name, value in (("time_limit_s", cpu_limit_s), ("deadline_monotonic_s", deadline_monotonic_s)):
            if value is not None and math.isnan(value):
                raise ValueError(f"{name} must be a number of seconds or None, not NaN")
        self.cpu_limit_s = cpu_limit_s
        self.deadline_monotonic_s = deadline_monotonic_s
        self.cpu_started_s = time.thread_time()
        self._expired = False

    def cpu_used_s(self) -> float:
        """CPU seconds this thread has spent since the budget started [s]."""
        return time.thread_time() - self.cpu_started_s

    def cpu_left_s(self) -> float | None:
        """CPU seconds left of the limit [s] (None: no limit)."""
        return None if self.cpu_limit_s is None else self.cpu_limit_s - self.cpu_used_s()

    def describe(self) -> str:
        """Which limit stopped the search, in words (for a diagnosis)."""
        left = self.cpu_left_s()
        if left is not None and left < 0:
            return f"the {self.cpu_limit_s:g} s time limit (CPU time of the search)"
        return "the request's deadline"

    def expired(self) -> bool:
        """True once the CPU-time limit is used up or the deadline has passed (and from then on)."""
        if not self._expired:
            left = self.cpu_left_s()
            self._expired = ((left is not None and left < 0) or
                             (self.deadline_monotonic_s is not None and time.monotonic() > self.deadline_monotonic_s))
        return self._expired
