"""Helpers shared by the subcommands of :mod:`polycdpr.cli` and :mod:`polycdpr.cli_design`:
errors, the robot and set options, orientations, backend names."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from typing import Any, NoReturn

from polycdpr.errors import PolycdprError

__all__ = [
    "THIN_FRAME",
    "CommandError",
    "Parser",
    "add_method_option",
    "add_set_options",
    "add_strict_option",
    "add_wrench_options",
    "at_pose",
    "check_in_frame",
    "check_method",
    "checked_set",
    "constant_wrench",
    "describe_set",
    "error_text",
    "external_text",
    "fail",
    "grid_bounds",
    "loaded_robot",
    "one_line",
    "orientation_argument",
    "parse_external_wrench",
    "pose_external_wrench",
    "robot_argument",
    "tol_argument",
    "twist_sets",
    "uses_gravity",
    "wrench_layout",
    "wrench_sets",
]


class CommandError(PolycdprError):
    """A usage error detected by a subcommand (reported like any other error)."""


class Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line on stderr with exit status 2."""

    def error(self, message: str) -> NoReturn:
        fail(f"{message} (see '{self.prog} --help')")


def one_line(text: str) -> str:
    return " ".join(str(text).split())


def error_text(exc: BaseException) -> str:
    """One line for an error: the message, and the file for an OSError."""
    if isinstance(exc, OSError) and exc.filename is not None:
        return one_line(f"{exc.strerror or exc}: {exc.filename}")
    return one_line(str(exc) or type(exc).__name__)


def fail(message: str) -> NoReturn:
    sys.stderr.write(f"polycdpr: error: {one_line(message)}\n")
    sys.stderr.flush()
    raise SystemExit(2)


# --------------------------------------------------------------------------- shared options


def robot_argument(name: str) -> Any:
    from polycdpr.robot import load_robot

    try:
        return load_robot(name)
    except UnicodeDecodeError as exc:
        # a binary file given as ROBOT (load_robot reads the text without catching this)
        raise CommandError(f"{name}: not a robot file (TOML text in UTF-8): {exc.reason} at "
                           f"byte {exc.start}") from None


def describe_set(S: Any) -> str:
    import numpy as np

    from polycdpr.sets import Box

    if isinstance(S, Box):
        lo, hi = np.asarray(S.lo) + 0.0, np.asarray(S.hi) + 0.0  # + 0.0: no "-0"
        if lo.size > 1 and np.all(lo == lo[0]) and np.all(hi == hi[0]):
            return f"box [{lo[0]:g}, {hi[0]:g}]^{lo.size}"
        return "box " + " x ".join(f"[{a:g}, {b:g}]" for a, b in zip(lo, hi, strict=True))
    return f"{type(S).__name__} in R^{S.ambient_dim}"


def checked_set(S: Any, option: str, text: str, bounded: bool) -> Any:
    """The set of ``option``, refused here when empty (or unbounded, for a required
    set) so that the error names the option, not the library's argument."""
    if S.is_empty():
        raise CommandError(f"{option}: the set {text!r} is empty")
    if bounded and not S.is_bounded():
        raise CommandError(f"{option}: the set {text!r} is unbounded (a required set must "
                           "be a polytope)")
    return S


def twist_sets(robot: Any, args: argparse.Namespace) -> tuple[Any, Any]:
    """The RTS (R^n) and ACVS (R^m) of the options; the ACVS defaults to the robot's."""
    from polycdpr.cli_parse import parse_rts, parse_set
    from polycdpr.sets import Box

    rts = checked_set(parse_rts(args.rts, *wrench_layout(robot), "--rts"), "--rts", args.rts,
                      bounded=True)
    if args.limits is not None:
        acvs = checked_set(parse_set(args.limits, robot.m, "--limits"), "--limits", args.limits,
                        bounded=False)
    elif robot.velocity_limits is not None:
        acvs = Box(robot.velocity_limits[:, 0], robot.velocity_limits[:, 1])
    else:
        raise CommandError(
            f"robot {robot.name!r} has no velocity limits in its file; give --limits"
        )
    return rts, acvs


