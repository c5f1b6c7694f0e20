"""Weighted-scoring trade study of launcher types (the QFD-style benchmark of the paper's Fig. 1).

Each concept (pneumatic, hydraulic, bungee cord, ...) is scored against each
requirement on a stated scale; a concept's total is the weighted sum
``Σ weight_r · score_r`` and its share is the total over the most any concept
could score, ``Σ weight_r · scale.max``.

Robustness of the ranking is answered exactly. The lead of the first concept
over the second, ``D = Σ w_r·(s1_r − s2_r)``, is linear in each weight, so
changing the weight of requirement ``r`` alone by ``δ`` gives
``D + δ·(s1_r − s2_r)``: the two tie at ``δ = −D / (s1_r − s2_r)``, and the
smallest ``|δ|`` over the requirements (weights staying non-negative) is the
margin. Dropping a requirement is setting its weight to zero.

Scores of quantitative requirements can come from a figure (an exit speed, a
cord mass, ...) mapped onto the scale by thresholds (:func:`threshold_score`).

Pure Python: no web or database code. Bad input raises :class:`TradeStudyError`
(a ``ValueError``) whose ``location`` names the offending entry, e.g.
``("concepts", 2, "scores", "LD Mass")``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

#: The status of a study whose first two concepts have the same total (request order breaks the tie).
TIED = "tied"
RANKED = "ranked"


Location = tuple[str | int, ...]


class TradeStudyError(ValueError):
    """An input the study cannot use: ``location`` is its path (list entries by index), ``field`` the same dotted."""

    def __init__(self, location: Location, message: str, value: object = None):
        self.location = tuple(location)
        self.field = ".".join(str(part) for part in self.location)
        self.reason = message
        self.value = value
        super().__init__(f"{self.field}: {message}")


@dataclass(frozen=True)
class Scale:
    """The score range every score must lie in, e.g. 0 … 10, from 0 up (shares are of the maximum) [score points]."""

    min: float
    max: float


@dataclass(frozen=True)
class Requirement:
    """A customer requirement and its weight [-] (any non-negative number; only ratios matter for ranking)."""

    name: str
    weight: float


@dataclass(frozen=True)
class Concept:
    """A launcher type and its score per requirement name (``None`` or absent = missing) [score points]."""

    name: str
    scores: Mapping[str, float | None]


@dataclass(frozen=True)
class Threshold:
    """One step of a figure-to-score map: the figure is ``at_least`` or ``at_most`` a bound [the figure's unit]."""

    score: float
    at_least: float | None = None
    at_most: float | None = None

    @property
    def bound(self) -> float:
        return self.at_least if self.at_least is not None else self.at_most  # type: ignore[return-value]

    def met_by(self, figure: float) -> bool:
        return figure >= self.bound if self.at_least is not None else figure <= self.bound


@dataclass(frozen=True)
class ThresholdMatch:
    """The score a figure maps onto, and which threshold gave it (``None``: none met, the scale's minimum)."""

    score: float
    index: int | None


@dataclass(frozen=True)
class Total:
    concept: str
    score: float          # weighted total [weight × score points]
    share: float          # score / max_score [-]


@dataclass(frozen=True)
class WeightSwap:
    """The smallest change of one weight that reverses the order of the first two concepts.

    ``weight_change`` is signed (negative: lower that weight); just past it the
    second concept leads, just short of it the first still does. ``None`` when
    no single weight can do it (the first scores at least as high as the second
    on every requirement whose weight could rise, and lowering weights to zero
    is not enough).
    """

    first: str
    second: str
    lead: float                           # first's total − second's [weight × score points]
    requirement: str | None
    weight_change: float | None
    new_weight: float | None


@dataclass(frozen=True)
class DropOne:
    """The ranking (best first) with one requirement left out."""

    requirement: str
    ranking: tuple[str, ...]
    totals: tuple[float, ...]
    leader_changed: bool


@dataclass(frozen=True)
class StudyResult:
    status: str                           # ranked | tied
    message: str
    totals: tuple[Total, ...]             # best first; equal totals keep the request's order
    max_score: float
    swap: WeightSwap | None               # None with a single concept
    drop_one: tuple[DropOne, ...]
    scores: dict[str, dict[str, float]] = field(default_factory=dict)   # the score table used

    @property
    def ranking(self) -> tuple[str, ...]:
        return tuple(t.concept for t in self.totals)


# -- checks ---------------------------------------------------------------------------------------------
def _finite(value: float, where: Location) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise TradeStudyError(where, f"must be a finite number, got {value!r}", value)
    return float(value)


def check_scale(scale: Scale) -> None:
    low, high = _finite(scale.min, ("scale", "min")), _finite(scale.max, ("scale", "max"))
    if low < 0:
        raise TradeStudyError(("scale", "min"), f"must not be negative, got {low:g}: a share of the maximum "
                                                "needs scores from 0 up", low)
    if not high > low:
        raise TradeStudyError(("scale", "max"), f"must exceed scale.min ({low:g}), got {high:g}")


def check_score(score: float, scale: Scale, where: Location) -> float:
    value = _finite(score, where)
    if not scale.min <= value <= scale.max:
        raise TradeStudyError(where, f"{value:g} is off the scale {scale.min:g} … {scale.max:g}", value)
    return value


def check_unique_names(names: Sequence[str], where: str) -> None:
    """Names must differ, ignoring case and surrounding blanks (two "LD Mass" rows would be ambiguous)."""
    seen: dict[str, int] = {}
    for i, name in enumerate(names):
        if not name.strip():
            raise TradeStudyError((where, i, "name"), "must not be empty")
        key = name.strip().casefold()
        if key in seen:
            raise TradeStudyError((where, i, "name"), f"{name!r} repeats {where}.{seen[key]}.name: give each a "
                                                      "different name", name)
        seen[key] = i


def check_requirements(requirements: Sequence[Requirement]) -> None:
    if not requirements:
        raise TradeStudyError(("requirements",), "give at least one requirement")
    check_unique_names([r.name for r in requirements], "requirements")
    for i, requirement in enumerate(requirements):
        weight = _finite(requirement.weight, ("requirements", i, "weight"))
        if weight < 0:
            raise TradeStudyError(("requirements", i, "weight"), f"must not be negative, got {weight:g}", weight)
    if not any(r.weight > 0 for r in requirements):
        raise TradeStudyError(("requirements",), "every weight is zero: give at least one requirement a "
                                                 "positive weight")


def check_concepts(concepts: Sequence[Concept], requirements: Sequence[Requirement], scale: Scale) -> None:
    if not concepts:
        raise TradeStudyError(("concepts",), "give at least one concept")
    check_unique_names([c.name for c in concepts], "concepts")
    names = [r.name for r in requirements]
    for i, concept in enumerate(concepts):
        for key in concept.scores:
            if key not in names:
                raise TradeStudyError(("concepts", i, "scores", key), f"is not a requirement; the requirements "
                                                                      f"are {', '.join(map(repr, names))}")
        for name in names:
            where = ("concepts", i, "scores", name)
            score = concept.scores.get(name)
            if score is None:
                raise TradeStudyError(where, f"missing score of {concept.name!r} for {name!r}: give one on the "
                                             f"scale {scale.min:g} … {scale.max:g}")
            check_score(score, scale, where)


def check_thresholds(thresholds: Sequence[Threshold], scale: Scale, where: Location = ("thresholds",)) -> None:
    """One kind (all ``at_least`` or all ``at_most``), listed best bound first so every step can be reached."""
    if not thresholds:
        raise TradeStudyError(where, "give at least one threshold")
    for i, step in enumerate(thresholds):
        if (step.at_least is None) == (step.at_most is None):
            raise TradeStudyError((*where, i), "give exactly one of at_least or at_most")
        _finite(step.bound, (*where, i, "at_least" if step.at_least is not None else "at_most"))
        check_score(step.score, scale, (*where, i, "score"))
    kind = "at_least" if thresholds[0].at_least is not None else "at_most"
    for i, (before, step) in enumerate(zip(thresholds, thresholds[1:]), start=1):
        if (step.at_least is not None) != (kind == "at_least"):
            raise TradeStudyError((*where, i), f"mixes at_least and at_most: use {kind} in every threshold")
        ordered = step.bound < before.bound if kind == "at_least" else step.bound > before.bound
        if not ordered:
            order = "decreasing" if kind == "at_least" else "increasing"
            raise TradeStudyError((*where, i, kind), f"{step.bound:g} after {before.bound:g}: list the bounds "
                                                     f"strictly {order} (the first one met gives the score)")


# -- scoring --------------------------------------------------------------------------------------------
def threshold_score(figure: float, thresholds: Sequence[Threshold], scale: Scale) -> ThresholdMatch:
    """The score of the first threshold ``figure`` meets, else the scale's minimum.

    Parameters
    ----------
    figure : the design's figure [the thresholds' unit]
    thresholds : best bound first, e.g. at_least 24 → 10, at_least 21.5 → 7 for a speed [m/s]
    scale : the study's scale
    """
    check_thresholds(thresholds, scale)
    value = _finite(figure, ("figure",))
    for i, step in enumerate(thresholds):
        if step.met_by(value):
            return ThresholdMatch(float(step.score), i)
    return ThresholdMatch(float(scale.min), None)


def weighted_total(weights: Mapping[str, float], scores: Mapping[str, float]) -> float:
    """``Σ weight_r · score_r`` over the requirements [weight × score points] (fsum: exact-as-possible)."""
    return math.fsum(weight * scores[name] for name, weight in weights.items())


def _ranked(weights: Mapping[str, float], table: Mapping[str, Mapping[str, float]]) -> list[tuple[str, float]]:
    """(concept, total) best first; equal totals keep the table's order (a stable sort)."""
    totals = [(name, weighted_total(weights, scores)) for name, scores in table.items()]
    return sorted(totals, key=lambda item: -item[1])


def weight_swap(weights: Mapping[str, float], first: Mapping[str, float], second: Mapping[str, float],
                names: tuple[str, str]) -> WeightSwap:
    """The exact smallest single-weight change that makes ``second`` outscore ``first`` (see the module doc)."""
    lead = weighted_total(weights, first) - weighted_total(weights, second)
    best: tuple[float, str] | None = None
    for requirement, weight in weights.items():
        difference = first[requirement] - second[requirement]
        if difference == 0:
            continue
        change = -lead / difference
        # Lowering a weight works only while it stays positive: at zero the two merely tie.
        if change < 0 and -change >= weight and lead > 0:
            continue
        if best is None or abs(change) < abs(best[0]):
            best = (change, requirement)
    if best is None:
        return WeightSwap(names[0], names[1], lead, None, None, None)
    change, requirement = best
    change = 0.0 if lead == 0 else change
    return WeightSwap(names[0], names[1], lead, requirement, change, weights[requirement] + change)


def evaluate(scale: Scale, requirements: Sequence[Requirement], concepts: Sequence[Concept]) -> StudyResult:
    """Totals, ranking, shares and robustness of a weighted-scoring study.

    Parameters
    ----------
    scale : the range of every score [score points]
    requirements : names and non-negative weights [-]
    concepts : names and a score for every requirement [score points]

    Raises
    ------
    TradeStudyError : a score off the scale or missing, a negative weight, a duplicate name
    """
    check_scale(scale)
    check_requirements(requirements)
    check_concepts(concepts, requirements, scale)
    weights = {r.name: float(r.weight) for r in requirements}
    table = {c.name: {r.name: float(c.scores[r.name]) for r in requirements} for c in concepts}  # type: ignore[arg-type]
    max_score = math.fsum(w * scale.max for w in weights.values())

    ranked = _ranked(weights, table)
    totals = tuple(Total(name, score, score / max_score) for name, score in ranked)
    swap = None
    if len(ranked) > 1:
        (a, _), (b, _) = ranked[0], ranked[1]
        swap = weight_swap(weights, table[a], table[b], (a, b))

    drops = []
    for requirement in weights:
        dropped = _ranked({k: (0.0 if k == requirement else w) for k, w in weights.items()}, table)
        drops.append(DropOne(requirement, tuple(n for n, _ in dropped), tuple(s for _, s in dropped),
                             dropped[0][0] != ranked[0][0]))

    status = TIED if swap is not None and swap.lead == 0 else RANKED
    return StudyResult(status, _message(totals, max_score, swap, status), totals, max_score, swap, tuple(drops),
                       table)


def _message(totals: tuple[Total, ...], max_score: float, swap: WeightSwap | None, status: str) -> str:
    best = totals[0]
    text = f"{best.concept} ranks first with {best.score:.4g} of {max_score:.4g} ({100 * best.share:.1f} %)"
    if swap is None:
        return text + "; it is the only concept"
    if status == TIED:
        return text + f", tied with {swap.second} (request order breaks the tie)"
    text += f", {swap.lead:.4g} ahead of {swap.second}"
    if swap.weight_change is None:
        return text + "; no change of a single weight reverses the two"
    return text + (f"; changing the weight of {swap.requirement!r} by {swap.weight_change:+.4g} "
                   f"(to {swap.new_weight:.4g}) would reverse the two")


# -- the paper's study, without its scores ---------------------------------------------------------------
#: Where the requirements and categories below come from.
PAPER_SOURCE = ("Novaković & Medar 2013, Scientific Technical Review 63(3): Table 1 (final list of essential "
                "requirements) and the five launcher categories of its introduction; Fig. 1 after J. Francis, "
                "final thesis report, UNSW@ADFA 2010")

#: Table 1 of the paper, left column then right column, in its own words.
PAPER_REQUIREMENTS = (
    "Final Launch Velocity",
    "Maximum Take-off Mass",
    "Operational Temperature Range",
    "LD Mass",
    "Maximum Length of the Launch Envelope",
    "Acceleration at Launch ≤ 10G",
    "Launching Angle Range",
    "Launching Remote Control",
    "Set Up Time < 15 minutes",
    "LD Disassembling for storage",
    "Number of the Set Up Personnel",
    "LD Safety, Reliability and easiness to operate",
)

#: The paper's five categories of launching devices (LD): our short name, and the paper's wording.
LAUNCHER_TYPES = (
    ("Pneumatic", "Pneumatic"),
    ("Hydraulic", "Hydraulic"),
    ("Bungee cord", "Bungee cord (the launcher this service sizes)"),
    ("Kinetic energy", "Kinetic Energy"),
    ("RATO", "Rocket Assisted Take-off (RATO)"),
)

#: The totals the paper quotes from Fig. 1 (its text gives no per-requirement scores and no weights).
PAPER_TOTALS = (("Bungee cord", 326.8, 394.0), ("Pneumatic", 320.0, None), ("RATO", 279.0, None))
