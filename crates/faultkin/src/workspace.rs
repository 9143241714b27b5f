//! Fault-tolerant workspaces (PK section 3).
//!
//! A point belongs to the k-fault-tolerant workspace (FTWS) when every k-ROD reaches it with its
//! failed joints frozen at every value of their range (general purpose fault tolerance, PK 3).
//!
//! # The sweep method (position tasks, free joints revolute without limits)
//! The workspace of a chain whose first joint turns freely about an axis is a solid of
//! revolution about that axis, so it is described exactly by its *profile*: the set of
//! (ρ, h) = (distance from the axis, height along it) of its points. Profiles nest: the profile
//! of the chain from free joint `f_i` is the image, under `(ρ, h)` about axis `f_i`, of the solid
//! of revolution of the profile from the next free joint `f_{i+1}`, carried through the fixed
//! placements and frozen joints between them. Each ROD's profile is therefore built by sweeping
//! 2-D grids (cell size δ), never by sampling its joint space. When no failed joint precedes the
//! ROD's first free joint, that joint's axis is fixed and a point is tested by one lookup of its
//! (ρ, h) in the profile about it; otherwise the profile is built about the second free axis and
//! a point `p` is tested by scanning the circle of `p` about the first free axis (angular step
//! ≤ δ/ρ, starting where the previous ROD hit) for a cell of that profile. Every sweep keeps two bounds:
//! * `e_in`: a marked cell's centre is within `e_in` of a true profile point (δ/√2 per level);
//! * `e_out`: every true profile point is within `e_out` of a marked centre (δ/2 + δ/√2 per
//!   level: the chord between swept angles and the cell quantisation).
//!
//! A ROD *reaches* `p` (within `e_in + δ/√2`) when a scanned circle point falls in a marked cell,
//! and certainly *misses* it when no scanned point falls within `e_out + δ/2 + δ/√2` of one. The
//! frozen values are sampled with step Δθ; between samples a ROD's workspace moves by at most
//! `r_j Δθ/2` (r_j a bound on the distance from axis j to the tip). A point is
//! * **inside** when every sampled ROD reaches it: then every ROD at every frozen value comes
//!   within the reported `tolerance = e_in + δ/√2 + Σ_j r_j Δθ_j/2` of it;
//! * **outside** when some sampled ROD certainly misses it (exact: that ROD exists);
//! * **uncertain** otherwise (a band of width O(δ + Δθ) about the boundary, which shrinks as the
//!   steps do).
//!
//! # The IK method (joint limits, prismatic joints, orientation tasks)
//! Each sampled ROD is solved for the point (and each sampled orientation) by damped least squares
//! from seeded restarts. Success certifies that the ROD reaches the target within `ik_tol`;
//! failure to converge classifies the point outside without a certificate.

use std::f64::consts::PI;
use std::sync::atomic::{AtomicUsize, Ordering};

use nalgebra::{DMatrix, DVector, IsometryMatrix3, Point3, Rotation3, Vector3};
use rayon::prelude::*;

use crate::error::{check_finite, FaultkinError, Result};
use crate::kinematics::{rotation_log, Kinematics};
use crate::robot::{JointType, Robot};
use crate::tolerance::subsets;

const SQRT_HALF: f64 = std::f64::consts::FRAC_1_SQRT_2;

/// Point classification.
pub const OUTSIDE: i8 = 0;
pub const INSIDE: i8 = 1;
pub const UNCERTAIN: i8 = -1;

/// How the FTWS is computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Nested revolution profiles (position tasks, free joints revolute and unlimited).
    Sweep,
    /// Damped least squares per point and ROD (any joints, limits, orientations).
    Ik,
}

/// Options of [`ftws_points`].
#[derive(Debug, Clone)]
pub struct FtwsOptions {
    /// Number of failed joints.
    pub k: usize,
    /// Sampling step Δθ of the frozen values (rad for revolute, m for prismatic joints).
    pub frozen_step: f64,
    /// Cell size δ of the profile grids (m), sweep method.
    pub profile_step: f64,
    /// Respect joint limits (free joints stay within them, frozen values range over them).
    pub qlim: bool,
    pub method: Method,
    /// Task rows of `[v; ω]` (IK method): [0, 1, 2] position, all six for the pose.
    pub rows: Vec<usize>,
    /// Target orientations (IK method with orientation rows); identity when empty.
    pub orientations: Vec<Rotation3<f64>>,
    /// Random restarts per IK solve after the warm start.
    pub ik_restarts: usize,
    /// Convergence tolerance of the IK task error (m, rad).
    pub ik_tol: f64,
    pub seed: u64,
}

impl Default for FtwsOptions {
    fn default() -> Self {
        Self {
            k: 1,
            frozen_step: 2.0 * PI / 72.0,
            profile_step: 0.02,
            qlim: false,
            method: Method::Sweep,
            rows: vec![0, 1, 2],
            orientations: Vec::new(),
            ik_restarts: 8,
            ik_tol: 1e-6,
            seed: 0,
        }
    }
}

/// Result of [`ftws_points`].
#[derive(Debug, Clone)]
pub struct FtwsPoints {
    /// [`INSIDE`], [`OUTSIDE`] or [`UNCERTAIN`] per point.
    pub status: Vec<i8>,
    /// Inside points are reached by every ROD at every frozen value within this distance (m);
    /// for the IK method, `ik_tol` plus the frozen-step term.
    pub tolerance: f64,
    /// The part of `tolerance` due to the profile grids (sweep method) or `ik_tol` (IK method):
    /// the sampled RODs reach inside points within it.
    pub reach_tolerance: f64,
    /// Number of sampled RODs (failure sets × frozen values).
    pub rods: usize,
}

// ---------------------------------------------------------------------------------------------
// Chain pieces

fn joint_transform(robot: &Robot, j: usize, q: f64) -> IsometryMatrix3<f64> {
    let jt = &robot.joints[j];
    jt.before * jt.motion(q) * jt.after
}

/// Transform from the frame after joint `a`'s motion to joint `b`'s frame before its motion
/// (`b > a`), with the joints between at the values in `q`.
fn between(robot: &Robot, a: usize, b: usize, q: &[f64]) -> IsometryMatrix3<f64> {
    let mut t = robot.joints[a].after;
    for j in a + 1..b {
        t *= joint_transform(robot, j, q[j]);
    }
    t * robot.joints[b].before
}

