"""``polycdpr workspace --cross-check``: every backend of each test over one sweep,
and whether they agree (verdicts away from the boundary, margins of the same kind).

The agreement rule is :func:`agreement`'s; :func:`run_cross_check` runs the sweeps
with the workspace command's progress bar and chunk sizes.
"""

from __future__ import annotations

import argparse
from typing import Any

from polycdpr.cli_common import CommandError

__all__ = ["agreement", "cross_check_methods", "run_cross_check"]


def cross_check_methods(rts: Any, rws: Any) -> dict[str, list[str]]:
    """The backends ``--cross-check`` runs for each test: the library's default checks
    (:data:`polycdpr.twist.DEFAULT_CHECKS`, :data:`polycdpr.wrench.DEFAULT_CHECKS`) and
    every backend a user registered."""
    from polycdpr import twist, wrench

    out: dict[str, list[str]] = {}
    for test, S, module, built_in in (
            ("twist", rts, twist, {"cable-space", "twist-space", "lp", "conic"}),
            ("wrench", rws, wrench, {"wrench-space", "tension-space", "conic"})):
        if S is not None:
            own = [n for n in module.BACKENDS.names() if n not in built_in]
            out[test] = [*module.DEFAULT_CHECKS[bool(S.is_polyhedral)], *own]
    return out


def agreement(test: str, results: dict[str, Any], limits: Any, tol: float | None,
               units: str) -> tuple[bool, list[str]]:
    """Whether the sweeps of one test agree, and the report lines.

    Two verdicts at a pose disagree unless one of the margins is within the band
    ``lp_rtol(tol) * scale`` of zero (a pose on the boundary may go either way; the LP
    backends are trusted to ``lp_rtol``); margins of backends of the same margin kind
    disagree when they differ by more than the band.  ``scale`` is the largest finite
    magnitude among the limits' bounds and the margins of the sweep."""
    import numpy as np

    from polycdpr import tolerance, twist, wrench

    registry = (twist if test == "twist" else wrench).BACKENDS
    names = list(results)
    feas = {k: np.asarray(v.feasible, dtype=bool) for k, v in results.items()}
    marg = {k: np.asarray(v.margin, dtype=float) for k, v in results.items()}
    finite = [np.abs(a[np.isfinite(a)]) for a in marg.values()]
    bounds = np.abs(np.concatenate([np.ravel(limits.lo), np.ravel(limits.hi)])) \
        if hasattr(limits, "lo") else np.zeros(0)
    scale = max([1e-300, *(float(a.max()) for a in finite if a.size),
                 *(float(b) for b in bounds[np.isfinite(bounds)])])
    band = tolerance.lp_rtol(tol) * scale
    ref = names[0]
    clash = np.zeros(feas[ref].shape, dtype=bool)
    for k in names[1:]:
        near = (np.abs(marg[k]) <= band) | (np.abs(marg[ref]) <= band)
        clash |= (feas[k] != feas[ref]) & ~near
    boundary = int(sum(((feas[k] != feas[ref]) & ~clash).sum() for k in names[1:]))
    n = len(feas[ref])
    lines = [f"cross-check {test}: {len(names)} backends ({', '.join(names)}) over {n} poses: "
             f"{int(clash.sum())} verdict disagreements"
             + (f" ({boundary} within {band:.3g} of the boundary, not counted)"
                if boundary else "")]
    ok = not clash.any()
    kinds: dict[str, list[str]] = {}
    for k in names:
        kinds.setdefault(registry.margin_kind(k), []).append(k)
    for kind, members in kinds.items():
        label = f"{kind} margin" if kind else "margin"
        if len(members) < 2:
            continue
        worst, pair = 0.0, (members[0], members[0])
        for other in members[1:]:
            a, b = marg[members[0]], marg[other]
            with np.errstate(invalid="ignore"):  # inf - inf: equal infinite margins
                gap = np.where(a == b, 0.0, np.abs(a - b))
            gap = np.where(np.isnan(gap), np.inf, gap)
            if gap.size and float(gap.max()) >= worst:
                worst, pair = float(gap.max()), (members[0], other)
        bad = worst > band
        ok = ok and not bad
        lines.append(f"  largest {label} difference: {worst:.3g} {units} ({pair[0]} vs "
                     f"{pair[1]})" + (f": MORE than the band {band:.3g}" if bad else ""))
    if len(kinds) > 1:
        lines.append("  margins of different kinds (" + ", ".join(
            f"{', '.join(v)}: {k or 'margin'}" for k, v in kinds.items())
            + ") are not compared with each other")
    if clash.any():
        i = int(np.flatnonzero(clash)[0])
        lines.append(f"  first disagreement at pose {i}: " + ", ".join(
            f"{k} {'feasible' if feas[k][i] else 'infeasible'} (margin {marg[k][i]:.6g})"
            for k in names))
    return ok, lines


def run_cross_check(args: argparse.Namespace, r: Any, poses: Any, sets: dict[str, Any],
                     methods: dict[str, list[str]], loads: dict[str, Any],
                     ) -> tuple[bool, list[str]]:
    """Every backend of each test over the sweep: whether they all agree, and the report."""
    # the bar and chunk rules of the workspace command itself (read from it at call
    # time: cli imports this module)
    from polycdpr import cli, workspace

    n = len(poses)
    slow = sorted({m for ms in methods.values() for m in ms if m in cli.SLOW_BACKENDS})
    if slow and n > args.max_poses:
        raise CommandError(
            f"--cross-check: {n} poses with {', '.join(slow)} (a problem per pose) would "
            f"take long; use a coarser --grid or raise --max-poses (now {args.max_poses})"
        )
    runs = [(test, m) for test, ms in methods.items() for m in ms]
    update, bar = cli._progress(n * len(runs), args.quiet)
    ok = True
    try:
        results: dict[str, dict[str, Any]] = {test: {} for test in methods}
        for i, (test, method) in enumerate(runs):
            step = None
            if update is not None:
                def step(done: int, _total: int, _base: int = i * n) -> None:
                    update(_base + done, n * len(runs))
            cond: Any
            if test == "twist":
                cond = workspace.twist_condition(sets["rts"], sets["acvs"], method=method,
                                                 tol=args.tol)
            else:
                cond = workspace.wrench_condition(sets["rws"], sets["tensions"], method=method,
                                                  tol=args.tol, **loads)
            chunk = workspace.CHUNK_SIZE if step is None else cli._chunk_size(
                r, poses, [cond],
                cli._slow(test == "twist" and method, test == "wrench" and method))
            results[test][method] = workspace.sweep(r, poses, cond, chunk_size=chunk,
                                                    progress=step)
    finally:
        if bar is not None:
            bar.close()
    report: list[str] = []
    for test, res in results.items():
        limits = sets["acvs"] if test == "twist" else sets["tensions"]
        units = "m/s" if test == "twist" else ""
        agree, lines = agreement(test, res, limits, args.tol, units)
        ok = ok and agree
        report += lines
    return ok, report
