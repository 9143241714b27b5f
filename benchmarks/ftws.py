"""Fault-tolerant workspace benchmark: faultkin.ftws (nested revolution profiles, Rust, rayon)
against the brute-force baseline of public research code (random forward sampling of every
ROD, cells marked where samples land, FTWS = intersection of the RODs' marked cells), run in the
same process on the same grid and the same frozen-angle samples, at matched accuracy.

Accuracy is the intersection over union (IoU) of the inside cells with the exact FTWS (the disk
of radius 2 for four unit links, PK eq. 12; the paper's description of the 5-DOF template's X-Z
cross-section). The baseline doubles its samples per ROD until it matches our IoU or runs out of
its time budget; its time at matched accuracy is reported (a lower bound when the budget ran
out). Medians over repeats; ratios baseline/ours.

    python benchmarks/ftws.py            # all three cases
    python benchmarks/ftws.py --quick    # smaller budgets
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import faultkin
import numpy as np
from faultkin import models


def timed(fn, repeats):
    times, out = [], None
    for _ in range(repeats):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times), out


def iou(a, b):
    return float((a & b).sum() / max((a | b).sum(), 1))


def brute_force(robot, k, frozen_step, grid_axes, cell_of, samples, rng, in_slab=None):
    """Random forward sampling of every k-ROD (k = 1): for each failed joint and frozen value,
    ``samples`` uniform random configurations of the free joints; a cell is reached by the ROD
    when a sample's tip lands in it or in a face neighbour (``cell_of`` maps tips to flat cell
    indices, -1 outside)."""
    n = robot.n
    ncells = int(np.prod([len(a) for a in grid_axes]))
    ftws = np.ones(ncells, bool)
    frozen = np.arange(0.0, 2 * math.pi, 2 * math.pi / round(2 * math.pi / frozen_step))
    for j in range(n):
        for th in frozen:
            q = rng.uniform(-math.pi, math.pi, (samples, n))
            q[:, j] = th
            tips = np.asarray(robot.fkine(q))[:, :3, 3]
            if in_slab is not None:
                tips = tips[in_slab(tips)]
            idx = cell_of(tips)
            hit = np.zeros(ncells, bool)
            hit[idx[idx >= 0]] = True
            # Usual practice: a cell counts as reached when a sample lands in it or in one of
            # its neighbours (fills sampling gaps at the cost of a one-cell outward bias).
            g = hit.reshape([len(a) for a in grid_axes])
            d = g.copy()
            for axis in range(g.ndim):
                d[tuple(slice(1, None) if i == axis else slice(None) for i in range(g.ndim))] |= g[
                    tuple(slice(None, -1) if i == axis else slice(None) for i in range(g.ndim))
                ]
                d[tuple(slice(None, -1) if i == axis else slice(None) for i in range(g.ndim))] |= g[
                    tuple(slice(1, None) if i == axis else slice(None) for i in range(g.ndim))
                ]
            ftws &= d.ravel()
    return ftws


def grid_index(lo, h, counts, coords):
    ij = np.floor((coords - lo) / h).astype(int)
    ok = np.all((ij >= 0) & (ij < counts), axis=1)
    flat = np.ravel_multi_index(tuple(np.clip(ij, 0, np.array(counts) - 1).T), counts)
    return np.where(ok, flat, -1)


def run_case(name, ours_fn, exact, baseline_fn, budget, repeats, ladder=()):
    """``ours_fn(**settings)`` runs faultkin.ftws; ``ladder`` lists coarser settings tried to
    match the baseline's best accuracy when the baseline cannot reach ours."""
    t_ours, w = timed(ours_fn, repeats)
    acc = iou(w.inside, exact)
    print(f"\n{name}")
    print(
        f"  faultkin.ftws: median {t_ours:8.3f} s over {repeats}, IoU {acc:.4f}, "
        f"measure {w.measure:.4f} +- {w.error:.4f}, tolerance {w.tolerance:.4f}, rods {w.rods}"
    )
    samples, spent, history = 1000, 0.0, []
    while True:
        t = time.perf_counter()
        inside = baseline_fn(samples)
        dt = time.perf_counter() - t
        spent += dt
        b_acc = iou(inside, exact)
        history.append((samples, dt, b_acc))
        print(f"  brute force:   {samples:8d} samples/ROD {dt:8.2f} s, IoU {b_acc:.4f}")
        if b_acc >= acc - 1e-3 or spent + 2 * dt > budget:
            break
        samples *= 2
    best = max(h[2] for h in history)
    if best >= acc - 1e-3:
        dt = next(h[1] for h in history if h[2] >= acc - 1e-3)
        print(f"  ratio baseline/ours at IoU {acc:.4f}: {dt / t_ours:.1f}x")
        return w
    print(
        f"  baseline below our accuracy within its {budget:.0f} s budget (best IoU {best:.4f} vs "
        f"{acc:.4f}): ratio >= {history[-1][1] / t_ours:.1f}x"
    )
    if best < 0.5:
        return w
    # Matched accuracy the other way: our cheapest settings reaching the baseline's best IoU.
    target = best - 1e-3
    dt_base = next(h[1] for h in history if h[2] >= target)
    for settings in ladder:
        t_l, w_l = timed(lambda s=settings: ours_fn(**s), repeats)
        a_l = iou(w_l.inside, exact)
        print(f"  faultkin.ftws {settings}: median {t_l:.3f} s, IoU {a_l:.4f}")
        if a_l >= target:
            print(
                f"  ratio baseline/ours at the baseline's best IoU {best:.4f}: "
                f"{dt_base / t_l:.1f}x ({dt_base:.2f} s vs {t_l:.3f} s)"
            )
            break
    return w


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    budget = 30.0 if args.quick else 150.0
    repeats = 3
    rng = np.random.default_rng(0)
    fs = math.radians(5)

    # 1. Planar four unit links, 200 x 200 grid over [-2.5, 2.5]^2.
    arm = models.planar([1.0] * 4)
    region = [(-2.5, 2.5), (-2.5, 2.5)]
    res = 200
    h = 5.0 / res
    axes = [-2.5 + (np.arange(res) + 0.5) * h] * 2
    xx, yy = np.meshgrid(*axes, indexing="ij")
    exact = (xx**2 + yy**2 <= 4.0).ravel()
    run_case(
        "planar 4 unit links, k = 1, 200 x 200 grid (target < 2 s)",
        lambda profile_step=h / 4, frozen_step=fs: faultkin.ftws(
            arm,
            k=1,
            region=region,
            resolution=res,
            frozen_step=frozen_step,
            profile_step=profile_step,
        ),
        exact,
        lambda s: brute_force(
            arm, 1, fs, axes, lambda p: grid_index(-2.5, h, (res, res), p[:, :2]), s, rng
        ),
        budget,
        repeats,
        ladder=[
            {"profile_step": h, "frozen_step": math.radians(10)},
            {"profile_step": h / 2, "frozen_step": math.radians(10)},
            {"profile_step": h / 2, "frozen_step": fs},
        ],
    )

    # 2. PK 5-DOF template, X-Z cross-section at 0.05 m over [-2.6, 2.6]^2.
    t5 = models.paredis_5dof(0.3, 0.3)
    h = 0.05
    region = [(-2.6, 2.6), (-2.6, 2.6)]
    cnt = round(5.2 / h)
    axes = [-2.6 + (np.arange(cnt) + 0.5) * h] * 2
    xx, zz = np.meshgrid(*axes, indexing="ij")
    exact = ((np.abs(xx) <= 2) & ((np.abs(xx) - 1) ** 2 + zz**2 <= 4)).ravel()
    run_case(
        "5-DOF template X-Z cross-section, spacing 0.05 m (target < 60 s)",
        lambda: faultkin.ftws(
            t5,
            k=1,
            plane="xz",
            region=region,
            spacing=h,
            frozen_step=math.radians(2),
            profile_step=h / 4,
        ),
        exact,
        lambda s: brute_force(
            t5,
            1,
            math.radians(2),
            axes,
            lambda p: grid_index(-2.6, h, (cnt, cnt), p[:, [0, 2]]),
            s,
            rng,
            in_slab=lambda p: np.abs(p[:, 1]) <= h / 2,
        ),
        budget,
        1,
    )

    # 3. Full volume at 0.1 m over the reach ball, with a progress bar.
    print("\n5-DOF template full FTWS volume, spacing 0.1 m, default region (target < 10 min)")
    t = time.perf_counter()
    v = faultkin.ftws(
        t5, k=1, spacing=0.1, frozen_step=math.radians(3), profile_step=0.025, progress=True
    )
    dt = time.perf_counter() - t
    exact_v = 4 * math.pi * (math.sqrt(3) + 2 * math.pi / 3)
    print(
        f"  faultkin.ftws: {dt:8.2f} s, {v.status.size} cells, volume {v.measure:.3f} +- "
        f"{v.error:.3f} (revolved paper section {exact_v:.3f}), tolerance {v.tolerance:.3f}"
    )


if __name__ == "__main__":
    main()