/// Tip point in the frame after joint `a`'s motion, with the joints after it at `q`.
fn tip_after(robot: &Robot, a: usize, q: &[f64]) -> Vector3<f64> {
    let mut t = robot.joints[a].after;
    for j in a + 1..robot.n() {
        t *= joint_transform(robot, j, q[j]);
    }
    (t * robot.tool).translation.vector
}

/// Joint `b`'s frame before its motion, in the world, with the joints before it at `q`.
fn joint_frame(robot: &Robot, b: usize, q: &[f64]) -> IsometryMatrix3<f64> {
    let mut t = robot.base;
    for j in 0..b {
        t *= joint_transform(robot, j, q[j]);
    }
    t * robot.joints[b].before
}

/// Bound on the distance from the origin of joint `a`'s frame to the tip: the sum of the fixed
/// translations (rotations do not change lengths) plus the prismatic travel.
fn reach_from(robot: &Robot, a: usize, qlim: bool) -> f64 {
    let mut r = 0.0;
    for (j, jt) in robot.joints.iter().enumerate().skip(a) {
        if j > a {
            r += jt.before.translation.vector.norm();
        }
        r += jt.after.translation.vector.norm();
        if jt.kind == JointType::Prismatic {
            let [lo, hi] = jt.limits;
            let travel = if qlim {
                lo.abs().max(hi.abs())
            } else {
                f64::INFINITY
            };
            r += travel;
        }
    }
    r + robot.tool.translation.vector.norm()
}

/// Bound on the distance from the world base origin to the tip.
pub fn reach_bound(robot: &Robot, qlim: bool) -> f64 {
    robot.joints[0].before.translation.vector.norm() + reach_from(robot, 0, qlim)
}

fn finite_range(robot: &Robot, j: usize) -> Option<(f64, f64)> {
    let [lo, hi] = robot.joints[j].limits;
    (lo.is_finite() && hi.is_finite()).then_some((lo, hi))
}

/// Whether joint `j` turns without limit for this computation.
fn unlimited_revolute(robot: &Robot, j: usize, qlim: bool) -> bool {
    let jt = &robot.joints[j];
    jt.kind == JointType::Revolute
        && (!qlim || finite_range(robot, j).map_or(true, |(lo, hi)| hi - lo >= 2.0 * PI - 1e-12))
}

/// The frozen values of failed joint `j` and its share of the position tolerance: half the gap
/// between samples times the lever arm of the joint (1 for a prismatic joint).
fn frozen_values(robot: &Robot, j: usize, opts: &FtwsOptions) -> Result<(Vec<f64>, f64)> {
    let (vals, half_gap) = frozen_samples(robot, j, opts.frozen_step, opts.qlim)?;
    let lever = if robot.joints[j].kind == JointType::Revolute {
        reach_from(robot, j, opts.qlim)
    } else {
        1.0
    };
    Ok((vals, lever * half_gap))
}

/// Samples of the frozen values of joint `j` and half the gap between samples.
fn frozen_samples(robot: &Robot, j: usize, step: f64, qlim: bool) -> Result<(Vec<f64>, f64)> {
    if unlimited_revolute(robot, j, qlim) {
        let count = ((2.0 * PI / step).ceil() as usize).max(1);
        let gap = 2.0 * PI / count as f64;
        return Ok(((0..count).map(|s| s as f64 * gap).collect(), gap / 2.0));
    }
    let (lo, hi) = finite_range(robot, j).ok_or_else(|| {
        FaultkinError::invalid(format!(
            "joint {j} is prismatic without finite limits: its frozen values cannot be sampled \
             (give it limits and pass qlim=True)"
        ))
    })?;
    if hi - lo <= 0.0 {
        return Ok((vec![lo], 0.0));
    }
    let count = ((hi - lo) / step).ceil() as usize + 1;
    let gap = (hi - lo) / (count - 1) as f64;
    Ok(((0..count).map(|s| lo + s as f64 * gap).collect(), gap / 2.0))
}

/// Cartesian product of per-joint samples, each combination as a full-length q.
fn combos(n: usize, joints: &[usize], samples: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let mut out = vec![vec![0.0; n]];
    for (&j, vals) in joints.iter().zip(samples) {
        let mut next = Vec::with_capacity(out.len() * vals.len());
        for q in &out {
            for &v in vals {
                let mut q2 = q.clone();
                q2[j] = v;
                next.push(q2);
            }
        }
        out = next;
    }
    out
}

// ---------------------------------------------------------------------------------------------
// Profiles

fn axis_frame(a: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let helper = if a.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let u = a.cross(&helper).normalize();
    (u, a.cross(&u))
}

#[inline]
fn rho_h(a: &Vector3<f64>, y: &Vector3<f64>) -> (f64, f64) {
    let h = a.dot(y);
    let rho = (y - a * h).norm();
    (rho, h)
}

/// A boolean grid over (ρ, h): cell (i, j) covers ρ ∈ [iδ, (i+1)δ), h ∈ [h0 + jδ, h0 + (j+1)δ).
#[derive(Debug, Clone)]
struct Grid {
    delta: f64,
    h0: f64,
    i0: usize,
    ni: usize,
    nj: usize,
    bits: Vec<u64>,
}

impl Grid {
    fn new(delta: f64, h0: f64, i0: usize, ni: usize, nj: usize) -> Self {
        Self {
            delta,
            h0,
            i0,
            ni,
            nj,
            bits: vec![0; (ni * nj).div_ceil(64)],
        }
    }

    #[inline]
    fn index(&self, rho: f64, h: f64) -> Option<usize> {
        let fi = (rho / self.delta).floor();
        let fj = ((h - self.h0) / self.delta).floor();
        if fi < self.i0 as f64 || fj < 0.0 {
            return None;
        }
        let (i, j) = (fi as usize - self.i0, fj as usize);
        (i < self.ni && j < self.nj).then_some(i * self.nj + j)
    }

    #[inline]
    fn set(&mut self, idx: usize) {
        self.bits[idx / 64] |= 1 << (idx % 64);
    }

    #[inline]
    fn get(&self, idx: usize) -> bool {
        self.bits[idx / 64] & (1 << (idx % 64)) != 0
    }

    #[inline]
    fn contains(&self, rho: f64, h: f64) -> bool {
        self.index(rho, h).is_some_and(|i| self.get(i))
    }

