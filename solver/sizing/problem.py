"""What a sizing run is asked and what it answers (brief section 6).

Plain dataclasses: a script fills in :class:`DesignProblem` and gets a
:class:`DesignOutcome` back, which, like SciPy's ``OptimizeResult``, always
says ``success``, ``status`` and ``message``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum

from catalog.cord import Cord
from solver.domain import LaunchError, Rail, Vehicle
from solver.limits import MAX_ACCELERATION_LIMIT_G, MAX_SPEED_MARGIN
from solver.simulate import LaunchResult


class Objective(str, Enum):
    """What "best" means for a design."""

    MIN_PEAK_ACCELERATION = "min_peak_acceleration"
    MIN_CORD_COUNT = "min_cord_count"          # ties broken by peak acceleration
    MIN_STORED_ENERGY = "min_stored_energy"
    MIN_CORD_MASS = "min_cord_mass"


@dataclass(frozen=True)
class Requirements:
    """Launch requirements; defaults from the paper's design task."""

    speed_margin: float = 0.15          # exit speed >= (1 + margin) * stall speed [-]
    max_acceleration_g: float = 10.0    # peak acceleration limit [g = 9.81 m/s²]
    min_elongation: float = 0.20        # end-of-stroke strain floor [-] (the cord's own if tighter)
    max_elongation: float = 0.80        # start strain ceiling [-] (the cord's own if tighter)

    def __post_init__(self) -> None:
        # NaN fails every comparison, so a non-finite member breaks its own check (an infinite one too: each
        # range is bounded). Worded only when refused: every case of a batch builds one of these.
        checks = (
            (0 <= self.speed_margin <= MAX_SPEED_MARGIN, "requirements.speed_margin",
             lambda: f"must lie in [0, {MAX_SPEED_MARGIN:g}]"),
            (0 < self.max_acceleration_g <= MAX_ACCELERATION_LIMIT_G, "requirements.max_acceleration_g",
             lambda: f"must lie in (0, {MAX_ACCELERATION_LIMIT_G:g}] g"),
            (0 <= self.min_elongation < self.max_elongation <= 1.0, "requirements.min_elongation",
             lambda: "the window needs 0 <= min_elongation < max_elongation <= 1"),
        )
        for ok, name, message in checks:
            if not ok:
                raise LaunchError("invalid_input", f"{name}: {message()}", field=name)


@dataclass(frozen=True)
class DesignProblem:
    """A sizing request: the vehicle and rail, the cords to choose from, and what to optimise.

    ``cord_length_m`` fixes the un-stretched cord length; ``None`` lets the
    optimiser choose it. ``temperature_c`` and ``derating`` scale every cord's
    force (:meth:`catalog.cord.Cord.force_scale`). ``time_limit_s`` is the
    search's budget of work, in seconds of the reference machine's CPU time
    (:mod:`solver.work`: IPOPT iterations, integration steps and bounds, each
    at a fixed cost), so the same case stops at exactly the same point of its
    work under any load; ``deadline_monotonic_s`` is a
    :func:`time.monotonic` instant, the request's hard stop in wall time
    (:mod:`solver.sizing.budget`).
    """

    vehicle: Vehicle
    rail: Rail
    stall_speed_m_s: float
    cords: tuple[Cord, ...]
    requirements: Requirements = field(default_factory=Requirements)
    objective: Objective = Objective.MIN_PEAK_ACCELERATION
    max_cords: int = 16
    cord_length_m: float | None = None
    alternatives: int = 5
    include_cord_mass: bool = True
    temperature_c: float | None = None
    derating: float = 1.0
    time_limit_s: float | None = None
    deadline_monotonic_s: float | None = None

    @property
    def required_speed_m_s(self) -> float:
        return (1.0 + self.requirements.speed_margin) * self.stall_speed_m_s


@dataclass(frozen=True)
class DesignChoice:
    """A catapult configuration.

    ``preload_force_n`` is the force of the whole set at the end of the stroke:
    the pre-tension the roller setting leaves in the cords.
    """

    cord_id: str
    diameter_mm: float | None
    count: int
    cord_length_m: float
    roller_displacement_m: float
    preload_force_n: float


@dataclass(frozen=True)
class ConstraintMargin:
    """One requirement, how far the design is from it, and whether it binds.

    ``margin`` is positive when satisfied, in the constraint's own unit;
    ``relative_margin`` is ``margin / |limit|``.
    """

    name: str
    value: float
    limit: float
    unit: str
    margin: float
    relative_margin: float
    binding: bool


@dataclass
class DesignCandidate:
    """A feasible design, verified by an independent re-simulation."""

    design: DesignChoice
    performance: LaunchResult
    objective_value: float
    margins: list[ConstraintMargin]


@dataclass
class Diagnosis:
    """Why no design works, and what would make one work (computed, not canned)."""

    binding: list[str]
    message: str
    suggestions: list[str]
    quantities: dict[str, float] = field(default_factory=dict)


@dataclass
class SolverStats:
    candidates: int = 0          # cord × count pairs considered
    pruned: int = 0              # of those, excluded by the analytic bounds
    nlp_solves: int = 0          # IPOPT solves
    nlp_certified: int = 0       # NLP optima certified at a predicted vertex (KKT), without IPOPT
    wall_time_ms: float = 0.0
    timed_out: bool = False


@dataclass
class DesignOutcome:
    """The answer to a :class:`DesignProblem`."""

    success: bool
    status: str                  # "optimal" | "feasible" (time limit hit) | "infeasible" | "time_limit"
    message: str
    required_speed_m_s: float
    best: DesignCandidate | None
    alternatives: list[DesignCandidate]
    diagnosis: Diagnosis | None
    stats: SolverStats
    warnings: list[str] = field(default_factory=list)
    #: Where a fixed cord length made the request infeasible: the best design with the length left free.
    free_length_alternative: DesignCandidate | None = None
