"""The ``polycdpr`` command line.

::

    polycdpr paper --out DIR          reproduce the seed paper's Figs. 3-6 and check its statements
    polycdpr robots                   list the bundled robots
    polycdpr show ROBOT               print one robot
    polycdpr check ROBOT --pose ... --rts ... [--limits ...]      twist feasibility at one pose
    polycdpr workspace ROBOT --rts ... --grid ... [--out F] [--plot F.png]   over a grid

``ROBOT`` is a bundled robot's name or a path to a robot TOML file.  The set,
pose and grid syntax is :mod:`polycdpr.cli_parse`'s (and ``docs/tutorial.md``).

Exit status: 0 success (``check``: twist feasible), 1 a negative answer
(``check``: not twist feasible; ``paper``: a statement does not hold), 2 an
error, reported as one line ``polycdpr: error: ...`` on stderr, without a
traceback.

Each subcommand is one ``_add_<name>(subparsers)`` function that registers its
parser and sets ``func`` to a ``_cmd_<name>(args) -> int`` function: a new
subcommand (e.g. ``wrench``) is one more pair, listed in :data:`SUBCOMMANDS`.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NoReturn, TextIO

from polycdpr.errors import PolycdprError

# numpy and the analysis modules are imported inside the commands: '--help' and
# usage errors then answer without loading them

__all__ = ["SUBCOMMANDS", "build_parser", "main"]

#: sweeps with at least this many poses show a progress bar (on a terminal)
PROGRESS_MIN_POSES = 20000
#: violations printed by ``check`` (worst first)
MAX_VIOLATIONS = 10


class CommandError(PolycdprError):
    """A usage error detected by a subcommand (reported like any other error)."""


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line on stderr with exit status 2."""

    def error(self, message: str) -> NoReturn:
        _fail(f"{message} (see '{self.prog} --help')")


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def _error_text(exc: BaseException) -> str:
    """One line for an error: the message, and the file for an OSError."""
    if isinstance(exc, OSError) and exc.filename is not None:
        return _one_line(f"{exc.strerror or exc}: {exc.filename}")
    return _one_line(str(exc) or type(exc).__name__)


def _fail(message: str) -> NoReturn:
    sys.stderr.write(f"polycdpr: error: {_one_line(message)}\n")
    sys.stderr.flush()
    raise SystemExit(2)


# --------------------------------------------------------------------------- shared options


def _robot(name: str) -> Any:
    from polycdpr.robot import load_robot

    return load_robot(name)


def _describe_set(S: Any) -> str:
    import numpy as np

    from polycdpr.sets import Box

    if isinstance(S, Box):
        lo, hi = np.asarray(S.lo), np.asarray(S.hi)
        if lo.size > 1 and np.all(lo == lo[0]) and np.all(hi == hi[0]):
            return f"box [{lo[0]:g}, {hi[0]:g}]^{lo.size}"
        return "box " + " x ".join(f"[{a:g}, {b:g}]" for a, b in zip(lo, hi, strict=True))
    return f"{type(S).__name__} in R^{S.ambient_dim}"


def _sets(robot: Any, args: argparse.Namespace) -> tuple[Any, Any]:
    """The RTS (R^n) and ACVS (R^m) of the options; the ACVS defaults to the robot's."""
    from polycdpr.cli_parse import parse_set
    from polycdpr.sets import Box

    rts = parse_set(args.rts, robot.n, "--rts")
    if args.limits is not None:
        acvs = parse_set(args.limits, robot.m, "--limits")
    elif robot.velocity_limits is not None:
        acvs = Box(robot.velocity_limits[:, 0], robot.velocity_limits[:, 1])
    else:
        raise CommandError(
            f"robot {robot.name!r} has no velocity limits in its file; give --limits"
        )
    return rts, acvs


def _add_set_options(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--rts", required=True, metavar="SET",
        help="required twist set: '1' (every DOF in [-1, 1]), '-1:1,-0.5:0.5' (a box), "
        "'1,0.5' (symmetric per DOF) or a .json/.toml/.npz polytope file (m/s, rad/s)",
    )
    p.add_argument(
        "--limits", metavar="SET",
        help="available cable velocity set: '1.3' (every cable in [-1.3, 1.3] m/s), "
        "'1,1.2,1.3' (symmetric per cable), '-1:2,...' or a polytope file; "
        "default: the robot file's velocity limits",
    )
    p.add_argument("--tol", type=float, default=None, help="relative tolerance (default: policy)")


