//! Inverse kinematics by damped least squares (Levenberg–Marquardt) with joint limits, locked
//! joints and seeded random restarts; batched over targets.
//!
//! The task error of a configuration is `e = [p* − p; log(R* Rᵀ)]` in the world frame (the
//! rotation part as a rotation vector), restricted to the task's rows; near a solution
//! `e(q + Δq) ≈ e(q) − J Δq` with `J` the geometric Jacobian `[v; ω]` of [`Kinematics::jacob0`].
//! A step is `Δq = Jᵀ (J Jᵀ + λ² 1)⁻¹ e` over the free joints; λ shrinks after a step that
//! lowers ‖e‖ and grows after one that does not, so the method is Gauss–Newton (quadratic) near
//! a regular solution and gradient descent far from one.

use nalgebra::{IsometryMatrix3, Matrix6, Matrix6xX, Vector6};

use crate::batch::for_each_row;
use crate::error::{check_finite, FaultkinError, Result};
use crate::kinematics::{rotation_log, Kinematics};
use crate::robot::{JointType, Robot};

/// The rows of the tip twist `[vx, vy, vz, ωx, ωy, ωz]` (world frame) a task constrains.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Task {
    pub rows: [bool; 6],
}

impl Task {
    /// Position and orientation of the tool frame (6 rows).
    pub const POSE: Task = Task { rows: [true; 6] };
    /// Position of the tool point only (3 rows).
    pub const POSITION: Task = Task {
        rows: [true, true, true, false, false, false],
    };

    /// A task from row indices into `[vx, vy, vz, ωx, ωy, ωz]` (each 0..5, no repeats). Subsets
    /// of the position rows are exact; a strict subset of the orientation rows constrains those
    /// components of the rotation-vector error `log(R* Rᵀ)`, which the Jacobian's ω rows match
    /// only to first order in the free rotation.
    pub fn from_rows(rows: &[usize]) -> Result<Self> {
        let mut mask = [false; 6];
        for &r in rows {
            if r >= 6 {
                return Err(FaultkinError::invalid(format!(
                    "task row {r} is out of range: rows index [vx, vy, vz, wx, wy, wz] (0..5)"
                )));
            }
            if mask[r] {
                return Err(FaultkinError::invalid(format!(
                    "task row {r} is given twice"
                )));
            }
            mask[r] = true;
        }
        if rows.is_empty() {
            return Err(FaultkinError::invalid("a task needs at least one row"));
        }
        Ok(Task { rows: mask })
    }

    /// Parses `"pose"` or `"position"`.
    pub fn parse(name: &str) -> Result<Self> {
        match name {
            "pose" => Ok(Self::POSE),
            "position" => Ok(Self::POSITION),
            other => Err(FaultkinError::invalid(format!(
                "task must be \"pose\", \"position\" or a list of rows of [vx, vy, vz, wx, wy, wz], got {other:?}"
            ))),
        }
    }

    /// Number of constrained rows.
    pub fn dim(&self) -> usize {
        self.rows.iter().filter(|&&r| r).count()
    }

    /// Indices of the constrained rows.
    pub fn row_indices(&self) -> Vec<usize> {
        (0..6).filter(|&r| self.rows[r]).collect()
    }

    /// Task error `[p* − p; log(R* Rᵀ)]`, zero outside the task's rows.
    pub fn error(&self, target: &IsometryMatrix3<f64>, tip: &IsometryMatrix3<f64>) -> Vector6<f64> {
        let dp = target.translation.vector - tip.translation.vector;
        let dr = rotation_log(&(target.rotation * tip.rotation.inverse()));
        let mut e = Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z);
        for r in 0..6 {
            if !self.rows[r] {
                e[r] = 0.0;
            }
        }
        e
    }

    /// The geometric Jacobian with the rows outside the task zeroed, into `j` (6 × n).
    pub fn jacobian(&self, robot: &Robot, kin: &Kinematics, j: &mut Matrix6xX<f64>) {
        kin.jacob0_into(robot, j.as_mut_slice());
        for r in 0..6 {
            if !self.rows[r] {
                j.row_mut(r).fill(0.0);
            }
        }
    }
}

/// Why an IK solve stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IkReason {
    /// ‖e‖ ≤ tol.
    Converged,
    /// Every attempt used its iterations without meeting tol.
    MaxIterations,
    /// Every attempt stopped at a point where no step lowers ‖e‖ (a local minimum of ‖e‖: the
    /// target is out of reach from there, or out of reach within the joint limits).
    Stalled,
}

