"""Workspace results read by a person: ``polycdpr show-result`` and the capacity of
``polycdpr workspace --capacity`` (its printed range and its map).

::

    polycdpr show-result FILE         the setting and the summary of a result file
                                      (.npz or .csv from 'workspace --out' or
                                      WorkspaceResult.save)
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any, TextIO

from polycdpr.cli_common import CommandError

# numpy and matplotlib are imported inside the functions: '--help' answers without them

__all__ = ["RESULT_SUBCOMMANDS", "capacity_figure", "capacity_text", "describe_metadata"]


# --------------------------------------------------------------------------- capacity


def capacity_text(capacity: Any) -> str:
    """The range of a twist capacity map, with the poses where it is not a number
    (``inf``: no cable limit sees the RTS; ``-inf``: no scale of the RTS is feasible)."""
    import numpy as np

    cap = np.asarray(capacity, dtype=float)
    finite = cap[np.isfinite(cap)]
    parts = [f"min {finite.min() + 0.0:.6g}, max {finite.max() + 0.0:.6g}" if finite.size
             else "no finite value"]
    n_inf = int(np.count_nonzero(cap == np.inf))
    n_none = int(np.count_nonzero(cap == -np.inf))
    if n_inf:
        parts.append(f"unbounded at {n_inf} poses")
    if n_none:
        parts.append(f"no feasible scale at {n_none} poses")
    return ("twist capacity: " + ", ".join(parts)
            + " (the largest feasible scale of the RTS; at least 1 where twist feasible)")


def _drawn_capacity(cap: Any) -> tuple[Any, list[str]]:
    """Finite values to draw for a capacity map, and what was put in place of the others.

    An unbounded capacity is drawn above every finite one and above 1 (it is feasible
    at every scale); an empty interval of scales at 0 (nothing is feasible)."""
    import numpy as np

    finite = cap[np.isfinite(cap)]
    top = max(float(finite.max()) if finite.size else 1.0, 1.5)
    notes = []
    if np.any(cap == np.inf):
        notes.append(f"unbounded at {int(np.count_nonzero(cap == np.inf))} poses, "
                     f"drawn at {top:.3g}")
    if np.any(cap == -np.inf):
        notes.append(f"no feasible scale at {int(np.count_nonzero(cap == -np.inf))} poses, "
                     "drawn at 0")
    drawn = np.where(cap == np.inf, top, np.where(cap == -np.inf, 0.0, cap))
    return drawn, notes


def _centre_at_zero(fig: Any) -> None:
    """Give the filled maps of ``fig`` a colour norm centred at 0 when their field does
    not change sign, so that white is the boundary and blue feasible in every capacity
    map (the margin maps spread a one-signed field over the whole red-blue range)."""
    from matplotlib.colors import TwoSlopeNorm

    filled = [c for ax in fig.axes[:-1] for c in ax.collections
              if getattr(c, "filled", False)]
    if not filled:
        return
    lo, hi = float(filled[0].norm.vmin), float(filled[0].norm.vmax)
    if lo < 0.0 < hi:
        return
    reach = max(abs(lo), abs(hi), 1e-300)
    norm = TwoSlopeNorm(vcenter=0.0, vmin=-reach, vmax=reach)
    for c in filled:
        c.set_norm(norm)
    bar = getattr(filled[0], "colorbar", None)
    if bar is not None:
        bar.update_normal(filled[0])


def capacity_figure(ws: Any, robot: Any, twist: bool, title: str, wrench_units: str) -> Any:
    """The capacity map of a sweep: a planar map or a grid of z slices
    (:func:`polycdpr.plot_spatial.plot_margin_map`, :func:`~polycdpr.plot_spatial.plot_slices`).

    ``twist``: the twist capacity ``ws.metrics["capacity"]``, drawn as ``capacity - 1``
    (the diverging scale of the margin maps centred at capacity 1, the boundary of the
    twist feasible workspace) with the colour bar labelled in capacity; otherwise the
    wrench capacity margin (the margin of the wrench-space sweep) in ``wrench_units``.
    """
    import numpy as np
    from matplotlib.ticker import FuncFormatter

    from polycdpr import plot_spatial

    grid = ws.grid
    if twist:
        cap = np.asarray(ws.metrics["capacity"], dtype=float)
        drawn, notes = _drawn_capacity(cap)
        # the capacity is the largest feasible scale s_max; an ACVS that excludes zero
        # speed also has a smallest one, s_min > 0, and a pose with s_min > 1 is
        # infeasible at capacity >= 1: the map must not draw it on the feasible side
        per = ws.per_condition or {}
        verdict = per["twist"].feasible if "twist" in per else None if per else ws.feasible
        if verdict is not None and np.shape(verdict) == cap.shape:
            wrong = ~np.asarray(verdict, dtype=bool) & (drawn >= 1.0)
            if wrong.any():
                drawn = np.where(wrong, 0.0, drawn)
                notes.append(f"infeasible at scale 1 though the capacity is at least 1 at "
                             f"{int(np.count_nonzero(wrong))} poses (the ACVS excludes zero "
                             "speed: smaller scales fail), drawn at 0")
        field = ws.reshape(drawn - 1.0)
        units = "scale of the RTS"
        if notes:
            title = f"{title}\n({'; '.join(notes)})"
    else:
        wm = ws.metrics["wrench_margin"] if "wrench_margin" in ws.metrics else ws.margin
        field = ws.reshape(np.asarray(wm, dtype=float))
        units = wrench_units
    if len(grid.axes) == 2:
        fig = plot_spatial.plot_margin_map(grid.axes[0], grid.axes[1], field,
                                           robot=robot, units=units, title=title)
    else:
        fig = plot_spatial.plot_slices(grid.axes, field, slices=min(6, len(grid.axes[2])),
                                       robot=robot, units=units, title=title)
    _centre_at_zero(fig)
    bar = fig.axes[-1]  # both functions add the shared colour bar last
    if twist:
        bar.yaxis.set_major_formatter(FuncFormatter(lambda t, _pos: f"{t + 1.0:g}"))
        bar.set_ylabel(r"twist capacity (scale of the RTS); black line: capacity $= 1$")
        if len(grid.axes) == 2:
            share = float(np.mean(cap >= 1.0))
            fig.axes[0].set_title(f"{title}\ncapacity $\\geq 1$ at {share:.0%} of the poses",
                                  fontsize="medium")
    else:
        bar.set_ylabel(f"wrench capacity margin ({units}); black line: margin $= 0$")
    return fig


# --------------------------------------------------------------------------- show-result


def _set_text(d: Any) -> str:
    """A set as a result's metadata records it (``describe_set``): a box as its
    intervals (runs of equal ones as a power), another set by its type."""
    if not isinstance(d, Mapping):
        return str(d)
    if "lo" in d and "hi" in d:
        runs: list[list[Any]] = []
        for iv in zip(list(d["lo"]), list(d["hi"]), strict=True):
            if runs and runs[-1][0] == iv:
                runs[-1][1] += 1
            else:
                runs.append([iv, 1])
        return "box " + " x ".join(f"[{lo:g}, {hi:g}]" + (f"^{k}" if k > 1 else "")
                                   for (lo, hi), k in runs)
    kind = str(d.get("type", "set"))
    if "generators" in d:
        return f"{kind} with {len(d['generators'][0]) if d['generators'] else 0} generators"
    if "A" in d:
        return f"{kind} with {len(d['A'])} inequalities"
    if "vertices" in d:
        return f"{kind} with {len(d['vertices'])} vertices"
    return kind


def _limits_text(rows: Any, units: str) -> str:
    if rows is None:
        return "none"
    if all(r == rows[0] for r in rows):
        return f"[{rows[0][0]:g}, {rows[0][1]:g}] {units} on each of the {len(rows)} cables"
    return ", ".join(f"cable {i + 1}: [{lo:g}, {hi:g}]" for i, (lo, hi) in enumerate(rows)) \
        + f" {units}"


def _orientation_meta(ori: Any) -> str:
    if ori is None:
        return "none (identity)"
    if isinstance(ori, Mapping):
        if "quantifier" in ori:
            return f"{ori['quantifier']} of {len(ori.get('orientations', []))} orientations"
        if "axis" in ori:
            return f"an axis of {len(ori['axis'])} orientations"
    if isinstance(ori, (int, float)):
        return f"{ori:g} rad"
    if isinstance(ori, list):
        return "rotation " + "; ".join(" ".join(f"{v + 0.0:.6g}" for v in row)
                                       if isinstance(row, list) else f"{row:g}" for row in ori)
    return str(ori)


def _condition_text(c: Mapping[str, Any]) -> str:
    parts = [f"method {c.get('method', '?')}"]
    for key, label in (("rts", "RTS"), ("acvs", "ACVS"), ("rws", "RWS"),
                       ("tensions", "tensions")):
        if c.get(key) is not None:
            text = f"{label} {_set_text(c[key])}"
            src = c.get(f"{key}_from")
            if src and src != "argument":
                text += f" (from {src})"
            parts.append(text)
    if c.get("gravity"):
        parts.append(f"gravity (mass {c.get('mass')} kg)")
    if c.get("external_wrench") is not None:
        we = c["external_wrench"]
        parts.append("external wrench " + (
            "(" + ", ".join(f"{v:g}" for v in we) + ")" if isinstance(we, list) else str(we)))
    if c.get("capacity"):
        parts.append("with its capacity")
    if c.get("tol") is not None:
        parts.append(f"tol {c['tol']:g}")
    return ", ".join(parts)


def describe_metadata(meta: Mapping[str, Any]) -> list[str]:
    """Lines for a person from a result's ``metadata`` (any missing key is skipped)."""
    lines: list[str] = []
    robot = meta.get("robot") or {}
    if robot:
        lines.append(f"robot:       {robot.get('name') or '?'} "
                     f"({robot.get('motion_pattern', '?')}, m = {robot.get('m', '?')} cables, "
                     f"n = {robot.get('n', '?')} DOF)")
        if robot.get("source"):
            lines.append(f"source:      {robot['source']}")
        lines.append(f"velocity limits: {_limits_text(robot.get('velocity_limits'), 'm/s')}")
        lines.append(f"tension limits:  {_limits_text(robot.get('tension_limits'), 'N')}")
        if robot.get("mass") is not None:
            lines.append(f"mass:        {robot['mass']:g} kg")
    if "orientation" in meta:
        lines.append(f"orientation: {_orientation_meta(meta['orientation'])}")
    for c in meta.get("conditions") or ():
        if isinstance(c, Mapping):
            lines.append(f"condition {c.get('name', '?')}: {_condition_text(c)}")
    command = meta.get("command")
    if isinstance(command, Mapping):
        opts = command.get("options") or {}
        # what shaped the result: not the progress bar, nor a limit of a check not run
        skip = {"command", "robot", "quiet"} | (set() if opts.get("cross_check")
                                                 else {"max_poses"}) | (
            set() if opts.get("store") else {"store_dtype"})
        shown = " ".join(f"--{k.replace('_', '-')}" + ("" if v is True else f" {v}")
                         for k, v in opts.items() if k not in skip and v not in (None, False))
        lines.append(f"command:     {command.get('name', '?')} {opts.get('robot', '')} "
                     f"{shown}".rstrip())
    lines.append(f"polycdpr:    {meta.get('polycdpr_version', 'unknown version')}")
    return lines


