"""A cord as the solver uses it: curves, limits and mass, ready to evaluate.

:class:`Cord` is the runtime form of a catalogue entry (built-in or a user's).
The file format and its validation live in :mod:`catalog.schema`; this class
only holds checked data and answers the solver's questions.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from catalog.curves import CurveFit, ForceCurve, fit_to_slots
from catalog.quality import force_band

#: Working window recommended by cord makers (the paper, "Dynamic System Description").
DEFAULT_MIN_ELONGATION = 0.20
DEFAULT_MAX_ELONGATION = 0.80
#: Never stretch a cord past 100 % (the paper).
DEFAULT_STRAIN_LIMIT = 1.0


@dataclass(frozen=True)
class Cord:
    """One cord type: the force of a single cord against strain, and its limits.

    ``temperature_coefficient_per_k`` is the relative change of force per
    kelvin above ``reference_temperature_c`` (None: unknown, no correction).
    """

    id: str
    loading: ForceCurve
    name: str = ""
    manufacturer: str = ""
    diameter_mm: float | None = None
    unloading: ForceCurve | None = None
    min_elongation: float = DEFAULT_MIN_ELONGATION
    max_elongation: float = DEFAULT_MAX_ELONGATION
    strain_limit: float = DEFAULT_STRAIN_LIMIT
    rated_load_n: float | None = None
    breaking_load_n: float | None = None
    mass_kg_per_m: float | None = None
    temperature_coefficient_per_k: float | None = None
    reference_temperature_c: float = 20.0
    builtin: bool = False
    sources: dict[str, dict[str, str]] = field(default_factory=dict)
    #: Caveats a designer should see with any result using this cord (e.g. hysteresis, derived data).
    notes: tuple[str, ...] = ()
    #: ``published``, ``measured`` or ``estimated`` (:mod:`catalog.quality`); None: not stated (an inline cord).
    data_quality: str | None = None
    #: How curves of more than :data:`catalog.curves.MAX_SEGMENTS` segments were fitted onto that many
    #: (set on construction; empty: the curves are the data's own).
    curve_fit: tuple[CurveFit, ...] = field(default=(), compare=False)

    def __post_init__(self) -> None:
        # Every solver function is built per segment slot, so a curve of many points is fitted
        # once here, and the NLP, the simulator and every check see the same fitted curve.
        fitted, fits = fit_to_slots({"loading": self.loading, "unloading": self.unloading})
        if fits:
            object.__setattr__(self, "loading", fitted["loading"])
            object.__setattr__(self, "unloading", fitted["unloading"])
            object.__setattr__(self, "curve_fit", tuple(self.curve_fit) + fits)

    @property
    def force_band(self) -> tuple[float, float] | None:
        """Factors (low, high) on the force that bracket the real cord's, for an estimated cord [-]."""
        return force_band(self.data_quality)

    @property
    def launch_branch(self) -> str:
        """``unloading`` where the cord has that branch (the launch unloads it), else ``loading``."""
        return "unloading" if self.unloading is not None else "loading"

    def force_scale(self, temperature_c: float | None = None, derating: float = 1.0) -> float:
        """Factor on the catalogue force for temperature [°C] and an ageing derating [-]."""
        if not 0 < derating <= 1.5:
            raise ValueError(f"cord {self.id}: derating factor must lie in (0, 1.5], got {derating}")
        scale = derating
        if temperature_c is not None and self.temperature_coefficient_per_k is not None:
            scale *= 1.0 + self.temperature_coefficient_per_k * (temperature_c - self.reference_temperature_c)
        if scale <= 0:
            raise ValueError(f"cord {self.id}: temperature {temperature_c} °C gives a non-positive force")
        return scale

    def launch_curve(self) -> ForceCurve:
        """The branch the launch runs on, unscaled."""
        return self.unloading if self.unloading is not None else self.loading

    def window(self, min_elongation: float | None = None, max_elongation: float | None = None) -> tuple[float, float]:
        """The tighter of a request's window and the cord's own [-], inside the curve's data."""
        curve = self.launch_curve()
        lo = max(self.min_elongation, min_elongation if min_elongation is not None else self.min_elongation,
                 curve.strain_min)
        hi = min(self.max_elongation, max_elongation if max_elongation is not None else self.max_elongation,
                 curve.strain_max, self.strain_limit)
        return lo, hi

    def assumption_notes(self, temperature_c: float | None = None) -> list[str]:
        """What a result with this cord assumed where data are missing, plus the entry's own notes."""
        out = []
        if self.unloading is None:
            out.append(f"cord {self.id}: no unloading branch is known; the launch runs on the loading curve "
                       "(hysteresis neglected)")
        note = self.temperature_note(temperature_c)
        if note:
            out.append(note)
        out.extend(f"cord {self.id}: {fit.text()}" for fit in self.curve_fit)
        out.extend(f"cord {self.id}: {n}" for n in self.notes)
        return out

    def temperature_note(self, temperature_c: float | None) -> str | None:
        """Say when a temperature was given but the cord has no coefficient to apply it."""
        if temperature_c is not None and self.temperature_coefficient_per_k is None:
            return (f"cord {self.id}: no stiffness temperature coefficient is known; "
                    f"the catalogue force is used unchanged at {temperature_c:g} °C")
        return None
