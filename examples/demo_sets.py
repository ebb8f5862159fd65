"""Quick-start demo of polycdpr's polytope core.

Usage::

    python examples/demo_sets.py

Builds a 3-D zonotope, converts it to H- and V-representations (closed form
and cdd), tests a few containments — one true, one false with its witness and
margin — and prints the results.  Exit status 0 when every check agrees with
what the demo expects, 1 otherwise.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from polycdpr import Box, HPolytope, VPolytope, Zonotope, contains


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.parse_args(argv)
    np.set_printoptions(precision=4, suppress=True)
    ok = True

    # A zonotope c + G u, u in [-1, 1]^4: generators are the columns of G.
    Z = Zonotope(center=[1.0, 0.0, 0.5], generators=[[1.0, 0.0, 0.5, 0.2],
                                                      [0.0, 1.0, 0.5, -0.3],
                                                      [0.0, 0.0, 0.4, 0.6]])
    print(f"zonotope: centre {Z.center}, {Z.generators.shape[1]} generators in R^3")

    H = Z.to_h()  # closed form: facet normals from pairs of generators
    print(f"  H-representation: {H.A.shape[0]} facets (2·C(4, 2) = 12 in general position)")
    V = Z.to_v()
    print(f"  V-representation: {V.vertices.shape[0]} vertices")
    back = VPolytope(V.vertices).to_h()  # a fresh V-polytope: through cdd, conditioned, verified
    print(f"  V -> H through cdd: {back.A.shape[0]} facets")

    checks = [
        ("a box around the centre", Box([0.6, -0.3, 0.3], [1.4, 0.3, 0.7]), True),
        ("the zonotope in its own H-rep", Z, True),
        ("a segment poking out along z", VPolytope([[1.0, 0.0, 0.5], [1.0, 0.0, 2.0]]), False),
    ]
    print("\ncontainment in the zonotope:")
    for label, inner, expected in checks:
        res = contains(H, inner)
        print(f"  {label:<32s} contained={res.contained!s:<5s} margin={res.margin:+.4f}"
              f"  ({res.method})")
        if not res:
            print(f"  {'':<32s} witness {res.witness}: in the inner set, outside the zonotope")
        ok &= res.contained is expected

    # The same question in every representation gives the same answer.
    inner = Box([0.6, -0.3, 0.3], [1.4, 0.3, 0.7])
    outers: list[tuple[str, Zonotope | HPolytope | VPolytope]] = [
        ("Zonotope", Z), ("HPolytope", H), ("VPolytope", V)
    ]
    answers = {name: bool(contains(outer, inner)) for name, outer in outers}
    print(f"\nbox in zonotope, by representation of the outer set: {answers}")
    ok &= all(answers.values())

    print("\nall checks as expected" if ok else "\nUNEXPECTED RESULT")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
