"""The ``polycdpr`` command line.

(Over 600 lines: one parser-and-command pair per analysis subcommand, each with the
checks that let its errors name the option, and the workspace command's progress and
chunk rules, which its tests patch here; the shared helpers are in
:mod:`polycdpr.cli_common`, the design commands in :mod:`polycdpr.cli_design`, the
result commands in :mod:`polycdpr.cli_result`, the backends' agreement of
``workspace --cross-check`` in :mod:`polycdpr.cli_cross_check`.)

::

    polycdpr paper --out DIR          reproduce the seed paper's Figs. 3-6 and check its statements
    polycdpr robots                   list the bundled robots
    polycdpr show ROBOT               print one robot
    polycdpr check ROBOT --pose ... --rts ... [--limits ...]      twist feasibility at one pose
    polycdpr wrench ROBOT --pose ... --rws ... [--tensions ...] [--gravity]
                                      wrench feasibility at one pose
    polycdpr workspace ROBOT --rts ... --grid ... [--out F] [--plot F.png]   over a grid
    polycdpr workspace ROBOT --wrench --rws ... --grid ...        wrench feasible workspace
    polycdpr workspace ROBOT --twist --wrench --rts ... --rws ... --grid ...   both at once
    polycdpr workspace ... --cross-check [--max-poses N]    every backend, exit 1 on disagreement
    polycdpr workspace ... --capacity [--plot F.png]        the twist capacity over the grid
    polycdpr show-result FILE         the setting and the summary of a result file (.npz, .csv)
    polycdpr size ROBOT --grid ... --rts ... (--rws ... | --accel ...)   winch requirements
    polycdpr certify ROBOT --region ... --rts ... [--wrench --rws ...]  certified workspace
    polycdpr capacity ROBOT --pose ... [--rts ...] [--rws ...] [--payload KG@x,y,z]
                                      twist capacity and wrench capacity margin, with their limits
    polycdpr convert IN OUT.toml      a robot (CASPR XML, WireX .wcrfx, TOML) as a TOML robot file

``ROBOT`` is a bundled robot's name or a path to a robot file: TOML, a CASPR
model (``NAME_bodies.xml`` or ``NAME_cables.xml``) or a WireX ``.wcrfx`` file.  The set,
pose and grid syntax is :mod:`polycdpr.cli_parse`'s (and ``docs/tutorial.md``).
``--strict`` (``check``, ``capacity``, ``workspace``) refuses a pose outside the frame
of exit points instead of warning.  Cables, facets and rows are numbered from 1 in
everything printed.

Exit status: 0 success (``check``, ``wrench``: feasible), 1 a negative answer
(``check``, ``wrench``: not feasible; ``paper``: a statement does not hold;
``workspace --cross-check``: the backends disagree), 2 an
error, reported as one line ``polycdpr: error: ...`` on stderr, without a
traceback; 141 (quietly) when the reader of the output has gone (``| head``).

Each subcommand is one ``_add_<name>(subparsers)`` function that registers its
parser and sets ``func`` to a ``_cmd_<name>(args) -> int`` function: a new
subcommand is one more pair, listed in :data:`SUBCOMMANDS`.
"""

from __future__ import annotations

import argparse
import io
import itertools
import os
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, TextIO

from polycdpr.cli_common import (
    CommandError,
    Parser,
    add_method_option,
    add_set_options,
    add_strict_option,
    add_wrench_options,
    at_pose,
    check_in_frame,
    check_method,
    constant_wrench,
    describe_set,
    error_text,
    external_text,
    fail,
    grid_bounds,
    loaded_robot,
    orientation_argument,
    pose_external_wrench,
    robot_argument,
    tol_argument,
    twist_sets,
    uses_gravity,
    wrench_layout,
    wrench_sets,
)
from polycdpr.cli_cross_check import cross_check_methods, run_cross_check
from polycdpr.cli_design import DESIGN_SUBCOMMANDS
from polycdpr.cli_result import RESULT_SUBCOMMANDS, capacity_figure, capacity_text
from polycdpr.errors import PolycdprError

# numpy and the analysis modules are imported inside the commands: '--help' and
# usage errors then answer without loading them

__all__ = ["SUBCOMMANDS", "build_parser", "main"]

#: a sweep shows a progress bar (on a terminal) once it has run this long, whatever its
#: size: a slow backend on a few hundred poses takes as long as a fast one on millions
PROGRESS_DELAY = 1.0
#: backends that solve an optimisation problem per pose: small chunks, so that the bar
#: moves (the vectorised backends keep large chunks for speed)
SLOW_BACKENDS = frozenset({"lp", "tension-space", "conic"})
#: the time a chunk of a slow backend's sweep is sized to take (from a measurement on a
#: few poses): the bar then moves about every second even where poses take several times
#: longer than the measured ones
CHUNK_SECONDS = 0.25
#: poses, spread over the sweep, on which the time per pose of a slow backend is measured
PROBE_POSES = 4
#: the largest chunk of a slow backend's sweep, and the smallest of a fast one's
FAST_CHUNK = 4096
#: the largest sweep ``workspace --cross-check`` runs with a slow backend (``--max-poses``)
CROSS_CHECK_MAX_POSES = 2000
#: violations printed by ``check`` (worst first)
MAX_VIOLATIONS = 10


# --------------------------------------------------------------------------- robots, show


def _add_robots(sub: Any) -> None:
    p = sub.add_parser("robots", help="list the bundled robots",
                       description="List the bundled robots (name, motion pattern, cables).")
    p.set_defaults(func=_cmd_robots)


def _cmd_robots(args: argparse.Namespace, out: TextIO) -> int:
    from polycdpr.robot import list_robots

    for name in list_robots():
        r = robot_argument(name)
        out.write(f"{name:16s} {r.motion_pattern:5s} n = {r.n}  m = {r.m}\n")
    return 0


def _add_show(sub: Any) -> None:
    p = sub.add_parser("show", help="print one robot",
                       description="Print a robot: geometry, limits, source, assumptions.")
    p.add_argument("robot", metavar="ROBOT", help="bundled robot name or robot TOML file")
    p.add_argument("--toml", action="store_true", help="print the robot file instead")
    p.set_defaults(func=_cmd_show)


def _cmd_show(args: argparse.Namespace, out: TextIO) -> int:
    r = robot_argument(args.robot)
    out.write((r.to_toml() if args.toml else r.describe()).rstrip("\n") + "\n")
    return 0


