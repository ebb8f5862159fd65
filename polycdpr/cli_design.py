"""The design subcommands of ``polycdpr``: questions a designer asks of a whole region.

::

    polycdpr size ROBOT (--grid ... | --region lo:hi,...) --rts ... (--rws ... | --accel ...)
                  [--payload KG[@x,y,z]]
                                      peak winch speed, tension and power per cable (over
                                      a grid, or certified over every pose of a region)
    polycdpr certify ROBOT --region lo:hi,lo:hi[,lo:hi] [--rts ...] [--wrench --rws ...]
                       [--min-width W] [--plot F] [--out F.npz]
                                      prove boxes of positions feasible / infeasible
    polycdpr capacity ROBOT --pose ... [--rts ...] [--rws ...] [--payload ...]
                       [--external-wrench f,m]
                                      twist capacity and wrench capacity margin at one pose,
                                      with the cable / facet and the twist / wrench that limit them

The syntax of sets, poses and grids is :mod:`polycdpr.cli_parse`'s; the shared
options are :mod:`polycdpr.cli_common`'s.
"""

from __future__ import annotations

import argparse
from typing import Any, TextIO

from polycdpr.cli_common import (
    CommandError,
    add_set_options,
    add_strict_option,
    add_wrench_options,
    check_in_frame,
    checked_set,
    grid_bounds,
    orientation_argument,
    robot_argument,
    tol_argument,
    twist_sets,
    wrench_layout,
    wrench_sets,
)

__all__ = ["DESIGN_SUBCOMMANDS", "parse_payload"]


def parse_payload(text: str, dp: int, name: str = "--payload") -> tuple[float, Any]:
    """``KG`` or ``KG@x,y[,z]``: a point-mass payload and where it sits on the platform (m).

    Examples
    --------
    >>> parse_payload("100@0,0,-0.5", 3)
    (100.0, array([ 0. ,  0. , -0.5]))
    """
    import numpy as np

    from polycdpr.cli_parse import parse_number

    mass_text, _, where = text.partition("@")
    mass = parse_number(mass_text, name)
    if not mass > 0:
        raise CommandError(f"{name}: the payload mass must be positive (kg), got {text!r}")
    if not where:
        return mass, None
    parts = where.split(",")
    if len(parts) != dp:
        raise CommandError(
            f"{name}: the payload position {where!r} needs {dp} coordinates (m, platform frame)"
        )
    return mass, np.array([parse_number(p, name) for p in parts])


# --------------------------------------------------------------------------- size


def _add_size(sub: Any) -> None:
    p = sub.add_parser(
        "size", help="winch requirements (speed, tension, power per cable) over a grid "
        "or a certified region",
        description="Per cable, the peak cable speed the required twist set asks for over the "
        "grid, the smallest upper tension limit with which every pose is wrench feasible "
        "(--rws, static) or dynamically feasible (--accel, with the twists of --rts), and a "
        "conservative peak power (speed x tension). With --region instead of --grid the "
        "limits are proved for every pose of the box (certify), bracketed by the "
        "requirement on a grid of it.",
    )
    p.add_argument("robot", metavar="ROBOT", help="bundled robot name or robot file")
    where = p.add_mutually_exclusive_group(required=True)
    where.add_argument("--grid",
                       help="'NXxNY[xNZ]' cells over the workspace bounds or lo:hi:n per axis (m)")
    where.add_argument("--region", metavar="LO:HI,...",
                       help="certified sizing over this box of positions, one lo:hi per "
                       "coordinate (m)")
    p.add_argument("--orientation", help="constant orientation: theta (1R2T) or "
                   "roll,pitch,yaw (3R3T), rad")
    p.add_argument("--rts", metavar="SET",
                   help="required twist set (m/s, rad/s): the speeds; with --accel, the twists")
    group = p.add_mutually_exclusive_group(required=True)
    group.add_argument("--rws", metavar="SET",
                       help="static sizing: required (external) wrench set, force,moment (N, N·m)")
    group.add_argument("--accel", metavar="SET",
                       help="dynamic sizing: platform accelerations (m/s², rad/s²)")
    p.add_argument("--payload", metavar="KG[@x,y,z]",
                   help="a point-mass payload on the platform at an offset (platform frame, m)")
    p.add_argument("--lower", metavar="N", type=float,
                   help="lower tension limit of every cable (N); default: the robot's")
    p.add_argument("--no-gravity", action="store_true", help="leave out the platform's weight")
    p.add_argument("--uniform-only", action="store_true",
                   help="only the uniform tension limit (no per-cable bisections)")
    p.add_argument("--min-width", type=float, metavar="W",
                   help="with --region: smallest box side certify bisects (m); default 1/128 "
                   "of the region")
    p.add_argument("--max-boxes", type=int, metavar="K",
                   help="with --region: largest number of boxes of one certify run "
                   "(default 5000)")
    p.add_argument("--resolution", type=float, metavar="R",
                   help="relative resolution of the tension bisections (default 1e-4 on a "
                   "grid, 0.01 on a region)")
    p.add_argument("--tol", type=tol_argument, default=None,
                   help="relative tolerance (default: policy)")
    p.add_argument("--quiet", action="store_true", help="no progress bar (it appears on a "
                   "terminal once the search has run for a second)")
    p.set_defaults(func=_cmd_size)


