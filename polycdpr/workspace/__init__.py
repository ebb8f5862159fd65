"""Workspaces: pose sets, conditions swept over them, results with their setting.

A *workspace* here is a finite set of poses (usually a :class:`PoseGrid`) on which
feasibility *conditions* are evaluated in vectorised chunks by :func:`sweep`:

- :mod:`~polycdpr.workspace.poses`: :func:`grid`, :class:`PoseGrid`, :func:`grid_edges`,
  :func:`lazy_grid` (generated chunk by chunk), :func:`orientation_grid`;
- :mod:`~polycdpr.workspace.conditions`: the :class:`Condition` protocol,
  :func:`twist_condition`, :func:`wrench_condition`;
- :mod:`~polycdpr.workspace.length`: :func:`length_condition` (cable lengths within
  the robot's ``length_limits``);
- :mod:`~polycdpr.workspace.sweep`: :func:`sweep` and the classic
  :func:`twist_feasible_workspace`, :func:`wrench_feasible_workspace`,
  :func:`feasible_workspace`, :func:`dynamic_feasible_workspace`;
- :mod:`~polycdpr.workspace.design`: :func:`design_sweep` (many candidate geometries
  against one pose set) and :class:`DesignTable`;
- :mod:`~polycdpr.workspace.distributed`: the chunks of a sweep on Dask, results in a
  resumable zarr store (``sweep(..., scheduler=, store=)``);
- :mod:`~polycdpr.workspace.certified`: :func:`certify` (proofs over continuous pose
  boxes by interval analysis, box tests in ``_box_enclosures``, ``_box_twist``,
  ``_box_wrench``) and :class:`CertifiedWorkspace`
  (:mod:`~polycdpr.workspace.certified_result`);
- :mod:`~polycdpr.workspace.result`: :class:`WorkspaceResult` (verdicts, margins,
  metrics, metadata, :meth:`~WorkspaceResult.save` / :meth:`~WorkspaceResult.load`,
  connected components) and :func:`feasible_components`.

References
----------
S. Lessanibahri, M. Gouttefarde, S. Caro, P. Cardou, "Twist Feasibility Analysis
of Cable-Driven Parallel Robots", CableCon 2017 (twist feasible workspace, Fig. 6).
"""

from __future__ import annotations

from polycdpr.workspace.certified import CertifiedWorkspace, certify
from polycdpr.workspace.conditions import (
    Condition,
    ConditionResult,
    TwistCondition,
    WrenchCondition,
    twist_condition,
    wrench_condition,
)
from polycdpr.workspace.design import DesignTable, design_sweep
from polycdpr.workspace.length import LengthCondition, length_condition
from polycdpr.workspace.poses import (
    MAX_GRID_POSES,
    LazyGrid,
    PoseGrid,
    grid,
    grid_edges,
    lazy_grid,
    orientation_grid,
)
from polycdpr.workspace.result import WorkspaceResult, feasible_components
from polycdpr.workspace.sweep import (
    CHUNK_SIZE,
    dynamic_feasible_workspace,
    feasible_workspace,
    sweep,
    twist_feasible_workspace,
    wrench_feasible_workspace,
)

__all__ = [
    "CHUNK_SIZE",
    "MAX_GRID_POSES",
    "CertifiedWorkspace",
    "Condition",
    "ConditionResult",
    "DesignTable",
    "LazyGrid",
    "LengthCondition",
    "PoseGrid",
    "TwistCondition",
    "WorkspaceResult",
    "WrenchCondition",
    "certify",
    "design_sweep",
    "dynamic_feasible_workspace",
    "feasible_components",
    "feasible_workspace",
    "grid",
    "grid_edges",
    "lazy_grid",
    "length_condition",
    "orientation_grid",
    "sweep",
    "twist_condition",
    "twist_feasible_workspace",
    "wrench_condition",
    "wrench_feasible_workspace",
]
