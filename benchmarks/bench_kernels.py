"""Benchmark: the fused numba kernels against the numpy path, side by side in one run.

Run ``python benchmarks/bench_kernels.py [--poses 1000000] [--big] [--wrench-poses 64000]``
(``--big`` adds the twist sweep over 10^7 positions; ``--no-ball``, ``--no-wrench``
skip those sections).

* **TFW**: CoGiRo (3R3T, 8 cables) at identity orientation, a regular grid of
  positions in x in [-5, 5], y in [-3.5, 3.5], z in [0.5, 4.5] m, the box RTS
  ``|v_k| <= 0.5 m/s, |ω_k| <= 0.5 rad/s`` and limits ±1.75 m/s (the setting of
  ``bench_twist.py``).  numpy: ``workspace.twist_feasible_workspace`` with the
  kernels off (``conditions.USE_KERNELS = False``: batched Jacobians per chunk,
  margin, verdict, MRCV and violation mask).  Sweep with kernels: the same call
  with the kernels on (the default; the numpy path completes flagged and
  infeasible poses).  Raw kernel: :func:`polycdpr.feasibility._kernels.twist_margins`
  with the MRCV (margin, verdict, MRCV, fallback mask).  Target: kernel >= 10x numpy.
* **WFW**: CoGiRo, box RWS ±(100 N, 100 N, 100 N, 20 N·m, 20 N·m, 20 N·m) around
  the platform's weight (gravity), tensions 100..5000 N (``bench_wrench.py``).
  numpy: ``workspace.wrench_feasible_workspace(..., gravity=True)`` with the
  kernels off; the same sweep with the kernels on; the raw kernel
  :func:`polycdpr.feasibility._kernels_wrench.wrench_margins`.  Target >= 3x.
* **Ball TFW**: the TFW above with the product-of-balls RTS of the CLI's
  ``ball:1,0.645`` (``||v|| <= 1 m/s`` times ``||ω|| <= 0.645 rad/s``, near the
  capacity: mixed verdicts): the numpy sweep against the kernel sweep (ratio printed).

Times are the best of ``--repeats`` runs, wall clock and process CPU time (the
machine is shared: CPU time is the fairer figure); kernel and numpy runs
alternate.  The kernel runs on all of numba's threads and, for the rate per core,
on one.  Memory: peak traced allocations (tracemalloc; numba's own allocations
are not traced) and, in a fresh subprocess per measurement, the growth of the
resident set (its high-water mark VmHWM, reset before the sweep through
``/proc/self/clear_refs``, minus the RSS before it; ``resource.getrusage`` only
where that is unavailable, as it keeps the parent's peak across fork + exec), both
per pose.  Compile
time: a subprocess with an empty numba cache directory (first call: compilation)
and a second one on that cache (what the next run pays).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path
from typing import Any

import numpy as np
from _timing import best_of

ROOT = Path(__file__).resolve().parent.parent
LIMIT = 1.75
HALF_T = np.full(6, 0.5)
HALF_W = np.array([100.0, 100.0, 100.0, 20.0, 20.0, 20.0])
BOUNDS = [[-5.0, 5.0], [-3.5, 3.5], [0.5, 4.5]]
#: the flop rate that bounds a 2-core machine (about 400 flops per pose for 8 cables,
#: ~4e10 flop/s per core with SIMD): the issue's figure
FLOP_LIMIT = 1e8
_NOT_RESET = "; the peak could not be reset: an upper bound"


def _grid(N: int) -> Any:
    from polycdpr import workspace

    k = round(N ** (1 / 3))
    return workspace.grid(BOUNDS, [k, k, max(N // (k * k), 1)])


def _rss() -> int:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def _hwm() -> int:
    """The resident high-water mark (VmHWM).  ``getrusage``'s ``ru_maxrss`` is not
    used when this is available: across fork + exec it keeps the parent's peak."""
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) * 1024
    return 0


def _reset_peak() -> bool:
    """Reset the kernel's resident high-water mark (Linux >= 4.0), so that the peak
    read after a sweep is the sweep's, not that of the setup before it."""
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
        return True
    except OSError:
        return False


