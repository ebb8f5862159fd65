"""Minkowski sum ``S + T = {x + y : x in S, y in T}`` of two convex sets.

Algorithm
---------
* Zonotope + zonotope: ``(c1 + c2, [G1 G2])``, generators concatenated
  (closed form; Girard, HSCC 2005); box + box is the box ``[lo1 + lo2, hi1 + hi2]``.
* Otherwise the sum of V-representations (Minkowski–Weyl; Ziegler, "Lectures
  on Polytopes", 1995, section 1.1): the vertices of the sum are among the
  pairwise sums of vertices, its recession cone is the sum of the recession
  cones (rays and lines joined).  The pairwise sums are pruned to extreme
  points with ``VPolytope.minimal()``.
* H + H is returned as an H-polytope (``to_h()`` of the V-sum), following
  Polyhedra.jl's rule that an operation returns the representation its
  operands came in.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from polycdpr.errors import InvalidInputError
from polycdpr.sets.base import ConvexSet

if TYPE_CHECKING:
    from polycdpr.sets.vpolytope import VPolytope

__all__ = ["minkowski_sum"]


def minkowski_sum(S: ConvexSet, T: ConvexSet) -> ConvexSet:
    """The Minkowski sum of two sets of the same ambient dimension.

    Parameters
    ----------
    S, T : ConvexSet
        HPolytope, VPolytope, Zonotope or Box.

    Returns
    -------
    ConvexSet
        A Box for box + box, a Zonotope for zonotope + zonotope, an HPolytope
        for H + H, a VPolytope otherwise.  If either set is empty the sum is
        empty.

    Raises
    ------
    InvalidInputError
        If an argument is not a convex set or the ambient dimensions differ.

    Algorithm
    ---------
    Generators concatenated for zonotopes; otherwise pairwise vertex sums
    with rays and lines joined, pruned to extreme points (see the module
    docstring).
    """
    from polycdpr.sets.hpolytope import HPolytope
    from polycdpr.sets.zonotope import Box, Zonotope

    for name, X in (("S", S), ("T", T)):
        if not isinstance(X, ConvexSet):
            raise InvalidInputError(f"{name} must be a convex set, got {type(X).__name__}")
    if S.ambient_dim != T.ambient_dim:
        raise InvalidInputError(
            "Minkowski sum of sets of different ambient dimensions "
            f"({S.ambient_dim} and {T.ambient_dim})"
        )
    if isinstance(S, Box) and isinstance(T, Box):
        return Box(S.lo + T.lo, S.hi + T.hi)
    if isinstance(S, Zonotope) and isinstance(T, Zonotope):
        return Zonotope(S.center + T.center, np.hstack((S.generators, T.generators)))
    V = _v_sum(S.to_v(), T.to_v())
    if isinstance(S, HPolytope) and isinstance(T, HPolytope):
        return V.to_h()
    return V


def _v_sum(P: VPolytope, Q: VPolytope) -> VPolytope:
    """``conv(Vp ⊕ Vq) + cone(Rp ∪ Rq) + span(Lp ∪ Lq)``, pruned to extreme points."""
    from polycdpr.sets.vpolytope import VPolytope

    d = P.ambient_dim
    if P.vertices.shape[0] == 0 or Q.vertices.shape[0] == 0:
        return VPolytope(np.zeros((0, d)))
    # a sum v + w is extreme only if v and w are: prune the operands first, so that
    # the pairwise sums (and the LPs that prune them) stay few
    P, Q = P.minimal(), Q.minimal()
    sums = (P.vertices[:, None, :] + Q.vertices[None, :, :]).reshape(-1, d)
    rays = np.concatenate((P.rays, Q.rays))
    lines = np.concatenate((P.lines, Q.lines))
    W = VPolytope(
        sums,
        rays if rays.shape[0] else None,
        lines if lines.shape[0] else None,
    )
    return W.minimal()
