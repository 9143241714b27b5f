//! Task-specific fault tolerance (PK section 4.2): the preimage of a Cartesian path for an arm
//! with one degree of redundancy, and the acceptability of every posture of it — whether the
//! reduced-order derivative (ROD) left by freezing joint j there can still follow the rest of the
//! path without reaching an internal singularity (the global fault-tolerance condition).
//!
//! Task coordinates are rows of the geometric Jacobian `[v; ω]` (0..3 position, 3..6
//! orientation); the task error of a configuration against a target pose is
//! `[p − p*; log(R R*ᵀ)]` restricted to those rows, whose Jacobian is the same rows of `J`.

use nalgebra::{IsometryMatrix3, Translation3, Vector3};

use crate::batch::for_each_row;
use crate::error::{check_finite, FaultkinError, Result};
use crate::kinematics::{rotation_log, Kinematics};
use crate::robot::{JointType, Robot};

/// Selected task coordinates: indices into `[vx, vy, vz, ωx, ωy, ωz]`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TaskRows(Vec<usize>);

impl TaskRows {
    /// Validates a list of distinct rows in 0..6 (as [`crate::ik::Task::from_rows`] does),
    /// keeping their order.
    pub fn new(rows: &[usize]) -> Result<Self> {
        crate::ik::Task::from_rows(rows)?;
        Ok(Self(rows.to_vec()))
    }

    /// Number of task coordinates m.
    pub fn m(&self) -> usize {
        self.0.len()
    }

    pub fn rows(&self) -> &[usize] {
        &self.0
    }
}

/// Solves the m × m system `a x = b` in place (partial pivoting); returns the determinant of
/// `a`, or `None` when it is singular to working precision. `a` is row-major and is destroyed.
pub(crate) fn solve_in_place(a: &mut [f64], m: usize, b: &mut [f64]) -> Option<f64> {
    let mut det = 1.0;
    for c in 0..m {
        let p = (c..m).max_by(|&x, &y| a[x * m + c].abs().total_cmp(&a[y * m + c].abs()))?;
        let pivot = a[p * m + c];
        if pivot.abs() < 1e-300 || !pivot.is_finite() {
            return None;
        }
        if p != c {
            for k in 0..m {
                a.swap(p * m + k, c * m + k);
            }
            b.swap(p, c);
            det = -det;
        }
        det *= pivot;
        for r in c + 1..m {
            let f = a[r * m + c] / pivot;
            if f != 0.0 {
                for k in c..m {
                    a[r * m + k] -= f * a[c * m + k];
                }
                b[r] -= f * b[c];
            }
        }
    }
    for c in (0..m).rev() {
        let mut s = b[c];
        for k in c + 1..m {
            s -= a[c * m + k] * b[k];
        }
        b[c] = s / a[c * m + c];
    }
    Some(det)
}

/// Linear interpolation of poses: positions linearly, rotations along the geodesic.
pub fn interpolate_pose(
    a: &IsometryMatrix3<f64>,
    b: &IsometryMatrix3<f64>,
    s: f64,
) -> IsometryMatrix3<f64> {
    let p = a.translation.vector.lerp(&b.translation.vector, s);
    let r = a.rotation.slerp(&b.rotation, s);
    IsometryMatrix3::from_parts(Translation3::from(p), r)
}

/// The pose of a sampled path at α ∈ [0, 1] (samples at α_i = i / (N − 1)).
pub fn path_pose(targets: &[IsometryMatrix3<f64>], alpha: f64) -> IsometryMatrix3<f64> {
    let last = targets.len() - 1;
    if last == 0 {
        return targets[0];
    }
    let x = (alpha.clamp(0.0, 1.0)) * last as f64;
    let i = (x.floor() as usize).min(last - 1);
    interpolate_pose(&targets[i], &targets[i + 1], x - i as f64)
}

/// Reusable workspace for task-space Newton steps.
#[derive(Debug, Clone)]
pub struct TaskSolver {
    pub kin: Kinematics,
    full_jac: Vec<f64>,
    /// Selected rows of J, row-major m × n (frozen columns zeroed).
    jac: Vec<f64>,
    square: Vec<f64>,
    rhs: Vec<f64>,
    err: Vec<f64>,
    m: usize,
    n: usize,
}