    fn centres(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        self.bits.iter().enumerate().flat_map(move |(w, &word)| {
            let mut word = word;
            std::iter::from_fn(move || {
                if word == 0 {
                    return None;
                }
                let b = word.trailing_zeros() as usize;
                word &= word - 1;
                let idx = w * 64 + b;
                Some((idx / self.nj, idx % self.nj))
            })
        })
    }

    fn centre(&self, i: usize, j: usize) -> (f64, f64) {
        (
            ((i + self.i0) as f64 + 0.5) * self.delta,
            self.h0 + (j as f64 + 0.5) * self.delta,
        )
    }

    fn count(&self) -> usize {
        self.bits.iter().map(|w| w.count_ones() as usize).sum()
    }
}

/// The profile of a chain about its first free axis, with the bounds `e_in`, `e_out`.
#[derive(Debug, Clone)]
struct Profile {
    marked: Grid,
    /// Cells whose centre lies within `dilation` of a marked centre.
    dilated: Grid,
    e_in: f64,
    e_out: f64,
    /// Bound on the distance of its points from the axis origin.
    reach: f64,
}

impl Profile {
    /// Builds the grids from the marked cells of a full grid, shrinking them to the bounding box
    /// of the marked cells plus the dilation margin.
    fn from_full(full: &Grid, e_in: f64, e_out: f64, reach: f64, dilation: f64) -> Self {
        let delta = full.delta;
        let margin = (dilation / delta).ceil() as usize + 1;
        let (mut imin, mut imax, mut jmin, mut jmax) = (usize::MAX, 0, usize::MAX, 0);
        for (i, j) in full.centres() {
            imin = imin.min(i);
            imax = imax.max(i);
            jmin = jmin.min(j);
            jmax = jmax.max(j);
        }
        if imin == usize::MAX {
            let empty = Grid::new(delta, 0.0, 0, 0, 0);
            return Self {
                marked: empty.clone(),
                dilated: empty,
                e_in,
                e_out,
                reach,
            };
        }
        let gi0 = (full.i0 + imin).saturating_sub(margin);
        let gj0 = jmin as i64 - margin as i64;
        let ni = full.i0 + imax + margin + 1 - gi0;
        let nj = jmax + 2 * margin + 1 - jmin;
        let h0 = full.h0 + gj0 as f64 * delta;
        let mut marked = Grid::new(delta, h0, gi0, ni, nj);
        let mut dilated = Grid::new(delta, h0, gi0, ni, nj);
        let r = (dilation / delta).floor() as i64;
        let offsets: Vec<(i64, i64)> = (-r..=r)
            .flat_map(|a| (-r..=r).map(move |b| (a, b)))
            .filter(|&(a, b)| ((a * a + b * b) as f64).sqrt() * delta <= dilation + 1e-12)
            .collect();
        for (i, j) in full.centres() {
            let gi = (full.i0 + i - gi0) as i64;
            let gj = j as i64 - gj0;
            marked.set(gi as usize * nj + gj as usize);
            for &(a, b) in &offsets {
                let (x, y) = (gi + a, gj + b);
                if x >= 0 && y >= 0 && (x as usize) < ni && (y as usize) < nj {
                    dilated.set(x as usize * nj + y as usize);
                }
            }
        }
        Self {
            marked,
            dilated,
            e_in,
            e_out,
            reach,
        }
    }
}

/// Empty full grid covering ρ ∈ [0, reach], h ∈ [−reach, reach].
fn full_grid(delta: f64, reach: f64) -> Grid {
    let ni = (reach / delta).ceil() as usize + 2;
    // Rows are centred on multiples of δ, so a planar chain's h = 0 is a row centre.
    let half = (reach / delta).ceil() as usize + 2;
    Grid::new(delta, -(half as f64 + 0.5) * delta, 0, ni, 2 * half + 1)
}

/// The profile coordinates `(ρ, h)` about the unit axis `a` of the circle
/// `y(ψ) = U cos ψ + V sin ψ + W` (U ⊥ V, |U| = |V|), evaluated without forming `y`:
/// `h = a·y` and `ρ² = |y|² − h²` with `|y|² = |U|² + |W|² + 2 (U·W) cos ψ + 2 (V·W) sin ψ`.
struct CircleMap {
    hc: f64,
    hs: f64,
    h0: f64,
    nc: f64,
    ns: f64,
    n0: f64,
}

impl CircleMap {
    fn new(a: &Vector3<f64>, u: &Vector3<f64>, v: &Vector3<f64>, w: &Vector3<f64>) -> Self {
        Self {
            hc: a.dot(u),
            hs: a.dot(v),
            h0: a.dot(w),
            nc: 2.0 * u.dot(w),
            ns: 2.0 * v.dot(w),
            n0: u.norm_squared() + w.norm_squared(),
        }
    }

    #[inline]
    fn eval(&self, cs: f64, sn: f64) -> (f64, f64) {
        let h = self.hc * cs + self.hs * sn + self.h0;
        let n2 = self.nc * cs + self.ns * sn + self.n0;
        ((n2 - h * h).max(0.0).sqrt(), h)
    }
}

/// One sweep: the profile about axis `a` (unit, in the frame after joint `f_i`'s motion) of the
/// solid of revolution about `a_next` of the marked cells of `src`, carried by `g` (joint
/// `f_{i+1}`'s frame in that frame). Returns a full grid covering radius `reach`.
fn sweep(
    src: &Grid,
    a: &Vector3<f64>,
    a_next: &Vector3<f64>,
    g: &IsometryMatrix3<f64>,
    delta: f64,
    reach: f64,
) -> Grid {
    let mut next = full_grid(delta, reach);
    let (u, v) = axis_frame(a_next);
    let gr = g.rotation.matrix();
    let (gu, gv, ga, gt) = (gr * u, gr * v, gr * a_next, g.translation.vector);
    let cells: Vec<(usize, usize)> = src.centres().collect();
    for (ci, cj) in cells {
        let (rho, h) = src.centre(ci, cj);
        let map = CircleMap::new(a, &(gu * rho), &(gv * rho), &(ga * h + gt));
        let count = ((2.0 * PI * rho / delta).ceil() as usize).max(1);
        let (ds, dc) = (2.0 * PI / count as f64).sin_cos();
        let (mut sn, mut cs) = (0.0f64, 1.0f64);
        for _ in 0..count {
            let (r2, h2) = map.eval(cs, sn);
            if let Some(idx) = next.index(r2, h2) {
                next.set(idx);
            }
            (sn, cs) = (sn * dc + cs * ds, cs * dc - sn * ds);
        }
    }
    next
}

