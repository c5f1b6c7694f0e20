from __future__ import annotations

from pydantic import Field

from app.schemas.base import ResponseModel, served_form
from app.schemas.designs import DesignPage, DesignResponse


class Point(ResponseModel):
    x_m: float


class PointWithLabel(ResponseModel):
    x_m: float
    label: str | None = None


class PointLabelledOtherwise(ResponseModel):
    x_m: float
    label: str | None = Field("origin")


class Cloud(ResponseModel):
    points: list[Point]


class CloudOfLabelled(ResponseModel):
    points: list[PointWithLabel]


def test_the_served_form_changes_with_a_member_a_default_or_a_nested_model():
    forms = [served_form(model) for model in (Point, PointWithLabel, PointLabelledOtherwise, Cloud, CloudOfLabelled)]
    assert len(set(forms)) == len(forms)
    assert all(len(form) == 32 and int(form, 16) >= 0 for form in forms)   # fits designs.served_form


def test_the_served_form_of_a_model_is_the_same_in_every_process():
    import subprocess
    import sys

    other = subprocess.run([sys.executable, "-c", "from app.schemas.base import served_form; "
                            "from app.schemas.designs import DesignResponse; print(served_form(DesignResponse))"],
                           capture_output=True, text=True, check=True)
    assert other.stdout.strip() == served_form(DesignResponse) != served_form(DesignPage)
