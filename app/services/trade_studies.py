"""Trade studies: scores computed from stored design cases, the study evaluated by :mod:`solver.trade_study`,
stored whole, read back; the template from the paper's Table 1."""

from __future__ import annotations

from typing import Any

from sqlalchemy.orm import Session

from app.core.db import read_transaction, write_transaction
from app.core.errors import Problem, not_found
from app.models import DesignCase, TradeStudy, new_id, utc_now
from app.schemas.trade_studies import FIGURES, TradeStudyRequest
from solver import trade_study as ts

API_PREFIX = "/api/v1/trade-studies"
REPORT_PREFIX = "/trade-studies"

#: Which requirement of the paper's Table 1 each design figure can score.
TEMPLATE_FIGURES = {
    "Final Launch Velocity": "final_speed_m_s",
    "Maximum Take-off Mass": "take_off_mass_kg",
    "LD Mass": "cord_mass_kg",
    "Maximum Length of the Launch Envelope": "envelope_length_m",
    "Acceleration at Launch ≤ 10G": "acceleration_g",
}

#: figure → (block of the stored case, key): where the stored case holds it.
FIGURE_SOURCES = {
    "final_speed_m_s": ("performance", "exit_speed_m_s"),
    "take_off_mass_kg": ("request", "uav", "mass_kg"),
    "acceleration_g": ("performance", "peak_acceleration_g"),
    "cord_mass_kg": ("performance", "cords_mass_kg"),
    "envelope_length_m": ("request", "rail", "stroke_m"),
}


def field_problem(location: tuple[str | int, ...], reason: str, value: Any = None) -> Problem:
    """A 422 naming one field of the body (the same shape as the schema's validation errors)."""
    field = ".".join(str(part) for part in location)
    entry: dict[str, Any] = {"location": ["body", *location], "field": field, "reason": reason,
                             "type": "value_error"}
    if value is None or isinstance(value, (bool, int, float, str)):
        entry["input"] = value
    return Problem(422, f"1 invalid field: {field}: {reason}", slug="validation-error",
                   title="The request is not valid", errors=[entry])


def _study_problem(exc: ts.TradeStudyError) -> Problem:
    return field_problem(exc.location, exc.reason, exc.value)


# -- scores from stored designs ---------------------------------------------------------------------
def design_figure(case: DesignCase, figure: str, where: tuple[str | int, ...]) -> tuple[float, str]:
    """The figure as the stored case answered it, and where it sits in the case."""
    if case.response.get("design") is None:
        raise field_problem((*where, "design_id"), f"design case {case.id} is {case.status}: it has no design, so "
                                                   "no figure to score (see its diagnosis)", case.id)
    path = FIGURE_SOURCES[figure]
    value: Any = case.request if path[0] == "request" else case.response
    for key in path[1:] if path[0] == "request" else path:
        value = value[key]
    return float(value), ".".join(path)


def _computed_scores(session: Session, body: TradeStudyRequest, scale: ts.Scale) -> list[dict[str, Any]]:
    concepts = {c.name: c for c in body.concepts}
    requirements = {r.name for r in body.requirements}
    seen: dict[tuple[str, str], int] = {}
    out = []
    for i, item in enumerate(body.computed):
        where = ("computed", i)
        if item.concept not in concepts:
            raise field_problem((*where, "concept"), f"{item.concept!r} is not a concept of the study", item.concept)
        if item.requirement not in requirements:
            raise field_problem((*where, "requirement"), f"{item.requirement!r} is not a requirement of the study",
                                item.requirement)
        if concepts[item.concept].scores.get(item.requirement) is not None:
            raise field_problem((*where, "requirement"), f"{item.concept!r} already has a score for "
                                                         f"{item.requirement!r} in concepts: give it one way")
        pair = (item.concept, item.requirement)
        if pair in seen:
            raise field_problem((*where, "requirement"), f"{item.concept!r} × {item.requirement!r} is computed "
                                                         f"already by computed.{seen[pair]}")
        seen[pair] = i
        thresholds = [ts.Threshold(t.score, t.at_least, t.at_most) for t in item.thresholds]
        try:
            ts.check_thresholds(thresholds, scale, (*where, "thresholds"))
        except ts.TradeStudyError as exc:
            raise _study_problem(exc) from None
        with read_transaction(session):
            case = session.get(DesignCase, item.design_id)
        if case is None:
            raise field_problem((*where, "design_id"), f"no design case with id {item.design_id!r}", item.design_id)
        value, source = design_figure(case, item.figure, where)
        match = ts.threshold_score(value, thresholds, scale)
        out.append({"concept": item.concept, "requirement": item.requirement, "design_id": case.id,
                    "figure": item.figure, "value": value, "unit": FIGURES[item.figure][1], "source": source,
                    "score": match.score,
                    "threshold": None if match.index is None else
                    item.thresholds[match.index].model_dump(exclude_none=True)})
    return out


