"""POST/GET /api/v1/trade-studies: weighted scoring of launcher types, optionally scored from stored designs."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import ConfigDict, Field, Strict

from app.schemas.base import RequestModel, ResponseModel, StoredResource, quantity

MAX_REQUIREMENTS = 50
MAX_CONCEPTS = 20
MAX_THRESHOLDS = 10
#: Computed scores: five figures for a few concepts is the use; the bound keeps bodies small.
MAX_COMPUTED = 50
MAX_NAME_LENGTH = 200
#: Largest score and weight: totals stay far inside floating point (50 × 1e6 × 1e6).
MAX_SCALE = 1e6

#: The figures of a stored design case a score can be computed from (name → what it is and its unit).
FIGURES: dict[str, tuple[str, str]] = {
    "final_speed_m_s": ("exit speed at the rail end (performance.exit_speed_m_s)", "m/s"),
    "take_off_mass_kg": ("UAV mass the design launches (request.uav.mass_kg)", "kg"),
    "acceleration_g": ("peak acceleration along the stroke (performance.peak_acceleration_g)", "g"),
    "cord_mass_kg": ("mass of all the cords (performance.cords_mass_kg)", "kg"),
    "envelope_length_m": ("rail stroke the launch needs (request.rail.stroke_m)", "m"),
}
Figure = Literal["final_speed_m_s", "take_off_mass_kg", "acceleration_g", "cord_mass_kg", "envelope_length_m"]

#: A score inside ``scores``: a JSON number (not a string or boolean), or null for "not scored yet".
Score = Annotated[float, Strict()] | None
Name = Annotated[str, Field(min_length=1, max_length=MAX_NAME_LENGTH)]

EXAMPLE_REQUIREMENTS = [{"name": "Final Launch Velocity", "weight": 5}, {"name": "LD Mass", "weight": 3},
                        {"name": "Set Up Time < 15 minutes", "weight": 4}]
TRADE_STUDY_EXAMPLE = {
    "name": "three requirements, illustrative scores",
    "scale": {"min": 0, "max": 10},
    "requirements": EXAMPLE_REQUIREMENTS,
    "concepts": [
        {"name": "Pneumatic", "scores": {"Final Launch Velocity": 9, "LD Mass": 4, "Set Up Time < 15 minutes": 5}},
        {"name": "Bungee cord", "scores": {"Final Launch Velocity": 7, "LD Mass": 8, "Set Up Time < 15 minutes": 8}},
        {"name": "RATO", "scores": {"Final Launch Velocity": 10, "LD Mass": 7, "Set Up Time < 15 minutes": 3}},
    ],
}
#: A score computed from a stored design (the bungee concept's speed), in place of its entry in ``scores``.
COMPUTED_EXAMPLE = {"concept": "Bungee cord", "requirement": "Final Launch Velocity", "design_id": "<a design id>",
                    "figure": "final_speed_m_s",
                    "thresholds": [{"at_least": 24, "score": 10}, {"at_least": 21.5, "score": 7},
                                   {"at_least": 18.7, "score": 3}]}


class ScaleIn(RequestModel):
    min: float = quantity(description="Lowest score (not negative: shares are of the maximum)",
                          unit="score points", ge=0, le=MAX_SCALE)
    max: float = quantity(description="Highest score (must exceed min)", unit="score points", gt=0, le=MAX_SCALE)


class RequirementIn(RequestModel):
    name: Name = Field(description="The requirement, unique (case and blanks ignored)")
    weight: float = quantity(description="Its weight; only ratios matter for the ranking", unit="-", ge=0,
                             le=MAX_SCALE)


class ConceptIn(RequestModel):
    name: Name = Field(description="The launcher type, unique (case and blanks ignored)")
    scores: dict[str, Score] = Field(
        max_length=MAX_REQUIREMENTS, description="Score per requirement name, on the scale. A requirement scored "
                                                 "by `computed` is left out here")


class ThresholdIn(RequestModel):
    """One step: the figure is at least (or at most) the bound → this score. The first step met gives the score."""

    score: float = quantity(description="The score of this step, on the scale", unit="score points")
    at_least: float | None = quantity(None, description="Met when the figure ≥ this (higher is better); list "
                                                        "steps by decreasing bound", unit="figure's unit")
    at_most: float | None = quantity(None, description="Met when the figure ≤ this (lower is better); list steps "
                                                       "by increasing bound", unit="figure's unit")


class ComputedScoreIn(RequestModel):
    model_config = ConfigDict(json_schema_extra={"examples": [COMPUTED_EXAMPLE]})

    concept: Name = Field(description="The concept the score is for (a name in `concepts`)")
    requirement: Name = Field(description="The requirement (a name in `requirements`)")
    design_id: str = Field(max_length=36, description="A stored design case (POST /api/v1/designs) with a design")
    figure: Figure = Field(description="; ".join(f"`{k}`: {text} [{unit}]" for k, (text, unit) in FIGURES.items()))
    thresholds: list[ThresholdIn] = Field(min_length=1, max_length=MAX_THRESHOLDS,
                                          description="Best bound first; a figure meeting none scores the scale's "
                                                      "minimum")


class TradeStudyRequest(RequestModel):
    model_config = ConfigDict(json_schema_extra={"examples": [TRADE_STUDY_EXAMPLE]})

    name: str | None = Field(None, max_length=MAX_NAME_LENGTH, description="A label for the study")
    scale: ScaleIn
    requirements: list[RequirementIn] = Field(min_length=1, max_length=MAX_REQUIREMENTS)
    concepts: list[ConceptIn] = Field(min_length=1, max_length=MAX_CONCEPTS)
    computed: list[ComputedScoreIn] = Field(default_factory=list, max_length=MAX_COMPUTED,
                                            description="Scores computed from stored design cases")


class TotalOut(ResponseModel):
    concept: str
    score: float = quantity(description="Σ weight × score", unit="weight × score points")
    share: float = quantity(description="score / max_score", unit="-")
    rank: int = Field(description="1 = best; equal totals keep the request's order")


class DropOneOut(ResponseModel):
    requirement: str = Field(description="The requirement left out")
    ranking: list[str] = Field(description="Concepts best first without it")
    totals: list[float] = quantity(description="Their totals, in the same order", unit="weight × score points")
    leader_changed: bool = Field(description="Another concept ranks first without it")


class RobustnessOut(ResponseModel):
    swap_weight_change: float | None = quantity(
        description="The smallest change of one weight (signed; negative = lower it) that reverses the first two "
                    "concepts: just past it the second leads, just short of it the first does. 0 when they tie; "
                    "null when no single weight can (or with one concept)", unit="-")
    requirement: str | None = Field(description="Whose weight that is")
    first: str | None = Field(None, description="The concept ranked first")
    second: str | None = Field(None, description="The concept ranked second")
    lead: float | None = quantity(None, description="first's total − second's", unit="weight × score points")
    new_weight: float | None = quantity(None, description="That requirement's weight at the tie", unit="-")
    drop_one: list[DropOneOut] = Field(description="The ranking with each requirement left out in turn")


class ThresholdOut(ResponseModel):
    score: float
    at_least: float | None = None
    at_most: float | None = None


class ComputedScoreOut(ResponseModel):
    concept: str
    requirement: str
    design_id: str
    figure: str
    value: float = Field(description="The design's figure, in `unit`, as the stored case answered it")
    unit: str
    source: str = Field(description="Where in the stored design case the figure is")
    score: float = quantity(description="The score the thresholds give it", unit="score points")
    threshold: ThresholdOut | None = Field(description="The step met; null: none, so the scale's minimum")


class TradeStudyLinks(ResponseModel):
    self: str
    csv: str
    chart: str
    report: str


class TradeStudyResponse(StoredResource):
    """A stored trade study: totals best first, robustness of the ranking, and which scores were computed."""

    kind: Literal["trade_study"] = "trade_study"
    name: str | None
    status: Literal["ranked", "tied"] = Field(description="tied: the first two have the same total")
    success: bool
    message: str
    request: dict[str, Any] = Field(description="The request as understood")
    scale: dict[str, float]
    totals: list[TotalOut] = Field(description="Best first")
    max_score: float = quantity(description="Σ weight × scale.max: the most any concept could score",
                                unit="weight × score points")
    robustness: RobustnessOut
    computed_scores: list[ComputedScoreOut] = Field(description="The scores computed from stored design cases")
    scores: dict[str, dict[str, float]] = Field(description="The score table used (concept → requirement → "
                                                            "score), computed scores included")
    links: TradeStudyLinks


class TemplateRequirement(ResponseModel):
    name: str
    weight: float | None = Field(description="Left for the team (null)")
    figure: str | None = Field(None, description="The design figure a score can be computed from, where there is "
                                                 "one")


class TemplateConcept(ResponseModel):
    name: str
    description: str
    scores: dict[str, float | None] = Field(description="Left for the team (null)")


class PaperTotal(ResponseModel):
    concept: str
    score: float
    of: float | None


class TradeStudyTemplate(ResponseModel):
    """Table 1's requirements and the five launcher categories, weights and scores left for the team."""

    description: str
    source: str
    scale: dict[str, float | None]
    requirements: list[TemplateRequirement]
    concepts: list[TemplateConcept]
    paper_totals: list[PaperTotal] = Field(description="The totals the paper quotes from its Fig. 1 (not its "
                                                       "per-requirement scores, which its text does not give)")
