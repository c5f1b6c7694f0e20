"""Scale-out: two service processes on one PostgreSQL database share one batch.

The schema is migrated once before either starts (the deployment's one
migration step). A trigger, added by this test only, writes every claim (an
item going to ``running``) to an audit table, so every claim is seen, not
sampled: each item is claimed exactly once, by one of the two servers; both
servers take part; every item succeeds with one attempt and one design case,
and no design is stored twice.
"""

from __future__ import annotations

import copy
from collections import Counter

import httpx
import psycopg
import pytest

from app.core import migrate
from app.schemas.examples import DESIGN_EXAMPLE
from tests.app.helpers import live_server
from tests.app.test_server import wait_done
from tests.reliability.conftest import _libpq, record

AUDIT = """
CREATE TABLE claim_audit (item_id varchar(36), claimed_by varchar(64), attempts integer,
                          at timestamptz DEFAULT clock_timestamp());
CREATE FUNCTION audit_claim() RETURNS trigger LANGUAGE plpgsql AS $$
BEGIN
  IF NEW.status = 'running' AND OLD.status IS DISTINCT FROM 'running' THEN
    INSERT INTO claim_audit (item_id, claimed_by, attempts) VALUES (NEW.id, NEW.claimed_by, NEW.attempts);
  END IF;
  RETURN NEW;
END $$;
CREATE TRIGGER batch_items_claims AFTER UPDATE ON batch_items FOR EACH ROW EXECUTE FUNCTION audit_claim();
"""


def cases(count: int) -> dict:
    out = []
    for i in range(count):
        case = copy.deepcopy(DESIGN_EXAMPLE)
        case["name"] = f"shared {i}"
        case["uav"]["stall_speed_m_s"] = 15.0 + 6.0 * i / count
        case["search"]["alternatives"] = 3
        out.append(case)
    return {"name": "shared by two servers", "cases": out}


def run_shared_batch(url: str, tmp_path, count: int) -> None:
    migrate.upgrade(url)                                   # one migration step before the rollout
    with psycopg.connect(_libpq(url), autocommit=True) as connection:
        connection.execute(AUDIT)
    log = tmp_path / "servers.log"
    with live_server(url, log, workers=1) as (first, first_process), \
            live_server(url, log, workers=1) as (second, second_process):
        with httpx.Client(base_url=first, timeout=60) as http_first, \
                httpx.Client(base_url=second, timeout=60) as http_second:
            accepted = http_first.post("/api/v1/batches", json=cases(count))
            assert accepted.status_code == 202, accepted.text
            location = accepted.headers["location"]
            finished = wait_done(http_second, location, timeout_s=300)
            assert http_first.get(location).json() == finished          # both see the same state
            for item in finished["items"]:
                design = (http_first if item["position"] % 2 else http_second).get(f"/api/v1/designs/{item['design_id']}")
                assert design.status_code == 200 and design.json()["name"] == f"shared {item['position']}"
        pids = {first_process.pid, second_process.pid}

    assert finished["status"] == "succeeded" and finished["succeeded"] == count
    assert all(item["attempts"] == 1 for item in finished["items"]), "an item was run more than once"
    assert len({item["design_id"] for item in finished["items"]}) == count
    with psycopg.connect(_libpq(url)) as connection:
        claims = connection.execute("SELECT item_id, claimed_by, attempts FROM claim_audit").fetchall()
        item_ids = {row[0] for row in connection.execute("SELECT id FROM batch_items")}
        designs = connection.execute("SELECT count(*) FROM designs").fetchone()[0]
    per_item = Counter(item for item, _, _ in claims)
    assert set(per_item) == item_ids, "an item was never claimed (lost)"
    assert set(per_item.values()) == {1}, f"items claimed twice: {[i for i, n in per_item.items() if n > 1]}"
    per_server = Counter(int(server.split("/")[1]) for _, server, _ in claims)
    assert set(per_server) == pids, f"claims by {per_server}, servers {pids}: both must take part"
    assert designs == count, "a design case was stored twice"
    record("scale-out: items shared by two servers", count)
    record("scale-out: claims per server", " / ".join(str(n) for n in sorted(per_server.values())), "set")


def test_two_servers_share_one_batch_on_postgresql(fresh_postgres_url, tmp_path):
    run_shared_batch(fresh_postgres_url, tmp_path, 24)


@pytest.mark.slow
def test_two_servers_share_a_large_batch_on_postgresql(fresh_postgres_url, tmp_path):
    run_shared_batch(fresh_postgres_url, tmp_path, 120)