def _cmd_size(args: argparse.Namespace, out: TextIO) -> int:
    import sys

    import numpy as np

    from polycdpr import dynamics, sizing, workspace
    from polycdpr.cli_parse import parse_grid, parse_grouped_set, parse_rts, parse_rws

    r = robot_argument(args.robot)
    if args.payload is not None:
        if r.mass is None:
            raise CommandError(f"--payload: robot {r.name!r} has no mass in its file")
        mass, where = parse_payload(args.payload, r.dp)
        r = dynamics.with_payload(r, mass, where)
    gravity = not args.no_gravity
    if gravity and r.mass is None:
        raise CommandError(f"robot {r.name!r} has no mass in its file: give --no-gravity "
                           "or add 'mass = ...' (kg)")
    rts = None
    if args.rts is not None:
        rts = checked_set(parse_rts(args.rts, *wrench_layout(r), "--rts"), "--rts", args.rts,
                          bounded=True)
    rws = accel = None
    if args.rws is not None:
        rws = checked_set(parse_rws(args.rws, *wrench_layout(r), "--rws"), "--rws", args.rws,
                          bounded=True)
    else:
        groups = wrench_layout(r)
        accel = checked_set(
            parse_grouped_set(args.accel, *groups, "--accel", ("m/s²", "rad/s²")),
            "--accel", args.accel, bounded=True)
    if args.region is None:
        for opt, value in (("--min-width", args.min_width), ("--max-boxes", args.max_boxes)):
            if value is not None:
                raise CommandError(f"{opt} belongs to certified sizing: give --region")
        bounds = r.workspace_bounds if r.workspace_bounds is not None else \
            grid_bounds(r, args.grid)
        axes = parse_grid(args.grid, r.dp, bounds, "--grid")
        spec = np.array([[a[0], a[-1], a.size] for a in axes])
        poses = workspace.grid(spec, orientation=orientation_argument(r, args.orientation))
        bar = update = None
        if not args.quiet and sys.stderr.isatty():
            from tqdm import tqdm

            bar = tqdm(total=1, unit="step", file=sys.stderr, leave=False, delay=1.0,
                       desc="feasibility over all poses")

            def update(done: int, total: int) -> None:
                assert bar is not None
                bar.total = total
                bar.update(done - bar.n)
        try:
            res: Any = sizing.winch_requirements(
                r, poses, rts=rts, rws=rws, accelerations=accel,
                lower=args.lower, gravity=gravity, per_cable=not args.uniform_only,
                tol=args.tol, resolution=1e-4 if args.resolution is None else args.resolution,
                progress=update,
            )
        finally:
            if bar is not None:
                bar.close()
    else:
        if args.min_width is not None and not args.min_width > 0:
            raise CommandError(f"--min-width must be positive, got {args.min_width:g}")
        max_boxes = 5_000 if args.max_boxes is None else args.max_boxes
        if max_boxes < 1:
            raise CommandError(f"--max-boxes must be a positive integer, got {max_boxes}")
        cbar: Any = None
        runs = None
        if not args.quiet and sys.stderr.isatty():
            from tqdm import tqdm

            # the number of certify runs is not known in advance: a counter
            cbar = tqdm(unit="certify run", file=sys.stderr, leave=False, delay=1.0)

            def runs(what: str, limit: float, proved: bool) -> None:
                cbar.set_description(f"{what}: {limit:.6g} N {'proved' if proved else 'open'}")
                cbar.update(1)
        try:
            res = sizing.certified_winch_requirements(
                r, _region(args.region, r.dp), rts=rts, rws=rws, accelerations=accel,
                lower=args.lower, gravity=gravity, orientation=orientation_argument(
                    r, args.orientation), per_cable=not args.uniform_only,
                resolution=0.01 if args.resolution is None else args.resolution,
                min_width=args.min_width, max_boxes=max_boxes, tol=args.tol, progress=runs,
            )
        finally:
            if cbar is not None:
                cbar.close()
    out.write(f"{res}\n")
    return 0