/// Profile about the axis of free joint `free[level]` of the chain with frozen values `q`,
/// computed from the tip inwards by sweeps (see the module docs).
fn build_profile(robot: &Robot, free: &[usize], level: usize, q: &[f64], delta: f64) -> Profile {
    let m = free.len();
    let last = free[m - 1];
    let a_last = robot.joints[last].axis.into_inner();
    let c = tip_after(robot, last, q);
    let mut reach_last = c.norm() + delta;
    let mut grid = full_grid(delta, reach_last);
    let (r0, h0) = rho_h(&a_last, &c);
    if let Some(idx) = grid.index(r0, h0) {
        grid.set(idx);
    }
    let mut e_in = delta * SQRT_HALF;
    let mut e_out = delta * SQRT_HALF;
    for i in (level..m - 1).rev() {
        let (fi, fnext) = (free[i], free[i + 1]);
        let a = robot.joints[fi].axis.into_inner();
        let a_next = robot.joints[fnext].axis.into_inner();
        let g = between(robot, fi, fnext, q);
        let reach = g.translation.vector.norm() + reach_last + delta;
        grid = sweep(&grid, &a, &a_next, &g, delta, reach);
        reach_last = reach;
        e_in += delta * SQRT_HALF;
        e_out += delta * 0.5 + delta * SQRT_HALF;
    }
    let dilation = e_out + delta * 0.5 + delta * SQRT_HALF;
    Profile::from_full(&grid, e_in, e_out, reach_last, dilation)
}

/// The profile one level further in (about `free[0]` from one about `free[1]`), the joints
/// between them at `q`.
fn extend_profile(robot: &Robot, free: &[usize], src: &Profile, q: &[f64], delta: f64) -> Profile {
    let a = robot.joints[free[0]].axis.into_inner();
    let a_next = robot.joints[free[1]].axis.into_inner();
    let g = between(robot, free[0], free[1], q);
    let reach = g.translation.vector.norm() + src.reach + delta;
    let grid = sweep(&src.marked, &a, &a_next, &g, delta, reach);
    let e_in = src.e_in + delta * SQRT_HALF;
    let e_out = src.e_out + delta * 0.5 + delta * SQRT_HALF;
    Profile::from_full(
        &grid,
        e_in,
        e_out,
        reach,
        e_out + delta * 0.5 + delta * SQRT_HALF,
    )
}

/// Rough cost (inner-loop steps) of sweeping `p` once.
fn sweep_cost(p: &Profile, delta: f64) -> f64 {
    p.marked
        .centres()
        .map(|(i, j)| (2.0 * PI * p.marked.centre(i, j).0 / delta).ceil().max(1.0))
        .sum()
}

/// One failure set and its sampled RODs, sweep method. A ROD is one choice of prefix, middle
/// and tail sample; the profile depends only on the tail, so it is built once per tail sample.
struct SweepFamily {
    free: Vec<usize>,
    /// Profiles are about the first free axis and points are looked up directly.
    direct: bool,
    /// World-to-(first free joint frame) transforms, one per sample of the failed joints before
    /// the first free joint.
    prefix_inv: Vec<IsometryMatrix3<f64>>,
    /// Inverses of the placement from the first free joint (after its motion) to the second free
    /// joint's frame, one per sample of the failed joints between them (identity when only one
    /// joint is free).
    mid_inv: Vec<IsometryMatrix3<f64>>,
    /// Direct families: profiles about the first free axis, one per sample of all failed
    /// joints. Otherwise: profiles about the second free axis, one per sample of the failed
    /// joints after the second free joint.
    profiles: Vec<Profile>,
    tolerance: f64,
    reach_tolerance: f64,
}

impl SweepFamily {
    fn rods(&self) -> usize {
        self.prefix_inv.len() * self.mid_inv.len() * self.profiles.len()
    }
}

