"""The batch dispatcher's database steps: atomic claims, recovery of abandoned items, release on shutdown."""

from __future__ import annotations

import asyncio
import socket
from datetime import timedelta

from sqlalchemy import select

from app.core.db import read_transaction, write_transaction
from app.core.errors import Problem
from app.models import Batch, BatchItem, DesignCase, utc_now
from app.services.cords import base_catalog
from app.services.dispatcher import BatchDispatcher
from app.services.solver_pool import SolverPool
from tests.app.helpers import make_settings, sent_statements


def dispatcher(sessions, **settings) -> BatchDispatcher:
    config = make_settings("sqlite://", batch_lease_s=60, batch_max_attempts=2, **settings)
    return BatchDispatcher(sessions, SolverPool(0, warm_up=False), base_catalog(None), config)


def add_batch(sessions, *items: dict) -> list[str]:
    with sessions() as session, write_transaction(session):
        batch = Batch(total=len(items))
        batch.items = [BatchItem(position=i, request={}, **{"attempts": 0, **item}) for i, item in enumerate(items)]
        session.add(batch)
    return [item.id for item in batch.items]


def items(sessions) -> dict[str, BatchItem]:
    with sessions() as session, read_transaction(session):
        return {item.id: item for item in session.scalars(select(BatchItem))}


def test_each_item_is_claimed_once(sessions):
    ids = add_batch(sessions, {"status": "queued"}, {"status": "queued"}, {"status": "queued"})
    first, second = dispatcher(sessions), dispatcher(sessions)
    claims = [first.claim_next(), second.claim_next(), first.claim_next(), second.claim_next()]
    claimed = [c.id for c in claims if c is not None]
    assert sorted(claimed) == sorted(ids) and claims[-1] is None
    state = items(sessions)
    assert {state[i].status for i in ids} == {"running"}
    assert all(state[i].lease_expires_at > utc_now() for i in ids)
    assert [state[i].attempts for i in ids] == [0, 0, 0], "a claim is not a run: a run counts when a worker takes it"


def test_items_of_a_dead_server_are_requeued_or_failed(sessions):
    now = utc_now()
    dead_here = f"{socket.gethostname()}/999999999/abcd1234"          # no such process on this host
    alive_elsewhere = "another-host/1234/abcd1234"
    ids = add_batch(
        sessions,
        {"status": "running", "claimed_by": dead_here, "attempts": 1, "lease_expires_at": now + timedelta(hours=1)},
        {"status": "running", "claimed_by": alive_elsewhere, "attempts": 1,
         "lease_expires_at": now - timedelta(seconds=1)},                 # its lease ran out
        {"status": "running", "claimed_by": alive_elsewhere, "attempts": 1,
         "lease_expires_at": now + timedelta(hours=1)},                   # still leased: left alone
        {"status": "running", "claimed_by": dead_here, "attempts": 2, "lease_expires_at": now},
    )
    dispatcher(sessions).recover()
    state = items(sessions)
    assert [state[i].status for i in ids] == ["queued", "queued", "running", "failed"]
    assert state[ids[3]].error["status"] == 500 and "2 times" in state[ids[3]].error["detail"]


def test_shutdown_returns_running_items_to_the_queue(sessions):
    add_batch(sessions, {"status": "queued"})
    own = dispatcher(sessions)
    claimed = own.claim_next()
    own.release_own()
    item = items(sessions)[claimed.id]
    assert (item.status, item.claimed_by, item.attempts) == ("queued", None, 0)


def test_a_result_for_an_item_no_longer_ours_is_dropped(sessions):
    add_batch(sessions, {"status": "queued"})
    own = dispatcher(sessions)
    claimed = own.claim_next()
    with sessions() as session, write_transaction(session):        # another server re-queued it meanwhile
        session.get(BatchItem, claimed.id).claimed_by = "someone-else/1/x"
    own.fail(claimed, Problem(500, "late"), retry=False)
    assert items(sessions)[claimed.id].status == "running"


def add_owned_batch(sessions, owner: str, count: int) -> list[str]:
    with sessions() as session, write_transaction(session):
        batch = Batch(total=count, created_by=owner)
        batch.items = [BatchItem(position=i, request={}, status="queued", attempts=0) for i in range(count)]
        session.add(batch)
    return [item.id for item in batch.items]


def test_groups_are_claimed_whole_and_owners_take_turns(sessions):
    first = add_owned_batch(sessions, "key-a", 5)
    second = add_owned_batch(sessions, "key-b", 3)            # queued after all of key-a's items
    own = dispatcher(sessions)
    claims = [own.claim_group(2) for _ in range(5)]
    assert [[c.id for c in group] for group in claims] == [first[:2], second[:2], first[2:4], second[2:], first[4:]]
    assert all(c.created_by == "key-a" for c in claims[0]) and all(c.created_by == "key-b" for c in claims[1])
    assert own.claim_group(2) == []
    assert {item.status for item in items(sessions).values()} == {"running"}


def test_a_group_is_a_few_rounds_per_worker_at_most_the_setting(sessions):
    own = dispatcher(sessions, batch_group_size=16)            # one worker (thread mode)
    assert [own.group_size(n) for n in (1, 8, 9, 40, 200)] == [1, 1, 2, 5, 16]