# --------------------------------------------------------------------------- certify


def _add_certify(sub: Any) -> None:
    p = sub.add_parser(
        "certify", help="prove boxes of positions feasible or infeasible (interval analysis)",
        description="Branch and bound over a box of positions (constant orientation): each "
        "box is proved feasible (every pose in it passes every test), proved infeasible (no "
        "pose does), or left undetermined once narrower than --min-width. Tests: the twist "
        "test (--rts, --limits) by default, the wrench test with --wrench (--rws, --tensions, "
        "--gravity), or both.",
    )
    p.add_argument("robot", metavar="ROBOT", help="bundled robot name or robot file")
    p.add_argument("--region", required=True, metavar="LO:HI,...",
                   help="the box of positions, one lo:hi per coordinate (m)")
    p.add_argument("--twist", action="store_true", help="the twist test (default)")
    p.add_argument("--wrench", action="store_true", help="the wrench test")
    add_set_options(p, rts_required=False)
    add_wrench_options(p, rws_required=False)
    p.add_argument("--orientation", help="constant orientation: theta (1R2T) or "
                   "roll,pitch,yaw (3R3T), rad")
    p.add_argument("--min-width", type=float, metavar="W",
                   help="smallest box side bisected (m); default 1/128 of the region")
    p.add_argument("--max-boxes", type=int, default=1_000_000, metavar="K",
                   help="largest number of boxes (default 10^6)")
    p.add_argument("--plot", metavar="FILE", help="draw the boxes by status (.png, .pdf, .svg)")
    p.add_argument("--out", metavar="FILE.npz", help="write the certified boxes")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_certify)


def _region(text: str, dp: int) -> tuple[Any, Any]:
    from polycdpr.cli_parse import parse_box_bounds

    if text.count(",") + 1 != dp or text.count(":") != dp:
        raise CommandError(f"--region: {text!r} must be {dp} lo:hi ranges (m), comma separated")
    return parse_box_bounds(text, dp, "--region")


