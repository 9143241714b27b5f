"""The whole self-motion manifold of a tool pose, and its certified best and worst postures.

Indices are 0-based: joint ``i`` is the papers' joint i+1.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import _core
from .redundancy import PostureResult, optimize_posture

__all__ = ["Branch", "Extremes", "SelfMotion", "extremes", "self_motion"]


class Branch(np.ndarray):
    """One branch of a self-motion manifold: an (M, n) array of configurations, ordered along
    the manifold when ``ordered``; ``closed`` marks a loop (the last point joins the first);
    ``ends`` says how each end stops: "closed", "limit k" (joint index k at a limit),
    "singular", "max_points", or "sample" for sampled (unordered) manifolds."""

    closed: bool
    ordered: bool
    ends: tuple[str, str]

    def __new__(cls, q, closed=False, ordered=True, ends=("", "")):
        obj = np.asarray(q, dtype=float).view(cls)
        obj.closed = bool(closed)
        obj.ordered = bool(ordered)
        obj.ends = tuple(ends)
        return obj

    def __array_finalize__(self, obj):
        if obj is None:
            return
        self.closed = getattr(obj, "closed", False)
        self.ordered = getattr(obj, "ordered", True)
        self.ends = getattr(obj, "ends", ("", ""))


class SelfMotion(list):
    """The branches of :func:`self_motion` (a list of :class:`Branch`), with the ``robot``,
    pose ``T``, ``task`` and ``qlim`` they belong to."""

    def __init__(self, branches, robot, T, task, qlim, step):
        super().__init__(branches)
        self.robot = robot
        self.T = np.asarray(T, dtype=float)
        self.task = task
        self.qlim = qlim
        self.step = step

    @property
    def points(self) -> np.ndarray:
        """All configurations of all branches, (sum M, n)."""
        if not self:
            return np.zeros((0, self.robot.n))
        return np.concatenate([np.asarray(b) for b in self], axis=0)


def self_motion(
    robot,
    T,
    task="pose",
    step: float = 0.01,
    seeds=64,
    qlim: bool = True,
    seed: int = 0,
    max_points: int = 100_000,
) -> SelfMotion:
    """Every configuration that holds the tool pose ``T`` (4, 4), as branches.

    With one degree of redundancy (n minus the task rows is 1) each connected component is a
    curve, traced by predictor–corrector continuation (a step of ``step`` rad along the unit
    null-space tangent, then Newton on ``[J; tᵀ]Δq = [e; 0]``) both ways from a seed until it
    closes into a loop or meets a joint limit (its end point solved exactly, the joint frozen
    at the limit). ``seeds`` is a count of random starts inside the limits (seeded by ``seed``)
    or starts (N, n); each start is solved by :func:`faultkin.ikine` and traced unless it lies
    on a branch already traced, so every component some seed reaches is covered. With more
    redundancy the manifold is sampled: one unordered branch of the distinct seed solutions.

    Joint values are taken as real numbers inside finite limits (q and q + 2π are distinct
    configurations when the range allows both); revolute joints without limits (or with
    ``qlim=False``) wrap.

    ``max_points`` caps the points of one branch. Branch copies shifted by 2π in a joint whose
    range exceeds a turn are traced too (seeded from the shifted points of traced branches).

    Example (EM eq. 37)::

        >>> robot = faultkin.models.rrc_k1207i()
        >>> T = [[0, 0, -1, -0.25], [0, 1, 0, -0.60], [1, 0, 0, 0], [0, 0, 0, 1]]
        >>> branches = faultkin.self_motion(robot, T, step=0.01)
        >>> len(branches), branches[0].shape[1], branches[0].ends[0]
        (14, 7, 'limit 2')
        >>> obj = faultkin.objectives.object_measure(robot, 4, 6, faultkin.Moments.box(
        ...     (0.06, 0.06, 0.18), (0, 0, 0.19)), faultkin.Calibration(0.1))
        >>> ex = faultkin.extremes(branches, obj)  # ex.best.q, ex.worst.value, ex.ratio
    """
    raw = _core._self_motion(
        robot, T, task, float(step), seeds, bool(qlim), int(seed), int(max_points)
    )
    branches = [Branch(q, closed, ordered, ends) for q, closed, ordered, ends in raw]
    return SelfMotion(branches, robot, T, task, qlim, step)


@dataclass
class Extremes:
    """Result of :func:`extremes`: the refined ``best`` (lowest) and ``worst`` (highest)
    postures as :class:`PostureResult`, the best and worst sampled values, and the number of
    sampled points."""

    best: PostureResult
    worst: PostureResult
    sampled_best: float
    sampled_worst: float
    samples: int

    @property
    def ratio(self) -> float:
        """worst / best."""
        return self.worst.value / self.best.value if self.best.value != 0 else float("inf")


def _values(objective, points):
    if isinstance(objective, _core.Objective):
        return np.asarray(objective.values(points), dtype=float)
    return np.array([float(objective(q)[0]) for q in points])


def _candidates(branches, values, sense, count):
    """Indices (into the stacked points) of the best sampled local extrema, at most ``count``."""
    sgn = 1.0 if sense == "min" else -1.0
    picks = []
    start = 0
    for b in branches:
        m = len(b)
        v = sgn * values[start : start + m]
        if b.ordered and m > 2:
            if b.closed:
                left, right = np.roll(v, 1), np.roll(v, -1)
            else:
                left = np.concatenate([[np.inf], v[:-1]])
                right = np.concatenate([v[1:], [np.inf]])
            local = np.nonzero((v <= left) & (v <= right))[0]
        else:
            local = np.arange(m)
        picks.extend((v[i], start + i) for i in local)
        start += m
    picks.sort()
    return [i for _, i in picks[:count]]


def extremes(branches: SelfMotion, objective, candidates: int = 4) -> Extremes:
    """The global best (minimum) and worst (maximum) of ``objective`` over all ``branches`` of a
    :func:`self_motion` result: every sampled point is evaluated, the ``candidates`` best sampled
    local extrema of each sense are refined by :func:`optimize_posture` (holding the pose), and
    the most extreme refined posture is returned. Because the branches sample every component
    densely, the refined best is at least as low (the worst at least as high) as any sample.
    """
    if not isinstance(branches, SelfMotion):
        raise TypeError("branches must be the result of faultkin.self_motion")
    pts = branches.points
    if len(pts) == 0:
        from .errors import InvalidArgumentError

        raise InvalidArgumentError("the self-motion manifold is empty: no seed reached the pose")
    values = _values(objective, pts)
    out = {}
    for sense in ("min", "max"):
        idx = _candidates(branches, values, sense, candidates)
        res = optimize_posture(
            branches.robot,
            pts[idx],
            objective,
            sense=sense,
            task=branches.task,
            qlim=branches.qlim,
            T=branches.T,
        )
        sampled = values[idx[0]]
        pick = (min if sense == "min" else max)(res, key=lambda r: r.value)
        # Refinement never loses to the sample it started from.
        if (sense == "min" and pick.value > sampled) or (sense == "max" and pick.value < sampled):
            q = pts[idx[0]].copy()
            pick = PostureResult(q, float(sampled), 0, "sampled", 0.0, np.nan, np.nan, [])
        out[sense] = pick
    return Extremes(out["min"], out["max"], float(values.min()), float(values.max()), len(pts))
