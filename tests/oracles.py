"""Slow, obviously-correct reference implementations for the tests, in plain numpy.

Written from the definitions in English & Maciejewski ("EM") and the DH conventions, without
looking at how the core computes anything: link transforms are multiplied out matrix by matrix,
point errors are actual displacements of points when the failed joint is moved, object measures
are quadratures of EM eq. (6) over sampled object points, and free swings are found by scanning
the joint angle for the lowest centre of mass.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

# ---------------------------------------------------------------------------------------------
# Rigid transforms


def rotx(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def rotz(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def trans(x: float, y: float, z: float) -> np.ndarray:
    t = np.eye(4)
    t[:3, 3] = (x, y, z)
    return t


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    """A uniformly random proper rotation (QR of a Gaussian matrix, signs fixed)."""
    qm, rm = np.linalg.qr(rng.normal(size=(3, 3)))
    qm = qm @ np.diag(np.sign(np.diag(rm)))
    if np.linalg.det(qm) < 0:
        qm[:, 0] = -qm[:, 0]
    return qm


def random_transform(rng: np.random.Generator, scale: float = 1.0) -> np.ndarray:
    t = np.eye(4)
    t[:3, :3] = random_rotation(rng)
    t[:3, 3] = rng.uniform(-scale, scale, 3)
    return t


def apply(t: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Maps points (..., 3) through the homogeneous transform t."""
    return points @ t[:3, :3].T + t[:3, 3]


def skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0.0]])


# ---------------------------------------------------------------------------------------------
# Serial chains from DH tables


@dataclass
class Chain:
    """A DH chain: rows (n, 4) of (a, d, alpha, theta), joint types "R"/"P", convention
    "standard" (Paul: A = Rz(θ+q) Tz(d) Tx(a) Rx(α), joint i about z_{i-1}) or "modified"
    (Craig: A = Rx(α) Tx(a) Rz(θ+q) Tz(d), joint i about z_i). Prismatic joints add q to d."""

    rows: np.ndarray
    types: str
    convention: str = "standard"
    base: np.ndarray = field(default_factory=lambda: np.eye(4))
    tool: np.ndarray = field(default_factory=lambda: np.eye(4))
    masses: np.ndarray | None = None
    coms: np.ndarray | None = None
    qlim: np.ndarray | None = None

    @property
    def n(self) -> int:
        return len(self.types)

    def _pieces(self, k: int, qk: float):
        """(pre, post): the link transform is pre @ post, and the joint axis is the z-axis of
        the frame T_{k-1} @ pre."""
        a, d, alpha, theta = self.rows[k]
        if self.types[k] == "R":
            theta = theta + qk
        else:
            d = d + qk
        if self.convention == "standard":
            return np.eye(4), rotz(theta) @ trans(0, 0, d) @ trans(a, 0, 0) @ rotx(alpha)
        return rotx(alpha) @ trans(a, 0, 0), rotz(theta) @ trans(0, 0, d)

    def frames(self, q) -> list[np.ndarray]:
        """World frames of links 0..n (frame 0 the base)."""
        out = [self.base.copy()]
        for k in range(self.n):
            pre, post = self._pieces(k, q[k])
            out.append(out[-1] @ pre @ post)
        return out

    def axes(self, q) -> list[tuple[np.ndarray, np.ndarray]]:
        """(point, unit direction) of every joint axis in the world frame."""
        fr = self.frames(q)
        out = []
        for k in range(self.n):
            pre, _ = self._pieces(k, q[k])
            t = fr[k] @ pre
            out.append((t[:3, 3].copy(), t[:3, 2].copy()))
        return out

    def frames_batch(self, Q) -> np.ndarray:
        """World frames of links 0..n for a batch Q (N, n): (N, n+1, 4, 4), the same products
        of elementary transforms as :meth:`frames`, one configuration a row."""
        Q = np.atleast_2d(np.asarray(Q, float))
        N = len(Q)
        out = np.empty((N, self.n + 1, 4, 4))
        out[:, 0] = self.base
        for k in range(self.n):
            a, d, alpha, theta = self.rows[k]
            th = theta + (Q[:, k] if self.types[k] == "R" else 0.0)
            dd = d + (Q[:, k] if self.types[k] == "P" else 0.0)
            Rz = np.zeros((N, 4, 4))
            Rz[:, 0, 0] = Rz[:, 1, 1] = np.cos(th)
            Rz[:, 1, 0] = np.sin(th)
            Rz[:, 0, 1] = -np.sin(th)
            Rz[:, 2, 2] = Rz[:, 3, 3] = 1.0
            Tz = np.tile(np.eye(4), (N, 1, 1))
            Tz[:, 2, 3] = dd
            if self.convention == "standard":
                A = Rz @ Tz @ (trans(a, 0, 0) @ rotx(alpha))
            else:
                A = (rotx(alpha) @ trans(a, 0, 0)) @ Rz @ Tz
            out[:, k + 1] = out[:, k] @ A
        return out

    def fkine(self, q) -> np.ndarray:
        return self.frames(q)[-1] @ self.tool

    def jacob0(self, q) -> np.ndarray:
        """Geometric Jacobian of the tool point, rows [v; ω] in the world frame."""
        p = self.fkine(q)[:3, 3]
        jac = np.zeros((6, self.n))
        for k, (a, z) in enumerate(self.axes(q)):
            if self.types[k] == "R":
                jac[:3, k] = np.cross(z, p - a)
                jac[3:, k] = z
            else:
                jac[:3, k] = z
        return jac

    def point_world(self, q, k: int, r: np.ndarray) -> np.ndarray:
        """World position of points r (..., 3) fixed in the frame of link index k."""
        return apply(self.frames(q)[k + 1], np.asarray(r, dtype=float))

    def moved(self, q, i: int, e: float) -> np.ndarray:
        """The configuration after joint i deviates by e, the healthy joints held."""
        q2 = np.array(q, dtype=float)
        q2[i] += e
        return q2