def tol_argument(text: str) -> float:
    """``--tol``: a finite number >= 0 (argparse reports the error with the option name)."""
    import math

    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(value) or value < 0:
        raise argparse.ArgumentTypeError(f"{text!r} must be a finite number >= 0")
    return value


def add_set_options(p: argparse.ArgumentParser, rts_required: bool = True) -> None:
    p.add_argument(
        "--rts", required=rts_required, metavar="SET",
        help="required twist set: '1' (every DOF in [-1, 1] m/s; translational robots), "
        "'1,0.2' (1 m/s on every linear and 0.2 rad/s on every angular DOF; 1R2T, 3R3T), "
        "'-1:1,-0.5:0.5' or '1,0.5' (per DOF) or a .json/.toml/.npz polytope file",
    )
    p.add_argument(
        "--limits", metavar="SET",
        help="available cable velocity set: '1.3' (every cable in [-1.3, 1.3] m/s), "
        "'1,1.2,1.3' (symmetric per cable), '-1:2,...' or a polytope file; "
        "default: the robot file's velocity limits",
    )
    p.add_argument("--tol", type=tol_argument, default=None,
                   help="relative tolerance (default: policy)")


def add_method_option(p: argparse.ArgumentParser, default: str | None = "cable-space") -> None:
    p.add_argument(
        "--method", default=default, metavar="NAME",
        help="twist feasibility backend: cable-space (Problem 1, default), twist-space "
        "(Problem 2), lp, or one registered with polycdpr.twist.register_backend",
    )


def orientation_argument(robot: Any, text: str | None) -> Any:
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


def at_pose(compute: Callable[[], Any], position: Any) -> Any:
    """``compute()`` at the one pose of ``--pose``: a zero-length cable is reported
    against ``--pose`` and its coordinates (the library names a batch index)."""
    from polycdpr.errors import ZeroLengthCableError

    try:
        return compute()
    except ZeroLengthCableError as exc:
        where = ", ".join(f"{v + 0.0:g}" for v in position)
        raise CommandError(
            f"--pose: cable {exc.cable + 1} has zero length at ({where}): its attachment "
            "point is on its exit point, where the cable has no direction"
        ) from None


def add_strict_option(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--strict", action="store_true",
        help="refuse (exit status 2) a pose outside the frame of the exit points (their box, "
        "extended down to the ground and to the robot's workspace bounds) instead of "
        "warning about it",
    )


def check_in_frame(robot: Any, positions: Any, option: str, strict: bool,
                   tol: float | None = None) -> None:
    """With ``--strict``, the first of ``positions`` (rows) outside the robot's frame is an
    error naming the pose and the frame's box; the frame and its tolerance are those of
    the robot's :class:`~polycdpr.errors.OutsideFrameWarning`."""
    if not strict:
        return
    import re
    import warnings

    import numpy as np

    from polycdpr.errors import OutsideFrameWarning

    warn = getattr(robot, "_warn_outside_frame", None)
    if warn is None:
        raise CommandError(f"--strict: robot {getattr(robot, 'name', '?')!r} has no frame "
                           "of exit points to check the poses against")
    for row in np.atleast_2d(np.asarray(positions, dtype=np.float64)):
        with warnings.catch_warnings():
            warnings.simplefilter("error", OutsideFrameWarning)
            try:
                warn(row[None, :], tol)
            except OutsideFrameWarning as exc:
                box = re.search(r"outside the frame (.*) m \(first", str(exc))
                where = ", ".join(f"{v + 0.0:g}" for v in row)
                frame = f"the frame {box.group(1)} m" if box else f"the frame ({exc})"
                raise CommandError(
                    f"{option}: the pose ({where}) is outside {frame} of robot "
                    f"{robot.name!r} (refused by --strict; without it, a warning)"
                ) from None


