"""Polytope algebra: H- and V-polytopes, zonotopes and boxes, containment.

This subpackage knows nothing about robots; it imports only
:mod:`polycdpr.errors` from the rest of the package.
"""

from polycdpr.sets.base import ConvexSet
from polycdpr.sets.containment import ContainmentResult, contains
from polycdpr.sets.hpolytope import HPolytope
from polycdpr.sets.vpolytope import VPolytope
from polycdpr.sets.zonotope import Box, Zonotope

__all__ = ["Box", "ContainmentResult", "ConvexSet", "HPolytope", "VPolytope", "Zonotope", "contains"]
