//! Task coordinates and the task-space Newton solver shared by the preimage, the
//! acceptability test and the controller.

use nalgebra::{IsometryMatrix3, Translation3};

use crate::error::Result;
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
}

/// Joint-space distance with revolute joints compared modulo 2π.
pub(super) fn wrapped_distance(robot: &Robot, a: &[f64], b: &[f64]) -> f64 {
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

pub(super) fn within_limits(robot: &Robot, q: &[f64]) -> bool {
    robot
        .joints
        .iter()
        .zip(q)
        .all(|(j, &v)| v >= j.limits[0] && v <= j.limits[1])
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, Rotation3, Unit, Vector3};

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
