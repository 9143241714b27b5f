"""Benchmark of the EM failure measures: ô_i for all joints (EM eq. 22) and their gradients.

For the RRC K-1207i (with its "cylinders" objects) and a random 12-joint chain it prints the
configurations per second of ``faultkin.measures`` and ``faultkin.measures_gradient``, called
once from Python (µs per call) and batched (N configurations per call), against two baselines
run in the same process:

  (a) numpy: a vectorised implementation of the same composite formulas written below
      (outboard moments as suffix sums, ô_i as their second moment about axis i, EM eq. 26/31,
      and the rate at which joint j's motion changes it for ∂ô_i/∂q_j, EM eqs. 32-36);
  (b) naive: EM eq. (22) evaluated per joint and per object, ô_i = Σ_{k≥i} o_i(Ω_k), one
      ``faultkin.object_measure`` (or ``object_measure_gradient``) call per pair (i, k).

A scaling table from n = 4 to n = 64 then shows ô growing linearly with n and its gradient
quadratically (EM section IV), with the fitted exponents. Every figure is a median of repeats.
The core's figures are given in wall-clock time and in CPU time (all threads): on a machine
shared with other work the CPU time spread over the cores is what an idle machine would give.

    python benchmarks/measures.py            # N = 10^5
    python benchmarks/measures.py --quick    # smaller batches, for a smoke run

Use a release build for figures (``maturin develop --release``, or ``maturin build --release``
and put the installed wheel first on PYTHONPATH); FAULTKIN_THREADS=k sets the core's thread
count (default: all cores).
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

# numpy's BLAS threads would spin on the same two cores after every baseline call and bill
# their CPU time to this process; the baselines' small matrix products do not need them.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import faultkin  # noqa: E402
import numpy as np  # noqa: E402


def median_wall_cpu(fn, repeats: int, inner: int = 1) -> tuple[float, float]:
    """Medians over ``repeats`` of the wall-clock and the process CPU time (all threads) of
    ``inner`` back-to-back calls, per call. On a shared machine the CPU time is the steadier
    figure: time spent waiting for a core does not count."""
    fn()  # warm-up
    wall, cpu = [], []
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        for _ in range(inner):
            fn()
        wall.append((time.perf_counter() - t0) / inner)
        cpu.append((time.process_time() - c0) / inner)
    return statistics.median(wall), statistics.median(cpu)


def median_seconds(fn, repeats: int, inner: int = 1) -> float:
    """Median over ``repeats`` of the wall-clock time of ``inner`` back-to-back calls."""
    return median_wall_cpu(fn, repeats, inner)[0]


# ---------------------------------------------------------------------------------------------
# Test subjects


def random_chain(n: int, seed: int, prismatic: float = 0.2):
    """A random standard-DH chain with finite prismatic limits, and a random box per link."""
    rng = np.random.default_rng(seed)
    rows = np.column_stack(
        [
            rng.uniform(-0.5, 0.5, n),
            rng.uniform(-0.5, 0.5, n),
            rng.uniform(-np.pi, np.pi, n),
            rng.uniform(-np.pi, np.pi, n),
        ]
    )
    types = "".join("P" if rng.random() < prismatic else "R" for _ in range(n))
    is_p = np.array([t == "P" for t in types])
    qlim = np.vstack([np.where(is_p, -1.0, -np.inf), np.where(is_p, 1.0, np.inf)])
    robot = faultkin.Robot.from_dh(
        rows,
        joint_types=types,
        qlim=qlim,
        masses=rng.uniform(0.5, 3.0, n),
        coms=rng.uniform(-0.2, 0.2, (n, 3)),
        name=f"random {n}-joint",
    )
    objects = [
        faultkin.Moments.box(rng.uniform(0.05, 0.3, 3), center=rng.uniform(-0.2, 0.2, 3))
        for _ in range(n)
    ]
    return robot, objects


def configurations(robot, count: int, seed: int) -> np.ndarray:
    lo, hi = robot.qlim
    lo, hi = np.maximum(lo, -np.pi), np.minimum(hi, np.pi)
    return np.random.default_rng(seed).uniform(lo, hi, (count, robot.n))


# ---------------------------------------------------------------------------------------------
# (a) numpy implementation of the same formulas, vectorised over configurations


class NumpyMeasures:
    """ô and ∂ô/∂q for a locked failure (q̃ = q_locked − q), all configurations at once."""

    def __init__(self, robot, objects, q_locked, phi: str):
        pl = robot.placements()
        self.origins, self.axes, self.after = pl["origins"], pl["axes"], pl["after"]
        self.base = robot.base
        self.revolute = np.array([t == "R" for t in robot.joint_types])
        self.n = robot.n
        self.q_locked = np.asarray(q_locked, float)
        self.phi = phi
        self.m = np.array([0.0 if o is None else o.m for o in objects])
        self.h = np.array([np.zeros(3) if o is None else o.h for o in objects])
        self.S = np.array([np.zeros((3, 3)) if o is None else o.S for o in objects])

    def _motion(self, k: int, q: np.ndarray) -> np.ndarray:
        """(N, 4, 4) motion of joint k: rotation about its axis (Rodrigues) or translation."""
        N = len(q)
        out = np.zeros((N, 4, 4))
        out[:, 3, 3] = 1.0
        u = self.axes[k]
        if self.revolute[k]:
            K = np.array([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0.0]])
            s, c = np.sin(q)[:, None, None], np.cos(q)[:, None, None]
            out[:, :3, :3] = np.eye(3) + s * K + (1 - c) * (K @ K)
        else:
            out[:, :3, :3] = np.eye(3)
            out[:, :3, 3] = q[:, None] * u
        return out

    def _composite(self, Q):
        """Axis points a, axis directions z, and the world-frame outboard moments
        C_i = Σ_{k≥i} ᵂM_k as (m (n,), h (N, n, 3), S (N, n, 3, 3))."""
        N, n = Q.shape
        T = np.broadcast_to(self.base, (N, 4, 4))
        a, z = np.empty((N, n, 3)), np.empty((N, n, 3))
        R, p = np.empty((N, n, 3, 3)), np.empty((N, n, 3))
        for k in range(n):
            J = T @ self.origins[k]
            a[:, k], z[:, k] = J[:, :3, 3], J[:, :3, :3] @ self.axes[k]
            T = J @ self._motion(k, Q[:, k]) @ self.after[k]
            R[:, k], p[:, k] = T[:, :3, :3], T[:, :3, 3]
        Rh = np.einsum("nkij,kj->nki", R, self.h)
        hw = Rh + self.m[:, None] * p
        Sw = (
            np.einsum("nkij,kjl,nkml->nkim", R, self.S, R)
            + np.einsum("nki,nkj->nkij", Rh, p)
            + np.einsum("nki,nkj->nkij", p, Rh)
            + self.m[:, None, None] * np.einsum("nki,nkj->nkij", p, p)
        )
        Cm = np.cumsum(self.m[::-1])[::-1]
        Ch = np.cumsum(hw[:, ::-1], axis=1)[:, ::-1]
        CS = np.cumsum(Sw[:, ::-1], axis=1)[:, ::-1]
        return a, z, Cm, Ch, CS

    @staticmethod
    def _about(Cm, Ch, CS, b):
        """First and second moments about the points b (broadcast over the last axes)."""
        hb = Ch - Cm[..., None] * b
        Sb = (
            CS
            - np.einsum("...i,...j->...ij", Ch, b)
            - np.einsum("...i,...j->...ij", b, Ch)
            + Cm[..., None, None] * np.einsum("...i,...j->...ij", b, b)
        )
        return hb, Sb

    def _phi(self, e):
        if self.phi == "path":
            return e * e, 2 * e
        return 2 * (1 - np.cos(e)), 2 * np.sin(e)

    def _line_moment(self, a, z, Cm, Ch, CS):
        """∫ρ‖(r − a_i) × z_i‖² over C_i (EM eq. 26's bracket)."""
        _, Sa = self._about(Cm[None, :], Ch, CS, a)
        return np.trace(Sa, axis1=-2, axis2=-1) - np.einsum("nki,nkij,nkj->nk", z, Sa, z)

    def measures(self, Q):
        a, z, Cm, Ch, CS = self._composite(Q)
        e = self.q_locked - Q
        line = self._line_moment(a, z, Cm, Ch, CS)
        return np.where(self.revolute, self._phi(e)[0] * line, e * e * Cm)

    def gradient(self, Q):
        N, n = Q.shape
        a, z, Cm, Ch, CS = self._composite(Q)
        e = self.q_locked - Q
        phi, dphi = self._phi(e)
        line = self._line_moment(a, z, Cm, Ch, CS)
        grad = np.zeros((N, n, n))
        for j in range(1, n):
            ai, zi, w = a[:, :j], z[:, :j], z[:, j][:, None, :]
            if self.revolute[j]:
                # joint j turns C_j about (b, w): rate of ∫ρ‖(r − a) × z‖² (EM eq. 34's role)
                hb, Sb = self._about(Cm[j], Ch[:, j], CS[:, j], a[:, j])
                hb, Sb = hb[:, None, :], Sb[:, None]
                eb = a[:, j][:, None, :] - ai
                zxw = np.cross(zi, w)
                rate = 2 * (
                    np.einsum("nki,nki->nk", np.broadcast_to(hb, eb.shape), np.cross(eb, w))
                    - np.einsum("nki,nkij,nkj->nk", zi, np.broadcast_to(Sb, (N, j, 3, 3)), zxw)
                    - np.einsum("nki,nki->nk", eb, zi)
                    * np.einsum("nki,nki->nk", np.broadcast_to(hb, zxw.shape), zxw)
                )
            else:
                # joint j slides C_j along w (EM eq. 35's role)
                ha = Ch[:, j][:, None, :] - Cm[j] * ai
                wz = np.einsum("nki,nki->nk", np.broadcast_to(w, zi.shape), zi)
                rate = 2 * (
                    np.einsum("nki,nki->nk", ha, np.broadcast_to(w, ha.shape))
                    - np.einsum("nki,nki->nk", ha, zi) * wz
                )
            grad[:, :j, j] = np.where(self.revolute[:j], phi[:, :j] * rate, 0.0)
        # ∂q̃_i/∂q_i = −1: the φ' term of EM eq. (32) and eq. (36)
        diag = np.where(self.revolute, -dphi * line, -2 * e * Cm)
        grad[:, np.arange(n), np.arange(n)] += diag
        return grad


# ---------------------------------------------------------------------------------------------
# (b) the naive per-joint, per-object evaluation of EM eq. (22)


def naive_measures(robot, q, failure, objects, phi):
    n = robot.n
    out = np.zeros(q.shape)
    for i in range(n):
        for k in range(i, n):
            if objects[k] is not None:
                out[..., i] += faultkin.object_measure(robot, q, i, k, objects[k], failure, phi)
    return out


def naive_gradient(robot, q, failure, objects, phi):
    n = robot.n
    out = np.zeros(q.shape[:-1] + (n, n))
    for i in range(n):
        for k in range(i, n):
            if objects[k] is not None:
                out[..., i, :] += faultkin.object_measure_gradient(
                    robot, q, i, k, objects[k], failure, phi
                )
    return out


# ---------------------------------------------------------------------------------------------


def rate(seconds_per_config: float) -> str:
    return f"{1 / seconds_per_config:12.4g}"


def subject_table(name, robot, objects, N, repeats, phi="path"):
    """Prints the single-call and batched figures for one robot; returns the core's figures
    for the targets (the slower of the locked and free-swinging failures), in wall-clock and in
    CPU time."""
    q_locked = configurations(robot, 1, 99)[0]
    locked = faultkin.Locked(q_locked)
    free = faultkin.FreeSwinging((0.0, 0.0, -9.81))
    Q = configurations(robot, N, 1)
    q = Q[0].copy()
    ref = NumpyMeasures(robot, objects, q_locked, phi)

    # the baselines compute the same numbers
    small = Q[:200]
    v_core, g_core = faultkin.measures_and_gradient(robot, small, locked, objects, phi)
    dv = np.abs(ref.measures(small) - v_core).max() / np.abs(v_core).max()
    dg = np.abs(ref.gradient(small) - g_core).max() / np.abs(g_core).max()
    nv = (
        np.abs(naive_measures(robot, small, locked, objects, phi) - v_core).max()
        / np.abs(v_core).max()
    )
    ng = (
        np.abs(naive_gradient(robot, small, locked, objects, phi) - g_core).max()
        / np.abs(g_core).max()
    )
    assert max(dv, dg, nv, ng) < 1e-9, (dv, dg, nv, ng)

    print(f"\n## {name} (n = {robot.n}, joint types {robot.joint_types}), phi = {phi!r}")
    print(
        f"   largest relative difference from the core: numpy ô {dv:.1e}, ∇ô {dg:.1e}; "
        f"naive ô {nv:.1e}, ∇ô {ng:.1e}"
    )
    print(f"   {'':34s}{'core':>12s}{'numpy':>12s}{'naive':>12s}{'vs numpy':>10s}{'vs naive':>10s}")

    def row(label, core, numpy_, naive, per_call=False):
        """Seconds per configuration (or per call) -> configs/s (or µs/call) and speed-ups."""

        def cell(t):
            if t is None:
                return f"{'—':>12s}"
            return f"{t * 1e6:12.2f}" if per_call else rate(t)

        ratios = [f"{t / core:9.0f}x" if t else f"{'':10s}" for t in (numpy_, naive)]
        unit = "µs/call" if per_call else "configs/s"
        print(f"   {label:34s}{cell(core)}{cell(numpy_)}{cell(naive)}{''.join(ratios)}   {unit}")

    # single call from Python (µs per call); the core's CPU times are kept for the projection
    inner = 2000
    cpu = {}
    s_core, cpu["single"] = median_wall_cpu(
        lambda: faultkin.measures(robot, q, locked, objects, phi), 15, inner
    )
    s_free, cpu["single_free"] = median_wall_cpu(
        lambda: faultkin.measures(robot, q, free, objects, phi), 15, inner
    )
    s_grad, cpu["single_grad"] = median_wall_cpu(
        lambda: faultkin.measures_gradient(robot, q, locked, objects, phi), 15, inner
    )
    q1 = q[None]
    s_np = median_seconds(lambda: ref.measures(q1), 7, 50)
    s_npg = median_seconds(lambda: ref.gradient(q1), 7, 20)
    s_nv = median_seconds(lambda: naive_measures(robot, q, locked, objects, phi), 7, 20)
    s_nvg = median_seconds(lambda: naive_gradient(robot, q, locked, objects, phi), 7, 20)
    row("single call ô (locked)", s_core, s_np, s_nv, per_call=True)
    row("single call ô (free-swing)", s_free, None, None, per_call=True)
    row("single call ∇ô (locked)", s_grad, s_npg, s_nvg, per_call=True)

    # batched, N configurations per call
    def batched(fn, f):
        wall, c = median_wall_cpu(lambda: fn(robot, Q, f, objects, phi), repeats)
        return wall / N, c / N

    b_core, cpu["batched"] = batched(faultkin.measures, locked)
    b_free, cpu["batched_free"] = batched(faultkin.measures, free)
    b_grad, cpu["batched_grad"] = batched(faultkin.measures_gradient, locked)
    b_gfree, cpu["batched_grad_free"] = batched(faultkin.measures_gradient, free)
    b_np = median_seconds(lambda: ref.measures(Q), 3) / N
    b_npg = median_seconds(lambda: ref.gradient(Q), 3) / N
    Qn = Q[: max(N // 10, 1000)]  # the naive route is slow; its rate does not depend on N
    b_nv = median_seconds(lambda: naive_measures(robot, Qn, locked, objects, phi), 3) / len(Qn)
    b_nvg = median_seconds(lambda: naive_gradient(robot, Qn, locked, objects, phi), 3) / len(Qn)
    row(f"batched ô, N = {N:g} (locked)", b_core, b_np, b_nv)
    row(f"batched ∇ô, N = {N:g} (locked)", b_grad, b_npg, b_nvg)
    row(f"batched ô, N = {N:g} (free-swing)", b_free, None, None)
    row(f"batched ∇ô, N = {N:g} (free-swing)", b_gfree, None, None)
    cores = threads_used()
    print(
        f"   core CPU time (all threads): batched ô {cpu['batched'] * 1e9:.0f} / "
        f"{cpu['batched_free'] * 1e9:.0f} ns per config (locked / free-swing), ∇ô "
        f"{cpu['batched_grad'] * 1e9:.0f} / {cpu['batched_grad_free'] * 1e9:.0f}; "
        f"single call ô {cpu['single'] * 1e6:.2f} / {cpu['single_free'] * 1e6:.2f} µs"
    )
    return {
        "wall": {
            "single": max(s_core, s_free),
            "batched": min(1 / b_core, 1 / b_free),
            "batched_grad": min(1 / b_grad, 1 / b_gfree),
        },
        # an idle machine with `cores` cores would need the CPU time spread over them
        "cpu": {
            "single": max(cpu["single"], cpu["single_free"]),
            "batched": cores / max(cpu["batched"], cpu["batched_free"]),
            "batched_grad": cores / max(cpu["batched_grad"], cpu["batched_grad_free"]),
        },
    }


def threads_used() -> int:
    env = os.environ.get("FAULTKIN_THREADS", "").strip()
    return int(env) if env.isdigit() and int(env) > 0 else os.cpu_count() or 1


def scaling_table(sizes, budget: float):
    """CPU time per configuration (all threads; steadier than wall clock on a shared machine)
    of the batched ô and ∇ô on random chains of growing n, and the exponent p of t ∝ n^p."""
    print("\n## Scaling with n (random chains, one box per link, locked failure, phi = 'path')")
    print("   CPU µs per configuration (all threads), median of 5; wall clock in brackets")
    print(f"   {'n':>4s}{'N':>9s}{'ô':>20s}{'∇ô':>22s}{'∇ô / ô':>9s}")
    t_hat, t_grad = [], []
    for n in sizes:
        robot, objects = random_chain(n, seed=1000 + n, prismatic=0.0)
        locked = faultkin.Locked(configurations(robot, 1, 7)[0])
        N_hat = int(min(200_000, max(2000, budget / (0.05e-6 * n))))
        N_grad = int(min(100_000, max(500, budget / (0.01e-6 * n * n))))
        Q = configurations(robot, max(N_hat, N_grad), 3)
        Qh, Qg = Q[:N_hat], Q[:N_grad]
        wh, th = median_wall_cpu(
            lambda r=robot, Q=Qh, f=locked, o=objects: faultkin.measures(r, Q, f, o, "path"), 5
        )
        wg, tg = median_wall_cpu(
            lambda r=robot, Q=Qg, f=locked, o=objects: faultkin.measures_gradient(
                r, Q, f, o, "path"
            ),
            5,
        )
        wh, th, wg, tg = wh / N_hat, th / N_hat, wg / N_grad, tg / N_grad
        t_hat.append(th)
        t_grad.append(tg)
        local = ""
        if len(t_hat) > 1:  # exponents between this size and the previous one
            step = np.log(n / sizes[len(t_hat) - 2])
            local = (
                f"   local exponents: ô {np.log(t_hat[-1] / t_hat[-2]) / step:.2f}, "
                f"∇ô {np.log(t_grad[-1] / t_grad[-2]) / step:.2f}"
            )
        cells = f"{th * 1e6:10.3f} ({wh * 1e6:7.3f}){tg * 1e6:12.3f} ({wg * 1e6:7.3f})"
        print(f"   {n:4d}{N_hat:9d}{cells}{tg / th:9.1f}{local}")
    ln = np.log(sizes)
    for label, lo in (("n = 4..64", 0), ("n = 16..64", 2)):
        p_hat = np.polyfit(ln[lo:], np.log(t_hat[lo:]), 1)[0]
        p_grad = np.polyfit(ln[lo:], np.log(t_grad[lo:]), 1)[0]
        print(
            f"   fitted exponent over {label:10s}: ô {p_hat:.2f} (O(n) claimed), "
            f"∇ô {p_grad:.2f} (O(n²) claimed)"
        )
    # The gradient's per-joint O(n) work (kinematics, moments) is dearer than its per-pair
    # O(n²) work, so the exponent nears 2 only slowly; a two-term fit shows the split.
    # Fitted in relative terms (each row divided by its time) so small n weigh as much as
    # large n, and with a ≥ 0: noise must not buy a negative linear term.
    n_arr, t_arr = np.asarray(sizes, float), np.asarray(t_grad)
    basis = np.column_stack([n_arr, n_arr**2]) / t_arr[:, None]
    (a, b), *_ = np.linalg.lstsq(basis, np.ones_like(t_arr), rcond=None)
    if a < 0:
        a, b = 0.0, float(np.sum(t_arr * n_arr**2) / np.sum(n_arr**4))
    share = b * n_arr[-1] ** 2 / (a * n_arr[-1] + b * n_arr[-1] ** 2)
    print(
        f"   ∇ô ≈ {a * 1e9:.1f} ns·n + {b * 1e9:.2f} ns·n² per configuration; the n² term is "
        f"{100 * share:.0f} % of the time at n = {sizes[-1]}"
    )


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="smaller batches, for a smoke run")
    parser.add_argument("-N", type=int, default=None, help="batch size (default 10^5)")
    args = parser.parse_args()
    N = args.N or (10_000 if args.quick else 100_000)
    repeats = 3 if args.quick else 7
    threads = os.environ.get("FAULTKIN_THREADS", f"all ({os.cpu_count()})")
    print(
        f"# faultkin {faultkin.__version__} measures benchmark: N = {N}, threads = {threads}, "
        f"median of {repeats} batched repeats; load average {os.getloadavg()[0]:.2f} at start"
    )

    k1207i = faultkin.models.rrc_k1207i()
    res7 = subject_table(
        "RRC K-1207i, 'cylinders' objects", k1207i, k1207i.link_objects("cylinders"), N, repeats
    )
    robot12, objects12 = random_chain(12, seed=12)
    subject_table("random 12-joint chain, one box per link", robot12, objects12, N, repeats)
    scaling_table([4, 8, 16, 32, 64], budget=0.05 if args.quick else 0.25)

    print("\n## Targets (K-1207i, the slower of locked and free-swinging)")
    print(
        f"   wall clock: this run, load average {os.getloadavg()[0]:.2f} at the end (other "
        f"processes slow it); CPU time: the core's CPU seconds spread over {threads_used()} "
        "cores, what an idle machine would give"
    )
    targets = [
        ("batched ô, n = 7 (configs/s)", "batched", 2e6, ">="),
        ("batched ∇ô, n = 7 (configs/s)", "batched_grad", 3e5, ">="),
        ("single call (µs)", "single", 3.0, "<"),
    ]
    for label, key, target, op in targets:
        cells = []
        for clock in ("wall", "cpu"):
            value = res7[clock][key] * (1e6 if key == "single" else 1)
            ok = value >= target if op == ">=" else value < target
            cells.append(f"{clock} {value:10.4g} {'met' if ok else 'MISSED':6s}")
        print(f"   {label:30s} target {op} {target:<8g} {'   '.join(cells)}")


if __name__ == "__main__":
    main()
