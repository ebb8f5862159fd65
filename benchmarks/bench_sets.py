"""Benchmarks of the polytope core, measured side by side in one run.

Run ``python benchmarks/bench_sets.py`` (about 20 s).  Each line prints the
best-of-repeats CPU time per call (``timeit`` with ``time.process_time``), the
ratio to the reference method and the target of issue 2; a missed target is
followed by a cProfile breakdown of where the time goes:

1. closed-form H-rep of a 6-D zonotope with 8 generators (112 facets) versus
   mapping its 256 sign vertices and converting them with cdd (which, in
   floating point, may lose facets: the count cdd found is printed);
2. zonotope-in-H containment (``contains``) versus the same test by one
   support LP per facet (``polycdpr.sets._lp``);
3. H-to-V through polycdpr (``HPolytope.to_v()`` on fresh, uncached objects:
   emptiness LP, conditioning, cdd, verification) versus raw cdd on the same
   matrix.

BLAS runs single-threaded here (see below) so that CPU times are not inflated
by idle worker threads.

This script is not part of the package, so it may import ``cdd`` directly.
"""

from __future__ import annotations

import argparse
import cProfile
import itertools
import os
import pstats
import time
import timeit
from collections.abc import Callable
from pathlib import Path

# CPU time (process_time) counts every thread: OpenBLAS's workers busy-wait for a while
# after each BLAS call, and that spin was billed to whichever function ran next (raw cdd
# ran after ours, and looked 1.5x slower than it is).  One BLAS thread measures each side
# alone; set before numpy is imported.  (OPENBLAS_NUM_THREADS=... overrides.)
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import cdd  # noqa: E402  (after the thread settings)
import numpy as np  # noqa: E402
from numpy.typing import NDArray  # noqa: E402

from polycdpr.sets import HPolytope, Zonotope, _lp, contains  # noqa: E402
from polycdpr.sets.zonotope import zonotope_hrep  # noqa: E402

Array = NDArray[np.float64]


def best_times(
    fns: list[Callable[[], object]], budget: float = 1.0, repeat: int = 7
) -> list[float]:
    """Best CPU time per call of each function, the repeats interleaved.

    The machine this runs on is shared: CPU time of this process
    (``time.process_time``) is not inflated by other processes the way wall
    time is, and interleaving the repeats makes a remaining burst of load
    (cache, memory bandwidth) hit both sides of a ratio instead of one.
    """
    numbers = []
    for fn in fns:
        t0 = time.process_time()
        fn()
        once = max(time.process_time() - t0, 1e-6)
        numbers.append(max(1, int(budget / repeat / once)))
    best = [float("inf")] * len(fns)
    for _ in range(repeat):
        for j, (fn, number) in enumerate(zip(fns, numbers, strict=True)):
            t = timeit.timeit(fn, number=number, timer=time.process_time)
            best[j] = min(best[j], t / number)
    return best


def where_time_goes(fn: Callable[[], object], calls: int = 3, top: int = 6) -> None:
    """Print the polycdpr functions that take the most CPU time in ``fn`` (cProfile)."""
    prof = cProfile.Profile(time.process_time)
    prof.enable()
    for _ in range(calls):
        fn()
    prof.disable()
    stats = pstats.Stats(prof)
    rows = [
        (tt / calls, ct / calls, f"{Path(file).name}:{line}({name})")
        for (file, line, name), (_, _, tt, ct, _) in stats.stats.items()  # type: ignore[attr-defined]
        if "polycdpr" in file or file == "~"
    ]
    rows.sort(reverse=True)
    print("  where the time goes (CPU per call; own time, cumulative):")
    for tt, ct, label in rows[:top]:
        print(f"    {fmt(tt)} own  {fmt(ct)} cum  {label}")


def fmt(seconds: float) -> str:
    if seconds < 1e-3:
        return f"{seconds * 1e6:8.1f} µs"
    return f"{seconds * 1e3:8.2f} ms"


def row(label: str, ours: float, ref: float, ref_label: str, target: str, ok: bool) -> None:
    if ours <= ref:
        ratio = f"ours {ref / ours:6.1f}x faster"
    else:
        ratio = f"ours {ours / ref:6.2f}x slower"
    print(f"  {label:<36s} {fmt(ours)}   {ref_label:<32s} {fmt(ref)}   {ratio}")
    print(f"  {'':<36s} target: {target}  ->  {'met' if ok else 'MISSED'}")


# ---- 1. zonotope H-rep --------------------------------------------------------------


def cdd_v_to_h(points: Array) -> tuple[Array, Array]:
    """Raw cdd V-to-H of a point cloud: (A, b) of the inequalities (equalities excluded)."""
    mat = cdd.matrix_from_array(
        np.hstack([np.ones((points.shape[0], 1)), points]).tolist(),
        rep_type=cdd.RepType.GENERATOR,
    )
    ineq = cdd.copy_inequalities(cdd.polyhedron_from_matrix(mat))
    M = np.array(ineq.array, dtype=float).reshape(-1, points.shape[1] + 1)
    keep = np.setdiff1d(np.arange(M.shape[0]), np.fromiter(ineq.lin_set, dtype=int))
    return -M[keep, 1:], M[keep, 0]


