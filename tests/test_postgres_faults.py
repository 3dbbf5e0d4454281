"""PostgreSQL going away mid-class (issue 22): nothing is lost, students hear "delayed" then
"saved", and "send everyone" is pushed (NOTIFY) and still heard after the server restarts.

Runs on a throwaway cluster (conftest's ``postgres``); skips without PostgreSQL locally,
fails under CI.
"""

from __future__ import annotations

import threading
import time

import pytest

from jacobian_tutor.app.progress import Attempt, open_store
from jacobian_tutor.app.progress.writer import LAG_NOTICE

pytestmark = [pytest.mark.slow, pytest.mark.timeout(240)]


def count_attempts(url: str) -> int:
    import psycopg

    with psycopg.connect(url) as conn:
        (n,) = conn.execute("SELECT COUNT(*) FROM attempts").fetchone()
    return int(n)


@pytest.mark.parametrize("mode", ["immediate", "fast"])
def test_a_postgres_restart_mid_class_loses_no_attempt(postgres, mode):
    """20 students check answers 10 times a second each while the server is stopped (a
    crash: ``immediate``; an administrator's restart: ``fast``), kept down 3 s and started
    again: every attempt is stored once, and each student told "delayed" is told "saved"."""
    url = postgres.new_database()
    store = open_store(url)
    tokens = [store.student(f"s{i:02d}", "C", pin="2468").token for i in range(20)]
    told: list[tuple[str, bool]] = []
    told_lock = threading.Lock()
    submitted = [0]
    stop = threading.Event()

    def notice_of(token: str):
        def notice(saved: bool) -> None:
            with told_lock:
                told.append((token, saved))

        return notice

    def student(token: str) -> None:
        k = 0
        while not stop.is_set():
            store.submit(Attempt(token, "nullspace", f"e{k % 3}", k % 2 == 0, time.time(),
                                 notice_of(token)))  # fmt: skip
            with told_lock:
                submitted[0] += 1
            k += 1
            stop.wait(0.1)

    threads = [threading.Thread(target=student, args=(t,)) for t in tokens]
    for t in threads:
        t.start()
    time.sleep(1.0)
    down = time.monotonic()
    postgres.stop(mode)
    time.sleep(3.0)  # longer than LAG_NOTICE: the students waiting are told
    postgres.start()
    up = time.monotonic()
    assert store.flush(30.0), f"still queued: {len(store.writer.pending())}"
    recovered = time.monotonic() - up
    time.sleep(1.0)
    stop.set()
    for t in threads:
        t.join()
    assert store.flush(30.0)
    print(
        f"{mode}: down {up - down:.1f} s, queue drained {recovered:.2f} s after the start;"
        f" {submitted[0]} attempts, {store.writer.failures} failed tries"
    )
    assert count_attempts(url) == submitted[0] == store.writer.stored
    assert store.writer.failures > 0  # the writer did meet the outage
    delayed = {tok for tok, saved in told if not saved}
    saved = {tok for tok, saved in told if saved}
    assert len(delayed) == len(tokens) and saved == delayed  # every student, both notices
    assert 3.0 > LAG_NOTICE
    store.close()


def test_send_everyone_is_pushed_and_heard_after_a_restart(postgres):
    """A command queued by one process wakes another's listener at once (NOTIFY), only for
    its class; after the server restarts the listener reconnects and hears the next one."""
    url = postgres.new_database()
    sender, receiver = open_store(url), open_store(url)
    woken = threading.Event()
    stop = receiver.listen("C", woken.set)
    assert woken.wait(5.0)  # once on connecting: commands sent while it was away
    woken.clear()
    t0 = time.monotonic()
    sender.send_command("C", "goto", "nullspace")
    assert woken.wait(5.0)
    latency = time.monotonic() - t0
    woken.clear()
    sender.send_command("OTHER", "goto", "nullspace")
    assert not woken.wait(1.0)  # another class's command does not wake this class
    postgres.restart("fast")
    assert woken.wait(15.0)  # reconnected (and woken once for what it may have missed)
    woken.clear()
    deadline = time.monotonic() + 15.0
    while True:  # the sender's pooled connections died with the server: it retries
        try:
            sender.send_command("C", "goto", "manipulability")
            break
        except Exception:
            assert time.monotonic() < deadline
            time.sleep(0.2)
    assert woken.wait(5.0)
    print(f"NOTIFY to the other process's listener: {latency * 1e3:.1f} ms")
    stop()
    sender.close()
    receiver.close()


