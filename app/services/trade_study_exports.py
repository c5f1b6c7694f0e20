"""A stored trade study as CSV (the scoring matrix) and as a bar chart like the paper's Fig. 1 (SVG)."""

from __future__ import annotations

import csv
import io
from typing import Any

from matplotlib import colormaps
from matplotlib.figure import Figure      # the object API: no pyplot global state, safe off the main thread


def study_csv(study: dict[str, Any]) -> str:
    """The matrix a spreadsheet holds: one row per requirement (weight, then each concept's score, best concept
    first), then the totals, shares and ranks; computed scores are listed after a blank line."""
    order = [t["concept"] for t in study["totals"]]
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(["requirement", "weight", *order])
    for requirement in study["request"]["requirements"]:
        name = requirement["name"]
        writer.writerow([name, requirement["weight"], *(study["scores"][c][name] for c in order)])
    writer.writerow(["total", study["max_score"], *(t["score"] for t in study["totals"])])
    writer.writerow(["share", 1.0, *(t["share"] for t in study["totals"])])
    writer.writerow(["rank", "", *(t["rank"] for t in study["totals"])])
    if study["computed_scores"]:
        writer.writerow([])
        writer.writerow(["computed_concept", "computed_requirement", "design_id", "figure", "value", "unit", "score"])
        for item in study["computed_scores"]:
            writer.writerow([item["concept"], item["requirement"], item["design_id"], item["figure"], item["value"],
                             item["unit"], item["score"]])
    return out.getvalue()


def study_svg(study: dict[str, Any]) -> bytes:
    buffer = io.BytesIO()
    study_figure(study).savefig(buffer, format="svg", metadata={"Date": None})
    return buffer.getvalue()


def study_figure(study: dict[str, Any]) -> Figure:
    """One bar per concept, best first, stacked by requirement (weight × score; hatched where the score was
    computed from a design), its total above it and the maximum as a dashed line."""
    totals = study["totals"]
    concepts = [t["concept"] for t in totals]
    requirements = study["request"]["requirements"]
    colours = colormaps["tab20"].resampled(max(len(requirements), 1))
    figure = Figure(figsize=(9, 5.4), layout="constrained")
    axis = figure.add_subplot()
    positions = list(range(len(concepts)))
    bottom = [0.0] * len(concepts)
    computed = {(item["concept"], item["requirement"]) for item in study["computed_scores"]}
    for k, requirement in enumerate(requirements):
        heights = [requirement["weight"] * study["scores"][c][requirement["name"]] for c in concepts]
        bars = axis.bar(positions, heights, bottom=bottom, color=colours(k), edgecolor="white", linewidth=0.5,
                        label=requirement["name"])
        for bar, concept in zip(bars, concepts):
            if (concept, requirement["name"]) in computed:      # scored from a stored design
                bar.set_hatch("//")
        bottom = [b + h for b, h in zip(bottom, heights)]
    for x, total in zip(positions, totals):
        axis.annotate(f"{total['score']:.4g} ({100 * total['share']:.1f} %)", (x, total["score"]),
                      xytext=(0, 3), textcoords="offset points", ha="center", va="bottom", fontsize="small")
    axis.axhline(study["max_score"], color="0.3", linestyle="--", linewidth=1,
                 label=f"maximum {study['max_score']:.4g}")
    axis.set_xticks(positions, concepts)
    axis.set_ylabel("weighted score [Σ weight × score]")
    axis.set_ylim(0, 1.12 * study["max_score"])
    axis.grid(True, axis="y", alpha=0.3)
    axis.set_title(study.get("name") or "Launcher trade study")
    axis.legend(loc="upper left", bbox_to_anchor=(1.01, 1), fontsize="x-small", title="requirement",
                title_fontsize="small")
    return figure
