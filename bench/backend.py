"""Backend benchmark: median µs per call of the math a lesson runs on every update.

Rows:
- planar2 jacobian (closed form, one configuration);
- batched 256×256 det J map (the singularity-lock heat map);
- Panda analysis step: ``robot.jacobian`` + ``analyze`` + ``dls_rates`` (one SVD shared);
- its parts, to show where the time goes.

With the ``bench`` extra installed, roboticstoolbox-python (and modern-robotics) do the same
work in the same run, and the table gives ratios (peer time / our time; > 1 means we are
faster). This machine is shared: compare the ratios, not the absolute times.

Run: ``python bench/backend.py [--repeat 7] [--number 2000]``.
"""

from __future__ import annotations

import argparse
import platform
import statistics
import timeit
from collections.abc import Callable

import numpy as np

from jacobian_tutor.lessons import planar2
from jacobian_tutor.lessons.analysis import analyze
from jacobian_tutor.lessons.control import dls_rates
from jacobian_tutor.lessons.robots import load

STEP = "panda step: jacobian + analyze + dls"


def median_us(fn: Callable[[], object], number: int, repeat: int) -> float:
    """Median over ``repeat`` runs of the mean µs per call over ``number`` calls."""
    fn()  # warm up
    runs = timeit.repeat(fn, number=number, repeat=repeat)
    return statistics.median(runs) / number * 1e6


def paired_us(
    ours: Callable[[], object], peer: Callable[[], object], number: int, repeat: int
) -> tuple[float, float]:
    """Median µs per call of two functions measured in alternation (fair on a busy machine)."""
    ours(), peer()
    a, b = [], []
    for _ in range(repeat):
        a.append(timeit.timeit(ours, number=number) / number * 1e6)
        b.append(timeit.timeit(peer, number=number) / number * 1e6)
    return statistics.median(a), statistics.median(b)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--number", type=int, default=2000)
    args = parser.parse_args()
    n, r = args.number, args.repeat

    panda = load("panda")
    q = panda.neutral()
    v = np.array([0.1, -0.05, 0.02, 0.0, 0.1, 0.0])
    q2 = np.array([0.3, 1.1])
    grid = np.stack(np.meshgrid(*[np.linspace(-np.pi, np.pi, 256)] * 2, indexing="ij"), -1)

    def panda_step() -> np.ndarray:
        J = panda.jacobian(q)  # (6, 7)
        a = analyze(J)
        return dls_rates(J, v, 0.05, a)

    J = panda.jacobian(q)
    a = analyze(J)
    rows: list[tuple[str, float, str, float | None]] = [
        ("planar2 jacobian", median_us(lambda: planar2.jacobian(q2, 1.0, 0.8), n, r), "", None),
        (
            "det J map 256x256",
            median_us(lambda: planar2.det_jacobian(grid, 1.0, 0.8), max(1, n // 100), r),
            "",
            None,
        ),
        ("panda jacobian", median_us(lambda: panda.jacobian(q), n, r), "", None),
        ("panda analyze(J)", median_us(lambda: analyze(J), n, r), "", None),
        (
            "panda dls_rates (SVD reused)",
            median_us(lambda: dls_rates(J, v, 0.05, a), n, r),
            "",
            None,
        ),
        ("numpy svd 6x7 alone", median_us(lambda: np.linalg.svd(J), n, r), "", None),
    ]
    try:
        import roboticstoolbox as rtb
    except ImportError:
        rtb = None
    if rtb is not None:
        rtb_panda = rtb.models.Panda()

        def rtb_step() -> float:
            rtb_panda.jacob0(q)
            return float(rtb_panda.manipulability(q))

        def rtb_jac() -> np.ndarray:
            return rtb_panda.jacob0(q)

        ours, peer = paired_us(panda_step, rtb_step, n, r)
        rows.append(
            ("panda step: jacobian + analyze + dls", ours, "rtb jacob0 + manipulability", peer)
        )
        jac_ours, jac_peer = paired_us(lambda: panda.jacobian(q), rtb_jac, n, r)
        rows.append(("panda jacobian", jac_ours, "rtb jacob0", jac_peer))
    else:
        rows.append(
            ("panda step: jacobian + analyze + dls", ours, "(bench extra not installed)", None)
        )
    try:
        import modern_robotics as mr
    except ImportError:
        mr = None
    if mr is not None:
        ur5 = load("ur5")
        q6 = ur5.neutral()
        S = ur5.space_jacobian(np.zeros(6))  # screw axes at the zero configuration
        js_ours, js_peer = paired_us(
            lambda: ur5.space_jacobian(q6), lambda: mr.JacobianSpace(S, q6), n // 10, r
        )
        rows.append(("ur5 space_jacobian", js_ours, "mr.JacobianSpace", js_peer))

    print(f"# backend benchmark — {platform.node()}, {platform.processor() or platform.machine()}, "
          f"Python {platform.python_version()}, numpy {np.__version__}")  # fmt: skip
    print("| work | ours µs | peer | peer µs | ratio peer/ours |\n|---|---:|---|---:|---:|")
    for name, us, peer_name, peer_us in rows:
        ratio = f"{peer_us / us:.2f}" if peer_us else ""
        peer_txt = f"{peer_us:.1f}" if peer_us else ""
        print(f"| {name} | {us:.1f} | {peer_name} | {peer_txt} | {ratio} |")


if __name__ == "__main__":
    main()