def check_method(registry: Any, name: str, option: str) -> None:
    """An unknown backend name is an error naming the option, the choices and the
    nearest name (a typo such as 'cable-spase')."""
    import difflib

    names = registry.names()
    if name in names:
        return
    near = difflib.get_close_matches(name, names, n=1)
    hint = f"; did you mean {near[0]!r}?" if near else ""
    raise CommandError(
        f"{option}: {name!r} is not a {registry.kind} feasibility backend (choose from "
        f"{', '.join(names)}){hint}"
    )


def wrench_layout(robot: Any) -> tuple[int, int]:
    """(force, moment) coordinate counts of the robot's wrench ``[force, moment]``."""
    return int(robot.dp), int(robot.n) - int(robot.dp)


#: a frame thinner than this fraction of its largest extent along some axis is no
#: workspace for the ``NXxNY`` grid form (all exit points near one plane, e.g. a ceiling)
THIN_FRAME = 0.05


def grid_bounds(robot: Any, grid: str) -> Any:
    """The frame of the exit points, for a ``NXxNY`` grid on a robot without workspace
    bounds; an error when the frame is flat along an axis (a suspended robot's exit points
    all near the ceiling): cells over it would sweep the ceiling, not the workspace."""
    import numpy as np

    bounds = np.asarray(robot.frame_bounds, dtype=float)
    if ":" in grid:
        return bounds
    extent = bounds[:, 1] - bounds[:, 0]
    thin = np.flatnonzero(extent < THIN_FRAME * extent.max())
    if thin.size:
        k = int(thin[0])
        raise CommandError(
            f"--grid: robot {robot.name!r} has no workspace_bounds in its file, and its exit "
            f"points span only [{bounds[k, 0]:g}, {bounds[k, 1]:g}] m along {'xyz'[k]}: a "
            f"{grid!r} grid over them would not sweep the workspace; give lo:hi:n per axis "
            f"in m (e.g. --grid=-3:3:13,-2:2:9,1:3:5)"
        )
    return bounds


def add_wrench_options(p: argparse.ArgumentParser, rws_required: bool = True,
                       loads: bool = False) -> None:
    p.add_argument(
        "--rws", required=rws_required, metavar="SET",
        help="required wrench set: external wrenches [force, moment] the platform must "
        "withstand (N, N·m): '100' (every coordinate in [-100, 100]), '100,20' (robots with "
        "moments: +-100 N on every force, +-20 N·m on every moment), one item per wrench "
        "coordinate (--rws=-50:50,-50:50,-200:0: a value starting with '-' needs '='), "
        "or a .json/.toml/.npz polytope file",
    )
    p.add_argument(
        "--tensions", metavar="SET",
        help="tension limits (N): 'lo:hi' (every cable), 'lo:hi,lo:hi,...' (per cable) or a "
        "polytope file; default: the robot file's tension limits",
    )
    p.add_argument(
        "--gravity", action="store_true",
        help="add the platform's weight (the robot file's mass, g = 9.81 m/s^2) to every "
        "required wrench",
    )
    if loads:
        p.add_argument(
            "--payload", metavar="KG[@x,y[,z]]",
            help="a point mass carried by the platform, at an offset in the platform frame "
            "(m; the platform origin by default): its weight and the moment of the offset "
            "join the external wrench (implies --gravity; needs the robot's mass)",
        )
        p.add_argument(
            "--external-wrench", metavar="WRENCH",
            help="a constant external wrench [force, moment] on the platform (N, N·m), added "
            "to every required wrench: one number per wrench coordinate, or 'f,m' on robots "
            "with moments (f on every force, m on every moment coordinate); a value "
            "starting with '-' needs '=' (--external-wrench=-10,0,0)",
        )