/// Tolerances of the task-space Newton iterations.
#[derive(Debug, Clone, Copy)]
pub struct NewtonOptions {
    /// Converged when every task error component is below this.
    pub tol: f64,
    pub max_iter: usize,
    /// Largest joint step of one iteration (rad or m); longer steps are scaled down.
    pub max_step: f64,
}

impl Default for NewtonOptions {
    fn default() -> Self {
        Self {
            tol: 1e-10,
            max_iter: 30,
            max_step: 0.5,
        }
    }
}

impl TaskSolver {
    pub fn new(robot: &Robot, rows: &TaskRows) -> Self {
        let (m, n) = (rows.m(), robot.n());
        Self {
            kin: Kinematics::workspace(robot),
            full_jac: vec![0.0; 6 * n],
            jac: vec![0.0; m * n],
            square: vec![0.0; m * m],
            rhs: vec![0.0; m],
            err: vec![0.0; m],
            m,
            n,
        }
    }

    /// The task error of the last [`TaskSolver::error`] call (m values).
    pub fn last_error(&self) -> &[f64] {
        &self.err
    }

    /// Task error of `q` against `target` into `self.err`; returns its max-norm. Also leaves
    /// the kinematics of q in `self.kin`.
    pub fn error(
        &mut self,
        robot: &Robot,
        q: &[f64],
        rows: &TaskRows,
        target: &IsometryMatrix3<f64>,
    ) -> f64 {
        self.kin.update_unchecked(robot, q);
        let tip = &self.kin.tip;
        let dp = tip.translation.vector - target.translation.vector;
        let dr = rotation_log(&(tip.rotation * target.rotation.inverse()));
        let full = [dp.x, dp.y, dp.z, dr.x, dr.y, dr.z];
        let mut norm: f64 = 0.0;
        for (k, &r) in rows.rows().iter().enumerate() {
            self.err[k] = full[r];
            norm = norm.max(full[r].abs());
        }
        norm
    }

    /// Fills the selected rows of the Jacobian at the kinematics in `self.kin`, with the column of
    /// `frozen` zeroed.
    fn fill_jacobian(&mut self, robot: &Robot, rows: &TaskRows, frozen: Option<usize>) {
        self.kin.jacob0_into(robot, &mut self.full_jac);
        for (k, &r) in rows.rows().iter().enumerate() {
            for c in 0..self.n {
                self.jac[k * self.n + c] = if Some(c) == frozen {
                    0.0
                } else {
                    self.full_jac[6 * c + r]
                };
            }
        }
    }

    /// Minimum-norm Newton step `Δq = Jᵀ (J Jᵀ + λ² 1)⁻¹ e` into `dq` (frozen joint kept still).
    fn step(&mut self, damping: f64, dq: &mut [f64]) -> bool {
        let (m, n) = (self.m, self.n);
        for a in 0..m {
            for b in 0..m {
                let mut s = 0.0;
                for c in 0..n {
                    s += self.jac[a * n + c] * self.jac[b * n + c];
                }
                self.square[a * m + b] = s + if a == b { damping * damping } else { 0.0 };
            }
        }
        self.rhs.copy_from_slice(&self.err);
        if solve_in_place(&mut self.square, m, &mut self.rhs).is_none() {
            return false;
        }
        for c in 0..n {
            dq[c] = (0..m).map(|a| self.jac[a * n + c] * self.rhs[a]).sum();
        }
        true
    }

    /// Newton iterations moving `q` onto `target` by minimum-norm steps, joint `frozen` held.
    /// Returns whether the task error fell below `opts.tol`.
    pub fn project(
        &mut self,
        robot: &Robot,
        q: &mut [f64],
        rows: &TaskRows,
        target: &IsometryMatrix3<f64>,
        frozen: Option<usize>,
        opts: &NewtonOptions,
        dq: &mut [f64],
    ) -> bool {
        for _ in 0..opts.max_iter {
            if self.error(robot, q, rows, target) < opts.tol {
                return true;
            }
            self.fill_jacobian(robot, rows, frozen);
            if !self.step(1e-9, dq) {
                return false;
            }
            let len = dq.iter().fold(0.0_f64, |a, d| a.max(d.abs()));
            let scale = if len > opts.max_step {
                opts.max_step / len
            } else {
                1.0
            };
            for c in 0..self.n {
                q[c] -= scale * dq[c];
            }
            if q.iter().any(|v| !v.is_finite()) {
                return false;
            }
        }
        self.error(robot, q, rows, target) < opts.tol
    }

