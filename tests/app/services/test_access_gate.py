"""Whether a server runs open, decided without a database read on every request."""

from __future__ import annotations

import pytest

from app.api import access
from app.api.access import OPEN_RECHECK_S, AccessGate
from app.core.auth import Role
from app.services import keys


class Clock:
    def __init__(self) -> None:
        self.now_s = 1000.0

    def monotonic(self) -> float:
        return self.now_s


@pytest.fixture
def clock(monkeypatch) -> Clock:
    clock = Clock()
    monkeypatch.setattr(access.time, "monotonic", clock.monotonic)
    return clock


def make_key_elsewhere(sessions) -> None:
    """A key made as the CLI makes one: in another process, so this gate is not told."""
    with sessions() as session:
        keys.create(session, Role.ADMIN, "from the CLI")


def test_an_open_server_looks_at_the_key_table_at_most_once_per_recheck_interval(sessions, clock):
    gate = AccessGate(sessions, "127.0.0.1")
    assert gate.open_known() is None, "never looked: it must read"
    assert gate.is_open()
    assert gate.open_known() is True
    make_key_elsewhere(sessions)
    clock.now_s += 0.9 * OPEN_RECHECK_S
    assert gate.open_known() is True, "within the interval it trusts its last look"
    clock.now_s += 0.2 * OPEN_RECHECK_S
    assert gate.open_known() is None, "past it, it must look again"
    assert not gate.is_open()
    assert gate.open_known() is False, "keys seen: closed for good"


def test_a_key_made_over_http_closes_the_server_at_once(sessions, clock):
    gate = AccessGate(sessions, "127.0.0.1")
    assert gate.is_open() and gate.open_known() is True
    gate.key_made()
    assert gate.open_known() is False and not gate.is_open()


def test_a_server_on_a_network_address_is_never_open(sessions, clock):
    assert AccessGate(sessions, "0.0.0.0").open_known() is False