def test_a_student_passing_while_postgres_is_down_is_told_and_keeps_the_pass(postgres):
    """A class on PostgreSQL (in-process server): the server stops; Ada's pass shows at once,
    she is told saving is delayed (no raw error), Bob's slider still answers; once the
    server is back the pass is stored, Ada is told, and after rejoining she has it."""
    import asyncio

    from test_classroom import CODE, TEACHER, has_lesson, join, one_passed, pass_jacobian
    from test_security import _alive, _raw_errors

    from jacobian_tutor.app.classroom import ClassConfig
    from jacobian_tutor.app.server import TutorServer

    url = postgres.new_database()
    config = ClassConfig(open_store(url), CODE, TEACHER, ask_name=True)
    server = TutorServer("127.0.0.1", 0, "jacobian-2dof", "planar2", config=config)
    server.start()

    def titles(c) -> str:
        return " ".join(str(n.get("title")) for n in c.all_notifications)

    async def scenario() -> None:
        ada = await join(server.port, CODE, "Ada")
        bob = await join(server.port, CODE, "Bob")
        await ada.wait_for(has_lesson, timeout=30)
        await bob.wait_for(has_lesson, timeout=30)
        await asyncio.to_thread(postgres.stop, "fast")
        try:
            await pass_jacobian(ada)  # the pass shows at once
            await _alive(bob, 33.0)
            await ada.wait_for(lambda c: "delayed" in titles(c), timeout=LAG_NOTICE + 10)
            await _alive(bob, 34.0)
            assert not _raw_errors(ada) and not _raw_errors(bob)
        finally:
            await asyncio.to_thread(postgres.start)
        await ada.wait_for(lambda c: "saved" in titles(c), timeout=20)
        await ada.close()
        again = await join(server.port, CODE, "Ada")
        await again.wait_for(one_passed, timeout=30)
        await again.close()
        await bob.close()

    try:
        asyncio.run(scenario())
    finally:
        server.stop()
        assert config.store is not None
        config.store.close()
    store = open_store(url)
    (ada,) = [s for s in store.summary(CODE) if s[0] == "Ada"]
    assert ada[1] == 1  # the pass is in PostgreSQL
    store.close()


def test_machines_whose_clocks_differ_keep_each_others_students(postgres, monkeypatch):
    """Presence rows are stamped with the server's clock: a machine whose clock runs 30 s
    ahead neither drops another machine's students as stale nor is dropped itself."""
    import jacobian_tutor.app.progress.queries as queries
    from jacobian_tutor.app.progress import Here

    url = postgres.new_database()
    a, b = open_store(url), open_store(url)
    real = time.time

    class Clock:
        skew = 0.0

        @staticmethod
        def time() -> float:
            return real() + Clock.skew

    monkeypatch.setattr(queries, "time", Clock)
    b.heartbeat("B", "C", [Here("tb", "Bob", "nullspace", 3)], 0)  # B's clock is right
    Clock.skew = 30.0  # A's runs 30 s ahead
    a.heartbeat("A", "C", [Here("ta", "Ada", "nullspace", 3)], 0)
    names = [p.name for p in a.present("C", a.clock() - 6.0)]
    assert names == ["Ada", "Bob"], names
    assert abs(a.clock() - real()) < 5.0
    a.close()
    b.close()