# --------------------------------------------------------------------------- check


def _add_check(sub: Any) -> None:
    p = sub.add_parser(
        "check", help="twist feasibility at one pose",
        description="Is the required twist set feasible at one pose? Prints the verdict, "
        "the margin (m/s) and the violations. Exit status 0 feasible, 1 not, 2 error.",
    )
    p.add_argument("robot", metavar="ROBOT", help="bundled robot name or robot TOML file")
    p.add_argument(
        "--pose", required=True,
        help="x,y (2T); x,y,theta (1R2T, rad); x,y,z (3T); x,y,z,roll,pitch,yaw (3R3T, rad)",
    )
    add_set_options(p)
    add_method_option(p)
    p.add_argument("--cross-check", action="store_true",
                   help="run every backend and fail if they disagree")
    add_strict_option(p)
    p.set_defaults(func=_cmd_check)


def _violation_text(v: Any) -> str:
    import numpy as np

    what = (f"cable {v.constraint + 1} {v.limit} limit" if v.limit in ("max", "min")
            else f"ACVS {v.limit} {v.constraint + 1}")
    twist_ = ", ".join(f"{x:g}" for x in np.asarray(v.point))
    return f"{what} exceeded by {v.excess:.6g} m/s at required twist ({twist_})"


def _length_lines(robot: Any, position: Any, orientation: Any, tol: float | None
                  ) -> tuple[bool, list[str]]:
    """Whether the pose keeps every cable within the robot's ``length_limits`` (True
    without limits), and the report lines: the lengths, and each cable outside."""
    import numpy as np

    from polycdpr import workspace
    from polycdpr.workspace.length import cable_length_text

    if getattr(robot, "length_limits", None) is None:
        return True, []
    lc = workspace.length_condition(tol=tol)
    res = lc.evaluate(robot, np.asarray(position)[None], orientation)
    L, lim = res.metrics["cable_lengths"][0], lc.limits(robot)
    ok = bool(res.feasible[0])
    lines = ["lengths: " + ", ".join(f"cable {i + 1}: {v:.6g}" for i, v in enumerate(L)) + " m",
             f"length limits: {'within' if ok else 'NOT within'}, margin {res.margin[0]:.6g} m"]
    lines += [f"  violation: {cable_length_text(int(i), L[i], *lim[i])}"
              for i in np.flatnonzero(np.asarray(res.violations)[0])]
    return ok, lines


def _cmd_check(args: argparse.Namespace, out: TextIO) -> int:
    from polycdpr import twist
    from polycdpr.cli_parse import parse_pose

    if not args.cross_check:
        check_method(twist.BACKENDS, args.method, "--method")
    r = robot_argument(args.robot)
    position, orientation = parse_pose(args.pose, r.dp, r.pattern.orientation, "--pose")
    check_in_frame(r, position, "--pose", args.strict, args.tol)
    rts, acvs = twist_sets(r, args)
    J = at_pose(lambda: r.jacobian(position, orientation), position)
    if args.cross_check:
        results = twist.cross_check(J, rts, acvs, tol=args.tol)
    else:
        results = {args.method: twist.twist_feasible(J, rts, acvs, method=args.method,
                                                     tol=args.tol)}
    res = next(iter(results.values()))
    mrcv = twist.max_required_cable_velocity(J, rts)
    out.write(f"robot:  {_pose_text(r, position, orientation)}\n")
    out.write(f"RTS:    {describe_set(rts)}\nACVS:   {describe_set(acvs)}\n")
    out.write("MRCV:   " + ", ".join(f"cable {i + 1}: {v:.6g}" for i, v in enumerate(mrcv))
              + " m/s\n")
    for name, rr in results.items():
        verdict = "twist feasible" if rr else "NOT twist feasible"
        out.write(f"{name:12s} {verdict}, margin {rr.margin + 0.0:.6g} m/s\n")
    if args.cross_check:
        out.write(f"cross-check: {len(results)} backends agree\n")
    shown = res.violations[:MAX_VIOLATIONS]
    for v in shown:
        out.write(f"  violation: {_violation_text(v)}\n")
    if len(res.violations) > len(shown):
        out.write(f"  ... and {len(res.violations) - len(shown)} more violations\n")
    lengths_ok, lines = _length_lines(r, position, orientation, args.tol)
    for line in lines:
        out.write(line + "\n")
    return 0 if res and lengths_ok else 1


# --------------------------------------------------------------------------- wrench



def _margin_units(robot: Any, short: bool = False) -> str:
    """The units of a capacity margin on this robot."""
    if wrench_layout(robot)[1] == 0:
        return "N"
    return "N, N·m" if short else "N along force directions, N·m along moment directions"


def _describe_rws(S: Any, robot: Any) -> str:
    import numpy as np

    from polycdpr.sets import Box

    nf, nm = wrench_layout(robot)
    if isinstance(S, Box) and nm > 0:
        lo, hi = np.asarray(S.lo) + 0.0, np.asarray(S.hi) + 0.0
        groups = [(lo[:nf], hi[:nf], "forces, N"), (lo[nf:], hi[nf:], "moments, N·m")]
        if all(np.all(a == a[0]) and np.all(b == b[0]) for a, b, _ in groups):
            return " x ".join(f"[{a[0]:g}, {b[0]:g}]^{a.size} ({what})" for a, b, what in groups)
    text = describe_set(S)
    return text + (" (N)" if nm == 0 else " (forces N, moments N·m)")


def _wrench_text(w: Any) -> str:
    import numpy as np

    return "(" + ", ".join(f"{x:g}" for x in np.asarray(w, dtype=float)) + ")"


def _cable_subsets(W: Any, tensions: Any, tol: float | None) -> Any:
    """Cable numbers (1-based) of the AWS facet subsets, or None where the facet index
    does not name a cable subset (rank-deficient W, a tension set that is not a box)."""
    import numpy as np

    from polycdpr import wrench
    from polycdpr.sets import Box

    if not isinstance(tensions, Box):
        return None
    fac = wrench.aws_facets(W, tensions, tol=tol)
    if not bool(fac.full_rank[0]):
        return None
    # a cable of zero tension range contributes no generator: map generators to cables
    cables = np.flatnonzero(np.asarray(tensions.hi) > np.asarray(tensions.lo)) + 1
    return cables[fac.subsets]