# ---------------------------------------------------------------------------------------------
# Point error, EM eqs. (1)-(4), measured as motion


def point_displacement(chain: Chain, q, i: int, k: int, r, e: float) -> float:
    """Euclidean distance a point r of link k actually moves when joint i deviates by e."""
    before = chain.point_world(q, k, r)
    after = chain.point_world(chain.moved(q, i, e), k, r)
    return float(np.linalg.norm(after - before))


def sweep(q, i: int, ts) -> np.ndarray:
    """Configurations (len(ts), n): q with joint i moved by each t, the healthy joints held."""
    Q = np.tile(np.asarray(q, float), (len(ts), 1))
    Q[:, i] += ts
    return Q


def point_path_length(chain: Chain, q, i: int, k: int, r, e: float, steps: int = 4000) -> float:
    """Length of the path the point r of link k traces while joint i moves by e (healthy joints
    stationary), summed over many small chords."""
    F = chain.frames_batch(sweep(q, i, np.linspace(0.0, e, steps + 1)))[:, k + 1]
    pts = np.einsum("nij,j->ni", F[:, :3, :3], np.asarray(r, float)) + F[:, :3, 3]
    return float(np.sum(np.linalg.norm(np.diff(pts, axis=0), axis=1)))


def squared_point_errors(chain: Chain, q, i: int, k: int, pts: np.ndarray, e: float, phi: str):
    """e_i² (EM eq. 1) for points pts (N, 3) of link k. "euclidean" (eq. 3): the squared
    distance each point actually moves. "path" (eq. 2): q̃² times the squared distance from the
    axis of joint i (revolute), q̃² (prismatic)."""
    if i > k:
        return np.zeros(len(pts))
    if phi == "euclidean" or chain.types[i] == "P":
        before = chain.point_world(q, k, pts)
        after = chain.point_world(chain.moved(q, i, e), k, pts)
        return np.sum((after - before) ** 2, axis=1)
    a, z = chain.axes(q)[i]
    d = chain.point_world(q, k, pts) - a
    perp = d - np.outer(d @ z, z)
    return e * e * np.sum(perp**2, axis=1)