def test_an_item_that_ran_before_is_claimed_alone(sessions):
    """A kill re-queues whole groups; their items then run one by one, so the next kill charges few of them."""
    with sessions() as session, write_transaction(session):
        batch = Batch(total=6)
        batch.items = [BatchItem(position=i, request={}, status="queued", attempts=attempts)
                       for i, attempts in enumerate([1, 1, 0, 0, 2, 0])]
        session.add(batch)
    ids = [item.id for item in batch.items]
    own = dispatcher(sessions)
    claims = [[c.id for c in own.claim_group(4)] for _ in range(4)]
    assert claims == [ids[:1], ids[1:2], [ids[2], ids[3], ids[5]], ids[4:5]]
    assert [items(sessions)[i].attempts for i in ids] == [1, 1, 0, 0, 2, 0]


def test_a_run_counts_when_a_worker_takes_it_and_a_shutdown_refunds_it(sessions):
    add_batch(sessions, {"status": "queued"}, {"status": "queued"}, {"status": "queued"})
    own, other = dispatcher(sessions), dispatcher(sessions)
    solving, waiting = own.claim_next(), own.claim_next()
    elsewhere = other.claim_next()
    own.mark_started([solving.id, elsewhere.id])            # not ours: another server's item is not charged
    state = items(sessions)
    assert (state[solving.id].attempts, state[waiting.id].attempts, state[elsewhere.id].attempts) == (1, 0, 0)
    own.release_own()
    state = items(sessions)
    assert [(state[i].status, state[i].attempts) for i in (solving.id, waiting.id)] == [("queued", 0)] * 2
    assert state[elsewhere.id].status == "running"


def statements_during(sessions, action) -> int:
    """How many statements the database is sent while ``action()`` runs (an executemany counts once)."""
    with sent_statements(sessions.kw["bind"]) as sent:
        action()
    return len(sent)


def test_a_groups_outcomes_are_written_whatever_their_mix(sessions):
    add_owned_batch(sessions, "owner", 7)
    own = dispatcher(sessions, batch_group_size=7)
    group = own.claim_group(7)
    outcomes = []
    for k, claimed in enumerate(group):
        if k % 3 == 0:
            outcomes.append((claimed, DesignCase(status="succeeded", request={}, response={"k": k})))
        else:
            outcomes.append((claimed, (Problem(422, f"item {k}"), k % 3 == 2)))    # failed; re-queued
    own.record(outcomes)
    state = items(sessions)
    for k, claimed in enumerate(group):
        item = state[claimed.id]
        assert item.claimed_by is None and item.lease_expires_at is None
        if k % 3 == 0:
            assert item.status == "succeeded" and item.error is None and item.finished_at is not None
            with sessions() as session, read_transaction(session):
                assert session.get(DesignCase, item.design_id).response == {"k": k}
        elif k % 3 == 1:
            assert item.status == "failed" and item.error["detail"] == f"item {k}" and item.finished_at
        else:
            assert item.status == "queued" and item.error["detail"] == f"item {k}" and item.finished_at is None


def test_a_group_of_results_takes_as_many_statements_whatever_its_size(sessions):
    """The write lock every other writer waits for is held for a few statements, not one or two per item."""
    own = dispatcher(sessions, batch_group_size=12)      # owners take turns: each group is the new owner's

    def record_group(size: int) -> int:
        add_owned_batch(sessions, f"owner-{size}", size)
        group = own.claim_group(size)
        assert len(group) == size
        outcomes = [(claimed, DesignCase(status="succeeded", request={}, response={})) for claimed in group]
        return statements_during(sessions, lambda: own.record(outcomes))

    assert record_group(2) == record_group(12)


def test_a_group_with_an_item_no_longer_ours_writes_the_others(sessions):
    add_owned_batch(sessions, "owner", 2)
    own = dispatcher(sessions, batch_group_size=2)
    lost, kept = own.claim_group(2)
    with sessions() as session, write_transaction(session):        # another server re-queued one meanwhile
        session.get(BatchItem, lost.id).claimed_by = "someone-else/1/x"
    own.record([(lost, DesignCase(status="succeeded", request={}, response={})),
                (kept, DesignCase(status="succeeded", request={}, response={}))])
    state = items(sessions)
    assert state[lost.id].status == "running" and state[lost.id].design_id is None
    assert state[kept.id].status == "succeeded" and state[kept.id].design_id is not None
    with sessions() as session, read_transaction(session):
        assert len(session.scalars(select(DesignCase)).all()) == 1, "the lost item's design is not stored"


def test_stop_ends_the_dispatch_loop_even_when_a_wake_up_comes_with_the_cancel(sessions):
    """Stopping cancels the loops while the groups it cancels wake the dispatch loop. Python 3.11's wait_for
    loses a cancel that arrives as the awaited event is set (its result wins), and the loop then polled on
    forever: a server kept running after SIGINT, its listener closed, until killed."""
    async def scenario() -> None:
        batches = dispatcher(sessions, batch_poll_interval_s=0.5)
        await batches.start()
        await asyncio.sleep(0.05)                      # the dispatch loop waits for a wake-up (nothing queued)
        batches._wake.set()                            # what a group cancelled by stop() does in its callback
        await asyncio.wait_for(batches.stop(), 5)      # the cancel comes in the same turn of the event loop
        assert all(task.done() for task in batches._loops)

    asyncio.run(scenario())