def _wrench_violation_text(v: Any, subsets: Any, units: str) -> str:
    at = f"at required wrench {_wrench_text(v.point)}"
    if v.limit == "facet":
        if subsets is not None:
            f, sign = divmod(v.constraint, 2)
            cables = ", ".join(str(int(c)) for c in subsets[f])
            what = f"AWS facet {'-' if sign else '+'}n of cables {{{cables}}}"
        else:
            what = f"AWS facet row {v.constraint + 1}"
        return f"{what} exceeded by {v.excess:.6g} ({units}) {at}"
    if v.limit == "equality":
        return (f"wrench outside the span of the cable wrenches (AWS equality "
                f"{v.constraint + 1}) by {v.excess:.6g} {at}")
    if v.limit in ("max", "min"):
        return f"cable {v.constraint + 1} {v.limit} tension limit exceeded by {v.excess:.6g} N {at}"
    return f"tension set row {v.constraint + 1} exceeded by {v.excess:.6g} N {at}"


def _nominal_wrench(rws: Any) -> Any:
    """The centre of the RWS (a box's or zonotope's centre, else its vertex mean)."""
    import numpy as np

    from polycdpr.sets import Zonotope

    if isinstance(rws, Zonotope):
        return np.asarray(rws.center, dtype=float)
    return np.asarray(rws.to_v().vertices, dtype=float).mean(axis=0)


def _add_wrench(sub: Any) -> None:
    p = sub.add_parser(
        "wrench", help="wrench feasibility at one pose",
        description="Can the cables withstand every wrench of the required wrench set at "
        "one pose, within their tension limits (W tau + w + w_e = 0, eq. (3) of the seed "
        "paper)? Prints the verdict, the capacity margin (the distance from the required "
        "wrenches to the boundary of the available wrench set: N along forces, N·m along "
        "moments), the violations (AWS facet, i.e. cable subset, or cable, and required "
        "wrench) and optionally a tension distribution. Exit status 0 feasible, 1 not, "
        "2 error.",
    )
    p.add_argument("robot", metavar="ROBOT", help="bundled robot name or robot TOML file")
    p.add_argument(
        "--pose", required=True,
        help="x,y (2T); x,y,theta (1R2T, rad); x,y,z (3T); x,y,z,roll,pitch,yaw (3R3T, rad); "
        "with --orientation, the position only",
    )
    p.add_argument("--orientation", help="the orientation apart from --pose: theta (1R2T) or "
                   "roll,pitch,yaw (3R3T), rad")
    add_wrench_options(p, loads=True)
    group = p.add_mutually_exclusive_group()
    group.add_argument(
        "--method", default="wrench-space", metavar="NAME",
        help="wrench feasibility backend: wrench-space (hyperplane shifting, margin = "
        "capacity margin; default), tension-space (an LP per RWS vertex, margin in N of "
        "tension), or one registered with polycdpr.wrench.register_backend",
    )
    group.add_argument("--cross-check", action="store_true",
                       help="run every backend and fail (status 2) if they disagree")
    p.add_argument(
        "--distribution", choices=("lp", "qp"),
        help="also print one tension vector for the nominal wrench (w_e plus the RWS "
        "centre): lp = minimum 1-norm, qp = closest to the mid tensions",
    )
    p.add_argument("--tol", type=tol_argument, default=None,
                   help="relative tolerance (default: policy)")
    p.set_defaults(func=_cmd_wrench)


def _one_pose(robot: Any, pose: str, orientation: str | None) -> tuple[Any, Any]:
    """Position and orientation from --pose (full pose) or --pose and --orientation."""
    from polycdpr.cli_parse import parse_pose

    if orientation is None:
        return parse_pose(pose, robot.dp, robot.pattern.orientation, "--pose")
    position, _ = parse_pose(pose, robot.dp, "none", "--pose")
    return position, orientation_argument(robot, orientation)


def _pose_text(robot: Any, position: Any, orientation: Any) -> str:
    text = ", ".join(f"{v + 0.0:g}" for v in position)
    out = f"{robot.name} ({robot.motion_pattern}, {robot.m} cables) at ({text})"
    if orientation is None:
        return out
    return out + f", orientation {_orientation_text(orientation)}"


def _orientation_text(orientation: Any) -> str:
    """An angle as ``0.1 rad``, a rotation matrix as its rows (no ``-0``)."""
    import numpy as np

    if np.ndim(orientation) == 0:
        # + 0.0 turns -0 into 0
        return f"{float(orientation) + 0.0:g} rad"
    # a rotation matrix: entries in [-1, 1], so rounding drops cos(pi/2) = 6e-17
    ori = np.array2string(np.round(np.asarray(orientation, dtype=float), 12) + 0.0,
                          separator=", ",
                          formatter={"float_kind": lambda x: f"{x:.6g}"},
                          max_line_width=10**6)
    return " ".join(ori.split())


def _cmd_wrench(args: argparse.Namespace, out: TextIO) -> int:
    from polycdpr import wrench

    if not args.cross_check:
        check_method(wrench.BACKENDS, args.method, "--method")
    r = loaded_robot(robot_argument(args.robot), args)
    position, orientation = _one_pose(r, args.pose, args.orientation)
    rws, tensions = wrench_sets(r, args)
    W = at_pose(lambda: r.wrench_matrix(position, orientation), position)
    we = pose_external_wrench(r, args, position, orientation)
    if args.cross_check:
        results = wrench.cross_check(W, rws, tensions, tol=args.tol, external_wrench=we)
    else:
        results = {args.method: wrench.wrench_feasible(
            W, rws, tensions, method=args.method, tol=args.tol, external_wrench=we)}
    units = _margin_units(r)
    cap = wrench.capacity_margin(W, rws, tensions, external_wrench=we, tol=args.tol)
    out.write(f"robot:    {_pose_text(r, position, orientation)}\n")
    out.write(f"RWS:      {_describe_rws(rws, r)}\n")
    out.write(f"tensions: {describe_set(tensions)} N\n")
    if we is None:
        out.write("external: none\n")
    else:
        out.write(f"external: {external_text(r, args)}, w_e = {_wrench_text(we)}\n")
    out.write(f"capacity margin: {cap + 0.0:.6g} ({units})\n")
    for name, rr in results.items():
        verdict = "wrench feasible" if rr else "NOT wrench feasible"
        kind = {"wrench-space": "capacity margin", "tension-space": "N, tension margin"}
        tag = f" ({kind[name]})" if name in kind else ""
        out.write(f"{name:13s} {verdict}, margin {rr.margin + 0.0:.6g}{tag}\n")
    if args.cross_check:
        out.write(f"cross-check: {len(results)} backends agree\n")
    name, res = next(iter(results.items()))
    subsets = _cable_subsets(W, tensions, args.tol) if res.violations else None
    shown = res.violations[:MAX_VIOLATIONS]
    for v in shown:
        out.write(f"  violation ({name}): "
                  f"{_wrench_violation_text(v, subsets, _margin_units(r, short=True))}\n")
    if len(res.violations) > len(shown):
        out.write(f"  ... and {len(res.violations) - len(shown)} more violations\n")
    if args.distribution is not None:
        w = _nominal_wrench(rws) + (0.0 if we is None else we)
        dist = wrench.tension_distribution(W, w, tensions, method=args.distribution,
                                           tol=args.tol)
        how = {"lp": "minimum 1-norm", "qp": "closest to the mid tensions"}[args.distribution]
        out.write(f"tension distribution ({args.distribution}, {how}) for w = "
                  f"{_wrench_text(w)}:\n")
        if dist.tensions is not None:
            out.write("  " + ", ".join(f"cable {i + 1}: {t:.6g}"
                                       for i, t in enumerate(dist.tensions)) + " N\n")
        else:
            out.write(f"  none: {dist.reason}\n")
    lengths_ok, lines = _length_lines(r, position, orientation, args.tol)
    for line in lines:
        out.write(line + "\n")
    return 0 if res and lengths_ok else 1