# ---------------------------------------------------------------------------------------------
# Quadrature rules on primitive solids: points (N, 3) and weights (N,) with Σw f ≈ ∫ρ f


def _gauss(n: int, lo: float, hi: float):
    x, w = np.polynomial.legendre.leggauss(n)
    return 0.5 * (hi - lo) * x + 0.5 * (hi + lo), 0.5 * (hi - lo) * w


def box_points(size, center=(0, 0, 0), density=1.0, order=4):
    size, center = np.asarray(size, float), np.asarray(center, float)
    axes = [_gauss(order, c - s / 2, c + s / 2) for s, c in zip(size, center, strict=True)]
    gx, gy, gz = np.meshgrid(*[a[0] for a in axes], indexing="ij")
    wx, wy, wz = np.meshgrid(*[a[1] for a in axes], indexing="ij")
    pts = np.stack([gx.ravel(), gy.ravel(), gz.ravel()], axis=1)
    return pts, density * (wx * wy * wz).ravel()


def _frame_along(u: np.ndarray) -> np.ndarray:
    """Columns (e1, e2, u): a right-handed orthonormal frame with third axis u."""
    u = u / np.linalg.norm(u)
    t = np.array([1.0, 0, 0]) if abs(u[0]) < 0.9 else np.array([0, 1.0, 0])
    e1 = np.cross(u, t)
    e1 /= np.linalg.norm(e1)
    return np.stack([e1, np.cross(u, e1), u], axis=1)


def cylinder_points(p0, p1, radius, density=1.0, order=6, sectors=16):
    """Polar quadrature: Gauss in radius (with the r dr Jacobian) and along the axis, equally
    spaced angles (exact for the low-degree trigonometric polynomials of e_i²)."""
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    length = np.linalg.norm(p1 - p0)
    frame = _frame_along(p1 - p0)
    rs, wr = _gauss(order, 0.0, radius)
    zs, wz = _gauss(order, 0.0, length)
    th = np.arange(sectors) * 2 * np.pi / sectors
    R, T, Z = np.meshgrid(rs, th, zs, indexing="ij")
    W = np.einsum("i,j,k->ijk", wr * rs, np.full(sectors, 2 * np.pi / sectors), wz)
    local = np.stack([(R * np.cos(T)).ravel(), (R * np.sin(T)).ravel(), Z.ravel()], axis=1)
    return p0 + local @ frame.T, density * W.ravel()


def sphere_points(center, radius, density=1.0, order=6, sectors=16):
    rs, wr = _gauss(order, 0.0, radius)
    cs, wc = _gauss(order, -1.0, 1.0)
    ph = np.arange(sectors) * 2 * np.pi / sectors
    R, C, P = np.meshgrid(rs, cs, ph, indexing="ij")
    S = np.sqrt(1 - C**2)
    W = np.einsum("i,j,k->ijk", wr * rs**2, wc, np.full(sectors, 2 * np.pi / sectors))
    local = np.stack([(R * S * np.cos(P)).ravel(), (R * S * np.sin(P)).ravel(), (R * C).ravel()], 1)
    return np.asarray(center, float) + local, density * W.ravel()


def cloud_moments(pts: np.ndarray, w: np.ndarray):
    """(m, h, S, I) of weighted points by direct summation; I = Σ w RᵀR with R = [r]×."""
    m = float(np.sum(w))
    h = w @ pts
    S = np.einsum("n,ni,nj->ij", w, pts, pts)
    I = sum(wk * skew(p).T @ skew(p) for wk, p in zip(w, pts, strict=True))
    return m, h, S, np.asarray(I)


# ---------------------------------------------------------------------------------------------
# Object and multi-object measures, EM eqs. (6) and (22), by quadrature


def object_measure_quadrature(chain, q, i, k, pts, w, e, phi) -> float:
    """o_i of EM eq. (6): Σ w e_i² over the quadrature points of an object on link k."""
    return float(w @ squared_point_errors(chain, q, i, k, pts, e, phi))