impl IkReason {
    pub fn name(self) -> &'static str {
        match self {
            IkReason::Converged => "converged",
            IkReason::MaxIterations => "max_iterations",
            IkReason::Stalled => "stalled",
        }
    }

    fn code(self) -> f64 {
        match self {
            IkReason::Converged => 0.0,
            IkReason::MaxIterations => 1.0,
            IkReason::Stalled => 2.0,
        }
    }

    fn from_code(c: f64) -> Self {
        match c as i64 {
            0 => IkReason::Converged,
            1 => IkReason::MaxIterations,
            _ => IkReason::Stalled,
        }
    }
}

/// Options of [`ikine`].
#[derive(Debug, Clone, PartialEq)]
pub struct IkOptions {
    pub task: Task,
    /// Joints held at their initial value (an arm after a locking failure).
    pub locked: Vec<usize>,
    /// Keep every joint inside its limits.
    pub qlim: bool,
    /// Success when ‖e‖ ≤ tol (metres and radians).
    pub tol: f64,
    /// Iterations per attempt.
    pub max_iter: usize,
    /// Random restarts after the first attempt from `q0`.
    pub restarts: usize,
    /// Seed of the restarts (each target draws from its own stream, so results do not depend
    /// on the thread count).
    pub seed: u64,
}

impl Default for IkOptions {
    fn default() -> Self {
        Self {
            task: Task::POSE,
            locked: Vec::new(),
            qlim: true,
            tol: 1e-10,
            max_iter: 200,
            restarts: 10,
            seed: 0,
        }
    }
}

impl IkOptions {
    pub fn validate(&self, robot: &Robot) -> Result<()> {
        for &k in &self.locked {
            if k >= robot.n() {
                return Err(FaultkinError::invalid(format!(
                    "locked joint index {k} is out of range for a robot with {} joints (valid: 0..{})",
                    robot.n(),
                    robot.n() - 1
                )));
            }
        }
        if !(self.tol.is_finite() && self.tol > 0.0) {
            return Err(FaultkinError::invalid(format!(
                "tol must be positive and finite, got {}",
                self.tol
            )));
        }
        if self.max_iter == 0 {
            return Err(FaultkinError::invalid("max_iter must be at least 1"));
        }
        Ok(())
    }
}

/// The result of one IK solve.
#[derive(Debug, Clone, PartialEq)]
pub struct IkSolution {
    pub q: Vec<f64>,
    pub success: bool,
    /// Iterations over all attempts.
    pub iterations: usize,
    /// ‖e‖ at `q`.
    pub residual: f64,
    pub reason: IkReason,
}

/// SplitMix64: a small, fast, seedable generator for restarts and seeds (no dependency).
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// A stream for item `index` of a batch seeded with `seed`.
    pub fn stream(seed: u64, index: u64) -> Self {
        let mut g = Self(seed ^ index.wrapping_mul(0xD1B5_4A32_D192_ED03));
        g.next_u64();
        g
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// The sampling range of joint `k`: its limits when finite, else one turn (revolute) or
/// ±1 m (prismatic).
pub fn sample_range(robot: &Robot, k: usize, qlim: bool) -> (f64, f64) {
    let j = &robot.joints[k];
    let [lo, hi] = j.limits;
    let (dlo, dhi) = match j.kind {
        JointType::Revolute => (-std::f64::consts::PI, std::f64::consts::PI),
        JointType::Prismatic => (-1.0, 1.0),
    };
    if !qlim {
        return (dlo, dhi);
    }
    match (lo.is_finite(), hi.is_finite()) {
        (true, true) => (lo, hi),
        (true, false) => (lo, lo + (dhi - dlo)),
        (false, true) => (hi - (dhi - dlo), hi),
        (false, false) => (dlo, dhi),
    }
}

/// A random configuration, uniform in the sampling ranges of [`sample_range`].
pub fn random_configuration(robot: &Robot, qlim: bool, rng: &mut SplitMix64, out: &mut [f64]) {
    for (k, v) in out.iter_mut().enumerate() {
        let (lo, hi) = sample_range(robot, k, qlim);
        *v = lo + (hi - lo) * rng.uniform();
    }
}

/// Clamps `q` into the joint limits.
pub fn clamp_to_limits(robot: &Robot, q: &mut [f64]) {
    for (v, j) in q.iter_mut().zip(&robot.joints) {
        *v = v.clamp(j.limits[0], j.limits[1]);
    }
}

/// `Δq = Jᵀ (J Jᵀ + λ² 1)⁻¹ e` over the columns of `j` not marked in `frozen` (6 × 6 solve).
pub(crate) fn dls_step(
    j: &Matrix6xX<f64>,
    frozen: &[bool],
    e: &Vector6<f64>,
    lambda: f64,
    out: &mut [f64],
) -> bool {
    let mut a = Matrix6::<f64>::zeros();
    for (c, col) in j.column_iter().enumerate() {
        if !frozen[c] {
            a += col * col.transpose();
        }
    }
    for r in 0..6 {
        a[(r, r)] += lambda * lambda;
    }
    let Some(ch) = a.cholesky() else { return false };
    let y = ch.solve(e);
    for (c, col) in j.column_iter().enumerate() {
        out[c] = if frozen[c] { 0.0 } else { col.dot(&y) };
    }
    out.iter().all(|v| v.is_finite())
}

/// A reusable IK workspace for one robot (one per thread).
pub struct IkSolver<'a> {
    robot: &'a Robot,
    opts: &'a IkOptions,
    kin: Kinematics,
    j: Matrix6xX<f64>,
    locked: Vec<bool>,
    frozen: Vec<bool>,
    dq: Vec<f64>,
    trial: Vec<f64>,
}