def _add_method_option(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--method", default="cable-space", metavar="NAME",
        help="twist feasibility backend: cable-space (Problem 1, default), twist-space "
        "(Problem 2), lp, or one registered with polycdpr.twist.register_backend",
    )


def _orientation(robot: Any, text: str | None) -> Any:
    """A constant orientation for a sweep: an angle, or roll,pitch,yaw (rad)."""
    if text is None:
        return None
    from polycdpr.cli_parse import parse_number, parse_pose

    kind = robot.pattern.orientation
    if kind == "none":
        raise CommandError(f"robot {robot.name!r} ({robot.motion_pattern}) has no orientation")
    if kind == "angle":
        return parse_number(text, "--orientation")
    zeros = ",".join(["0"] * robot.dp)
    return parse_pose(f"{zeros},{text}", robot.dp, kind, "--orientation")[1]


# --------------------------------------------------------------------------- robots, show


def _add_robots(sub: Any) -> None:
    p = sub.add_parser("robots", help="list the bundled robots",
                       description="List the bundled robots (name, motion pattern, cables).")
    p.set_defaults(func=_cmd_robots)


def _cmd_robots(args: argparse.Namespace, out: TextIO) -> int:
    from polycdpr.robot import list_robots

    for name in list_robots():
        r = _robot(name)
        out.write(f"{name:16s} {r.motion_pattern:5s} n = {r.n}  m = {r.m}\n")
    return 0


def _add_show(sub: Any) -> None:
    p = sub.add_parser("show", help="print one robot",
                       description="Print a robot: geometry, limits, source, assumptions.")
    p.add_argument("robot", metavar="ROBOT", help="bundled robot name or robot TOML file")
    p.add_argument("--toml", action="store_true", help="print the robot file instead")
    p.set_defaults(func=_cmd_show)


def _cmd_show(args: argparse.Namespace, out: TextIO) -> int:
    r = _robot(args.robot)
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
    _add_set_options(p)
    _add_method_option(p)
    p.add_argument("--cross-check", action="store_true",
                   help="run every backend and fail if they disagree")
    p.set_defaults(func=_cmd_check)


def _violation_text(v: Any) -> str:
    import numpy as np

    what = (f"cable {v.constraint + 1} {v.limit} limit" if v.limit in ("max", "min")
            else f"ACVS {v.limit} {v.constraint + 1}")
    twist_ = ", ".join(f"{x:g}" for x in np.asarray(v.point))
    return f"{what} exceeded by {v.excess:.6g} m/s at required twist ({twist_})"


def _cmd_check(args: argparse.Namespace, out: TextIO) -> int:
    import numpy as np

    from polycdpr import twist
    from polycdpr.cli_parse import parse_pose

    r = _robot(args.robot)
    position, orientation = parse_pose(args.pose, r.dp, r.pattern.orientation, "--pose")
    rts, acvs = _sets(r, args)
    J = r.jacobian(position, orientation)
    if args.cross_check:
        results = twist.cross_check(J, rts, acvs, tol=args.tol)
    else:
        results = {args.method: twist.twist_feasible(J, rts, acvs, method=args.method,
                                                     tol=args.tol)}
    res = next(iter(results.values()))
    mrcv = twist.max_required_cable_velocity(J, rts)
    pose = ", ".join(f"{v:g}" for v in position)
    out.write(f"robot:  {r.name} ({r.motion_pattern}, {r.m} cables) at ({pose})")
    if orientation is None:
        out.write("\n")
    else:
        text = np.array2string(np.asarray(orientation), precision=6, separator=", ",
                               max_line_width=10**6)
        out.write(f", orientation {' '.join(text.split())}\n")
    out.write(f"RTS:    {_describe_set(rts)}\nACVS:   {_describe_set(acvs)}\n")
    out.write("MRCV:   " + ", ".join(f"cable {i + 1}: {v:.6g}" for i, v in enumerate(mrcv))
              + " m/s\n")
    for name, rr in results.items():
        verdict = "twist feasible" if rr else "NOT twist feasible"
        out.write(f"{name:12s} {verdict}, margin {rr.margin:.6g} m/s\n")
    if args.cross_check:
        out.write(f"cross-check: {len(results)} backends agree\n")
    shown = res.violations[:MAX_VIOLATIONS]
    for v in shown:
        out.write(f"  violation: {_violation_text(v)}\n")
    if len(res.violations) > len(shown):
        out.write(f"  ... and {len(res.violations) - len(shown)} more violations\n")
    return 0 if res else 1