# -- the study ----------------------------------------------------------------------------------------
def links(study_id: str) -> dict[str, str]:
    base = f"{API_PREFIX}/{study_id}"
    return {"self": base, "csv": f"{base}?format=csv", "chart": f"{base}/chart.svg",
            "report": f"{REPORT_PREFIX}/{study_id}"}


def evaluate(session: Session, body: TradeStudyRequest) -> dict[str, Any]:
    """The answer's figures (without id and links): totals, robustness, computed scores, the score table."""
    scale = ts.Scale(body.scale.min, body.scale.max)
    try:
        ts.check_scale(scale)
        ts.check_requirements([ts.Requirement(r.name, r.weight) for r in body.requirements])
        ts.check_unique_names([c.name for c in body.concepts], "concepts")
    except ts.TradeStudyError as exc:
        raise _study_problem(exc) from None
    computed = _computed_scores(session, body, scale)
    filled = {c.name: dict(c.scores) for c in body.concepts}
    for item in computed:
        filled[item["concept"]][item["requirement"]] = item["score"]
    try:
        result = ts.evaluate(scale, [ts.Requirement(r.name, r.weight) for r in body.requirements],
                             [ts.Concept(c.name, filled[c.name]) for c in body.concepts])
    except ts.TradeStudyError as exc:
        raise _study_problem(exc) from None
    swap = result.swap
    robustness = {
        "swap_weight_change": swap.weight_change if swap else None,
        "requirement": swap.requirement if swap else None,
        "first": swap.first if swap else None, "second": swap.second if swap else None,
        "lead": swap.lead if swap else None, "new_weight": swap.new_weight if swap else None,
        "drop_one": [{"requirement": d.requirement, "ranking": list(d.ranking), "totals": list(d.totals),
                      "leader_changed": d.leader_changed} for d in result.drop_one]}
    return {"status": result.status, "success": True, "message": result.message,
            "scale": {"min": scale.min, "max": scale.max},
            "totals": [{"concept": t.concept, "score": t.score, "share": t.share, "rank": rank}
                       for rank, t in enumerate(result.totals, start=1)],
            "max_score": result.max_score, "robustness": robustness, "computed_scores": computed,
            "scores": result.scores}


def create(session: Session, body: TradeStudyRequest) -> dict[str, Any]:
    """Evaluate the study and store it whole (request as understood, answer as answered)."""
    answer = evaluate(session, body)
    request = body.model_dump(mode="json")
    study_id, created_at = new_id(), utc_now()
    response = {"id": study_id, "kind": "trade_study", "name": body.name, "created_at": created_at.isoformat(),
                **answer, "request": request, "links": links(study_id)}
    with write_transaction(session):
        session.add(TradeStudy(id=study_id, created_at=created_at, name=body.name, status=answer["status"],
                               request=request, response=response))
    return response


def get(session: Session, study_id: str) -> dict[str, Any]:
    with read_transaction(session):
        study = session.get(TradeStudy, study_id)
    if study is None:
        raise not_found("trade study", study_id)
    return study.response


def template() -> dict[str, Any]:
    """Table 1 and the five categories, every weight and score null: the paper's text gives none of them."""
    names = ts.PAPER_REQUIREMENTS
    return {
        "description": "The paper's essential requirements (Table 1) and its five launcher categories. Weights, "
                       "scale and scores are left for the team: the paper's Fig. 1 (after Francis 2010) ranks "
                       "bungee cord first with 326.8 points of a total of 394, pneumatic second with 320 and RATO "
                       "third with 279, but its text gives neither the weights nor the per-requirement scores, "
                       "so none are filled in here. Fill them in (or compute the bungee cord's from a stored "
                       "design with `computed`, the figure named per requirement) and POST the study.",
        "source": ts.PAPER_SOURCE,
        "scale": {"min": None, "max": None},
        "requirements": [{"name": name, "weight": None, "figure": TEMPLATE_FIGURES.get(name)} for name in names],
        "concepts": [{"name": name, "description": wording, "scores": {r: None for r in names}}
                     for name, wording in ts.LAUNCHER_TYPES],
        "paper_totals": [{"concept": c, "score": s, "of": of} for c, s, of in ts.PAPER_TOTALS],
    }