impl<'a> IkSolver<'a> {
    /// A workspace; `opts` must have been validated against `robot`.
    pub fn new(robot: &'a Robot, opts: &'a IkOptions) -> Self {
        let n = robot.n();
        let mut locked = vec![false; n];
        for &k in &opts.locked {
            locked[k] = true;
        }
        Self {
            robot,
            opts,
            kin: Kinematics::workspace(robot),
            j: Matrix6xX::zeros(n),
            locked,
            frozen: vec![false; n],
            dq: vec![0.0; n],
            trial: vec![0.0; n],
        }
    }

    fn residual_at(&mut self, target: &IsometryMatrix3<f64>, q: &[f64]) -> (f64, Vector6<f64>) {
        self.kin.update_unchecked(self.robot, q);
        let e = self.opts.task.error(target, &self.kin.tip);
        (e.norm(), e)
    }

    /// One attempt from `q` (modified in place): `(iterations, residual, reason)`.
    fn descend(&mut self, target: &IsometryMatrix3<f64>, q: &mut [f64]) -> (usize, f64, IkReason) {
        let n = self.robot.n();
        let (mut r, mut e) = self.residual_at(target, q);
        let mut lambda = 1e-2;
        let mut slow = 0usize;
        for it in 0..self.opts.max_iter {
            if r <= self.opts.tol {
                return (it, r, IkReason::Converged);
            }
            self.kin.update_unchecked(self.robot, q);
            self.opts.task.jacobian(self.robot, &self.kin, &mut self.j);
            self.frozen.copy_from_slice(&self.locked);
            // Joints at a limit that the step pushes outward are frozen and the step recomputed.
            let mut ok = false;
            for _ in 0..=n {
                ok = dls_step(&self.j, &self.frozen, &e, lambda, &mut self.dq);
                if !ok || !self.opts.qlim {
                    break;
                }
                let mut changed = false;
                for k in 0..n {
                    let [lo, hi] = self.robot.joints[k].limits;
                    if !self.frozen[k]
                        && ((q[k] <= lo && self.dq[k] < 0.0) || (q[k] >= hi && self.dq[k] > 0.0))
                    {
                        self.frozen[k] = true;
                        changed = true;
                    }
                }
                if !changed {
                    break;
                }
            }
            if !ok {
                return (it + 1, r, IkReason::Stalled);
            }
            for k in 0..n {
                self.trial[k] = q[k] + self.dq[k];
            }
            if self.opts.qlim {
                clamp_to_limits(self.robot, &mut self.trial);
            }
            let trial = std::mem::take(&mut self.trial);
            let (r_new, e_new) = self.residual_at(target, &trial);
            self.trial = trial;
            if r_new < r {
                slow = if r_new > 0.999 * r { slow + 1 } else { 0 };
                q.copy_from_slice(&self.trial);
                r = r_new;
                e = e_new;
                lambda = (lambda / 3.0).max(1e-9);
                if slow > 30 {
                    return (it + 1, r, IkReason::Stalled);
                }
            } else {
                lambda *= 4.0;
                if lambda > 1e6 {
                    return (it + 1, r, IkReason::Stalled);
                }
            }
        }
        let reason = if r <= self.opts.tol {
            IkReason::Converged
        } else {
            IkReason::MaxIterations
        };
        (self.opts.max_iter, r, reason)
    }