def measures_quadrature(chain, q, objects, errors, phi) -> np.ndarray:
    """ô_i of EM eq. (22) for all i: the sum over links k ≥ i of the quadrature of eq. (6).
    ``objects[k]`` is (pts, w) or None."""
    out = np.zeros(chain.n)
    for i in range(chain.n):
        for k in range(i, chain.n):
            if objects[k] is not None:
                out[i] += object_measure_quadrature(chain, q, i, k, *objects[k], errors[i], phi)
    return out


# ---------------------------------------------------------------------------------------------
# Free-swinging failure by brute force


def outboard_heights(chain: Chain, Q, i: int, gravity) -> np.ndarray:
    """−g·c for the centre of mass c of links i..n-1 at each configuration of Q (N, n): the
    potential energy per unit outboard mass."""
    F = chain.frames_batch(Q)
    m = chain.masses[i:]
    c = np.einsum("nkij,kj->nki", F[:, i + 1 :, :3, :3], chain.coms[i:]) + F[:, i + 1 :, :3, 3]
    com = np.einsum("k,nki->ni", m, c) / m.sum()
    return -(com @ np.asarray(gravity, float))


def _argmin_on_circle(f, coarse: int = 721, levels: int = 3):
    """The angle in [-π, π) minimising f (vectorised over angles), by a coarse scan refined
    around the best sample."""
    ts = np.linspace(-np.pi, np.pi, coarse, endpoint=False)
    best = ts[np.argmin(f(ts))]
    width = 2 * np.pi / coarse
    for _ in range(levels):
        ts = np.linspace(best - width, best + width, 201)
        best = ts[np.argmin(f(ts))]
        width = 2 * width / 200
    return float(best)


def free_swing(chain: Chain, q, i: int, gravity) -> float:
    """Joint error of a free-swinging failure of joint i: the joint moves until the outboard
    centre of mass is lowest along gravity (the potential −g·c is sinusoidal in q_i, so the
    shorter arc to its minimum is downhill) and stops at a joint limit on the way. A prismatic
    joint slides to the limit that gravity pushes it towards."""
    g = np.asarray(gravity, float)
    lo, hi = chain.qlim[:, i] if chain.qlim is not None else (-np.inf, np.inf)
    if chain.types[i] == "P":
        _, z = chain.axes(q)[i]
        gz = g @ z
        if abs(gz) < 1e-12:
            return 0.0
        return float((hi if gz > 0 else lo) - q[i])

    def heights(ts):
        return outboard_heights(chain, sweep(q, i, ts), i, g)

    scan = heights(np.linspace(-np.pi, np.pi, 64))
    if np.ptp(scan) <= 1e-12 * np.linalg.norm(g):
        return 0.0  # the potential is flat (centre of mass on the axis or gravity along it)
    t = _argmin_on_circle(heights)
    if t > 0 and q[i] + t > hi:
        return float(hi - q[i])
    if t < 0 and q[i] + t < lo:
        return float(lo - q[i])
    return t


# ---------------------------------------------------------------------------------------------
# Finite differences


def central_jacobian(f, q, h: float = 1e-6) -> np.ndarray:
    """∂f/∂q_j by central differences: result[..., j]."""
    q = np.asarray(q, float)
    cols = []
    for j in range(len(q)):
        dq = np.zeros_like(q)
        dq[j] = h
        cols.append((np.asarray(f(q + dq)) - np.asarray(f(q - dq))) / (2 * h))
    return np.stack(cols, axis=-1)


# ---------------------------------------------------------------------------------------------
# Random test chains


def random_chain(
    rng: np.random.Generator, n: int, convention: str, prismatic: float = 0.3, limits: bool = False
) -> Chain:
    """A random DH chain of n joints, about a fraction ``prismatic`` of them prismatic, with
    random masses and centres of mass; with ``limits``, finite limits on every joint (prismatic
    joints always get finite limits, which a free-swinging failure needs)."""
    rows = np.column_stack(
        [
            rng.uniform(-0.6, 0.6, n),
            rng.uniform(-0.6, 0.6, n),
            rng.uniform(-np.pi, np.pi, n),
            rng.uniform(-np.pi, np.pi, n),
        ]
    )
    types = "".join("P" if rng.random() < prismatic else "R" for _ in range(n))
    lo = np.where(np.array(list(types)) == "P", -1.5, -np.inf)
    hi = np.where(np.array(list(types)) == "P", 1.5, np.inf)
    if limits:
        lo = np.where(np.array(list(types)) == "P", lo, -rng.uniform(0.5, 2.5, n))
        hi = np.where(np.array(list(types)) == "P", hi, rng.uniform(0.5, 2.5, n))
    return Chain(
        rows=rows,
        types=types,
        convention=convention,
        masses=rng.uniform(0.5, 3.0, n),
        coms=rng.uniform(-0.3, 0.3, (n, 3)),
        qlim=np.vstack([lo, hi]),
    )