def _cmd_certify(args: argparse.Namespace, out: TextIO) -> int:
    import sys
    from pathlib import Path

    from polycdpr import workspace

    r = robot_argument(args.robot)
    do_wrench = bool(args.wrench)
    do_twist = bool(args.twist) or not do_wrench
    if do_twist and args.rts is None:
        raise CommandError("--rts is required for the twist test (or give --wrench alone)")
    if do_wrench and args.rws is None:
        raise CommandError("--rws is required with --wrench")
    if args.min_width is not None and not args.min_width > 0:
        raise CommandError(f"--min-width must be positive, got {args.min_width:g}")
    for opt, target, suffixes in (("--out", args.out, (".npz",)),
                                  ("--plot", args.plot, (".png", ".pdf", ".svg"))):
        if target and not target.lower().endswith(suffixes):
            raise CommandError(f"{opt}: {target!r} must end in {' or '.join(suffixes)}")
        if target and not Path(target).resolve().parent.is_dir():
            raise CommandError(f"{opt}: no such folder {str(Path(target).parent)!r}")
    conditions: list[Any] = []
    if do_twist:
        rts, acvs = twist_sets(r, args)
        conditions.append(workspace.twist_condition(rts, acvs))
    if do_wrench:
        rws, tensions = wrench_sets(r, args)
        conditions.append(workspace.wrench_condition(rws, tensions, gravity=args.gravity))
    if r.length_limits is not None:  # a robot file with length limits: as in check, workspace
        conditions.append(workspace.length_condition(tol=args.tol))
    region = _region(args.region, r.dp)
    bar: Any = None
    progress = None
    if not args.quiet and sys.stderr.isatty():
        from tqdm import tqdm

        bar = tqdm(total=100.0, unit="%", file=sys.stderr, leave=False, delay=1.0,
                   bar_format="{desc} {bar} {n:.1f}% proved")

        def progress(level: int, proved: float, unproved: float) -> None:
            bar.set_description(f"level {level}: undetermined {100 * unproved:.2f} %")
            bar.update(100 * proved - bar.n)

    try:
        cw = workspace.certify(r, region, conditions,
                               orientation=orientation_argument(r, args.orientation),
                               min_width=args.min_width, max_boxes=args.max_boxes,
                               tol=args.tol, progress=progress)
    finally:
        if bar is not None:
            bar.close()
    tests = " and ".join(t for t, on in (("twist", do_twist), ("wrench", do_wrench),
                                         ("cable length", r.length_limits is not None)) if on)
    out.write(f"certified {tests} feasibility of {r.name} over {args.region} "
              f"({len(cw.status)} boxes{', truncated at --max-boxes' if cw.truncated else ''})\n")
    for status in ("feasible", "infeasible", "undetermined"):
        out.write(f"  {status:<13s} {cw.fraction(status):8.4%} of the region "
                  f"({cw.volume(status):.6g} m^{r.dp})\n")
    if args.out:
        cw.save(args.out)
        out.write(f"wrote {args.out}\n")
    if args.plot:
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(6, 4.8), layout="constrained")
        cw.plot(ax)
        fig.savefig(args.plot, dpi=150, bbox_inches="tight")
        plt.close(fig)
        out.write(f"wrote {args.plot}\n")
    return 0


# --------------------------------------------------------------------------- capacity


def _add_capacity(sub: Any) -> None:
    p = sub.add_parser(
        "capacity", help="how much faster, how much more load: the capacity at one pose",
        description="At one pose: the largest factor s with s·RTS inside the available twist "
        "set (twist capacity: the robot could go s times faster in every required direction), "
        "the cable and limit that stop it and the required twist that reaches the limit; and "
        "the wrench capacity margin (N along forces, N·m along moments: how far the required "
        "wrenches are from the boundary of the available wrench set), the AWS facet (cable "
        "subset) that limits it and the required wrench that reaches it. Give --rts for the "
        "twist answer, --rws for the wrench answer, or both. Exit status 0, 2 on an error.",
    )
    p.add_argument("robot", metavar="ROBOT", help="bundled robot name or robot file")
    p.add_argument(
        "--pose", required=True,
        help="x,y (2T); x,y,theta (1R2T, rad); x,y,z (3T); x,y,z,roll,pitch,yaw (3R3T, rad)",
    )
    add_set_options(p, rts_required=False)
    add_wrench_options(p, rws_required=False, loads=True)
    add_strict_option(p)
    p.set_defaults(func=_cmd_capacity)


def _vector_text(v: Any) -> str:
    import numpy as np

    return "(" + ", ".join(f"{x + 0.0:.6g}" for x in np.asarray(v, dtype=float)) + ")"


