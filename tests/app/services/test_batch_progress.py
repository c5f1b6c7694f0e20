"""A batch's document: its progress comes from the same rows as its items, and agrees with the aggregate query."""

from __future__ import annotations

from datetime import timedelta

import pytest

from app.core.db import write_transaction
from app.models import Batch, BatchItem, utc_now
from app.services import batches


def test_the_document_counts_its_own_items_as_the_aggregate_query_does(sessions):
    now = utc_now()
    states = [("succeeded", now - timedelta(seconds=9)), ("succeeded", now - timedelta(seconds=5)),
              ("failed", now - timedelta(seconds=7)), ("running", now - timedelta(seconds=1)), ("queued", None),
              ("queued", None), ("cancelled", None)]
    with sessions() as session, write_transaction(session):
        batch = Batch(total=len(states))
        batch.items = [BatchItem(position=i, request={}, status=status, attempts=0, started_at=started)
                       for i, (status, started) in enumerate(states)]
        session.add(batch)
    with sessions() as session:
        document = batches.get(session, batch.id)
        with session.begin():
            aggregate = batches.progress(session, session.get(Batch, batch.id))
    eta = aggregate.pop("eta_s")                     # from the clock at each call: equal to the rounding
    assert {key: document[key] for key in aggregate} == aggregate
    assert document["eta_s"] == pytest.approx(eta, abs=0.2) and eta == pytest.approx(9.0, abs=1.0)  # 3 left × 9 s / 3
    assert (document["done"], document["succeeded"], document["failed"], document["status"]) == (4, 2, 1, "running")
    assert [item["status"] for item in document["items"]] == [status for status, _ in states]