def _setup() -> dict[str, Any]:
    from polycdpr import feasibility, tolerance
    from polycdpr.robot import load_robot
    from polycdpr.sets.zonotope import Box

    robot = load_robot("cogiro")
    tl = np.asarray(robot.tension_limits)
    req = feasibility.required_form("rws", Box(-HALF_W, HALF_W), 6, "the wrench")
    # the length at or below which the robot raises ZeroLengthCableError
    size = max(np.abs(robot.exit_points).max(), np.abs(robot.attachment_points).max())
    return {
        "robot": robot, "rts": Box(-HALF_T, HALF_T),
        "acvs": Box(np.full(8, -LIMIT), np.full(8, LIMIT)), "rws": Box(-HALF_W, HALF_W),
        "tl": tl, "req": req, "we": robot.gravity_wrench(),
        "rt": tolerance.rtol(), "min_length": float(tolerance.threshold(
            tolerance.rtol(), max(float(size), tolerance.TINY))),
    }


def _switch(kernels: bool) -> Any:
    from polycdpr.workspace import conditions

    conditions.USE_KERNELS = kernels
    return conditions


def _twist_numpy(s: dict[str, Any], g: Any, kernels: bool = False) -> Any:
    from polycdpr import workspace

    try:
        _switch(kernels)
        return workspace.twist_feasible_workspace(s["robot"], g, s["rts"], s["acvs"])
    finally:
        _switch(True)


def _twist_sweep(s: dict[str, Any], g: Any) -> Any:
    return _twist_numpy(s, g, kernels=True)


def _twist_kernel(s: dict[str, Any], P: np.ndarray, mrcv: bool = True) -> Any:
    from polycdpr.feasibility import _kernels

    r = s["robot"]
    return _kernels.twist_margins(
        r.exit_points, r.attachment_points, "3R3T", P, None, np.zeros(6),
        rts_half_widths=HALF_T, acvs_box=(np.full(8, -LIMIT), np.full(8, LIMIT)),
        rt=s["rt"], min_length=s["min_length"], want_mrcv=mrcv,
    )


def _wrench_numpy(s: dict[str, Any], g: Any, kernels: bool = False) -> Any:
    from polycdpr import workspace

    try:
        _switch(kernels)
        return workspace.wrench_feasible_workspace(s["robot"], g, s["rws"], gravity=True)
    finally:
        _switch(True)


def _wrench_sweep(s: dict[str, Any], g: Any) -> Any:
    return _wrench_numpy(s, g, kernels=True)


def _wrench_kernel(s: dict[str, Any], P: np.ndarray) -> Any:
    from polycdpr.feasibility import _kernels_wrench

    r = s["robot"]
    req = s["req"]
    return _kernels_wrench.wrench_margins(
        r.exit_points, r.attachment_points, "3R3T", P, None, (s["tl"][:, 0], s["tl"][:, 1]),
        req.c, req.G, rws_box=True, rws_size=req.size(), external_wrench=s["we"],
        rt=s["rt"], min_length=s["min_length"],
    )


def _child(what: str, N: int) -> None:
    """One measurement in a fresh process; prints a JSON line."""
    t0 = time.perf_counter()
    if what == "compile":
        from polycdpr.feasibility import _kernels, _kernels_wrench

        t_import = time.perf_counter() - t0
        t1 = time.perf_counter()
        _kernels.warm_up()
        t_twist = time.perf_counter() - t1
        t1 = time.perf_counter()
        _kernels_wrench.warm_up()
        t_wrench = time.perf_counter() - t1
        print(json.dumps({"import": t_import, "twist": t_twist, "wrench": t_wrench}))
        return
    s = _setup()
    g = _grid(N)
    P = np.array(g.positions)  # writeable: the raw kernel copies a read-only array
    if what.endswith("kernel"):
        from polycdpr.feasibility import _kernels, _kernels_wrench

        _kernels.warm_up()
        _kernels_wrench.warm_up()
    reset = _reset_peak()
    before = _rss()
    if what == "twist-numpy":
        _twist_numpy(s, g)
    elif what == "twist-sweep-kernel":
        _twist_sweep(s, g)
    elif what == "twist-kernel":
        _twist_kernel(s, P)
    elif what == "wrench-numpy":
        _wrench_numpy(s, g)
    elif what == "wrench-sweep-kernel":
        _wrench_sweep(s, g)
    elif what == "wrench-kernel":
        _wrench_kernel(s, P)
    peak = _hwm() if reset else resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    print(json.dumps({"N": int(P.shape[0]), "rss_growth": max(peak - before, 0),
                      "reset": reset}))