# --------------------------------------------------------------------------- workspace


def _add_workspace(sub: Any) -> None:
    p = sub.add_parser(
        "workspace", help="twist and/or wrench feasible workspace over a grid",
        description="Sweep a grid of positions (constant orientation) and report the "
        "feasible fraction and the connected components of the feasible workspace. Which "
        "test: --twist (the default) the twist feasible workspace (--rts, --limits); "
        "--wrench the wrench feasible workspace (--rws, --tensions, --gravity); both flags "
        "the combined workspace, where a pose is feasible when it passes both tests.",
    )
    p.add_argument("robot", metavar="ROBOT", help="bundled robot name or robot TOML file")
    p.add_argument("--twist", action="store_true",
                   help="the twist test (the default when --wrench is not given)")
    p.add_argument("--wrench", action="store_true",
                   help="the wrench test; with --twist, the combined (twist and wrench) test")
    add_set_options(p, rts_required=False)
    add_wrench_options(p, rws_required=False, loads=True)
    p.add_argument(
        "--grid", required=True,
        help="'150x110' (cells over the robot's workspace bounds, or its frame) or "
        "'lo:hi:n,lo:hi:n[,lo:hi:n]' per axis (m)",
    )
    p.add_argument("--orientation", help="constant orientation: theta (1R2T) or "
                   "roll,pitch,yaw (3R3T), rad; default none / identity")
    add_method_option(p, default=None)
    p.add_argument("--wrench-method", metavar="NAME",
                   help="wrench feasibility backend: wrench-space (default, vectorised over "
                   "poses), tension-space (LPs, slow) or a registered one")
    p.add_argument("--out", metavar="FILE", help="write per-pose results (.npz or .csv)")
    p.add_argument("--plot", metavar="FILE",
                   help="write a picture of the workspace (.png, .pdf or .svg): a map for a "
                   "planar robot, a grid of z slices for a spatial one; .html: an "
                   "interactive 3-D view of a spatial one (needs plotly: pip install "
                   "polycdpr[interactive])")
    p.add_argument(
        "--capacity", action="store_true",
        help="also map the capacity: the twist capacity (the largest feasible scale of the "
        "RTS, saved as the metric 'capacity', >= 1 where twist feasible) and, with --wrench, "
        "the wrench capacity margin (which is the wrench-space margin itself); printed as a "
        "range and, with --plot, drawn as a map or slices on the capacity scale (the twist "
        "capacity's when both tests run)",
    )
    p.add_argument("--plot-3d", action="store_true",
                   help="with --plot on a spatial robot: a 3-D view of the boundary of the "
                   "feasible region (needs scikit-image) instead of slices")
    p.add_argument(
        "--cross-check", action="store_true",
        help="sweep with every backend of each test (twist: cable-space, twist-space and lp "
        "or conic; wrench: wrench-space and tension-space or conic; and any registered one), "
        "report the agreement (poses, verdict disagreements, largest margin difference "
        "between backends whose margins measure the same thing) and exit 1 on a "
        "disagreement",
    )
    p.add_argument(
        "--max-poses", type=int, default=CROSS_CHECK_MAX_POSES, metavar="N",
        help="with --cross-check: the largest sweep run with the LP, tension-space or conic "
        f"backends, which solve a problem per pose (default {CROSS_CHECK_MAX_POSES})",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar (it appears on a "
                   "terminal once a sweep has run for a second)")
    add_strict_option(p)
    dist = p.add_mutually_exclusive_group()
    dist.add_argument("--workers", type=int, metavar="N",
                      help="sweep on a local Dask cluster of N worker processes (needs the "
                      "'dask' extra)")
    dist.add_argument("--scheduler", metavar="ADDRESS",
                      help="sweep on the Dask cluster of this scheduler (tcp://host:8786)")
    p.add_argument("--store", metavar="DIR",
                   help="write the results to this zarr store chunk by chunk; run the same "
                   "command again to resume an interrupted sweep")
    p.add_argument("--store-dtype", choices=("float64", "float32"), default="float64",
                   help="with --store: the dtype of the stored margins and metrics (float32 "
                   "halves the store; verdicts are stored as bits, exactly)")
    p.set_defaults(func=_cmd_workspace)


def _progress(total: int, quiet: bool) -> tuple[Callable[[int, int], None] | None, Any]:
    """A callback ``(done, total)`` and its tqdm bar on stderr, which appears only once the
    sweep has run :data:`PROGRESS_DELAY` seconds; none when quiet or not on a terminal."""
    if quiet or not sys.stderr.isatty():
        return None, None
    from tqdm import tqdm

    bar = tqdm(total=total, unit="pose", unit_scale=True, file=sys.stderr, leave=False,
               delay=PROGRESS_DELAY)

    def update(done: int, _total: int) -> None:
        bar.update(done - bar.n)

    return update, bar


def _slow(twist_method: str | bool, wrench_method: str | bool) -> bool:
    """Whether a sweep with these backends (False: that test is not run) solves a problem
    per pose: a backend of :data:`SLOW_BACKENDS`, or a registered one that takes one pose
    at a time."""
    from polycdpr import twist, wrench

    for registry, method in ((twist.BACKENDS, twist_method), (wrench.BACKENDS, wrench_method)):
        if isinstance(method, str) and (method in SLOW_BACKENDS
                                        or not registry.is_batched(method)):
            return True
    return False


def _seconds_per_pose(robot: Any, positions: Any, orientation: Any, conds: Sequence[Any]
                      ) -> float:
    """The time every condition takes on the poses, per pose (s)."""
    import time

    start = time.perf_counter()
    for c in conds:
        c.evaluate(robot, positions, orientation)
    return (time.perf_counter() - start) / max(len(positions), 1)


def _chunk_size(robot: Any, poses: Any, conds: Sequence[Any], slow: bool) -> int:
    """Poses per chunk of a sweep that shows a bar: for a slow backend, as many as take
    about :data:`CHUNK_SECONDS` (measured on :data:`PROBE_POSES` poses spread over the
    sweep), so that the bar moves about every second; for the vectorised backends, large
    chunks (at least :data:`FAST_CHUNK`, a hundredth of the sweep), which they need to
    be fast and still finish in well under a second."""
    import numpy as np

    from polycdpr.errors import PolycdprError

    N = len(poses)
    if not slow:
        return max(FAST_CHUNK, N // 100)
    k = np.unique(np.linspace(0, N - 1, min(N, PROBE_POSES)).round().astype(np.intp))
    ori = poses.orientation if poses.orientations is None else np.asarray(poses.orientation)[k]
    try:
        t = _seconds_per_pose(robot, np.asarray(poses.positions)[k], ori, conds)
    except PolycdprError:
        return 16  # the sweep reports the error, naming the pose
    if not t > 0.0:  # faster than the clock's resolution
        return FAST_CHUNK
    return int(np.clip(CHUNK_SECONDS / t, 1, FAST_CHUNK))


def _length_summary(robot: Any, ws: Any) -> list[str]:
    """Which cables are too short or too long at how many poses of a sweep."""
    import numpy as np

    L = ws.metrics["cable_lengths"]
    lim = np.asarray(robot.length_limits)
    viol = ws.per_condition["length"].violations
    parts = []
    for i in range(robot.m):
        short = int(np.count_nonzero(viol[:, i] & (L[:, i] < lim[i, 0])))
        long_ = int(np.count_nonzero(viol[:, i] & (L[:, i] > lim[i, 1])))
        parts += [f"cable {i + 1} too short ({short} poses)"] if short else []
        parts += [f"cable {i + 1} too long ({long_} poses)"] if long_ else []
    head = f"length limits: {', '.join(f'[{lo:g}, {hi:g}]' for lo, hi in lim)} m"
    return [head] + ([f"  outside: {', '.join(parts)}"] if parts else [])


def _write_results(path: Path, ws: Any, args: argparse.Namespace) -> None:
    """The per-pose results with their setting (:meth:`WorkspaceResult.save`), plus the
    command's options in the metadata (what was typed, e.g. the robot file's path)."""
    import dataclasses

    options = {k: v for k, v in vars(args).items()
               if k != "func" and (v is None or isinstance(v, (str, int, float, bool)))}
    meta = {**ws.metadata, "command": {"name": "polycdpr workspace", "options": options}}
    dataclasses.replace(ws, metadata=meta).save(path)


def _workspace_tests(args: argparse.Namespace) -> tuple[bool, bool]:
    """(twist, wrench): which tests the sweep runs; options of a test not run are errors
    (an option silently ignored would read as taken into account)."""
    do_wrench = bool(args.wrench)
    do_twist = bool(args.twist) or not do_wrench
    if do_twist and args.rts is None:
        raise CommandError(
            "--rts is required for the twist feasible workspace (for the wrench feasible "
            "workspace alone give --wrench and --rws)"
        )
    if do_wrench and args.rws is None:
        raise CommandError("--wrench needs --rws (the required wrench set)")
    if not do_twist:
        for opt, value in (("--rts", args.rts), ("--limits", args.limits),
                           ("--method", args.method)):
            if value is not None:
                raise CommandError(
                    f"{opt} belongs to the twist test: add --twist for the combined "
                    f"(twist and wrench) workspace, or drop {opt}"
                )
    if not do_wrench:
        for opt, value in (("--rws", args.rws), ("--tensions", args.tensions),
                           ("--gravity", args.gravity or None),
                           ("--payload", args.payload),
                           ("--external-wrench", args.external_wrench),
                           ("--wrench-method", args.wrench_method)):
            if value is not None:
                raise CommandError(f"{opt} belongs to the wrench test: add --wrench")
    return do_twist, do_wrench


#: longest set description that fits the title of one map panel
PANEL_LABEL_CHARS = 24


def _panel_label(S: Any, what: str, units: str) -> str:
    """The title of a map panel: the limits with their units, or what they are when
    their description would not fit the panel (per-cable boxes, polytopes)."""
    text = describe_set(S)
    return f"{text} {units}" if len(text) <= PANEL_LABEL_CHARS else f"{what} ({units})"


def _cmd_workspace(args: argparse.Namespace, out: TextIO) -> int:
    import numpy as np

    from polycdpr import twist, workspace, wrench
    from polycdpr.cli_parse import parse_grid
    from polycdpr.errors import ZeroLengthCableError

    do_twist, do_wrench = _workspace_tests(args)
    t_method = args.method or "cable-space"
    w_method = args.wrench_method or "wrench-space"
    if args.cross_check and (args.method is not None or args.wrench_method is not None):
        raise CommandError("--cross-check runs every backend: drop --method / --wrench-method")
    if args.max_poses < 1:
        raise CommandError(f"--max-poses must be at least 1, got {args.max_poses}")
    if do_twist:
        check_method(twist.BACKENDS, t_method, "--method")
    if do_wrench:
        check_method(wrench.BACKENDS, w_method, "--wrench-method")
    r = loaded_robot(robot_argument(args.robot), args)
    rts: Any = None
    acvs: Any = None
    rws: Any = None
    tensions: Any = None
    if do_twist:
        rts, acvs = twist_sets(r, args)
    if do_wrench:
        rws, tensions = wrench_sets(r, args)
    out_path = Path(args.out) if args.out else None
    if out_path is not None and out_path.suffix.lower() not in (".npz", ".csv"):
        raise CommandError(f"--out: {args.out!r} must end in .npz or .csv")
    for opt, target in (("--out", args.out), ("--plot", args.plot)):
        # fail before a long sweep, not after it
        if target and not Path(target).resolve().parent.is_dir():
            raise CommandError(f"{opt}: no such folder {str(Path(target).parent)!r}")
        if target and Path(target).is_dir():
            raise CommandError(f"{opt}: {target!r} is a folder, not a file name")
    from polycdpr.plot_spatial import SAVE_SUFFIXES

    html = bool(args.plot) and Path(args.plot).suffix.lower() == ".html"
    if args.plot and not html and Path(args.plot).suffix.lower() not in SAVE_SUFFIXES:
        raise CommandError(f"--plot: {args.plot!r} must end in {', '.join(SAVE_SUFFIXES)} "
                           "(or .html, an interactive 3-D view of a spatial workspace)")
    if html and r.dp != 3:
        raise CommandError("--plot: a .html file is the interactive 3-D view of a spatial "
                           f"workspace; this robot is planar (use {', '.join(SAVE_SUFFIXES)})")
    if html:
        from polycdpr.plot_html import require_plotly

        try:  # before the sweep, not after it
            require_plotly()
        except ImportError as exc:
            raise CommandError(f"--plot: {exc}") from None
    if args.plot_3d and not args.plot:
        raise CommandError("--plot-3d chooses the kind of --plot: give --plot FILE too")
    if args.plot_3d and r.dp != 3:
        raise CommandError("--plot-3d draws spatial workspaces (this robot is planar)")
    if args.capacity and do_wrench and w_method != "wrench-space":
        raise CommandError(f"--capacity: the wrench capacity margin is the margin of the "
                           f"wrench-space backend: drop --wrench-method {w_method}")
    if args.capacity and (args.plot_3d or html):
        raise CommandError("--capacity maps the capacity on slices; --plot-3d and a .html "
                           "--plot draw only the boundary of the feasible region: drop one "
                           "of them")
    bounds = r.workspace_bounds if r.workspace_bounds is not None else grid_bounds(r, args.grid)
    axes = parse_grid(args.grid, r.dp, bounds, "--grid")
    orientation = orientation_argument(r, args.orientation)
    # the frame is a box: the grid is inside when its corners are
    check_in_frame(r, list(itertools.product(*((a[0], a[-1]) for a in axes))), "--grid",
                   args.strict, args.tol)
    spec = np.array([[a[0], a[-1], a.size] for a in axes])
    poses = workspace.grid(spec, orientation=orientation)
    if args.store is None and args.store_dtype != "float64":
        raise CommandError("--store-dtype is the dtype of a store: give --store DIR too")
    loads: dict[str, Any] = {"gravity": uses_gravity(args),
                             "external_wrench": constant_wrench(r, args)} if do_wrench else {}
    conds: list[Any] = []
    if do_twist:
        conds.append(workspace.twist_condition(rts, acvs, method=t_method, tol=args.tol,
                                               capacity=args.capacity))
    if do_wrench:
        conds.append(workspace.wrench_condition(rws, tensions, method=w_method, tol=args.tol,
                                                **loads))
    lengths = r.length_limits is not None
    if lengths:  # a robot file with length_limits: poses outside them are infeasible
        conds.append(workspace.length_condition(tol=args.tol))
    update, bar = _progress(len(poses) * len(conds), args.quiet)
    # a store's chunks must not depend on whether a terminal shows a bar (resume)
    chunk = workspace.CHUNK_SIZE if update is None or args.store is not None else \
        _chunk_size(r, poses, conds, _slow(do_twist and t_method, do_wrench and w_method))
    common: dict[str, Any] = {"chunk_size": chunk, "progress": update, "store": args.store,
                              "store_dtype": args.store_dtype}
    cluster = None
    if args.workers is not None:
        if args.workers < 1:
            raise CommandError(f"--workers must be a positive integer, got {args.workers}")
        from polycdpr.workspace.distributed import local_cluster

        cluster = local_cluster(args.workers, dashboard_address=":0")
        common["scheduler"] = cluster.scheduler_address
    elif args.scheduler is not None:
        common["scheduler"] = args.scheduler
    try:
        ws = workspace.sweep(r, poses, conds, **common)
    except ZeroLengthCableError as exc:
        where = ", ".join(f"{v + 0.0:g}" for v in np.asarray(poses.positions)[exc.pose])
        raise CommandError(
            f"--grid: the pose ({where}) puts the attachment point of cable {exc.cable + 1} "
            "on its exit point, where the cable has no direction; move the grid off the exit "
            "points (the NXxNY form puts poses at cell centres)"
        ) from None
    finally:
        if bar is not None:
            bar.close()
        if cluster is not None:
            cluster.close()
    agreed, agreement = True, list[str]()
    if args.cross_check:
        agreed, agreement = run_cross_check(
            args, r, poses, {"rts": rts, "acvs": acvs, "rws": rws, "tensions": tensions},
            cross_check_methods(rts, rws), loads)
    comps = ws.components()
    methods = ([f"method {t_method}"] if do_twist else []) + (
        [f"wrench method {w_method}"] if do_wrench else [])
    at = "" if orientation is None else f" at orientation {_orientation_text(orientation)}"
    out.write(f"robot:  {r.name}, {len(ws)} poses on a "
              f"{' x '.join(str(a.size) for a in axes)} grid{at}, {', '.join(methods)}\n")
    if do_twist:
        out.write(f"RTS:    {describe_set(rts)}\nACVS:   {describe_set(acvs)}\n")
    if do_wrench:
        out.write(f"RWS:    {_describe_rws(rws, r)}\ntensions: {describe_set(tensions)} N\n")
        out.write(f"external: {external_text(r, args, per_pose=True)}\n")
    if len(conds) > 1:
        for test, res in ws.per_condition.items():
            ok = res.feasible
            out.write(f"{test} feasible: {ok.mean():.4f} ({int(ok.sum())} of {len(ws)})\n")
    if lengths:
        for line in _length_summary(r, ws):
            out.write(line + "\n")
    out.write(f"feasible fraction: {ws.fraction:.4f} ({int(ws.feasible.sum())} of {len(ws)})\n")
    sizes = ", ".join(str(c.size) for c in comps[:10]) + (", ..." if len(comps) > 10 else "")
    out.write(f"connected components: {len(comps)}" + (f" (sizes {sizes})" if comps else "")
              + "\n")
    if do_wrench:
        wm = ws.per_condition["wrench"].margin
        unit = {"wrench-space": f"capacity margin, {_margin_units(r)}",
                "tension-space": "tension margin, N"}.get(w_method, f"{w_method} margin")
        what = "wrench capacity margin" if args.capacity else "wrench margin"
        out.write(f"{what}: min {wm.min() + 0.0:.6g}, max {wm.max() + 0.0:.6g} ({unit})\n")
    if do_twist:
        out.write("max MRCV: " + ", ".join(f"cable {i + 1}: {v:.6g}"
                                           for i, v in enumerate(ws.mrcv.max(axis=0)))
                  + " m/s\n")
    if args.capacity and do_twist:
        out.write(capacity_text(ws.metrics["capacity"]) + "\n")
    for line in agreement:
        out.write(line + "\n")
    if out_path is not None:
        _write_results(out_path, ws, args)
        out.write(f"wrote {out_path}\n")
    if args.plot:
        from polycdpr import plot, plot_spatial

        sets = ([f"RTS {describe_set(rts)}, ACVS {describe_set(acvs)} m/s"] if do_twist else []
                ) + ([f"RWS {_describe_rws(rws, r)}, tensions {describe_set(tensions)} N"
                      + ("" if external_text(r, args) == "none"
                         else f", external {external_text(r, args)}")] if do_wrench else [])
        if orientation is not None or r.n > r.dp:
            sets.append("orientation " + ("identity" if orientation is None and r.dp == 3
                                          else "0 rad" if orientation is None
                                          else _orientation_text(orientation)))
        what = ("twist and wrench" if do_twist and do_wrench else "wrench" if do_wrench
                else "twist") + " feasible workspace" + (
                    " within the cable length limits" if lengths else "")
        if args.capacity:
            what = "twist capacity" if do_twist else "wrench capacity margin"
        # wrapped to the figure's width by the plot functions
        title = "\n".join([f"{r.name}: {what}", "; ".join(sets)])
        if args.capacity:
            fig = capacity_figure(ws, r, do_twist, plot_spatial.math_text(title),
                                  _margin_units(r, short=True))
        elif r.dp == 3:
            try:
                fig = plot_spatial.plot_workspace(
                    ws, r, "3d" if args.plot_3d or html else "slices",
                    title=title if html else plot_spatial.math_text(title),
                    save=args.plot if html else None)
            except ImportError as exc:
                raise CommandError(f"--plot-3d: {exc}") from None
        else:
            if len(conds) > 1:
                names = list(ws.per_condition)
                masks = {k: ws.reshape(v.feasible).T for k, v in ws.per_condition.items()}
                fields = {k: v.margin for k, v in ws.per_condition.items()}
                both = ", ".join(names[:-1]) + " and " + names[-1]
                masks[both], fields[both] = ws.reshape().T, ws.margin
            elif do_wrench:
                masks = {_panel_label(tensions, "tension limits", "N"): ws.reshape().T}
                fields = dict.fromkeys(masks, ws.margin)
            else:
                masks = {_panel_label(acvs, "cable speed limits", "m/s"): ws.reshape().T}
                fields = dict.fromkeys(masks, ws.margin)
            margins = {k: ws.reshape(v).T for k, v in fields.items()}
            closed = plot.closed_form_conditions(r, rts, acvs) \
                if do_twist and not do_wrench and not lengths else None
            style = {"margins": margins, "exit_points": r.exit_points,
                     "title": plot_spatial.math_text(title)}
            try:  # the boundary from the closed-form conditions where they hold
                fig = plot.plot_workspace_masks(
                    axes[0], axes[1], masks, orientation=orientation, **style,
                    conditions=None if closed is None else dict.fromkeys(masks, closed))
            except PolycdprError:
                fig = plot.plot_workspace_masks(axes[0], axes[1], masks, **style)
        if not html:
            plot_spatial.save_figure(fig, args.plot)
        out.write(f"wrote {args.plot}\n")
    if not agreed:
        out.write("cross-check: the backends DISAGREE (see above)\n")
    return 0 if agreed else 1


# --------------------------------------------------------------------------- paper


def _add_paper(sub: Any) -> None:
    p = sub.add_parser(
        "paper", help="reproduce the seed paper's case study (Figs. 3-6)",
        description="Reproduce Figs. 3 to 6 of Lessanibahri et al. (CableCon 2017) on the "
        "bundled paper-planar robot, write fig3.png ... fig6.png and print each numerical "
        "statement of the paper with the computed value. Exit status 1 if one fails.",
    )
    p.add_argument("--out", required=True, metavar="DIR", help="folder for the PNG files")
    p.add_argument("--grid", default="150x110", metavar="NXxNY",
                   help="workspace grid of Figs. 4 and 6 (default 150x110)")
    p.add_argument("--dpi", type=int, default=150, help="PNG resolution (default 150)")
    p.add_argument("--future-work", action="store_true",
                   help="also the paper's future work: a disc (ball) RTS of radius 1 m/s, its "
                   "MRCV, TFW and polygon approximations (future-disc-rts.png)")
    p.add_argument("--quiet", action="store_true", help="no progress bar (it appears on a "
                   "terminal once the reproduction has run for a second)")
    p.set_defaults(func=_cmd_paper)


def _paper_progress(total: int, quiet: bool) -> tuple[Callable[[int, int, str], None] | None,
                                                      Any]:
    """A callback ``(done, total, step)`` over the paper's steps and its tqdm bar on stderr,
    shown once the run has lasted :data:`PROGRESS_DELAY` seconds; none when quiet or not
    on a terminal."""
    if quiet or not sys.stderr.isatty():
        return None, None
    from tqdm import tqdm

    # steps are seconds apart: show each one (mininterval 0), once the delay has passed
    bar = tqdm(total=total, unit="step", file=sys.stderr, leave=False, delay=PROGRESS_DELAY,
               desc="paper", mininterval=0.0)

    def update(done: int, _total: int, step: str) -> None:
        bar.set_postfix_str(step, refresh=False)
        bar.update(done - bar.n)

    return update, bar


def _cmd_paper(args: argparse.Namespace, out: TextIO) -> int:
    # usage errors first: the reproduction loads matplotlib and takes seconds
    text = args.grid.strip().lower()
    counts = text.split("x")
    if len(counts) != 2 or not all(c.strip().isdigit() and int(c) >= 2 for c in counts):
        raise CommandError(f"--grid: {args.grid!r} must be NXxNY with counts >= 2, e.g. 150x110")
    if args.dpi < 20 or args.dpi > 600:
        raise CommandError(f"--dpi must be between 20 and 600, got {args.dpi}")
    target = Path(args.out)
    if target.exists() and not target.is_dir():
        raise CommandError(f"--out: {args.out!r} exists and is not a folder")
    from polycdpr import paper, paper_future

    total = paper.STEPS + (paper_future.STEPS if args.future_work else 0)
    update, bar = _paper_progress(total, args.quiet)
    try:
        results = paper.reproduce(target, grid=(int(counts[0]), int(counts[1])), dpi=args.dpi,
                                  progress=update)
        if args.future_work:
            after = None if update is None else (
                lambda done, _t, step: update(paper.STEPS + done, total, step))
            results = [*results, *paper_future.reproduce(target, dpi=args.dpi,
                                                         progress=after)]
    finally:
        if bar is not None:
            bar.close()
    out.write(paper.format_table(results) + "\n")
    out.write(f"figures written to {target}\n")
    return 0 if all(r.holds for r in results) else 1


# --------------------------------------------------------------------------- convert


def _add_convert(sub: Any) -> None:
    p = sub.add_parser(
        "convert", help="write a robot (CASPR XML, WireX .wcrfx, TOML) as a TOML robot file",
        description="Read a robot (a bundled name, a TOML file, a CASPR model NAME_bodies.xml "
        "or NAME_cables.xml, a WireX .wcrfx file) and write it as a polycdpr TOML robot file, "
        "e.g. to add the limits that the other format does not carry.",
    )
    p.add_argument("source", metavar="IN", help="bundled robot name or robot file")
    p.add_argument("target", metavar="OUT.toml", help="the TOML robot file to write")
    p.add_argument("--force", action="store_true", help="overwrite OUT if it exists")
    p.add_argument("--cable-set", metavar="ID", help="CASPR: the cable set to read "
                   "(default: the file's default_cable_set)")
    p.add_argument("--ignore-winches", action="store_true",
                   help="WireX: read the geometry of a file with <winch> elements (their "
                   "limits are not read)")
    p.set_defaults(func=_cmd_convert)


def _cmd_convert(args: argparse.Namespace, out: TextIO) -> int:
    target = Path(args.target)
    if target.suffix.lower() != ".toml":
        raise CommandError(f"OUT: {args.target!r} must be a .toml file")
    if target.exists() and not args.force:
        raise CommandError(f"OUT: {args.target!r} exists (pass --force to overwrite it)")
    source = Path(args.source)
    suffix = source.suffix.lower() if source.is_file() else ""
    if args.cable_set is not None and suffix != ".xml":
        raise CommandError("--cable-set applies to a CASPR model file (.xml) only")
    if args.ignore_winches and suffix != ".wcrfx":
        raise CommandError("--ignore-winches applies to a WireX file (.wcrfx) only")
    if args.cable_set is not None:
        from polycdpr.robot.caspr import robot_from_caspr

        name = source.name
        stem = name.rsplit("_", 1)[0] if name.endswith(("_bodies.xml", "_cables.xml")) else ""
        if not stem:
            raise CommandError(f"IN: {args.source!r} must be NAME_bodies.xml or NAME_cables.xml")
        robot = robot_from_caspr(source.with_name(f"{stem}_bodies.xml"),
                                 source.with_name(f"{stem}_cables.xml"), cable_set=args.cable_set)
    elif args.ignore_winches:
        from polycdpr.robot.wirex import robot_from_wcrfx

        robot = robot_from_wcrfx(source, ignore_winches=True)
    else:
        robot = robot_argument(args.source)
    target.write_text(robot.to_toml(), encoding="utf-8")
    out.write(f"wrote {args.target}: {robot.name}, {robot.motion_pattern}, m = {robot.m}\n")
    return 0


# --------------------------------------------------------------------------- main

#: the subcommands, in the order of ``--help``; each registers its own parser
SUBCOMMANDS: list[Callable[[Any], None]] = [
    _add_paper, _add_robots, _add_show, _add_check, _add_wrench, _add_workspace, _add_convert,
    *DESIGN_SUBCOMMANDS, *RESULT_SUBCOMMANDS,
]


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``polycdpr`` with every subcommand of :data:`SUBCOMMANDS`."""
    from polycdpr import __version__

    parser = Parser(
        prog="polycdpr",
        description="Twist and wrench feasibility of cable-driven parallel robots.",
        epilog="Run 'polycdpr COMMAND --help' for the options of a command.",
    )
    parser.add_argument("--version", action="version", version=f"polycdpr {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    for add in SUBCOMMANDS:
        add(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``polycdpr`` with ``argv`` (default ``sys.argv[1:]``); returns the exit status."""
    for stream in (sys.stdout, sys.stderr):
        # 'l̇' and 'N·m' on a stream that cannot encode them (PYTHONIOENCODING=ascii, a
        # cp1252 console) are escaped rather than a UnicodeEncodeError traceback
        if isinstance(stream, io.TextIOWrapper):
            stream.reconfigure(errors="backslashreplace")
    parser = build_parser()
    try:
        args = parser.parse_args(list(argv) if argv is not None else None)
        if args.command is None:
            fail("a command is required (see 'polycdpr --help')")
        status = int(args.func(args, sys.stdout))
        sys.stdout.flush()  # a closed pipe is then reported here, not at interpreter exit
        return status
    except SystemExit as exc:  # --help, --version, and fail
        return int(exc.code) if isinstance(exc.code, int) else (0 if exc.code is None else 2)
    except BrokenPipeError:
        # the reader left ('| head'): stop quietly, as cat and grep do; the interpreter's
        # last flush must not find the closed pipe again
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141  # 128 + SIGPIPE
    except (PolycdprError, OSError) as exc:
        sys.stderr.write(f"polycdpr: error: {error_text(exc)}\n")
        return 2
    except KeyboardInterrupt:
        sys.stderr.write("polycdpr: interrupted\n")
        return 130


if __name__ == "__main__":
    sys.exit(main())
