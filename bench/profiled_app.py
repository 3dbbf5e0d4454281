"""Run the tutor (``python -m jacobian_tutor`` arguments) under yappi, all threads, CPU clock.

``bench/classroom.py --profile DIR`` starts its server this way (single process only) and
sends SIGUSR1 when the measured window starts (the counts so far are dropped: connecting
and building are not counted) and SIGUSR2 when it ends: the functions by own and by total
CPU time, and the threads, are then written to ``$TUTOR_PROFILE.txt``. yappi is a bench
extra (``pip install yappi``).
"""

from __future__ import annotations

import io
import os
import signal
import sys

import yappi

from jacobian_tutor.app.cli import main


def dump(path: str) -> None:
    if not yappi.is_running():
        return
    yappi.stop()
    out = io.StringIO()
    stats = yappi.get_func_stats()
    for key, title in (("tsub", "own CPU time"), ("ttot", "total CPU time")):
        out.write(f"== functions by {title} ==\n")
        stats.sort(key, "desc")
        for s in list(stats)[:60]:
            where = f"{os.path.basename(s.module)}:{s.lineno} {s.name}"
            out.write(f"{s.tsub:9.3f} {s.ttot:9.3f} {s.ncall:9d}  {where}\n")
    out.write("== threads (CPU s) ==\n")
    for t in yappi.get_thread_stats():
        out.write(f"{t.ttot:9.3f}  {t.name}\n")
    with open(path + ".txt", "w") as f:
        f.write(out.getvalue())


if __name__ == "__main__":
    target = os.environ["TUTOR_PROFILE"]
    yappi.set_clock_type("cpu")
    yappi.start(builtins=False, profile_threads=True)
    signal.signal(signal.SIGUSR1, lambda *_: yappi.clear_stats())
    signal.signal(signal.SIGUSR2, lambda *_: dump(target))
    sys.exit(main(sys.argv[1:]))