def _run_child(args: list[str], env: dict[str, str] | None = None) -> dict[str, Any]:
    out = subprocess.run(
        [sys.executable, __file__, "--child", *args], capture_output=True, text=True,
        env={**os.environ, "PYTHONPATH": str(ROOT), **(env or {})}, check=True,
    )
    return dict(json.loads(out.stdout.strip().splitlines()[-1]))


def _traced_peak(fn: Any) -> int:
    tracemalloc.start()
    fn()
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return int(peak)


def _agree_sweeps(fast: Any, slow: Any, scale: Any, what: str) -> float:
    """The largest |Δ margin| / scale of two sweeps; exits if they disagree."""
    rel = float((np.abs(fast.margin - slow.margin) / scale).max())
    if not (np.array_equal(fast.feasible, slow.feasible)
            and np.array_equal(fast.violations, slow.violations)) or rel > 1e-12:
        raise SystemExit(f"the {what} sweeps with and without the kernels disagree")
    return rel


def _memory(kind: str, fns: dict[str, Any], N: int) -> None:
    """Traced peak and RSS growth per pose of each way, side by side."""
    traced = "   ".join(f"{name} {_traced_peak(fn) / N:7.1f}" for name, fn in fns.items())
    print(f"  traced peak B/pose   {traced}")
    grow = []
    reset = True
    for name in fns:
        r = _run_child([f"{kind}-{name}", str(N)])
        reset &= bool(r["reset"])
        grow.append(f"{name} {r['rss_growth'] / N:7.1f}")
    print(f"  RSS growth  B/pose   {'   '.join(grow)}  (fresh process each; peak resident "
          f"set during the sweep minus before it{'' if reset else _NOT_RESET})")


def _twist_section(s: dict[str, Any], N: int, repeats: int) -> None:
    import numba

    g = _grid(N)
    P = np.array(g.positions)  # writeable: the raw kernel copies a read-only array
    N = P.shape[0]
    ref = _twist_numpy(s, g)
    sweep = _twist_sweep(s, g)
    mg, ok, mrcv, fb = _twist_kernel(s, P)
    good = ~fb
    dm = float(np.abs(mg - ref.margin)[good].max())
    dq = float(np.abs(mrcv - ref.mrcv)[good].max())
    if not np.array_equal(ok[good], ref.feasible[good]) or dm > 1e-12 * 2 * LIMIT:
        raise SystemExit("kernel and numpy disagree on the TFW")
    rel = _agree_sweeps(sweep, ref, np.maximum(ref.mrcv.max(axis=1), LIMIT), "TFW")
    if float(np.abs(sweep.mrcv - ref.mrcv).max()) > 1e-12 * 2 * LIMIT:
        raise SystemExit("the TFW sweeps with and without the kernels disagree on the MRCV")
    print(f"TFW, CoGiRo, {N:,} positions, identity orientation, feasible fraction "
          f"{ref.fraction:.4f}; left to numpy (fallback) {int(fb.sum())}; "
          f"max |Δ margin| {dm:.2g} m/s, max |Δ MRCV| {dq:.2g} m/s; sweeps with and without "
          f"kernels: same verdicts and violations, max |Δ margin| / scale {rel:.2g}")
    threads = numba.get_num_threads()
    tn = ts = tk = tk1 = tkm = (np.inf, np.inf)
    for _ in range(repeats):
        tn = min(tn, best_of(lambda: _twist_numpy(s, g), 1))
        ts = min(ts, best_of(lambda: _twist_sweep(s, g), 1))
        tk = min(tk, best_of(lambda: _twist_kernel(s, P), 1))
        tkm = min(tkm, best_of(lambda: _twist_kernel(s, P, mrcv=False), 1))
        numba.set_num_threads(1)
        tk1 = min(tk1, best_of(lambda: _twist_kernel(s, P), 1))
        numba.set_num_threads(threads)
    print(f"  sweep, numpy path    {N / tn[0]:11.4g} poses/s  wall {tn[0]:.3f} s  "
          f"cpu {tn[1]:.3f} s   (twist_feasible_workspace, kernels off)")
    print(f"  sweep, kernels on    {N / ts[0]:11.4g} poses/s  wall {ts[0]:.3f} s  "
          f"cpu {ts[1]:.3f} s   speed-up {tn[0] / ts[0]:.1f}x wall, {tn[1] / ts[1]:.1f}x cpu"
          f"   target >= 10x")
    print(f"  raw kernel ({threads} thr) {N / tk[0]:11.4g} poses/s  wall {tk[0]:.3f} s  "
          f"cpu {tk[1]:.3f} s   speed-up {tn[0] / tk[0]:.1f}x wall, {tn[1] / tk[1]:.1f}x cpu")
    print(f"  raw kernel, no MRCV  {N / tkm[0]:11.4g} poses/s  wall {tkm[0]:.3f} s  "
          f"speed-up {tn[0] / tkm[0]:.1f}x wall")
    print(f"  raw kernel (1 thr)   {N / tk1[0]:11.4g} poses/s  per core, beside the "
          f"~{FLOP_LIMIT:.0e} poses/s flop limit ({N / tk1[0] / FLOP_LIMIT:.1%} of it); "
          f"numpy on one core {N / tn[1]:.4g} poses/s (cpu)")
    _memory("twist", {"numpy": lambda: _twist_numpy(s, g),
                      "sweep-kernel": lambda: _twist_sweep(s, g),
                      "kernel": lambda: _twist_kernel(s, P)}, N)