def _add_show_result(sub: Any) -> None:
    p = sub.add_parser(
        "show-result", help="print the setting and the summary of a workspace result file",
        description="Read a workspace result (.npz or .csv, written by 'polycdpr workspace "
        "--out' or WorkspaceResult.save) and print its setting (robot and its source, sets, "
        "limits, orientation, methods, polycdpr version) and its summary (poses, feasible "
        "fraction, margins, the constraints that break most often).",
    )
    p.add_argument("file", metavar="FILE", help="a .npz or .csv workspace result")
    p.set_defaults(func=_cmd_show_result)


def _cmd_show_result(args: argparse.Namespace, out: TextIO) -> int:
    import zipfile

    from polycdpr.errors import PolycdprError
    from polycdpr.workspace import WorkspaceResult

    path = Path(args.file)
    if not path.is_file():
        raise CommandError(f"FILE: no such file {args.file!r}")
    try:
        ws = WorkspaceResult.load(path)
    except PolycdprError as exc:
        raise CommandError(f"FILE: {exc}") from None
    except (ValueError, KeyError, TypeError, OSError, EOFError, zipfile.BadZipFile) as exc:
        # a damaged file, or an .npz / .csv of another program
        raise CommandError(f"FILE: {args.file!r} is not a polycdpr workspace result "
                           f"({type(exc).__name__}: {exc})") from None
    out.write(f"file:        {args.file} ({len(ws)} poses)\n")
    for line in describe_metadata(ws.metadata):
        out.write(line + "\n")
    if ws.metrics:
        import numpy as np

        out.write("metrics:     " + ", ".join(
            f"{k} {tuple(np.shape(v))}" for k, v in ws.metrics.items()) + "\n")
    out.write("\n" + str(ws) + "\n")
    return 0


#: the subcommands of this module, in the order of ``--help``
RESULT_SUBCOMMANDS: list[Callable[[Any], None]] = [_add_show_result]
