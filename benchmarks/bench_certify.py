"""Benchmark: certified twist feasible workspaces (proofs over boxes of positions).

Run ``python benchmarks/bench_certify.py [--planar-width W] [--cogiro-width W] [--plot PATH]``.

Two settings (issue 12):

* the seed paper's planar robot (2T, 3 cables, frame 3.5 m x 2.5 m), box RTS
  |v_x|, |v_y| <= 1 m/s, cable speed limits ±1.3 m/s (eq. (18)), region = the frame.
  Target: undetermined area below 1 % of the frame.  The grid fraction of the paper's
  Fig. 6 (150 x 110 cell centres, 0.1097) must lie between the certified-feasible
  fraction and the feasible-plus-undetermined fraction.
* CoGiRo (3R3T, 8 cables) at the reference orientation over its workspace box
  x in [-6, 6], y in [-4, 4], z in [0.5, 4] m, box RTS |v_x|, |v_y| <= 1.3 m/s,
  |v_z| <= 0.5 m/s, |ω_k| <= 0.1 rad/s, cable speed limits ±2 m/s (the robot file's
  assumption).  Target: undetermined volume below 5 %.

Printed: the fractions of each status, the number of boxes and the wall-clock and
process CPU time (the fairer figure on a shared machine).
"""

from __future__ import annotations

import argparse
import sys
import time
from types import SimpleNamespace

import numpy as np

from polycdpr import Box, load_robot, paper, workspace
from polycdpr.workspace import certify


def _run(label: str, fn: object) -> tuple[object, float, float]:
    t0, c0 = time.perf_counter(), time.process_time()
    out = fn()  # type: ignore[operator]
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    print(f"{label}: {wall:.2f} s wall, {cpu:.2f} s CPU")
    return out, wall, cpu


def planar(width: float, plot: str | None) -> bool:
    robot = load_robot("paper-planar")
    rts = Box([-1.0, -1.0], [1.0, 1.0])
    acvs = Box([-1.3] * 3, [1.3] * 3)
    fb = robot.frame_bounds
    cond = SimpleNamespace(rts=rts, acvs=acvs)
    cw, _, _ = _run(f"paper planar case, 1.3 m/s, min_width {width} m",
                    lambda: certify(robot, (fb[:, 0], fb[:, 1]), [cond], min_width=width))
    grid = workspace.twist_feasible_workspace(robot, paper._grid(robot, (150, 110)), rts, acvs)
    f, i, u = (cw.fraction(s) for s in ("feasible", "infeasible", "undetermined"))
    area = float(np.prod(fb[:, 1] - fb[:, 0]))
    print(f"  {cw}")
    print(f"  feasible {f * area:.4f} m², infeasible {i * area:.4f} m², "
          f"undetermined {u * area:.4f} m² of {area:.3f} m²")
    print(f"  grid fraction (150 x 110 cell centres) {grid.fraction:.4f}: "
          f"{f:.4f} <= {grid.fraction:.4f} <= {f + u:.4f} "
          f"{'holds' if f <= grid.fraction <= f + u else 'FAILS'}")
    print(f"  target undetermined < 1 % of the frame: {100 * u:.3f} % "
          f"{'met' if u < 0.01 else 'MISSED'}")
    if plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(5.6, 4.6), layout="constrained")
        cw.plot(ax)
        ax.plot(*robot.exit_points.T, "k^", ms=7, clip_on=False)
        ax.set_title(r"Certified TFW, paper case: $|\dot{l}_i| \leq 1.3$ m/s, "
                     r"RTS $[-1, 1]^2$ m/s", fontsize="small")
        from polycdpr.plot_spatial import save_figure

        save_figure(fig, plot, compact=True)
        print(f"  figure written to {plot}")
    return u < 0.01 and f <= grid.fraction <= f + u


def cogiro(width: float) -> bool:
    robot = load_robot("cogiro")
    rts = Box([-1.3, -1.3, -0.5, -0.1, -0.1, -0.1], [1.3, 1.3, 0.5, 0.1, 0.1, 0.1])
    wb = robot.workspace_bounds
    assert wb is not None

    def progress(level: int, proved: float, unproved: float) -> None:
        print(f"    level {level:2d}: proved {100 * proved:6.2f} %, "
              f"not yet proved {100 * unproved:6.2f} %", flush=True)

    cw, _, _ = _run(f"CoGiRo box RTS TFW over its workspace box, min_width {width} m",
                    lambda: certify(robot, (wb[:, 0], wb[:, 1]),
                                    [SimpleNamespace(rts=rts, acvs=None)], min_width=width,
                                    progress=progress))
    u = cw.fraction("undetermined")
    print(f"  {cw}")
    print(f"  target undetermined < 5 % of the volume: {100 * u:.3f} % "
          f"{'met' if u < 0.05 else 'MISSED'}")
    return u < 0.05


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--planar-width", type=float, default=0.005)
    ap.add_argument("--cogiro-width", type=float, default=0.2)
    ap.add_argument("--plot", default=None, help="write the planar figure here (png)")
    args = ap.parse_args(argv)
    ok = planar(args.planar_width, args.plot)
    ok = cogiro(args.cogiro_width) and ok
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