#: the ball RTS's radii (m/s, rad/s): a product of balls near CoGiRo's twist
#: capacity, so that the verdicts are mixed over the grid
BALL_RADII = (1.0, 0.645)


def _ball_rts() -> Any:
    """The CLI's ``ball:A,B`` for CoGiRo: ``||v|| <= A m/s`` times ``||ω|| <= B rad/s``."""
    from polycdpr.sets import Ball, CartesianProduct

    return CartesianProduct(Ball.origin(3, BALL_RADII[0]), Ball.origin(3, BALL_RADII[1]))


def _ball_sweep(s: dict[str, Any], g: Any, kernels: bool) -> Any:
    from polycdpr import workspace

    try:
        _switch(kernels)
        return workspace.twist_feasible_workspace(s["robot"], g, s["ball"], s["acvs"])
    finally:
        _switch(True)


def _ball_section(s: dict[str, Any], N: int, repeats: int) -> None:
    """TFW with a product-of-balls RTS: the numpy path against the kernel sweep."""
    g = _grid(N)
    N = len(g)
    s = {**s, "ball": _ball_rts()}
    ref = _ball_sweep(s, g, False)
    fast = _ball_sweep(s, g, True)
    rel = _agree_sweeps(fast, ref, np.maximum(ref.mrcv.max(axis=1), LIMIT), "ball TFW")
    tn = ts = (np.inf, np.inf)
    for _ in range(repeats):
        tn = min(tn, best_of(lambda: _ball_sweep(s, g, False), 1))
        ts = min(ts, best_of(lambda: _ball_sweep(s, g, True), 1))
    r1, r2 = BALL_RADII
    print(f"TFW, CoGiRo, {N:,} positions, RTS ball:{r1:g},{r2:g} (||v|| <= {r1:g} m/s, "
          f"||ω|| <= {r2:g} rad/s), "
          f"feasible fraction {ref.fraction:.4f}; same verdicts and violations, max |Δ margin| "
          f"/ scale {rel:.2g}")
    print(f"  sweep, numpy path    {N / tn[0]:11.4g} poses/s  wall {tn[0]:.3f} s  "
          f"cpu {tn[1]:.3f} s")
    print(f"  sweep, kernels on    {N / ts[0]:11.4g} poses/s  wall {ts[0]:.3f} s  "
          f"cpu {ts[1]:.3f} s   speed-up {tn[0] / ts[0]:.1f}x wall, {tn[1] / ts[1]:.1f}x cpu")


def _wrench_scale(s: dict[str, Any], P: Any) -> Any:
    """Per pose: the size of the available wrench set and of ``RWS + w_e``."""
    W = s["robot"].wrench_matrix(P)
    tl = s["tl"]
    aws = (np.linalg.norm(W @ tl.mean(axis=1), axis=1)
           + (np.linalg.norm(W, axis=1) * (tl[:, 1] - tl[:, 0]) / 2).sum(axis=1))
    return np.maximum(aws, s["req"].size() + np.linalg.norm(s["we"]))