    /// Solves for `target` from `q0` (validated, finite, length n), then from random restarts
    /// drawn from `rng`. Never fails: an unreachable target gives `success = false`.
    pub fn solve(
        &mut self,
        target: &IsometryMatrix3<f64>,
        q0: &[f64],
        rng: &mut SplitMix64,
    ) -> IkSolution {
        let n = self.robot.n();
        let mut q = q0.to_vec();
        if self.opts.qlim {
            clamp_to_limits(self.robot, &mut q);
        }
        let mut best: Option<IkSolution> = None;
        let mut total = 0usize;
        for attempt in 0..=self.opts.restarts {
            if attempt > 0 {
                random_configuration(self.robot, self.opts.qlim, rng, &mut q);
                for k in 0..n {
                    if self.locked[k] {
                        q[k] = if self.opts.qlim {
                            q0[k].clamp(
                                self.robot.joints[k].limits[0],
                                self.robot.joints[k].limits[1],
                            )
                        } else {
                            q0[k]
                        };
                    }
                }
            }
            let (it, r, reason) = self.descend(target, &mut q);
            total += it;
            let better = best.as_ref().map_or(true, |b| r < b.residual);
            if better {
                best = Some(IkSolution {
                    q: q.clone(),
                    success: reason == IkReason::Converged,
                    iterations: 0,
                    residual: r,
                    reason,
                });
            }
            if reason == IkReason::Converged {
                break;
            }
        }
        let mut sol = best.unwrap_or(IkSolution {
            q,
            success: false,
            iterations: 0,
            residual: f64::INFINITY,
            reason: IkReason::MaxIterations,
        });
        sol.iterations = total;
        sol
    }
}

/// Solves IK for every target. `q0s` holds one start (n values, broadcast) or one per target;
/// an empty `q0s` starts every target at the middle of the sampling ranges. Results in input
/// order, deterministic for a given seed whatever the thread count.
pub fn ikine(
    robot: &Robot,
    targets: &[IsometryMatrix3<f64>],
    q0s: &[f64],
    opts: &IkOptions,
) -> Result<Vec<IkSolution>> {
    opts.validate(robot)?;
    let n = robot.n();
    let rows = targets.len();
    let default_q0: Vec<f64> = (0..n)
        .map(|k| {
            let (lo, hi) = sample_range(robot, k, opts.qlim);
            0.5 * (lo + hi)
        })
        .collect();
    let starts: &[f64] = if q0s.is_empty() { &default_q0 } else { q0s };
    if starts.len() != n && starts.len() != rows * n {
        return Err(FaultkinError::dimension(
            "q0",
            format!("({n},) or ({rows}, {n}) values"),
            format!("{} values", starts.len()),
        ));
    }
    check_finite("q0", starts)?;
    let per_row = starts.len() != n;
    let width = n + 4;
    let mut packed = vec![0.0; rows * width];
    for_each_row(
        rows,
        width,
        &mut packed,
        || IkSolver::new(robot, opts),
        |solver, r, out| {
            let q0 = if per_row {
                &starts[r * n..(r + 1) * n]
            } else {
                starts
            };
            let mut rng = SplitMix64::stream(opts.seed, r as u64);
            let sol = solver.solve(&targets[r], q0, &mut rng);
            out[..n].copy_from_slice(&sol.q);
            out[n] = f64::from(u8::from(sol.success));
            out[n + 1] = sol.iterations as f64;
            out[n + 2] = sol.residual;
            out[n + 3] = sol.reason.code();
            Ok(())
        },
    )?;
    Ok(packed
        .chunks(width)
        .map(|c| IkSolution {
            q: c[..n].to_vec(),
            success: c[n] != 0.0,
            iterations: c[n + 1] as usize,
            residual: c[n + 2],
            reason: IkReason::from_code(c[n + 3]),
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models;

    #[test]
    fn reaches_a_reachable_pose_to_tolerance() {
        let robot = models::rrc_k1207i().expect("model");
        let q_true = [0.3, -1.2, -1.0, -1.5, 0.4, -0.8, 0.2];
        let kin = Kinematics::new(&robot, &q_true).expect("kin");
        let opts = IkOptions::default();
        let sols = ikine(&robot, &[kin.tip], &[], &opts).expect("ik");
        assert!(sols[0].success, "{:?}", sols[0]);
        let k2 = Kinematics::new(&robot, &sols[0].q).expect("kin");
        assert!(Task::POSE.error(&kin.tip, &k2.tip).norm() <= 1e-10);
    }

    #[test]
    fn unreachable_target_reports_failure() {
        let robot = models::planar(&[1.0, 1.0]).expect("model");
        let mut t = IsometryMatrix3::identity();
        t.translation.vector.x = 5.0;
        let opts = IkOptions {
            task: Task::POSITION,
            restarts: 2,
            ..IkOptions::default()
        };
        let sols = ikine(&robot, &[t], &[], &opts).expect("ik");
        assert!(!sols[0].success);
        assert!(
            (sols[0].residual - 3.0).abs() < 1e-6,
            "{}",
            sols[0].residual
        );
    }
}