def bench_hrep(c: Array, G: Array, budget: float) -> None:
    signs = np.array(list(itertools.product((-1.0, 1.0), repeat=G.shape[1])))
    A, _, _, _ = zonotope_hrep(c, G)
    ours, ours_obj, ref = best_times(
        [lambda: zonotope_hrep(c, G), lambda: Zonotope(c, G).to_h(),
         lambda: cdd_v_to_h(c + signs @ G.T)],
        budget,
    )
    Ac, _ = cdd_v_to_h(c + signs @ G.T)
    print(f"1. H-rep of a 6-D zonotope with 8 generators ({A.shape[0]} facets in closed form)")
    ok = ours < 1e-3
    row("closed form zonotope_hrep", ours, ref, "256 sign vertices -> cdd", "< 1 ms", ok)
    if not ok:
        where_time_goes(lambda: zonotope_hrep(c, G), calls=50)
    print(f"  {'Zonotope(c, G).to_h() (fresh)':<34s} {fmt(ours_obj)}")
    print(f"  cdd found {Ac.shape[0]} facets (closed form: {A.shape[0]})")


def facets_lost_10(seed: int = 1) -> None:
    """The trap of DESIGN.md: cdd on the 1024 sign vertices of a 6-D, 10-generator zonotope."""
    rng = np.random.default_rng(seed)
    c, G = rng.normal(size=6), rng.normal(size=(6, 10))
    signs = np.array(list(itertools.product((-1.0, 1.0), repeat=10)))
    t0 = timeit.default_timer()
    Ac, _ = cdd_v_to_h(c + signs @ G.T)
    t_cdd = timeit.default_timer() - t0
    A, _, _, _ = zonotope_hrep(c, G)
    print(f"  6-D, 10 generators (seed {seed}): closed form {A.shape[0]} facets, "
          f"cdd on 1024 sign vertices {Ac.shape[0]} facets ({t_cdd:.1f} s, run once)")


# ---- 2. zonotope-in-H containment ------------------------------------------------------


def lp_zonotope_in_h(P: HPolytope, Z: Zonotope) -> bool:
    """The same test by LP: ``max_{u in [-1,1]^k} (Gᵀa)·u`` per facet ``a``, by Clarabel."""
    k = Z.generators.shape[1]
    box_A = np.vstack([np.eye(k), -np.eye(k)])
    vals, _ = _lp.support_values(P.A @ Z.generators, box_A, np.ones(2 * k))
    h = P.A @ Z.center + vals
    n = np.linalg.norm(P.A, axis=1)
    return bool(np.all((P.b - h) / n >= -1e-7 * max(np.abs(P.b / n).max(), 1e-300)))


def bench_containment(c: Array, G: Array, budget: float) -> None:
    rng = np.random.default_rng(1)
    P = Zonotope(c, G).to_h()
    inner_in = Zonotope(c + 0.05 * rng.normal(size=c.size), 0.1 * rng.normal(size=G.shape))
    inner_out = Zonotope(c, 1.2 * G)
    assert contains(P, inner_in) and lp_zonotope_in_h(P, inner_in)
    assert not contains(P, inner_out) and not lp_zonotope_in_h(P, inner_out)
    ours, ours_out, ref = best_times(
        [lambda: contains(P, inner_in), lambda: contains(P, inner_out),
         lambda: lp_zonotope_in_h(P, inner_in)],
        budget,
    )
    print(f"2. zonotope (6-D, 8 generators) in H-polytope ({P.A.shape[0]} rows)")
    ok = ours < 50e-6
    row("contains (closed form), contained", ours, ref, "support LP per facet (Clarabel)",
        "< 50 µs", ok)
    if not ok:
        where_time_goes(lambda: contains(P, inner_in), calls=2000)
    print(f"  {'contains, not contained (+witness)':<34s} {fmt(ours_out)}")


# ---- 3. H-to-V --------------------------------------------------------------------------


def cdd_h_to_v(A: Array, b: Array) -> Array:
    """Raw cdd H-to-V: the vertices."""
    mat = cdd.matrix_from_array(
        np.hstack([b[:, None], -A]).tolist(), rep_type=cdd.RepType.INEQUALITY
    )
    gen = cdd.copy_generators(cdd.polyhedron_from_matrix(mat))
    M = np.array(gen.array, dtype=float).reshape(-1, A.shape[1] + 1)
    return M[M[:, 0] == 1.0, 1:]


def bench_h_to_v(c: Array, G: Array, budget: float) -> float:
    A, b, _, _ = zonotope_hrep(c, G)
    Vc = cdd_h_to_v(A, b)
    Vo = HPolytope(A, b).to_v().vertices
    ours, ref = best_times([lambda: HPolytope(A, b).to_v(), lambda: cdd_h_to_v(A, b)], budget)
    print(f"3. H-to-V of the same zonotope's H-rep ({A.shape[0]} rows, "
          f"{Vo.shape[0]} vertices; raw cdd: {Vc.shape[0]})")
    ok = ours <= 1.5 * ref
    row("HPolytope(A, b).to_v() (fresh)", ours, ref, "raw cdd on the same matrix",
        "within 1.5x of raw cdd", ok)
    if not ok:
        where_time_goes(lambda: HPolytope(A, b).to_v())
    return ours / ref


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--budget", type=float, default=1.0,
                        help="seconds spent per measured function (default 1)")
    parser.add_argument("--skip-cdd10", action="store_true",
                        help="skip the (slow, untimed) cdd facet count of the 10-generator case")
    args = parser.parse_args(argv)
    rng = np.random.default_rng(0)
    c, G = rng.normal(size=6), rng.normal(size=(6, 8))
    bench_hrep(c, G, args.budget)
    if not args.skip_cdd10:
        facets_lost_10()
    bench_containment(c, G, args.budget)
    bench_h_to_v(c, G, args.budget)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