def _wrench_section(s: dict[str, Any], N: int, repeats: int) -> None:
    g = _grid(N)
    P = np.array(g.positions)  # writeable: the raw kernel copies a read-only array
    N = P.shape[0]
    ref = _wrench_numpy(s, g)
    sweep = _wrench_sweep(s, g)
    mg, ok, _, fb = _wrench_kernel(s, P)
    good = ~fb
    scale = _wrench_scale(s, P)
    rel = float((np.abs(mg - ref.margin) / scale)[good].max())
    if not np.array_equal(ok[good], ref.feasible[good]) or rel > 1e-12:
        raise SystemExit("kernel and numpy disagree on the WFW")
    rels = _agree_sweeps(sweep, ref, scale, "WFW")
    print(f"WFW, CoGiRo with gravity, {N:,} positions, feasible fraction {ref.fraction:.4f}; "
          f"left to numpy (fallback) {int(fb.sum())}; max |Δ margin| / scale {rel:.2g}; "
          f"sweeps with and without kernels: same verdicts and violations, "
          f"max |Δ margin| / scale {rels:.2g}")
    tn = ts = tk = (np.inf, np.inf)
    for _ in range(repeats):
        tn = min(tn, best_of(lambda: _wrench_numpy(s, g), 1))
        ts = min(ts, best_of(lambda: _wrench_sweep(s, g), 1))
        tk = min(tk, best_of(lambda: _wrench_kernel(s, P), 1))
    print(f"  sweep, numpy path    {N / tn[0]:11.4g} poses/s  wall {tn[0]:.3f} s  "
          f"cpu {tn[1]:.3f} s   (wrench_feasible_workspace, gravity, kernels off)")
    print(f"  sweep, kernels on    {N / ts[0]:11.4g} poses/s  wall {ts[0]:.3f} s  "
          f"cpu {ts[1]:.3f} s   speed-up {tn[0] / ts[0]:.1f}x wall, {tn[1] / ts[1]:.1f}x cpu"
          f"   target >= 3x")
    print(f"  raw kernel           {N / tk[0]:11.4g} poses/s  wall {tk[0]:.3f} s  "
          f"cpu {tk[1]:.3f} s   speed-up {tn[0] / tk[0]:.1f}x wall, {tn[1] / tk[1]:.1f}x cpu")
    _memory("wrench", {"numpy": lambda: _wrench_numpy(s, g),
                       "sweep-kernel": lambda: _wrench_sweep(s, g),
                       "kernel": lambda: _wrench_kernel(s, P)}, N)


def _tension_box(s: dict[str, Any]) -> Any:
    from polycdpr.sets.zonotope import Box

    return Box(s["tl"][:, 0], s["tl"][:, 1])


def main() -> None:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--poses", type=int, default=1_000_000)
    parser.add_argument("--big", action="store_true", help="also 10^7 positions")
    parser.add_argument("--wrench-poses", type=int, default=64_000)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--no-ball", action="store_true", help="skip the ball-RTS sweep")
    parser.add_argument("--no-wrench", action="store_true", help="skip the WFW section")
    parser.add_argument("--child", nargs="+", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        _child(args.child[0], int(args.child[1]) if len(args.child) > 1 else 0)
        return

    with tempfile.TemporaryDirectory() as cache:
        first = _run_child(["compile"], {"NUMBA_CACHE_DIR": cache})
        second = _run_child(["compile"], {"NUMBA_CACHE_DIR": cache})
    print(f"compile, first call (empty cache): twist {first['twist']:.2f} s, wrench "
          f"{first['wrench']:.2f} s (import of numba and the modules {first['import']:.2f} s)")
    print(f"compile, second process (on-disk cache): twist {second['twist']:.3f} s, wrench "
          f"{second['wrench']:.3f} s (import {second['import']:.2f} s)")

    from polycdpr.feasibility import _kernels, _kernels_wrench

    _kernels.warm_up()
    _kernels_wrench.warm_up()
    s = _setup()
    _twist_section(s, args.poses, args.repeats)
    if args.big:
        _twist_section(s, 10_000_000, 1)
    if not args.no_ball:
        _ball_section(s, args.poses, args.repeats)
    if not args.no_wrench:
        _wrench_section(s, args.wrench_poses, args.repeats)


if __name__ == "__main__":
    main()
