"""polycdpr: twist and wrench feasibility of cable-driven parallel robots.

The public names are those of DESIGN.md::

    from polycdpr import HPolytope, VPolytope, Zonotope, Box, contains
    from polycdpr import CableRobot, load_robot, list_robots
    from polycdpr import twist, wrench, workspace

Names are imported on first use, so that ``import polycdpr`` stays cheap
(cvxpy and matplotlib load only when a function needs them).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

__version__ = "0.4.0"

_NAMES = {
    "HPolytope": "polycdpr.sets",
    "VPolytope": "polycdpr.sets",
    "Zonotope": "polycdpr.sets",
    "Box": "polycdpr.sets",
    "contains": "polycdpr.sets",
    "CableRobot": "polycdpr.robot",
    "load_robot": "polycdpr.robot",
    "list_robots": "polycdpr.robot",
}
_MODULES = {"sets", "robot", "twist", "wrench", "workspace", "plot", "errors"}

__all__ = sorted([*_NAMES, *_MODULES, "__version__"])

if TYPE_CHECKING:
    from polycdpr import errors, plot, robot, sets, twist, workspace, wrench
    from polycdpr.robot import CableRobot, list_robots, load_robot
    from polycdpr.sets import Box, HPolytope, VPolytope, Zonotope, contains


def __getattr__(name: str) -> Any:
    if name in _NAMES:
        return getattr(importlib.import_module(_NAMES[name]), name)
    if name in _MODULES:
        return importlib.import_module(f"polycdpr.{name}")
    raise AttributeError(f"module 'polycdpr' has no attribute {name!r}")


def __dir__() -> list[str]:
    return __all__
