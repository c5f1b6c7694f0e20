"""The warm parent of the solver workers: imported once in multiprocessing's fork server, which forks every worker.

The fork server is a fresh interpreter (started with ``spawn``'s clean
exec, never forked from the threaded web server) that imports the modules
it is told to preload, then forks one child per worker it is asked for. Preloading
this module imports the solver and builds its CasADi functions once; each worker then
starts as a copy-on-write copy of that state, its main thread holding the
warm per-thread cache (:mod:`solver.per_thread`), instead of importing
(~2 s) and building (~4–7 s) again. A worker replaced after a crash, a kill
or memory recycling is forked from here too, so it starts from this warm
state, never from a used worker's.

The fork server swallows an ``ImportError`` of a preloaded module and nothing
else, so this module catches its own failures and records them: a worker
that finds no successful warm-up here warms itself (:func:`warm_report`).
"""

from __future__ import annotations

import logging
import os

#: This process: the parent every forked worker checks for (its orphan watch).
PID = os.getpid()

# One thread per worker process: the math libraries must not start thread pools here (threads do not survive a
# fork, and with one worker per core they would only compete). Set before numpy/CasADi are first imported.
for _variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

log = logging.getLogger(__name__)

#: What :func:`warm` did: None (not asked), the warm-up's report, or the error that stopped it.
_report: dict | None = None
_error: str | None = None

try:                                        # the imports every job needs, once for every worker
    from app.services import jobs as _jobs   # noqa: F401 - imported for the forked workers
    # A batch's or sweep's acceptance (the request schemas and the services: 1.1 s to import in a worker without).
    from app.services import batches as _batches   # noqa: F401 - imported for the forked workers
    from app.services import sweep_store as _sweep_store   # noqa: F401 - imported for the forked workers
except Exception as exc:                    # noqa: BLE001 - the workers import (and fail) on their own
    _error = f"the solver modules did not import: {exc!r}"


def warm() -> None:
    """Build the solver's functions here, once (the workers inherit them); a failure is recorded, not raised."""
    global _report, _error
    if _report is not None or _error is not None:
        return
    try:
        from app.services import jobs

        _report = jobs.warm_up()
    except Exception as exc:                # noqa: BLE001 - the workers warm up (or build lazily) themselves
        _error = f"the warm-up failed: {exc!r}"
        log.exception("warm-up in the fork server failed; each worker will warm itself")


def warm_report() -> dict | None:
    """The successful warm-up this process holds (None: none, or it failed)."""
    return _report


warm()                                      # what the fork server preloads this module for
