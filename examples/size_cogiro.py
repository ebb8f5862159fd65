"""Size the winches of CoGiRo for a fast task with a 100 kg payload.

Usage::

    python examples/size_cogiro.py --out sizing [--certify]

Specification (balls: in any direction, base frame): platform speed up to
1 m/s and acceleration up to 2 m/s², no rotation (angular velocity and
acceleration zero); a 100 kg payload.  Platform dynamics: CASPR's published
CoGiRo model (91.058 kg, centre of mass (-0.034, -0.013, 0.264) m, inertia
about it, see ``polycdpr/robot/data/cogiro.toml``).  Assumption: the payload is
a point mass at the platform origin.

Prints the per-cable winch requirements (peak cable speed, smallest upper
tension limit, conservative peak power) over a grid of a region of the
workspace, and writes ``cogiro-dfw.png``: the dynamic feasible workspace at
z = 2 m against the static one, both with CoGiRo's tension limits (100 N to
5000 N).  With ``--certify`` it also prints the certified table over a small
box (bounds proved for every pose of it; a few minutes).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np

from polycdpr import Box, dynamics, load_robot, sizing, workspace
from polycdpr.sets import Ball, CartesianProduct

SPEED = 1.0  # m/s, any direction
ACCEL = 2.0  # m/s², any direction
PAYLOAD = 100.0  # kg
#: the box of positions of the certified sizing (m)
CERTIFIED_REGION = ([-0.5, -0.5, 1.5], [0.5, 0.5, 2.0])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=".", help="folder for cogiro-dfw.png")
    parser.add_argument("--grid", type=int, default=121, help="points along x of the slice")
    parser.add_argument("--certify", action="store_true",
                        help="also the certified sizing of a small box (a few minutes)")
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    robot = dynamics.with_payload(load_robot("cogiro"), PAYLOAD)
    # |v| <= 1 m/s and |a| <= 2 m/s² in every direction, ω = α = 0
    rts = CartesianProduct(Ball.origin(3, SPEED), Ball.origin(3, 0.0))
    acc = CartesianProduct(Ball.origin(3, ACCEL), Ball.origin(3, 0.0))
    print(robot)
    print()

    # sizing over the central region where the task runs
    region = workspace.grid(np.array([[-3.0, 3.0], [-2.0, 2.0], [1.0, 3.0]]), (7, 5, 5))
    req = sizing.winch_requirements(robot, region, rts=rts, accelerations=acc)
    print(req)
    print()
    if args.certify:
        def progress(what: str, limit: float, proved: bool) -> None:
            print(f"  certify ({what}) at {limit:.6g} N: {'proved' if proved else 'not proved'}",
                  flush=True)

        cert = sizing.certified_winch_requirements(robot, CERTIFIED_REGION, rts=rts,
                                                   accelerations=acc, progress=progress)
        print(cert)
        print()

    # the dynamic feasible workspace against the static one, slice z = 2 m
    nx = int(args.grid)
    ny = max(2, round(nx * 10.0 / 14.0))
    xs, ys = np.linspace(-7.0, 7.0, nx), np.linspace(-5.0, 5.0, ny)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    P = np.column_stack([X.ravel(), Y.ravel(), np.full(X.size, 2.0)])
    at_rest = Box(np.zeros(6), np.zeros(6))
    static = workspace.dynamic_feasible_workspace(robot, P, at_rest)
    moving = workspace.dynamic_feasible_workspace(robot, P, acc, rts)
    fs = np.asarray(static.feasible).reshape(nx, ny)
    fd = np.asarray(moving.feasible).reshape(nx, ny)
    assert not np.any(fd & ~fs), "a dynamically feasible pose must be statically feasible"
    print(f"slice z = 2 m, {P.shape[0]} poses: static feasible {fs.mean():.1%}, "
          f"dynamic feasible {fd.mean():.1%} (tensions 100 N to 5000 N)")

    fig, ax = plt.subplots(figsize=(7.5, 5.2))
    code = fs.astype(int) + fd.astype(int)  # 0 none, 1 static only, 2 both
    cmap = matplotlib.colors.ListedColormap(["#f2f2f2", "#9ecae1", "#08519c"])
    ax.pcolormesh(xs, ys, code.T, cmap=cmap, vmin=-0.5, vmax=2.5, shading="nearest")
    a = robot.exit_points
    ax.plot(a[:, 0], a[:, 1], "k^", ms=6, label="exit points")
    handles = [matplotlib.patches.Patch(color=cmap(2), label="dynamically feasible"),
               matplotlib.patches.Patch(color=cmap(1), label="statically feasible only"),
               matplotlib.patches.Patch(color=cmap(0), label="infeasible")]
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=3,
              fontsize=8)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"CoGiRo + {PAYLOAD:g} kg, z = 2 m: |v| <= {SPEED:g} m/s, "
                 f"|a| <= {ACCEL:g} m/s² in any direction", fontsize=9)
    fig.tight_layout()
    path = out / "cogiro-dfw.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