# --------------------------------------------------------------------------- workspace


def _add_workspace(sub: Any) -> None:
    p = sub.add_parser(
        "workspace", help="twist feasible workspace over a grid",
        description="Sweep a grid of positions (constant orientation) and report the "
        "feasible fraction and the connected components of the twist feasible workspace.",
    )
    p.add_argument("robot", metavar="ROBOT", help="bundled robot name or robot TOML file")
    _add_set_options(p)
    p.add_argument(
        "--grid", required=True,
        help="'150x110' (cells over the robot's workspace bounds, or its frame) or "
        "'lo:hi:n,lo:hi:n[,lo:hi:n]' per axis (m)",
    )
    p.add_argument("--orientation", help="constant orientation: theta (1R2T) or "
                   "roll,pitch,yaw (3R3T), rad; default none / identity")
    _add_method_option(p)
    p.add_argument("--out", metavar="FILE", help="write per-pose results (.npz or .csv)")
    p.add_argument("--plot", metavar="FILE.png", help="write a map of the workspace (planar)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_workspace)


def _progress(total: int, quiet: bool) -> tuple[Callable[[int, int], None] | None, Any]:
    if quiet or total < PROGRESS_MIN_POSES or not sys.stderr.isatty():
        return None, None
    from tqdm import tqdm

    bar = tqdm(total=total, unit="pose", unit_scale=True, file=sys.stderr, leave=False)

    def update(done: int, _total: int) -> None:
        bar.update(done - bar.n)

    return update, bar


def _write_results(path: Path, ws: Any, axes: Sequence[Any]) -> None:
    import numpy as np

    pos = ws.positions
    if path.suffix.lower() == ".npz":
        extra = {f"axis_{k}": a for k, a in enumerate(axes)}
        np.savez_compressed(
            path, positions=pos, feasible=ws.feasible, margin=ws.margin, mrcv=ws.mrcv,
            shape=np.array(ws.grid.shape), labels=ws.labels(), **extra,
        )
        return
    names = ["x", "y", "z"][: pos.shape[1]]
    header = [*names, "feasible", "margin", "component"]
    header += [f"mrcv_{i + 1}" for i in range(ws.mrcv.shape[1])]
    data = np.column_stack([pos, ws.feasible.astype(float), ws.margin,
                            ws.labels().astype(float), ws.mrcv])
    fmt = ["%.10g"] * pos.shape[1] + ["%d", "%.10g", "%d"] + ["%.10g"] * ws.mrcv.shape[1]
    np.savetxt(path, data, delimiter=",", header=",".join(header), comments="", fmt=fmt)


def _cmd_workspace(args: argparse.Namespace, out: TextIO) -> int:
    import numpy as np

    from polycdpr import workspace
    from polycdpr.cli_parse import parse_grid

    r = _robot(args.robot)
    rts, acvs = _sets(r, args)
    out_path = Path(args.out) if args.out else None
    if out_path is not None and out_path.suffix.lower() not in (".npz", ".csv"):
        raise CommandError(f"--out: {args.out!r} must end in .npz or .csv")
    for opt, target in (("--out", args.out), ("--plot", args.plot)):
        # fail before a long sweep, not after it
        if target and not Path(target).resolve().parent.is_dir():
            raise CommandError(f"{opt}: no such folder {str(Path(target).parent)!r}")
    if args.plot and r.dp != 2:
        raise CommandError("--plot draws planar workspaces only (this robot is spatial)")
    if args.plot and not args.plot.lower().endswith(".png"):
        raise CommandError(f"--plot: {args.plot!r} must end in .png")
    bounds = r.workspace_bounds if r.workspace_bounds is not None else r.frame_bounds
    axes = parse_grid(args.grid, r.dp, bounds, "--grid")
    orientation = _orientation(r, args.orientation)
    spec = np.array([[a[0], a[-1], a.size] for a in axes])
    poses = workspace.grid(spec, orientation=orientation)
    update, bar = _progress(len(poses), args.quiet)
    chunk = max(4096, len(poses) // 100) if update is not None else workspace.CHUNK_SIZE
    try:
        ws = workspace.twist_feasible_workspace(
            r, poses, rts, acvs, method=args.method, tol=args.tol, chunk_size=chunk,
            progress=update,
        )
    finally:
        if bar is not None:
            bar.close()
    comps = ws.components()
    out.write(f"robot:  {r.name}, {len(ws)} poses on a "
              f"{' x '.join(str(a.size) for a in axes)} grid, method {args.method}\n")
    out.write(f"RTS:    {_describe_set(rts)}\nACVS:   {_describe_set(acvs)}\n")
    out.write(f"feasible fraction: {ws.fraction:.4f} ({int(ws.feasible.sum())} of {len(ws)})\n")
    sizes = ", ".join(str(c.size) for c in comps[:10]) + (", ..." if len(comps) > 10 else "")
    out.write(f"connected components: {len(comps)}" + (f" (sizes {sizes})" if comps else "")
              + "\n")
    out.write("max MRCV: " + ", ".join(f"cable {i + 1}: {v:.6g}"
                                       for i, v in enumerate(ws.mrcv.max(axis=0))) + " m/s\n")
    if out_path is not None:
        _write_results(out_path, ws, axes)
        out.write(f"wrote {out_path}\n")
    if args.plot:
        from polycdpr import plot

        fig = plot.plot_workspace_masks(
            axes[0], axes[1], {f"{_describe_set(acvs)}": ws.reshape().T},
            exit_points=r.exit_points, title=f"{r.name}: twist feasible workspace",
        )
        fig.savefig(args.plot, dpi=100)
        out.write(f"wrote {args.plot}\n")
    return 0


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
    p.add_argument("--dpi", type=int, default=90, help="PNG resolution (default 90)")
    p.set_defaults(func=_cmd_paper)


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
    from polycdpr import paper

    results = paper.reproduce(target, grid=(int(counts[0]), int(counts[1])), dpi=args.dpi)
    out.write(paper.format_table(results) + "\n")
    out.write(f"figures written to {target}\n")
    return 0 if all(r.holds for r in results) else 1


# --------------------------------------------------------------------------- main

#: the subcommands, in the order of ``--help``; each registers its own parser
SUBCOMMANDS: list[Callable[[Any], None]] = [
    _add_paper, _add_robots, _add_show, _add_check, _add_workspace,
]


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``polycdpr`` with every subcommand of :data:`SUBCOMMANDS`."""
    from polycdpr import __version__

    parser = _Parser(
        prog="polycdpr",
        description="Twist feasibility of cable-driven parallel robots.",
        epilog="Run 'polycdpr COMMAND --help' for the options of a command.",
    )
    parser.add_argument("--version", action="version", version=f"polycdpr {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for add in SUBCOMMANDS:
        add(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``polycdpr`` with ``argv`` (default ``sys.argv[1:]``); returns the exit status."""
    parser = build_parser()
    try:
        args = parser.parse_args(list(argv) if argv is not None else None)
        if args.command is None:
            _fail("a command is required (see 'polycdpr --help')")
        return int(args.func(args, sys.stdout))
    except SystemExit as exc:  # --help, --version, and _fail
        return int(exc.code) if isinstance(exc.code, int) else (0 if exc.code is None else 2)
    except (PolycdprError, OSError) as exc:
        sys.stderr.write(f"polycdpr: error: {_error_text(exc)}\n")
        return 2
    except KeyboardInterrupt:
        sys.stderr.write("polycdpr: interrupted\n")
        return 130


if __name__ == "__main__":
    sys.exit(main())