/// Builds every failure set's profiles, reporting progress over the first half of a bar of
/// `2 npoints` units (the plan of profiles grows as the families are laid out).
fn sweep_families(
    robot: &Robot,
    opts: &FtwsOptions,
    npoints: usize,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<(Vec<SweepFamily>, usize)> {
    let built = AtomicUsize::new(0);
    let planned = AtomicUsize::new(0);
    // The profiles fill the first half of the bar, the points the second.
    let tick = || {
        let b = built.fetch_add(1, Ordering::Relaxed) + 1;
        let plan = planned.load(Ordering::Relaxed).max(b);
        progress(b * npoints / plan, 2 * npoints);
    };
    let n = robot.n();
    let delta = opts.profile_step;
    let mut fams = Vec::new();
    for set in subsets(n, opts.k) {
        let free: Vec<usize> = (0..n).filter(|j| !set.contains(j)).collect();
        for &j in &free {
            if !unlimited_revolute(robot, j, opts.qlim) {
                return Err(FaultkinError::invalid(format!(
                    "the sweep method needs every free joint revolute without limits; joint {j} \
                     is not (use method=\"ik\")"
                )));
            }
        }
        let f1 = free[0];
        // With one free joint the "second free joint" is past the tip: everything after f1 is tail.
        let f2 = free.get(1).copied().unwrap_or(f1);
        let mut frozen_term = 0.0;
        let (mut pre, mut mid, mut tail) = (Vec::new(), Vec::new(), Vec::new());
        let (mut s_pre, mut s_mid, mut s_tail) = (Vec::new(), Vec::new(), Vec::new());
        for &j in &set {
            let (vals, term) = frozen_values(robot, j, opts)?;
            frozen_term += term;
            if j < f1 {
                pre.push(j);
                s_pre.push(vals);
            } else if j < f2 {
                mid.push(j);
                s_mid.push(vals);
            } else {
                tail.push(j);
                s_tail.push(vals);
            }
        }
        let prefix_inv: Vec<IsometryMatrix3<f64>> = combos(n, &pre, &s_pre)
            .iter()
            .map(|q| joint_frame(robot, f1, q).inverse())
            .collect();
        // Profiles about the second free axis, one per tail sample.
        let level = if free.len() >= 2 { 1 } else { 0 };
        let tail_q = combos(n, &tail, &s_tail);
        planned.fetch_add(tail_q.len(), Ordering::Relaxed);
        let tails: Vec<Profile> = tail_q
            .par_iter()
            .map(|q| {
                let p = build_profile(robot, &free, level, q, delta);
                tick();
                p
            })
            .collect();
        let mid_q = combos(n, &mid, &s_mid);
        // With no failed joint before the first free one, every ROD's workspace is a solid of
        // revolution about that (fixed) axis: when one more sweep per ROD costs less than
        // scanning every point's circle, build the profiles about it and look points up directly.
        let rods = (mid_q.len() * tails.len()) as f64;
        let sweep_total: f64 =
            mid_q.len() as f64 * tails.iter().map(|p| sweep_cost(p, delta)).sum::<f64>();
        let scan_total = npoints as f64 * rods * 64.0;
        let direct = free.len() == 1 || (pre.is_empty() && sweep_total < scan_total);
        let (mid_inv, profiles): (Vec<IsometryMatrix3<f64>>, Vec<Profile>) = if free.len() == 1 {
            (vec![IsometryMatrix3::identity()], tails)
        } else if direct {
            planned.fetch_add(mid_q.len() * tails.len(), Ordering::Relaxed);
            let profiles = mid_q
                .par_iter()
                .flat_map_iter(|qm| tails.iter().enumerate().map(move |(ti, t)| (qm, ti, t)))
                .map(|(qm, _, t)| {
                    let p = extend_profile(robot, &free, t, qm, delta);
                    tick();
                    p
                })
                .collect();
            (vec![IsometryMatrix3::identity()], profiles)
        } else {
            let mid_inv = mid_q
                .iter()
                .map(|q| between(robot, f1, f2, q).inverse())
                .collect();
            (mid_inv, tails)
        };
        let e_in = profiles.iter().map(|p| p.e_in).fold(0.0, f64::max);
        fams.push(SweepFamily {
            free,
            direct,
            prefix_inv,
            mid_inv,
            profiles,
            tolerance: e_in + delta * SQRT_HALF + frozen_term,
            reach_tolerance: e_in + delta * SQRT_HALF,
        });
    }
    // Direct lookups first: they are cheap, and a point outside the FTWS usually leaves some
    // ROD's workspace whichever family it is in, so scans are mostly spent on inside points.
    // (The classification does not depend on the order.)
    fams.sort_by_key(|f| !f.direct);
    Ok((fams, built.load(Ordering::Relaxed)))
}

/// Classifies one world point against one sampled ROD (sweep method). `warm` carries the angle
/// of the last hit for this point, so neighbouring RODs start their scan where the last one hit.
fn sweep_query(
    robot: &Robot,
    fam: &SweepFamily,
    pre: &IsometryMatrix3<f64>,
    prof: &Profile,
    ginv: &IsometryMatrix3<f64>,
    p: &Point3<f64>,
    delta: f64,
    warm: &mut f64,
) -> i8 {
    let y = pre.transform_point(p).coords;
    let a = robot.joints[fam.free[0]].axis.into_inner();
    if fam.direct {
        let (rho, h) = rho_h(&a, &y);
        return if prof.marked.contains(rho, h) {
            INSIDE
        } else if prof.dilated.contains(rho, h) {
            UNCERTAIN
        } else {
            OUTSIDE
        };
    }
    let a2 = robot.joints[fam.free[1]].axis.into_inner();
    let (u, v) = axis_frame(&a);
    let h = a.dot(&y);
    let rho = (y - a * h).norm();
    // The scanned circle c(ψ) = h a + ρ (u cos ψ + v sin ψ), carried by ginv, in profile
    // coordinates about the second free axis.
    let gr = ginv.rotation.matrix();
    let map = CircleMap::new(
        &a2,
        &(gr * u * rho),
        &(gr * v * rho),
        &(gr * a * h + ginv.translation.vector),
    );
    let count = ((2.0 * PI * rho / delta).ceil() as usize).max(1);
    let step = 2.0 * PI / count as f64;
    let start = ((*warm / step).round() as i64).rem_euclid(count as i64) as usize;
    let mut possible = false;
    for t in 0..count {
        let off = t.div_ceil(2);
        let s = if t % 2 == 1 {
            start + off
        } else {
            start + count - off
        } % count;
        let (sn, cs) = (s as f64 * step).sin_cos();
        let (r2, h2) = map.eval(cs, sn);
        if let Some(idx) = prof.dilated.index(r2, h2) {
            if prof.dilated.get(idx) {
                possible = true;
                if prof.marked.contains(r2, h2) {
                    *warm = s as f64 * step;
                    return INSIDE;
                }
            }
        }
    }
    if possible {
        UNCERTAIN
    } else {
        OUTSIDE
    }
}

// ---------------------------------------------------------------------------------------------
// IK method

struct IkRod {
    free: Vec<usize>,
    q: Vec<f64>,
}

/// Damped least squares for the free joints of one ROD. Returns the final task error norm.
fn solve_ik(
    robot: &Robot,
    kin: &mut Kinematics,
    jac: &mut [f64],
    rod: &IkRod,
    q: &mut [f64],
    target_p: &Vector3<f64>,
    target_r: &Rotation3<f64>,
    rows: &[usize],
    qlim: bool,
    tol: f64,
) -> f64 {
    let m = rows.len();
    let nf = rod.free.len();
    let mut lambda = 1e-2;
    let err = |kin: &Kinematics| -> DVector<f64> {
        let dp = target_p - kin.tip.translation.vector;
        let dr = rotation_log(&(target_r * kin.tip.rotation.inverse()));
        DVector::from_iterator(
            m,
            rows.iter().map(|&r| if r < 3 { dp[r] } else { dr[r - 3] }),
        )
    };
    kin.update_unchecked(robot, q);
    let mut e = err(kin);
    let mut norm = e.norm();
    for _ in 0..100 {
        if norm <= tol {
            break;
        }
        kin.jacob0_into(robot, jac);
        let j = DMatrix::from_fn(m, nf, |r, c| jac[6 * rod.free[c] + rows[r]]);
        let jjt = &j * j.transpose() + DMatrix::identity(m, m) * (lambda * lambda);
        let Some(sol) = jjt.cholesky() else { break };
        let dq = j.transpose() * sol.solve(&e);
        let old: Vec<f64> = rod.free.iter().map(|&f| q[f]).collect();
        for (c, &f) in rod.free.iter().enumerate() {
            q[f] += dq[c];
            if qlim {
                let [lo, hi] = robot.joints[f].limits;
                q[f] = q[f].clamp(lo, hi);
            }
        }
        kin.update_unchecked(robot, q);
        let e2 = err(kin);
        let n2 = e2.norm();
        if n2 < norm {
            e = e2;
            norm = n2;
            lambda = (lambda * 0.3).max(1e-9);
        } else {
            for (c, &f) in rod.free.iter().enumerate() {
                q[f] = old[c];
            }
            kin.update_unchecked(robot, q);
            lambda *= 4.0;
            if lambda > 1e6 {
                break;
            }
        }
    }
    norm
}

struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn random_value(robot: &Robot, j: usize, qlim: bool, rng: &mut SplitMix) -> f64 {
    match (qlim, finite_range(robot, j)) {
        (true, Some((lo, hi))) => lo + (hi - lo) * rng.next(),
        _ => match robot.joints[j].kind {
            JointType::Revolute => (2.0 * rng.next() - 1.0) * PI,
            JointType::Prismatic => (2.0 * rng.next() - 1.0) * reach_bound(robot, qlim).min(10.0),
        },
    }
}

/// Whether the ROD `(free, frozen values in q)` reaches the target pose within `tol` from a warm
/// start `q` (updated with the solution) and `restarts` seeded random starts.
#[allow(clippy::too_many_arguments)]
pub fn rod_reaches(
    robot: &Robot,
    free: &[usize],
    q: &mut [f64],
    target_p: &Vector3<f64>,
    target_r: &Rotation3<f64>,
    rows: &[usize],
    qlim: bool,
    tol: f64,
    restarts: usize,
    seed: u64,
) -> bool {
    let mut kin = Kinematics::workspace(robot);
    let mut jac = vec![0.0; 6 * robot.n()];
    let rod = IkRod {
        free: free.to_vec(),
        q: q.to_vec(),
    };
    let mut rng = SplitMix(seed);
    let mut trial = rod.q.clone();
    for attempt in 0..=restarts {
        if attempt > 0 {
            for &f in free {
                trial[f] = random_value(robot, f, qlim, &mut rng);
            }
        }
        let res = solve_ik(
            robot, &mut kin, &mut jac, &rod, &mut trial, target_p, target_r, rows, qlim, tol,
        );
        if res <= tol {
            q.copy_from_slice(&trial);
            return true;
        }
        trial.copy_from_slice(&rod.q);
    }
    false
}

// ---------------------------------------------------------------------------------------------
// Entry point

/// Validates the options.
pub fn check_options(robot: &Robot, opts: &FtwsOptions) -> Result<()> {
    let n = robot.n();
    if opts.k == 0 || opts.k >= n {
        return Err(FaultkinError::invalid(format!(
            "k (number of failed joints) must be in 1..={} for a robot with {n} joints, got {}",
            n - 1,
            opts.k
        )));
    }
    if !(opts.frozen_step.is_finite() && opts.frozen_step > 0.0) {
        return Err(FaultkinError::invalid(format!(
            "frozen_step must be finite and positive, got {}",
            opts.frozen_step
        )));
    }
    if !(opts.profile_step.is_finite() && opts.profile_step > 0.0) {
        return Err(FaultkinError::invalid(format!(
            "profile_step must be finite and positive, got {}",
            opts.profile_step
        )));
    }
    if !(opts.ik_tol.is_finite() && opts.ik_tol > 0.0) {
        return Err(FaultkinError::invalid(format!(
            "ik_tol must be finite and positive, got {}",
            opts.ik_tol
        )));
    }
    crate::tolerance::check_rows(&opts.rows)?;
    if opts.method == Method::Sweep && opts.rows.iter().any(|&r| r >= 3) {
        return Err(FaultkinError::invalid(
            "the sweep method handles position tasks only (use method=\"ik\" for orientations)",
        ));
    }
    Ok(())
}

/// Classifies `points` (world frame, 3 values each) as inside, outside or uncertain of the
/// k-FTWS (see the module docs). `progress(done, total)` is called from worker threads as
/// points complete. Parallel over points with rayon; the result does not depend on the number
/// of threads.
pub fn ftws_points(
    robot: &Robot,
    points: &[f64],
    opts: &FtwsOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<FtwsPoints> {
    // FAULTKIN_THREADS=k runs on a pool of k threads (1: serially), as the other batches do.
    let threads = std::env::var("FAULTKIN_THREADS")
        .ok()
        .and_then(|v| v.trim().parse::<usize>().ok())
        .filter(|&k| k > 0);
    if let Some(k) = threads {
        if let Ok(pool) = rayon::ThreadPoolBuilder::new().num_threads(k).build() {
            return pool.install(|| ftws_points_in_pool(robot, points, opts, progress));
        }
    }
    ftws_points_in_pool(robot, points, opts, progress)
}

fn ftws_points_in_pool(
    robot: &Robot,
    points: &[f64],
    opts: &FtwsOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<FtwsPoints> {
    check_options(robot, opts)?;
    if points.len() % 3 != 0 {
        return Err(FaultkinError::dimension(
            "points",
            "a multiple of 3 values (M, 3)",
            points.len(),
        ));
    }
    check_finite("points", points)?;
    let total = points.len() / 3;
    let done = AtomicUsize::new(0);
    let chunk = 64;
    let reach = reach_bound(robot, opts.qlim);
    let base = robot.base.translation.vector;
    match opts.method {
        Method::Sweep => {
            let (fams, _) = sweep_families(robot, opts, total, progress)?;
            let offset = total;
            let rods = fams.iter().map(SweepFamily::rods).sum();
            let tolerance = fams.iter().map(|f| f.tolerance).fold(0.0, f64::max);
            let delta = opts.profile_step;
            let status: Vec<i8> = points
                .par_chunks(3 * chunk)
                .flat_map_iter(|pts| {
                    let out: Vec<i8> =
                        pts.chunks(3)
                            .map(|c| {
                                let p = Point3::new(c[0], c[1], c[2]);
                                if (p.coords - base).norm() > reach + delta {
                                    return OUTSIDE;
                                }
                                let mut worst = INSIDE;
                                for fam in &fams {
                                    let mut warm = 0.0;
                                    for prof in &fam.profiles {
                                        for (ginv, pre) in fam.mid_inv.iter().flat_map(|g| {
                                            fam.prefix_inv.iter().map(move |p| (g, p))
                                        }) {
                                            match sweep_query(
                                                robot, fam, pre, prof, ginv, &p, delta, &mut warm,
                                            ) {
                                                OUTSIDE => return OUTSIDE,
                                                UNCERTAIN => worst = UNCERTAIN,
                                                _ => {}
                                            }
                                        }
                                    }
                                }
                                worst
                            })
                            .collect();
                    let d = done.fetch_add(out.len(), Ordering::Relaxed) + out.len();
                    progress(offset + d, offset + total);
                    out
                })
                .collect();
            let reach_tolerance = fams.iter().map(|f| f.reach_tolerance).fold(0.0, f64::max);
            Ok(FtwsPoints {
                status,
                tolerance,
                reach_tolerance,
                rods,
            })
        }
        Method::Ik => {
            let n = robot.n();
            let mut rods: Vec<(Vec<usize>, Vec<f64>)> = Vec::new();
            let mut frozen_term: f64 = 0.0;
            for set in subsets(n, opts.k) {
                let free: Vec<usize> = (0..n).filter(|j| !set.contains(j)).collect();
                let mut samples = Vec::new();
                let mut term = 0.0;
                for &j in &set {
                    let (vals, joint_term) = frozen_values(robot, j, opts)?;
                    term += joint_term;
                    samples.push(vals);
                }
                frozen_term = frozen_term.max(term);
                for q in combos(n, &set, &samples) {
                    rods.push((free.clone(), q));
                }
            }
            let orientations = if opts.orientations.is_empty() {
                vec![Rotation3::identity()]
            } else {
                opts.orientations.clone()
            };
            let count = rods.len() * orientations.len();
            let status: Vec<i8> = points
                .par_chunks(3 * chunk)
                .enumerate()
                .flat_map_iter(|(ci, pts)| {
                    let out: Vec<i8> = pts
                        .chunks(3)
                        .enumerate()
                        .map(|(pi, c)| {
                            let target = Vector3::new(c[0], c[1], c[2]);
                            if (target - base).norm() > reach + opts.ik_tol {
                                return OUTSIDE;
                            }
                            let index = (ci * chunk + pi) as u64;
                            let mut warm = vec![0.0; n];
                            for (oi, rot) in orientations.iter().enumerate() {
                                for (ri, (free, q)) in rods.iter().enumerate() {
                                    let mut qq = warm.clone();
                                    for j in 0..n {
                                        if !free.contains(&j) {
                                            qq[j] = q[j];
                                        }
                                    }
                                    let seed = opts.seed
                                        ^ index.wrapping_mul(0x9E37_79B9)
                                        ^ ((oi * rods.len() + ri) as u64).wrapping_mul(0x85EB_CA6B);
                                    if !rod_reaches(
                                        robot,
                                        free,
                                        &mut qq,
                                        &target,
                                        rot,
                                        &opts.rows,
                                        opts.qlim,
                                        opts.ik_tol,
                                        opts.ik_restarts,
                                        seed,
                                    ) {
                                        return OUTSIDE;
                                    }
                                    warm = qq;
                                }
                            }
                            INSIDE
                        })
                        .collect();
                    let d = done.fetch_add(out.len(), Ordering::Relaxed) + out.len();
                    progress(d, total);
                    out
                })
                .collect();
            Ok(FtwsPoints {
                status,
                tolerance: opts.ik_tol + frozen_term,
                reach_tolerance: opts.ik_tol,
                rods: count,
            })
        }
    }
}

/// Count of marked profile cells of every sampled ROD (diagnostics and tests).
pub fn profile_cells(robot: &Robot, opts: &FtwsOptions) -> Result<usize> {
    check_options(robot, opts)?;
    let (fams, _) = sweep_families(robot, opts, 1, &|_, _| {})?;
    Ok(fams
        .iter()
        .flat_map(|f| f.profiles.iter())
        .map(|p| p.marked.count())
        .sum())
}

// ---------------------------------------------------------------------------------------------
// Closed form for planar revolute chains (generalising PK eqs. 8–12)

/// Inner radius of the workspace annulus of a planar revolute chain with link lengths `l`:
/// `max(0, max_i l_i − Σ_{j≠i} l_j)`.
fn inner_radius(l: &[f64]) -> f64 {
    let s: f64 = l.iter().sum();
    l.iter().map(|&x| 2.0 * x - s).fold(0.0, f64::max)
}

/// Intersects two sorted lists of disjoint closed intervals; intervals that cross by less than
/// `eps` (rounding in sums of lengths) are kept as points.
fn intersect(a: &[(f64, f64)], b: &[(f64, f64)], eps: f64) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for &(a0, a1) in a {
        for &(b0, b1) in b {
            let (lo, hi) = (a0.max(b0), a1.min(b1));
            if lo <= hi + eps {
                out.push((lo.min(hi), hi.max(lo)));
            }
        }
    }
    out.sort_by(|x, y| x.0.total_cmp(&y.0));
    out
}

/// The k-FTWS of a planar revolute chain without joint limits with link lengths `lengths`
/// (joint i at the base of link i, the first joint at the origin), as the closed radial
/// intervals `[r_lo, r_hi]` it covers (the FTWS is the union of the annuli). Degenerate
/// intervals (`r_lo == r_hi`, as in PK eq. 11) are kept; empty means no point is fault tolerant.
///
/// For a failure set F, a leading run of failed joints 1..j (if joint 1 failed) leaves the
/// joint j+1 at any point of the annulus `[a0, b0]` of links 1..j (a circle of radius l_1 for
/// j = 1); every later run of failed joints i..i+s−1 fuses links i−1..i+s−1 into one rigid link
/// whose length ranges over the annulus of those links. The remaining chain, with fixed lengths
/// and these length ranges `[lo_c, hi_c]`, reaches the annulus `[inner(L), Σ L]` around joint
/// j+1 for every choice L; so a point at radius r is reached by every ROD with failure set F iff
/// every distance d from it to the annulus `[a0, b0]` satisfies `I ≤ d ≤ O`, with
/// `O = Σ lo_c` (the shortest outer radius) and `I = max(0, max_c(hi_c − Σ_{c'≠c} lo_c'))` (the
/// largest inner radius). Those distances fill `[dist(r, [a0, b0]), r + b0]`, giving
/// `r ≤ O − b0` and `dist(r, [a0, b0]) ≥ I`. PK eqs. 8 and 10 are the cases F = {1..k} and
/// F = {k+2..2k+1} of these bounds.
pub fn planar_ftws_intervals(lengths: &[f64], k: usize) -> Result<Vec<(f64, f64)>> {
    let n = lengths.len();
    check_finite("lengths", lengths)?;
    if let Some(i) = lengths.iter().position(|&l| l < 0.0) {
        return Err(FaultkinError::invalid(format!(
            "link length lengths[{i}] must be non-negative, got {}",
            lengths[i]
        )));
    }
    if k == 0 || k >= n {
        return Err(FaultkinError::invalid(format!(
            "k (number of failed joints) must be in 1..={} for {n} links, got {k}",
            n.saturating_sub(1)
        )));
    }
    let total: f64 = lengths.iter().sum();
    let eps = 1e-12 * total.max(1.0);
    let mut allowed = vec![(0.0, total)];
    for set in subsets(n, k) {
        let failed = |j: usize| set.contains(&j);
        // Leading run: joints 0..lead are failed (0-based), links 0..lead fixed at any angles.
        let lead = (0..n).take_while(|&j| failed(j)).count();
        let (a0, b0) = if lead == 0 {
            (0.0, 0.0)
        } else {
            (inner_radius(&lengths[..lead]), lengths[..lead].iter().sum())
        };
        // Remaining links lead..n, fused across failed joints.
        let mut ranges: Vec<(f64, f64)> = Vec::new();
        let mut group: Vec<f64> = Vec::new();
        for link in lead..n {
            if link > lead && !failed(link) {
                ranges.push((inner_radius(&group), group.iter().sum()));
                group.clear();
            }
            group.push(lengths[link]);
        }
        ranges.push((inner_radius(&group), group.iter().sum()));
        let lo_sum: f64 = ranges.iter().map(|r| r.0).sum();
        let outer = lo_sum;
        let inner = ranges
            .iter()
            .map(|&(lo, hi)| hi - (lo_sum - lo))
            .fold(0.0, f64::max);
        let r_max = outer - b0;
        if r_max < -eps {
            return Ok(Vec::new());
        }
        let r_max = r_max.max(0.0);
        // dist(r, [a0, b0]) >= I: r <= a0 − I or r >= b0 + I (everything when I = 0).
        let mut ok = Vec::new();
        if inner <= 0.0 {
            ok.push((0.0, r_max));
        } else {
            if a0 - inner >= -eps {
                ok.push((0.0, (a0 - inner).clamp(0.0, r_max)));
            }
            if b0 + inner <= r_max + eps {
                ok.push(((b0 + inner).min(r_max), r_max));
            }
        }
        allowed = intersect(&allowed, &ok, eps);
        if allowed.is_empty() {
            return Ok(allowed);
        }
    }
    Ok(allowed)
}

/// Monte Carlo trials of single RODs: for each trial t, joints `failed[t]` frozen at
/// `frozen[t]` (the other joints free, starting from `start[t]`), whether the ROD reaches the
/// pose `targets[t]` on the task `rows` within `tol` (damped least squares with `restarts`
/// seeded restarts). `frozen` holds n values per trial: the failed joints' values and the start
/// of the free ones. Returns per trial the flag and the final configuration (n values);
/// parallel over trials.
pub fn rod_trials(
    robot: &Robot,
    failed: &[Vec<usize>],
    frozen: &[f64],
    targets: &[IsometryMatrix3<f64>],
    rows: &[usize],
    tol: f64,
    restarts: usize,
    seed: u64,
) -> Result<Vec<(bool, Vec<f64>)>> {
    let n = robot.n();
    let t = targets.len();
    if failed.len() != t || frozen.len() != t * n {
        return Err(FaultkinError::dimension(
            "trials",
            format!("{t} failure sets and {t} x {n} frozen values"),
            format!("{} failure sets and {} values", failed.len(), frozen.len()),
        ));
    }
    check_finite("frozen", frozen)?;
    crate::tolerance::check_rows(rows)?;
    for (i, set) in failed.iter().enumerate() {
        if let Some(&j) = set.iter().find(|&&j| j >= n) {
            return Err(FaultkinError::invalid(format!(
                "failed[{i}] names joint {j}, but the robot has joints 0..{}",
                n - 1
            )));
        }
    }
    Ok((0..t)
        .into_par_iter()
        .map(|i| {
            let free: Vec<usize> = (0..n).filter(|j| !failed[i].contains(j)).collect();
            let mut q = frozen[i * n..(i + 1) * n].to_vec();
            let p = targets[i].translation.vector;
            let r = targets[i].rotation;
            let ok = rod_reaches(
                robot,
                &free,
                &mut q,
                &p,
                &r,
                rows,
                false,
                tol,
                restarts,
                seed ^ (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15),
            );
            (ok, q)
        })
        .collect())
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::models::planar;

    #[test]
    fn closed_form_matches_pk() {
        // PK eq. 12: 2k+2 equal links give the disk of radius 2l.
        assert_eq!(
            planar_ftws_intervals(&[1.0; 4], 1).unwrap(),
            vec![(0.0, 2.0)]
        );
        assert_eq!(
            planar_ftws_intervals(&[1.0; 6], 2).unwrap(),
            vec![(0.0, 2.0)]
        );
        // PK eq. 11: 2k+1 equal links degenerate to a circle.
        assert_eq!(
            planar_ftws_intervals(&[1.0; 3], 1).unwrap(),
            vec![(1.0, 1.0)]
        );
    }

    #[test]
    fn sweep_classifies_planar4() {
        let robot = planar(&[1.0; 4]).unwrap();
        let opts = FtwsOptions {
            profile_step: 0.02,
            frozen_step: 2.0 * PI / 36.0,
            ..Default::default()
        };
        let pts = [0.5, 0.0, 0.0, 1.5, 0.3, 0.0, 2.6, 0.0, 0.0, 0.0, 3.5, 0.0];
        let r = ftws_points(&robot, &pts, &opts, &|_, _| {}).unwrap();
        assert_eq!(r.status, vec![INSIDE, INSIDE, OUTSIDE, OUTSIDE]);
    }
}
