"""What a worker runs for a group of batch items: the items one after another, each with its own deadline.

One hand-over for the group: the catalogue's cords, shared by the items,
are pickled once (pickle keeps one copy of an object named twice), and the
worker answers once. Each item's time limit counts from its own start, so a
case's status does not depend on where in the group it stood.
"""

from __future__ import annotations

import time
from typing import Any, Callable, Sequence

from app.services.solver_pool import with_deadline


def run_group(entries: Sequence[tuple[Callable[..., Any], tuple[Any, ...]]],
              wall_stop_s: float) -> list[tuple[bool, Any]]:
    """``(True, answer)`` or ``(False, exception)`` per ``(job, args)`` entry, in order; each entry stops in wall
    time ``wall_stop_s`` [s] after its own start (its work limit is in its problem)."""
    answers: list[tuple[bool, Any]] = []
    for job, args in entries:
        try:
            answers.append((True, job(*with_deadline(args, time.monotonic() + wall_stop_s))))
        except Exception as exc:                  # noqa: BLE001 - the item's own failure, recorded on it
            answers.append((False, exc))
    return answers