def parse_external_wrench(text: str, n_force: int, n_moment: int,
                          name: str = "--external-wrench") -> Any:
    """A constant wrench from ``w1,...,wn`` or, with moments, ``f,m`` (groups).

    Examples
    --------
    >>> parse_external_wrench("10,2", 3, 3).tolist()
    [10.0, 10.0, 10.0, 2.0, 2.0, 2.0]
    """
    import numpy as np

    from polycdpr.cli_parse import parse_number

    n = n_force + n_moment
    parts = [t.strip() for t in str(text).split(",")]
    if any(":" in t for t in parts):
        raise CommandError(f"{name}: {text!r} is one wrench, not a set: give numbers, no lo:hi")
    values = [parse_number(t, name) for t in parts]
    if len(values) == n:
        return np.array(values, dtype=float)
    if n_moment > 0 and len(values) == 2:
        return np.array([values[0]] * n_force + [values[1]] * n_moment, dtype=float)
    if len(values) == 1 and values[0] == 0.0:
        return np.zeros(n)
    forms = f"{n} numbers (one per wrench coordinate)"
    if n_moment > 0:
        forms += " or 2 (force N, moment N·m)"
    raise CommandError(f"{name}: {text!r} has {len(values)} number(s), expected {forms}")


def loaded_robot(robot: Any, args: argparse.Namespace) -> Any:
    """The robot with the ``--payload`` of the options (the robot itself without one)."""
    payload = getattr(args, "payload", None)
    if payload is None:
        return robot
    from polycdpr.cli_design import parse_payload

    if robot.mass is None:
        raise CommandError(f"--payload: robot {robot.name!r} has no mass in its file "
                           "(add 'mass = ...' in kg)")
    mass, where = parse_payload(payload, robot.dp)
    return robot.with_payload(mass, where)


def uses_gravity(args: argparse.Namespace) -> bool:
    """Whether the weight counts: ``--gravity``, or a ``--payload`` (whose only load is
    its weight)."""
    return bool(args.gravity) or getattr(args, "payload", None) is not None


def constant_wrench(robot: Any, args: argparse.Namespace) -> Any:
    """The ``--external-wrench`` of the options as an (n,) array, or None."""
    text = getattr(args, "external_wrench", None)
    if text is None:
        return None
    return parse_external_wrench(text, *wrench_layout(robot))


def pose_external_wrench(robot: Any, args: argparse.Namespace, position: Any,
                         orientation: Any) -> Any:
    """``w_e`` at one pose: the weight (``--gravity``, ``--payload``) plus the
    ``--external-wrench``; None when there is neither."""
    ext = constant_wrench(robot, args)
    if uses_gravity(args):
        we = robot.gravity_wrench(position, orientation)
        return we if ext is None else we + ext
    return ext


def external_text(robot: Any, args: argparse.Namespace, per_pose: bool = False) -> str:
    """What the external wrench is made of, for the report."""
    parts = []
    if uses_gravity(args):
        payload = getattr(args, "payload", None)
        what = f"weight of {robot.mass:g} kg"
        if payload is not None:
            what += f" (platform and payload {payload})"
        parts.append(what + (" at every pose" if per_pose else ""))
    ext = constant_wrench(robot, args)
    if ext is not None:
        parts.append("constant wrench (" + ", ".join(f"{v + 0.0:g}" for v in ext) + ")")
    return " + ".join(parts) if parts else "none"


def wrench_sets(robot: Any, args: argparse.Namespace) -> tuple[Any, Any]:
    """The RWS (R^n) and the tension set (R^m) of the options."""
    from polycdpr.cli_parse import parse_rws, parse_tensions
    from polycdpr.sets import Box

    rws = checked_set(parse_rws(args.rws, *wrench_layout(robot), "--rws"), "--rws", args.rws,
                   bounded=True)
    if args.tensions is not None:
        tensions = checked_set(parse_tensions(args.tensions, robot.m, "--tensions"),
                            "--tensions", args.tensions, bounded=False)
    elif robot.tension_limits is not None:
        tensions = Box(robot.tension_limits[:, 0], robot.tension_limits[:, 1])
    else:
        raise CommandError(
            f"robot {robot.name!r} has no tension limits in its file; give --tensions"
        )
    if uses_gravity(args) and robot.mass is None:
        raise CommandError(
            f"--gravity: robot {robot.name!r} has no mass in its file (add 'mass = ...' in kg)"
        )
    return rws, tensions
