"""How much a search may do: its own work budget and the request's wall-clock deadline.

The search's ``time_limit_s`` is a budget of **work**, not of time: every
piece of work is charged where it is done by what it is (IPOPT iterations
by the size of the NLP, integrations by their RK4 steps, the analytic
bounds per candidate; :mod:`solver.work`), at the CPU time each unit takes
on the reference machine. The limit still reads as seconds, the seconds
this work takes on that machine, quiet; but the same case does the same
work, so it stops at exactly the same point of its work on any machine and
under any load, and gives the same status. Only how long it takes changes.

The request's absolute ``deadline_monotonic_s`` (a :func:`time.monotonic`
instant, set by whoever received the request; ``CLOCK_MONOTONIC`` is shared
by the processes of one host) is the separate hard stop in wall time: past
it the answer is whatever was found so far. That one does depend on the
load: it is the safety net that bounds how long a caller waits.

Every phase of a sizing asks :meth:`SearchBudget.expired` before work that
costs an NLP or an integration: the bounds, each NLP, the diagnosis, the
free-length alternative, the robust search and its blame, the Pareto front.
Once expired, a budget stays expired. A piece of work under way when the
budget runs out is finished (an IPOPT solve is bounded by its ``max_iter``).
"""

from __future__ import annotations

import math
import time

from solver import work


class SearchBudget:
    """The work limit of one search [s of reference work] and the wall-clock deadline of its request.

    Parameters
    ----------
    time_limit_s : float or None
        Work the search may do, in seconds of the reference machine's CPU time
        (:mod:`solver.work`); None: no limit. 0 (or less) does no work at all.
    deadline_monotonic_s : float or None
        :func:`time.monotonic` instant [s] past which the search stops; None: none.
    """

    def __init__(self, time_limit_s: float | None, deadline_monotonic_s: float | None = None):
        for name, value in (("time_limit_s", time_limit_s), ("deadline_monotonic_s", deadline_monotonic_s)):
            if value is not None and math.isnan(value):
                raise ValueError(f"{name} must be a number of seconds or None, not NaN")
        self.time_limit_s = time_limit_s
        #: The limit in whole units of :mod:`solver.work` [µs of reference work]; None: no limit.
        self.work_limit_us = None if time_limit_s is None else math.floor(time_limit_s * 1e6)
        self.deadline_monotonic_s = deadline_monotonic_s
        self.work_started_us = work.done_us()
        self._expired = False

    def work_used_us(self) -> int:
        """Work this thread has done since the budget started [µs of reference work] (exact: a count)."""
        return work.done_us() - self.work_started_us

    def work_left_us(self) -> int | None:
        """Work left of the limit [µs of reference work] (None: no limit); <= 0 once used up."""
        return None if self.work_limit_us is None else self.work_limit_us - self.work_used_us()

    def describe(self) -> str:
        """Which limit stopped the search, in words (for a diagnosis)."""
        left = self.work_left_us()
        if left is not None and left <= 0:
            return (f"the {self.time_limit_s:g} s time limit (the search's work, counted in seconds of a "
                    f"reference machine: the same on any load)")
        return "the request's deadline"

    def expired(self) -> bool:
        """True once the work limit is used up or the deadline has passed (and from then on)."""
        if not self._expired:
            left = self.work_left_us()
            self._expired = ((left is not None and left <= 0) or
                             (self.deadline_monotonic_s is not None and time.monotonic() > self.deadline_monotonic_s))
        return self._expired