def robot_of(chain: Chain):
    """The faultkin Robot of a Chain (same DH table, inertials and limits)."""
    import faultkin

    return faultkin.Robot.from_dh(
        chain.rows,
        joint_types=chain.types,
        convention=chain.convention,
        qlim=chain.qlim,
        masses=chain.masses,
        coms=chain.coms,
        base=chain.base,
        tool=chain.tool,
    )


def random_q(rng: np.random.Generator, chain: Chain) -> np.ndarray:
    """A configuration inside the joint limits (away from them by 0.1)."""
    lo = np.maximum(chain.qlim[0], -np.pi) + 0.1
    hi = np.minimum(chain.qlim[1], np.pi) - 0.1
    return rng.uniform(lo, hi)


# ---------------------------------------------------------------------------------------------
# Random objects: primitives with both their exact Moments and a quadrature rule


def random_object(rng: np.random.Generator):
    """(Moments, pts, w): a randomly posed box, cylinder or sphere, or a union of two, with a
    random density; the Moments come from faultkin's exact constructors and ``transformed``,
    the points from the quadrature rules above mapped through the same pose."""
    import faultkin

    parts = []
    for _ in range(rng.integers(1, 3)):
        kind = rng.integers(3)
        rho = rng.uniform(0.5, 5.0)
        pose = random_transform(rng, 0.4)
        if kind == 0:
            size, center = rng.uniform(0.05, 0.5, 3), rng.uniform(-0.2, 0.2, 3)
            M = faultkin.Moments.box(size, center=center, density=rho)
            pts, w = box_points(size, center, rho)
        elif kind == 1:
            p0, p1, rad = (
                rng.uniform(-0.3, 0.3, 3),
                rng.uniform(-0.3, 0.3, 3),
                rng.uniform(0.02, 0.2),
            )
            M = faultkin.Moments.cylinder(p0, p1, rad, density=rho)
            pts, w = cylinder_points(p0, p1, rad, rho)
        else:
            c, rad = rng.uniform(-0.2, 0.2, 3), rng.uniform(0.05, 0.3)
            M = faultkin.Moments.sphere(c, rad, density=rho)
            pts, w = sphere_points(c, rad, rho)
        parts.append((M.transformed(pose), apply(pose, pts), w))
    M = sum(p[0] for p in parts)
    return M, np.vstack([p[1] for p in parts]), np.concatenate([p[2] for p in parts])


def smooth_free_swing_q(rng, chain, robot, gravity, tries=200):
    """A configuration where every free swing is differentiable: the unclipped swing is not
    within 0.05 rad of the branch switch at ±π, nor within 0.02 of a limit (where clipping
    starts). The unclipped swing comes from a copy of the robot without revolute limits."""
    import faultkin

    revolute = np.array([t == "R" for t in chain.types])
    lo, hi = chain.qlim
    unbounded = robot.with_qlim(
        np.vstack([np.where(revolute, -np.inf, lo), np.where(revolute, np.inf, hi)])
    )
    for _ in range(tries):
        q = random_q(rng, chain)
        swing = faultkin.FreeSwinging(gravity).errors(unbounded, q)[revolute]
        target = q[revolute] + swing
        margin = np.minimum(np.abs(target - lo[revolute]), np.abs(target - hi[revolute]))
        if np.all(np.abs(swing) < np.pi - 0.05) and np.all(margin > 0.02):
            return q
    raise AssertionError("no smooth configuration found")
