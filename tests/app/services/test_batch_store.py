"""Storing a batch: its items in a few multi-row statements, their values converted before the write transaction,
so the write lock is held briefly whatever its size."""

from __future__ import annotations

from sqlalchemy import select

from app.core.db import read_transaction, write_transaction
from app.models import Batch, BatchItem
from app.services.batches import new_batch, store_batch
from tests.app.services.test_dispatcher import statements_during


def stored(sessions, size: int) -> tuple[int, str]:
    new = new_batch(f"{size} cases", [{"case": k} for k in range(size)], "anonymous")

    def store() -> None:
        with sessions() as session:
            inserts = new.inserts(session.get_bind().dialect)
            with write_transaction(session):
                store_batch(session, inserts)

    return statements_during(sessions, store), new.batch.id


def test_a_batch_is_stored_in_a_statement_per_999_parameters_not_one_per_item(sessions):
    small, _ = stored(sessions, 2)
    large, large_id = stored(sessions, 300)
    assert large == small + 2                      # 9 columns: 111 items per statement, 300 items in 3
    with sessions() as session, read_transaction(session):
        batch = session.get(Batch, large_id)
        rows = session.scalars(select(BatchItem).where(BatchItem.batch_id == large_id)
                               .order_by(BatchItem.position)).all()
        assert batch.total == 300 and batch.created_by == "anonymous"
        assert [row.request for row in rows] == [{"case": k} for k in range(300)]
        assert {(row.status, row.attempts, row.created_at == batch.created_at) for row in rows} == {("queued", 0, True)}
        assert len({row.id for row in rows}) == 300


def test_nothing_is_encoded_or_converted_while_the_write_transaction_is_open(sessions, monkeypatch):
    """The items' requests are encoded, and the timestamps converted, when the statements are made, before the
    write transaction: inside it only statements are sent."""
    from app.core import db
    from app.models import UtcDateTime

    new = new_batch("encoded beforehand", [{"case": k, "name": "ü"} for k in range(50)], "anonymous")
    encode, encoded = db.json_values.dumps, []
    monkeypatch.setattr(db.json_values, "dumps", lambda document: encoded.append(document) or encode(document))
    convert, converted = UtcDateTime.process_bind_param, []
    monkeypatch.setattr(UtcDateTime, "process_bind_param",
                        lambda self, value, dialect: converted.append(value) or convert(self, value, dialect))
    with sessions() as session:
        inserts = new.inserts(session.get_bind().dialect)
        made = len(encoded), len(converted)
        with write_transaction(session):
            store_batch(session, inserts)
    requests = [document for document in encoded if isinstance(document, dict)]
    assert len(requests) == 50 and len(converted) == 51    # every item's request; their and the batch's creation time
    assert (len(encoded), len(converted)) == made
    monkeypatch.undo()
    with sessions() as session, read_transaction(session):
        rows = session.scalars(select(BatchItem.request).where(BatchItem.batch_id == new.batch.id)
                               .order_by(BatchItem.position)).all()
        batch = session.get(Batch, new.batch.id)
    assert rows == [{"case": k, "name": "ü"} for k in range(50)]
    assert (batch.name, batch.total, batch.created_by) == ("encoded beforehand", 50, "anonymous")