def _twist_limit(J: Any, rts: Any, acvs: Any, s_max: float, tol: float | None) -> tuple[str, Any]:
    """The ACVS row that bounds the twist capacity and the RTS point that reaches it.

    The row minimising ``d_r / h_r`` over rows with ``h_r = max_{t in RTS} c_r·J t > 0`` is
    the limit of :func:`polycdpr.twist.twist_capacity`; its ratio is checked against the
    library's ``s_max`` (a NumericalError when they differ)."""
    import numpy as np

    from polycdpr import tolerance
    from polycdpr.errors import NumericalError
    from polycdpr.sets import Box
    from polycdpr.sets.containment_convex import support_points

    J = np.asarray(J, dtype=float)
    m = J.shape[0]
    if isinstance(acvs, Box):
        C = np.vstack([np.eye(m), -np.eye(m)])
        d = np.concatenate([np.asarray(acvs.hi, float), -np.asarray(acvs.lo, float)])
        names = [f"cable {i + 1} max speed limit" for i in range(m)] + [
            f"cable {i + 1} min speed limit" for i in range(m)]
    else:
        H = acvs.to_h()
        C, d = np.asarray(H.A, float), np.asarray(H.b, float)
        names = [f"ACVS row {k + 1}" for k in range(C.shape[0])]
    keep = np.isfinite(d)
    D = C[keep] @ J
    d = d[keep]
    names = [nm for nm, k in zip(names, keep, strict=True) if k]
    h = np.asarray(rts.support(D), dtype=float).reshape(-1)
    pos = h > tolerance.rtol(tol) * np.maximum(np.abs(D).sum(axis=1), 1e-300)
    if not pos.any():
        raise NumericalError("twist capacity: no limiting row found for a finite capacity")
    ratio = np.where(pos, d / np.where(pos, h, 1.0), np.inf)
    k = int(np.argmin(ratio))
    if abs(ratio[k] - s_max) > tolerance.threshold(tolerance.rtol(tol), s_max, 1.0):
        raise NumericalError(f"twist capacity: the limiting row gives {ratio[k]:.12g}, the "
                             f"library {s_max:.12g}")
    point = support_points(rts, D[k:k + 1])[0]
    return names[k], point


def _wrench_limit(W: Any, rws: Any, tensions: Any, we: Any, margin: float,
                  tol: float | None) -> tuple[str, Any] | None:
    """The AWS facet that bounds the capacity margin and the required wrench that reaches
    it, or None where the closed-form facets do not describe the AWS (tensions not a box or
    zonotope, rank-deficient W).  Checked against the library's margin."""
    import numpy as np

    from polycdpr import tolerance, wrench
    from polycdpr.errors import NumericalError
    from polycdpr.sets import Box, Zonotope
    from polycdpr.sets.containment_convex import support_points

    if not isinstance(tensions, Zonotope):
        return None
    fac = wrench.aws_facets(W, tensions, tol=tol)
    if not bool(fac.full_rank[0]) or (fac.complete is not None and not bool(fac.complete[0])):
        return None
    valid = np.asarray(fac.valid[0], bool)
    n_f = np.asarray(fac.normals[0], float)[valid]
    hw = np.asarray(fac.half_widths[0], float)[valid]
    c = np.asarray(fac.center[0], float)
    we = np.zeros(c.shape) if we is None else np.asarray(we, float)
    U = np.concatenate([n_f, -n_f])  # the facets u·w <= u·c + hw
    b = U @ c + np.concatenate([hw, hw])
    # the cables produce -(w + w_e): h_Q(u) = h_RWS(-u) - u·w_e
    slack = b - (np.asarray(rws.support(-U), float).reshape(-1) - U @ we)
    k = int(np.argmin(slack))
    if abs(slack[k] - margin) > tolerance.threshold(tolerance.rtol(tol), margin, b[k], 1.0):
        raise NumericalError(f"capacity margin: the limiting facet gives {slack[k]:.12g}, the "
                             f"library {margin:.12g}")
    f, sign = k % n_f.shape[0], "-" if k >= n_f.shape[0] else "+"
    subset = np.asarray(fac.subsets)[np.flatnonzero(valid)[f]]
    if isinstance(tensions, Box):
        # generators are the cables with a tension range (a fixed cable has none)
        cables = np.flatnonzero(np.asarray(tensions.hi) > np.asarray(tensions.lo)) + 1
        who = "cables {" + ", ".join(str(int(i)) for i in cables[subset]) + "}"
    else:
        who = "tension generators {" + ", ".join(str(int(i) + 1) for i in subset) + "}"
    point = support_points(rws, -U[k:k + 1])[0]
    return f"AWS facet {sign}n of {who}, n = {_vector_text(U[k])}", point


