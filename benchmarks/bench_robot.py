"""Benchmark: batched Jacobians of CoGiRo (3R3T, 8 cables) over many poses.

Run ``python benchmarks/bench_robot.py [--poses N] [--loop-poses K] [--chunks]``.

Poses are random positions inside the box of the exit points (the frame) and
uniformly random orientations (rotation matrices).  The batched call is timed
on all N poses; the pose-by-pose Python loop is timed on K poses and
extrapolated linearly to N (said so in the output).  ``--chunks`` also times
the batched call for several block sizes (``polycdpr.robot.model.CHUNK``).
"""

from __future__ import annotations

import argparse
import os

# one core: keep BLAS from spreading the (small) GEMMs over threads
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402
from _timing import best_of  # noqa: E402

from polycdpr.robot import load_robot, model, random_rotations  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--poses", type=int, default=1_000_000)
    parser.add_argument("--loop-poses", type=int, default=2000)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--chunks", action="store_true", help="also scan block sizes")
    args = parser.parse_args()

    robot = load_robot("cogiro")
    rng = np.random.default_rng(12345)
    lo, hi = robot.frame_bounds.T
    # inside the frame, below the exit points (a suspended robot hangs under them)
    hi = hi.copy()
    hi[2] = lo[2] - 1.0
    lo = np.array([lo[0], lo[1], 0.0])
    N = args.poses
    positions = rng.uniform(lo, hi, size=(N, 3))
    rotations = random_rotations(N, rng)

    print(f"robot: {robot.name} ({robot.motion_pattern}, m = {robot.m}, n = {robot.n})")
    print(f"poses: {N:,} random positions in {lo.round(2).tolist()} .. {hi.round(2).tolist()} m,")
    print("       uniformly random rotation matrices (validated by jacobian())")
    print(f"cpu: os.cpu_count() = {os.cpu_count()}; numpy {np.__version__}")

    if args.chunks:
        saved = model.CHUNK
        for chunk in (256, 512, 1024, 2048, 4096, 8192, 32768, N):
            model.CHUNK = chunk
            t, c = best_of(lambda: robot.jacobian(positions, rotations), args.repeats)
            print(f"  CHUNK = {chunk:>9,}: wall {t:.3f} s ({N / t:,.0f} poses/s), "
                  f"cpu {c:.3f} s ({N / c:,.0f} poses/s)")
        model.CHUNK = saved

    J = robot.jacobian(positions, rotations)
    t_batch, c_batch = best_of(lambda: robot.jacobian(positions, rotations), args.repeats)
    print(f"batched jacobian: {N:,} poses, output {J.shape} float64 (CHUNK = {model.CHUNK}), "
          f"best of {args.repeats}:")
    print(f"  wall {t_batch:.3f} s -> {N / t_batch:,.0f} poses/s; "
          f"cpu {c_batch:.3f} s -> {N / c_batch:,.0f} poses/s")

    K = min(args.loop_poses, N)

    def loop() -> None:
        for k in range(K):
            robot.jacobian(positions[k], rotations[k])

    t_loop, c_loop = best_of(loop, 1)
    per_pose = t_loop / K
    print(f"pose-by-pose Python loop: timed on {K:,} poses, {t_loop:.3f} s wall "
          f"({c_loop:.3f} s cpu) -> {1 / per_pose:,.0f} poses/s;")
    print(f"  EXTRAPOLATED linearly to {N:,} poses: {per_pose * N:.1f} s wall")
    print(f"speed-up of the batched call over the loop: {per_pose * N / t_batch:,.0f}x wall, "
          f"{c_loop / K * N / c_batch:,.0f}x cpu")
    # the loop and the batch must agree (a benchmark of a wrong answer is worthless)
    ref = np.stack([robot.jacobian(positions[k], rotations[k]) for k in range(min(K, 100))])
    err = float(np.abs(ref - J[: ref.shape[0]]).max())
    print(f"max |batched - loop| over the first {ref.shape[0]} poses: {err:.1e}")


if __name__ == "__main__":
    main()