    /// Determinant of the square ROD Jacobian (the selected rows, joint `frozen` deleted) at the
    /// kinematics in `self.kin`; 0 when singular. Needs `m == n − 1`.
    pub fn rod_det(&mut self, robot: &Robot, rows: &TaskRows, frozen: usize) -> f64 {
        self.fill_jacobian(robot, rows, None);
        let (m, n) = (self.m, self.n);
        for a in 0..m {
            let mut col = 0;
            for c in 0..n {
                if c != frozen {
                    self.square[a * m + col] = self.jac[a * n + c];
                    col += 1;
                }
            }
        }
        self.rhs.fill(0.0);
        solve_in_place(&mut self.square, m, &mut self.rhs).unwrap_or(0.0)
    }

    /// A unit tangent of the self-motion manifold at the kinematics in `self.kin` (one degree of
    /// redundancy): the generalised cross product `ν_c = (−1)^c det(J without column c)`,
    /// normalised. Returns its norm before normalisation (0 at a singularity).
    fn tangent(&mut self, robot: &Robot, rows: &TaskRows, out: &mut [f64]) -> f64 {
        let n = self.n;
        let mut norm2 = 0.0;
        for c in 0..n {
            let d = self.rod_det(robot, rows, c);
            out[c] = if c % 2 == 0 { d } else { -d };
            norm2 += d * d;
        }
        let norm = norm2.sqrt();
        if norm > 0.0 {
            out.iter_mut().for_each(|v| *v /= norm);
        }
        norm
    }
}

/// Joint-space distance with revolute joints compared modulo 2π.
fn wrapped_distance(robot: &Robot, a: &[f64], b: &[f64]) -> f64 {
    let mut s = 0.0;
    for (k, j) in robot.joints.iter().enumerate() {
        let mut d = a[k] - b[k];
        if j.kind == JointType::Revolute {
            d = (d + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI)
                - std::f64::consts::PI;
        }
        s += d * d;
    }
    s.sqrt()
}

fn within_limits(robot: &Robot, q: &[f64]) -> bool {
    robot
        .joints
        .iter()
        .zip(q)
        .all(|(j, &v)| v >= j.limits[0] && v <= j.limits[1])
}

/// One connected self-motion manifold of a target, traced by continuation.
#[derive(Debug, Clone)]
pub struct Branch {
    /// Postures along the manifold, `len × n` row-major, ordered.
    pub points: Vec<f64>,
    /// Whether the manifold closes on itself (a loop); otherwise it ends at joint limits.
    pub closed: bool,
}

/// Options of the self-motion tracing.
#[derive(Debug, Clone, Copy)]
pub struct TraceOptions {
    /// Continuation step along the manifold (joint-space arc length).
    pub step: f64,
    /// Largest number of points of one branch.
    pub max_points: usize,
    /// Stop at joint limits (open branches) instead of ignoring them.
    pub qlim: bool,
    pub newton: NewtonOptions,
}

impl Default for TraceOptions {
    fn default() -> Self {
        Self {
            step: 0.02,
            max_points: 20_000,
            qlim: false,
            newton: NewtonOptions::default(),
        }
    }
}

fn check_one_redundancy(robot: &Robot, rows: &TaskRows) -> Result<()> {
    if robot.n() != rows.m() + 1 {
        return Err(FaultkinError::invalid(format!(
            "this analysis needs exactly one degree of redundancy: the robot has {} joints for {} task coordinates",
            robot.n(),
            rows.m()
        )));
    }
    Ok(())
}

