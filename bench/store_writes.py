"""Progress store throughput on each backend: SQLite file vs PostgreSQL server.

    python bench/store_writes.py [--postgres URL] [--attempts 2000]

Without ``--postgres`` it starts a throwaway cluster the way the tests do
(tests/postgres_support.py: Debian's binaries, as the postgres user). Measures, per backend:

- one at a time: ``record()`` (submit, then wait until committed): one transaction per
  attempt, the latency a lone student's check pays;
- a class at once: 20 threads submit ``--attempts`` in total as fast as they can, the
  one writer thread batches them; attempts stored per second until the queue is empty;
- the class sync's heartbeat of 100 students and the dashboard's read (median).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

from jacobian_tutor.app.progress import Attempt, Here, open_store  # noqa: E402


def measure(db: str, attempts: int) -> dict[str, float]:
    store = open_store(db)
    tokens = [store.student(f"s{i:03d}", "C").token for i in range(100)]
    t0 = time.perf_counter()
    one = 200
    for k in range(one):
        store.record(tokens[k % 20], "nullspace", f"e{k % 3}", k % 2 == 0)
    one_at_a_time = one / (time.perf_counter() - t0)

    def submit(token: str, n: int) -> None:
        for k in range(n):
            store.submit(Attempt(token, "nullspace", f"e{k % 3}", k % 2 == 0, time.time()))

    threads = [threading.Thread(target=submit, args=(t, attempts // 20)) for t in tokens[:20]]
    t0 = time.perf_counter()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert store.flush(120.0)
    batched = (attempts // 20 * 20) / (time.perf_counter() - t0)

    here = [Here(t, f"s{i:03d}", "nullspace", 3) for i, t in enumerate(tokens)]
    beats, reads = [], []
    for _ in range(30):
        t0 = time.perf_counter()
        store.heartbeat("bench", "C", here, 0)
        t1 = time.perf_counter()
        store.present("C", time.time() - 6)
        beats.append(t1 - t0)
        reads.append(time.perf_counter() - t1)
    store.close()
    return {
        "record() one at a time /s": one_at_a_time,
        "20 threads, batched /s": batched,
        "heartbeat 100 students ms": statistics.median(beats) * 1e3,
        "dashboard read 100 ms": statistics.median(reads) * 1e3,
    }


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--postgres", metavar="URL", help="an existing server (default: a throwaway)")
    p.add_argument("--attempts", type=int, default=2000)
    args = p.parse_args()
    import tempfile

    cluster = None
    url = args.postgres
    if url is None:
        from postgres_support import Cluster, find_bindir

        bindir = find_bindir()
        if bindir is None:
            raise SystemExit("no PostgreSQL binaries (apt-get install postgresql)")
        cluster = Cluster(bindir)
        url = cluster.new_database()
    try:
        with tempfile.TemporaryDirectory() as tmp:
            results = {
                "SQLite file": measure(str(Path(tmp) / "bench.sqlite3"), args.attempts),
                "PostgreSQL 127.0.0.1": measure(url, args.attempts),
            }
    finally:
        if cluster is not None:
            cluster.destroy()
    keys = list(next(iter(results.values())))
    print("| backend | " + " | ".join(keys) + " |")
    print("|---|" + "---:|" * len(keys))
    for backend, r in results.items():
        print(f"| {backend} | " + " | ".join(f"{r[k]:.1f}" for k in keys) + " |")


if __name__ == "__main__":
    main()
