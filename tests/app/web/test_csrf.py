"""The design form refuses cross-site posts: a foreign Origin (the hostile client's ``http://evil.example``), a
browser's post without the form's token, a forged token; a post from the form itself goes through."""

from __future__ import annotations

import re

import pytest

from app.web import forms
from tests.app.helpers import assert_problem

OWN_ORIGIN = "http://testserver"          # TestClient's host


def form_token(client) -> str:
    page = client.get("/designs/new")
    return re.search(r'name="csrf_token" value="([^"]+)"', page.text).group(1)


def stored_total(client) -> int:
    return client.get("/api/v1/designs", params={"limit": 1}).json()["total"]


def form(**extra: str) -> dict:
    values = forms.initial_values()
    values["search.alternatives"] = "0"
    values.update(extra)
    return values


@pytest.mark.parametrize("headers", [
    {"Origin": "http://evil.example"},
    {"Origin": "null"},                                       # a sandboxed or file:// page
    {"Referer": "http://evil.example/page.html"},
    {"Sec-Fetch-Site": "cross-site", "Origin": OWN_ORIGIN},
])
def test_a_cross_site_post_is_refused_and_stores_nothing(client, headers):
    before = stored_total(client)
    response = client.post("/designs/new", data=form(csrf_token=form_token(client)), headers=headers,
                           follow_redirects=False)
    document = assert_problem(response, 403)
    assert document["type"] == "/problems/csrf"
    assert stored_total(client) == before


@pytest.mark.parametrize("token", [None, "", "1700000000.deadbeef"])
def test_a_browser_post_without_a_valid_token_is_refused(client, token):
    data = form() if token is None else form(csrf_token=token)
    response = client.post("/designs/new", data=data, headers={"Origin": OWN_ORIGIN}, follow_redirects=False)
    assert_problem(response, 403)


def test_an_expired_token_is_refused(client, monkeypatch):
    token = form_token(client)
    from app.web import csrf

    later = int(token.split(".")[0]) + csrf.TOKEN_LIFETIME_S + 1
    monkeypatch.setattr(csrf.time, "time", lambda: later)
    response = client.post("/designs/new", data=form(csrf_token=token), headers={"Origin": OWN_ORIGIN},
                           follow_redirects=False)
    assert_problem(response, 403)


def test_the_forms_own_post_goes_through(client):
    response = client.post("/designs/new", data=form(csrf_token=form_token(client)),
                           headers={"Origin": OWN_ORIGIN, "Sec-Fetch-Site": "same-origin"}, follow_redirects=False)
    assert response.status_code == 303, response.text
    assert re.fullmatch(r"/designs/[0-9a-f-]{36}", response.headers["location"])