/// Walks the manifold from `start` in direction `sign` until it closes or stops; returns the
/// points after `start` and whether it closed.
fn walk(
    robot: &Robot,
    solver: &mut TaskSolver,
    rows: &TaskRows,
    target: &IsometryMatrix3<f64>,
    start: &[f64],
    sign: f64,
    opts: &TraceOptions,
) -> (Vec<f64>, bool) {
    let n = robot.n();
    let (mut q, mut dir, mut prev_dir, mut dq) =
        (start.to_vec(), vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    solver.error(robot, &q, rows, target);
    solver.tangent(robot, rows, &mut prev_dir);
    prev_dir.iter_mut().for_each(|v| *v *= sign);
    let mut out = Vec::new();
    let mut travelled = 0.0;
    let mut h = opts.step;
    while out.len() / n < opts.max_points {
        let mut cand: Vec<f64> = q.iter().zip(&prev_dir).map(|(a, d)| a + h * d).collect();
        let newton = NewtonOptions {
            max_step: opts.step * 4.0,
            ..opts.newton
        };
        let ok = solver.project(robot, &mut cand, rows, target, None, &newton, &mut dq);
        let moved = wrapped_distance(robot, &cand, &q);
        if !ok || moved > 3.0 * h || solver.tangent(robot, rows, &mut dir) == 0.0 {
            if h < opts.step / 64.0 {
                return (out, false);
            }
            h *= 0.5;
            continue;
        }
        if dir.iter().zip(&prev_dir).map(|(a, b)| a * b).sum::<f64>() < 0.0 {
            dir.iter_mut().for_each(|v| *v = -*v);
        }
        if opts.qlim && !within_limits(robot, &cand) {
            return (out, false);
        }
        travelled += moved;
        if travelled > 4.0 * opts.step && wrapped_distance(robot, &cand, start) < 1.5 * opts.step {
            return (out, true);
        }
        out.extend_from_slice(&cand);
        q = cand;
        prev_dir.copy_from_slice(&dir);
        h = (h * 1.5).min(opts.step);
    }
    (out, false)
}

/// Every self-motion manifold of `target` that the `seeds` (rows of n values) reach, traced by
/// continuation along the generalised cross product of the task Jacobian, with Newton
/// correction (one degree of redundancy).
pub fn trace_manifolds(
    robot: &Robot,
    rows: &TaskRows,
    target: &IsometryMatrix3<f64>,
    seeds: &[f64],
    opts: &TraceOptions,
) -> Result<Vec<Branch>> {
    check_one_redundancy(robot, rows)?;
    check_finite("seeds", seeds)?;
    let n = robot.n();
    let mut solver = TaskSolver::new(robot, rows);
    let mut dq = vec![0.0; n];
    let mut branches: Vec<Branch> = Vec::new();
    for seed in seeds.chunks(n) {
        let mut q = seed.to_vec();
        if !solver.project(robot, &mut q, rows, target, None, &opts.newton, &mut dq) {
            continue;
        }
        if opts.qlim && !within_limits(robot, &q) {
            continue;
        }
        let known = branches.iter().any(|b| {
            b.points
                .chunks(n)
                .any(|p| wrapped_distance(robot, p, &q) < 2.0 * opts.step)
        });
        if known {
            continue;
        }
        let (forward, closed) = walk(robot, &mut solver, rows, target, &q, 1.0, opts);
        let mut points = Vec::new();
        if closed {
            points.extend_from_slice(&q);
            points.extend_from_slice(&forward);
        } else {
            let (backward, _) = walk(robot, &mut solver, rows, target, &q, -1.0, opts);
            for p in backward.chunks(n).rev() {
                points.extend_from_slice(p);
            }
            points.extend_from_slice(&q);
            points.extend_from_slice(&forward);
        }
        branches.push(Branch { points, closed });
    }
    Ok(branches)
}

/// `count` postures spaced evenly by joint-space arc length along a branch (a loop is treated
/// as periodic, its first point repeated at the end of the arc).
pub fn resample(robot: &Robot, branch: &Branch, count: usize) -> Vec<f64> {
    let n = robot.n();
    let pts: Vec<&[f64]> = branch.points.chunks(n).collect();
    let mut cum = vec![0.0];
    let segments = if branch.closed {
        pts.len()
    } else {
        pts.len().saturating_sub(1)
    };
    for s in 0..segments {
        let (a, b) = (pts[s], pts[(s + 1) % pts.len()]);
        cum.push(cum[s] + wrapped_distance(robot, a, b));
    }
    let total = *cum.last().unwrap_or(&0.0);
    let mut out = Vec::with_capacity(count * n);
    let mut seg = 0;
    for c in 0..count {
        let t = if branch.closed {
            total * c as f64 / count as f64
        } else if count > 1 {
            total * c as f64 / (count - 1) as f64
        } else {
            0.0
        };
        while seg + 1 < segments && cum[seg + 1] < t {
            seg += 1;
        }
        let (a, b) = (pts[seg.min(pts.len() - 1)], pts[(seg + 1) % pts.len()]);
        let len = cum.get(seg + 1).copied().unwrap_or(cum[seg]) - cum[seg];
        let s = if len > 0.0 {
            ((t - cum[seg]) / len).clamp(0.0, 1.0)
        } else {
            0.0
        };
        for k in 0..n {
            // b may be a wrapped copy of a revolute angle: step along the short way
            let mut d = b[k] - a[k];
            if robot.joints[k].kind == JointType::Revolute {
                d = (d + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI)
                    - std::f64::consts::PI;
            }
            out.push(a[k] + s * d);
        }
    }
    out
}

/// The preimage θ(α, β) of one manifold along a sampled path.
#[derive(Debug, Clone)]
pub struct PreimageSheet {
    /// `n_alpha × n_beta × n` postures.
    pub thetas: Vec<f64>,
    /// `n_alpha × n_beta`: whether the posture was found on the preimage of p(α).
    pub valid: Vec<bool>,
    pub closed: bool,
}

/// The preimage of a sampled path for one degree of redundancy. At α = 0 every manifold the seeds
/// reach is traced and sampled at `n_beta` points evenly spaced in arc length: β ∈ [0, 1) is that
/// normalised arc length. Each point is then carried along the path by minimum-norm Newton
/// correction, which moves it normal to the self-motion manifold, so β keeps labelling the same
/// strand. A point that cannot be carried is marked invalid (and carried on from its last valid
/// posture).
pub fn preimage(
    robot: &Robot,
    rows: &TaskRows,
    targets: &[IsometryMatrix3<f64>],
    n_beta: usize,
    seeds: &[f64],
    opts: &TraceOptions,
) -> Result<Vec<PreimageSheet>> {
    if targets.is_empty() || n_beta == 0 {
        return Err(FaultkinError::invalid(
            "preimage needs at least one path sample and one beta sample",
        ));
    }
    let n = robot.n();
    let branches = trace_manifolds(robot, rows, &targets[0], seeds, opts)?;
    let n_alpha = targets.len();
    let mut sheets = Vec::with_capacity(branches.len());
    let mut solver = TaskSolver::new(robot, rows);
    let mut dq = vec![0.0; n];
    for branch in &branches {
        // resampling interpolates between traced points: put them back on the manifold
        let mut start = resample(robot, branch, n_beta);
        for q in start.chunks_mut(n) {
            solver.project(robot, q, rows, &targets[0], None, &opts.newton, &mut dq);
        }
        let mut thetas = vec![0.0; n_alpha * n_beta * n];
        let mut valid = vec![false; n_alpha * n_beta];
        thetas[..n_beta * n].copy_from_slice(&start);
        valid[..n_beta].fill(true);
        // Carry every strand along the path; strands are independent, so run them in parallel.
        let mut strands = vec![0.0; n_beta * (n_alpha * (n + 1))];
        let width = n_alpha * (n + 1);
        for_each_row(
            n_beta,
            width,
            &mut strands,
            || (TaskSolver::new(robot, rows), vec![0.0; n]),
            |(solver, dq), b, out| {
                let mut q = start[b * n..(b + 1) * n].to_vec();
                out[..n].copy_from_slice(&q);
                out[n] = 1.0;
                for i in 1..n_alpha {
                    let mut cand = q.clone();
                    let ok =
                        solver.project(robot, &mut cand, rows, &targets[i], None, &opts.newton, dq)
                            && wrapped_distance(robot, &cand, &q) < 0.5
                            && (!opts.qlim || within_limits(robot, &cand));
                    let o = &mut out[i * (n + 1)..(i + 1) * (n + 1)];
                    if ok {
                        q = cand;
                        o[..n].copy_from_slice(&q);
                        o[n] = 1.0;
                    } else {
                        o[..n].copy_from_slice(&q);
                        o[n] = 0.0;
                    }
                }
                Ok(())
            },
        )?;
        for b in 0..n_beta {
            for i in 0..n_alpha {
                let src = &strands[b * width + i * (n + 1)..b * width + (i + 1) * (n + 1)];
                thetas[(i * n_beta + b) * n..(i * n_beta + b + 1) * n].copy_from_slice(&src[..n]);
                valid[i * n_beta + b] = src[n] > 0.5;
            }
        }
        sheets.push(PreimageSheet {
            thetas,
            valid,
            closed: branch.closed,
        });
    }
    Ok(sheets)
}

/// Options of the acceptability test.
#[derive(Debug, Clone, Copy)]
pub struct AcceptOptions {
    /// |det J_ROD| below this counts as an internal singularity.
    pub singular_det: f64,
    /// Largest joint-space jump of one continuation step before it counts as losing the path.
    pub max_jump: f64,
    /// Halvings of a path step tried before giving up.
    pub max_halvings: usize,
    pub qlim: bool,
    /// Follow every cell's ROD to the end instead of reusing the next row's fates.
    pub exact: bool,
    pub newton: NewtonOptions,
}

impl Default for AcceptOptions {
    fn default() -> Self {
        Self {
            singular_det: 1e-6,
            max_jump: 0.25,
            max_halvings: 6,
            qlim: false,
            exact: false,
            newton: NewtonOptions {
                tol: 1e-9,
                ..NewtonOptions::default()
            },
        }
    }
}

/// Follows the path from sample `start` to the end with joint `frozen` held, by continuation of
/// the square ROD. Returns `None` when it reaches α = 1, or `Some(l)`: the path sample it could
/// not reach (an internal singularity — `det J_ROD` vanishing or changing sign — a lost path,
/// or a joint limit).
pub fn follow_rod(
    robot: &Robot,
    rows: &TaskRows,
    targets: &[IsometryMatrix3<f64>],
    start: usize,
    q0: &[f64],
    frozen: usize,
    opts: &AcceptOptions,
    solver: &mut TaskSolver,
    q: &mut [f64],
    dq: &mut [f64],
) -> Option<usize> {
    follow_rod_until(
        robot,
        rows,
        targets,
        start,
        targets.len() - 1,
        q0,
        frozen,
        opts,
        solver,
        q,
        dq,
    )
}

/// [`follow_rod`] up to path sample `end` only, leaving the posture reached there in `q`.
pub fn follow_rod_until(
    robot: &Robot,
    rows: &TaskRows,
    targets: &[IsometryMatrix3<f64>],
    start: usize,
    end: usize,
    q0: &[f64],
    frozen: usize,
    opts: &AcceptOptions,
    solver: &mut TaskSolver,
    q: &mut [f64],
    dq: &mut [f64],
) -> Option<usize> {
    q.copy_from_slice(q0);
    solver.error(robot, q, rows, &targets[start]);
    let det0 = solver.rod_det(robot, rows, frozen);
    if det0.abs() < opts.singular_det {
        return Some(start);
    }
    let n = q.len();
    let mut cand = q.to_vec();
    // secant predictor: the last accepted step, scaled to the next one
    let mut velocity = vec![0.0; n];
    let mut have_velocity = false;
    for l in start + 1..=end {
        // Sub-steps from sample l−1 to l, halved while Newton fails.
        let mut s: f64 = 0.0;
        let mut h: f64 = 1.0;
        let mut halvings = 0;
        while s < 1.0 {
            let next = (s + h).min(1.0);
            let target = interpolate_pose(&targets[l - 1], &targets[l], next);
            let span = next - s;
            for c in 0..n {
                cand[c] = q[c]
                    + if have_velocity {
                        velocity[c] * span
                    } else {
                        0.0
                    };
            }
            let converged = solver.project(
                robot,
                &mut cand,
                rows,
                &target,
                Some(frozen),
                &opts.newton,
                dq,
            );
            let jump = wrapped_distance(robot, &cand, q);
            let ok = converged
                && jump <= opts.max_jump
                && (!opts.qlim || within_limits(robot, &cand))
                && {
                    let det = solver.rod_det(robot, rows, frozen);
                    det.abs() >= opts.singular_det && det.signum() == det0.signum()
                };
            if ok {
                for c in 0..n {
                    velocity[c] = (cand[c] - q[c]) / span;
                }
                have_velocity = true;
                q.copy_from_slice(&cand);
                s = next;
                h = (h * 2.0).min(1.0);
            } else {
                halvings += 1;
                if halvings > opts.max_halvings {
                    return Some(l);
                }
                h *= 0.5;
                have_velocity = false;
            }
        }
    }
    None
}

/// Acceptability of every cell of a preimage sheet for a failure of joint `frozen`:
/// `-1` reaches the end of the path, `-2` invalid cell, `l ≥ 0` the α sample where the ROD gets
/// blocked. Also the ROD determinant at every cell (its zero set is the internally singular
/// locus). Both `n_alpha × n_beta`.
///
/// Rows are swept backwards from the end of the path. A cell's ROD is continued one path sample,
/// to a posture on the next row's preimage; when that posture lies between two neighbouring cells
/// of the next row that share one fate and the sign of `det J_ROD`, it shares that fate too (the
/// continuation is deterministic and the fate is constant between them; for two blocked
/// neighbours the blocking sample of the nearer one is taken). Otherwise — near the boundary of
/// the acceptable set, or when `opts.exact` — the ROD is followed to the end.
pub fn acceptability(
    robot: &Robot,
    rows: &TaskRows,
    targets: &[IsometryMatrix3<f64>],
    sheet: &PreimageSheet,
    n_beta: usize,
    frozen: usize,
    opts: &AcceptOptions,
) -> Result<(Vec<i64>, Vec<f64>)> {
    check_one_redundancy(robot, rows)?;
    if frozen >= robot.n() {
        return Err(FaultkinError::invalid(format!(
            "failed joint index {frozen} is out of range for a robot with {} joints",
            robot.n()
        )));
    }
    let n = robot.n();
    let n_alpha = targets.len();
    let cells = n_alpha * n_beta;
    if sheet.thetas.len() != cells * n || sheet.valid.len() != cells {
        return Err(FaultkinError::dimension(
            "preimage sheet",
            format!("{cells} cells"),
            format!("{} cells", sheet.valid.len()),
        ));
    }
    let theta = |i: usize, b: usize| &sheet.thetas[(i * n_beta + b) * n..(i * n_beta + b + 1) * n];
    let mut codes = vec![-2_i64; cells];
    let mut dets = vec![0.0_f64; cells];
    let mut row_out = vec![0.0_f64; n_beta * 2];
    for i in (0..n_alpha).rev() {
        let next_codes = if i + 1 < n_alpha {
            Some(&codes[(i + 1) * n_beta..(i + 2) * n_beta])
        } else {
            None
        };
        let next_dets = if i + 1 < n_alpha {
            Some(&dets[(i + 1) * n_beta..(i + 2) * n_beta])
        } else {
            None
        };
        for_each_row(
            n_beta,
            2,
            &mut row_out,
            || (TaskSolver::new(robot, rows), vec![0.0; n], vec![0.0; n]),
            |(solver, q, dq), b, out| {
                let q0 = theta(i, b);
                solver.error(robot, q0, rows, &targets[i]);
                let det0 = solver.rod_det(robot, rows, frozen);
                out[1] = det0;
                if !sheet.valid[i * n_beta + b] {
                    out[0] = -2.0;
                    return Ok(());
                }
                let full = |solver: &mut TaskSolver, q: &mut [f64], dq: &mut [f64]| {
                    follow_rod(robot, rows, targets, i, q0, frozen, opts, solver, q, dq)
                        .map_or(-1.0, |l| l as f64)
                };
                let (Some(nc), Some(nd)) = (next_codes, next_dets) else {
                    out[0] = if det0.abs() < opts.singular_det {
                        i as f64
                    } else {
                        -1.0
                    };
                    return Ok(());
                };
                if opts.exact {
                    out[0] = full(solver, q, dq);
                    return Ok(());
                }
                if let Some(l) = follow_rod_until(
                    robot,
                    rows,
                    targets,
                    i,
                    i + 1,
                    q0,
                    frozen,
                    opts,
                    solver,
                    q,
                    dq,
                ) {
                    out[0] = l as f64;
                    return Ok(());
                }
                // Both neighbours reach the end, or both are blocked (then at about the same
                // sample: the nearer neighbour's is taken).
                let same_fate = |x: i64, y: i64| (x == -1) == (y == -1) && x != -2 && y != -2;
                out[0] = match bracket(robot, sheet, n_beta, i + 1, b, q) {
                    Some((b1, b2))
                        if same_fate(nc[b1], nc[b2])
                            && nd[b1].signum() == det0.signum()
                            && nd[b2].signum() == det0.signum() =>
                    {
                        nc[b1] as f64
                    }
                    _ => full(solver, q, dq),
                };
                Ok(())
            },
        )?;
        for b in 0..n_beta {
            codes[i * n_beta + b] = row_out[2 * b] as i64;
            dets[i * n_beta + b] = row_out[2 * b + 1];
        }
    }
    Ok((codes, dets))
}

/// The two neighbouring cells of row `i` between which the posture `q` lies: the nearest cell
/// within a window around `b` and the nearer of its two neighbours; `None` when `q` is farther
/// from the row than its cells are from each other (not bracketed).
fn bracket(
    robot: &Robot,
    sheet: &PreimageSheet,
    n_beta: usize,
    i: usize,
    b: usize,
    q: &[f64],
) -> Option<(usize, usize)> {
    const WINDOW: isize = 6;
    let n = robot.n();
    let at = |c: usize| &sheet.thetas[(i * n_beta + c) * n..(i * n_beta + c + 1) * n];
    let wrap = |c: isize| -> Option<usize> {
        if sheet.closed {
            Some(c.rem_euclid(n_beta as isize) as usize)
        } else if c >= 0 && (c as usize) < n_beta {
            Some(c as usize)
        } else {
            None
        }
    };
    let (mut best, mut best_d) = (None, f64::INFINITY);
    for off in -WINDOW..=WINDOW {
        if let Some(c) = wrap(b as isize + off) {
            let d = wrapped_distance(robot, at(c), q);
            if d < best_d {
                best_d = d;
                best = Some(c);
            }
        }
    }
    let b1 = best?;
    let neighbours = [wrap(b1 as isize - 1), wrap(b1 as isize + 1)];
    let (b2, d2) = neighbours
        .iter()
        .flatten()
        .map(|&c| (c, wrapped_distance(robot, at(c), q)))
        .min_by(|x, y| x.1.total_cmp(&y.1))?;
    let spacing = wrapped_distance(robot, at(b1), at(b2));
    if best_d > spacing
        || d2 > 2.0 * spacing
        || !sheet.valid[i * n_beta + b1]
        || !sheet.valid[i * n_beta + b2]
    {
        return None;
    }
    Some((b1, b2))
}

/// A target pose from a position (identity orientation).
pub fn position_target(p: Vector3<f64>) -> IsometryMatrix3<f64> {
    IsometryMatrix3::from_parts(Translation3::from(p), nalgebra::Rotation3::identity())
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, Rotation3, Unit};

    #[test]
    fn solve_in_place_matches_a_known_system() {
        // a = [[2, 1, 0], [1, 3, 1], [0, 1, 4]], x = [1, -2, 3]
        let mut a = vec![2.0, 1.0, 0.0, 1.0, 3.0, 1.0, 0.0, 1.0, 4.0];
        let mut b = vec![0.0, -2.0, 10.0];
        let det = solve_in_place(&mut a, 3, &mut b).expect("regular");
        assert!((det - 18.0).abs() < 1e-12);
        for (x, want) in b.iter().zip([1.0, -2.0, 3.0]) {
            assert!((x - want).abs() < 1e-12);
        }
        let mut singular = vec![1.0, 2.0, 2.0, 4.0];
        let mut rhs = vec![1.0, 1.0];
        assert!(solve_in_place(&mut singular, 2, &mut rhs).is_none());
    }

    #[test]
    fn rotation_log_is_accurate_for_small_and_large_angles() {
        let axis = Unit::new_normalize(Vector3::new(0.3, -0.5, 0.8));
        for angle in [1e-12, 1e-9, 1e-6, 0.3, 2.0, std::f64::consts::PI - 1e-9] {
            let r = Rotation3::from_axis_angle(&axis, angle);
            let v = rotation_log(&r);
            let want = axis.into_inner() * angle;
            assert!(
                (v - want).norm() <= 1e-9 * angle.max(1e-3),
                "angle {angle}: {v:?} vs {want:?}"
            );
        }
        assert_eq!(
            rotation_log(&Rotation3::from_matrix_unchecked(Matrix3::identity())),
            Vector3::zeros()
        );
    }
}