def _cmd_capacity(args: argparse.Namespace, out: TextIO) -> int:
    import math

    from polycdpr import twist, wrench
    from polycdpr.cli_common import (
        at_pose,
        describe_set,
        external_text,
        loaded_robot,
        pose_external_wrench,
    )
    from polycdpr.cli_parse import parse_pose

    if args.rts is None and args.rws is None:
        raise CommandError("give --rts (twist capacity), --rws (wrench capacity margin) or both")
    if args.rts is None and args.limits is not None:
        raise CommandError("--limits belongs to the twist capacity: give --rts too")
    if args.rws is None:
        for opt, value in (("--tensions", args.tensions), ("--gravity", args.gravity or None),
                           ("--payload", args.payload),
                           ("--external-wrench", args.external_wrench)):
            if value is not None:
                raise CommandError(f"{opt} belongs to the wrench capacity: give --rws too")
    r = loaded_robot(robot_argument(args.robot), args)
    position, orientation = parse_pose(args.pose, r.dp, r.pattern.orientation, "--pose")
    check_in_frame(r, position, "--pose", args.strict, args.tol)
    where = ", ".join(f"{v + 0.0:g}" for v in position)
    out.write(f"robot:  {r.name} ({r.motion_pattern}, {r.m} cables) at ({where})\n")
    if args.rts is not None:
        rts, acvs = twist_sets(r, args)
        if not acvs.is_polyhedral:
            raise CommandError("--limits: the twist capacity needs a polytope of cable "
                               f"velocities (its rows are the limits), got a "
                               f"{type(acvs).__name__}")
        J = at_pose(lambda: r.jacobian(position, orientation), position)
        lo_hi = twist.twist_capacity(J, rts, acvs, return_interval=True)
        s_min, s_max = float(lo_hi[0]), float(lo_hi[1])  # one pose: a pair of floats
        out.write(f"RTS:    {describe_set(rts)}\nACVS:   {describe_set(acvs)}\n")
        if s_max == -math.inf:
            out.write("twist capacity: none (no scale s >= 0 of the RTS is feasible)\n")
        elif s_max == math.inf:
            out.write("twist capacity: unbounded (no cable limit sees the RTS)\n")
        else:
            limit, point = _twist_limit(J, rts, acvs, s_max, args.tol)
            lo = f" (and at least {s_min:.6g}: a cable must move)" if s_min > 0 else ""
            out.write(f"twist capacity: {s_max:.6g} x RTS{lo}\n")
            out.write(f"  limited by {limit}, reached by {s_max:.6g} x the required twist "
                      f"{_vector_text(point)}\n")
    if args.rws is not None:
        rws, tensions = wrench_sets(r, args)
        W = at_pose(lambda: r.wrench_matrix(position, orientation), position)
        we = pose_external_wrench(r, args, position, orientation)
        margin = float(wrench.capacity_margin(W, rws, tensions, external_wrench=we, tol=args.tol))
        units = "N" if wrench_layout(r)[1] == 0 else "N along forces, N·m along moments"
        out.write(f"RWS:    {describe_set(rws)}\ntensions: {describe_set(tensions)} N\n")
        ext = external_text(r, args)
        out.write(f"external: {ext}" + ("" if we is None else f", w_e = {_vector_text(we)}")
                  + "\n")
        out.write(f"wrench capacity margin: {margin + 0.0:.6g} ({units})"
                  + ("" if margin >= 0 else ": NOT wrench feasible") + "\n")
        found = _wrench_limit(W, rws, tensions, we, margin, args.tol)
        if found is None:
            out.write("  limiting facet: not identified (the AWS has no closed-form facets "
                      "here: tensions not a box or zonotope, or W rank-deficient)\n")
        else:
            out.write(f"  limited by {found[0]}, at required wrench {_vector_text(found[1])}\n")
    return 0


DESIGN_SUBCOMMANDS = [_add_size, _add_certify, _add_capacity]
