//! Batched entry points: `qs` holds `rows` configurations of n joint values each, row-major.
//! Outputs are row-major too (numpy's layout): a transform is 16 values, a Jacobian 6 × n, a
//! gradient n × n with `[i][j] = ∂(·)_i/∂q_j`.

use nalgebra::{IsometryMatrix3, Vector3};

use crate::alloc;
use crate::batch::{for_each_row, for_each_row2};
use crate::error::{first_non_finite, FaultkinError, Result};
use crate::failure::{FailureMode, OutboardComs};
use crate::kinematics::Kinematics;
use crate::measure::{self, check_objects, Evaluator, Phi};
use crate::moments::Moments;
use crate::robot::Robot;
use crate::simd;

/// Checks `qs` as `rows` finite configurations of the robot, naming a bad entry by its row.
pub fn check_batch(robot: &Robot, qs: &[f64], rows: usize) -> Result<()> {
    check_batch_rows(robot, qs, rows, 0)
}

/// [`check_batch`] of the rows `first..first + rows` of a larger batch, whose row numbers name
/// a bad entry: for callers that check a batch a slice at a time, as they copy it.
pub fn check_batch_rows(robot: &Robot, qs: &[f64], rows: usize, first: usize) -> Result<()> {
    if qs.len() != rows * robot.n() {
        return Err(FaultkinError::dimension(
            "q",
            format!("({rows}, {}) values", robot.n()),
            format!("{} values", qs.len()),
        ));
    }
    // Named here with its row, which the per-row check inside a batch cannot know.
    if let Some(p) = first_non_finite(qs) {
        let n = robot.n();
        let what = if rows == 1 && first == 0 {
            format!("q[{p}]")
        } else {
            format!("q[{}, {}]", first + p / n, p % n)
        };
        return Err(FaultkinError::NotFinite { what, value: qs[p] });
    }
    Ok(())
}

/// Checks that a failure mode carries 1 row (broadcast) or one row per configuration.
pub fn check_failure_rows(failure: &FailureMode, rows: usize) -> Result<()> {
    let r = failure.rows();
    if r != 1 && r != rows {
        return Err(FaultkinError::dimension(
            "given joint errors",
            format!("1 or {rows} rows (one per configuration)"),
            format!("{r} rows"),
        ));
    }
    Ok(())
}

/// The checks of a batch under a failure mode: finite configurations, a valid mode and one
/// row of given errors per configuration (or one for all).
fn check_batch_and_mode(
    robot: &Robot,
    qs: &[f64],
    rows: usize,
    failure: &FailureMode,
) -> Result<()> {
    check_batch(robot, qs, rows)?;
    failure.validate(robot)?;
    check_failure_rows(failure, rows)
}

/// The checks of a measures batch but its configurations: one object entry per link, a valid
/// failure mode with one row of given errors per configuration (or one for all).
pub(crate) fn check_model(
    robot: &Robot,
    failure: &FailureMode,
    objects: &[Moments],
    rows: usize,
) -> Result<()> {
    check_objects(robot, objects)?;
    failure.validate(robot)?;
    check_failure_rows(failure, rows)
}

/// Writes a transform as a row-major 4 × 4 homogeneous matrix.
pub fn write_transform(t: &IsometryMatrix3<f64>, out: &mut [f64]) {
    let m = t.to_homogeneous();
    for r in 0..4 {
        for c in 0..4 {
            out[4 * r + c] = m[(r, c)];
        }
    }
}

fn row(qs: &[f64], n: usize, r: usize) -> &[f64] {
    &qs[r * n..(r + 1) * n]
}

/// Base-to-tool transforms, `rows × 16`.
pub fn fkine(robot: &Robot, qs: &[f64], rows: usize) -> Result<Vec<f64>> {
    check_batch(robot, qs, rows)?;
    let n = robot.n();
    let mut out = alloc::zeros("poses", &[rows, 16])?;
    for_each_row(
        rows,
        16,
        &mut out,
        || Kinematics::scratch(robot),
        |kin, r, o| {
            kin.update(robot, row(qs, n, r))?;
            write_transform(&kin.tip, o);
            Ok(())
        },
    )?;
    Ok(out)
}

/// All link frames 0..n, `rows × (n+1) × 16`.
pub fn frames(robot: &Robot, qs: &[f64], rows: usize) -> Result<Vec<f64>> {
    check_batch(robot, qs, rows)?;
    let n = robot.n();
    let width = (n + 1) * 16;
    let mut out = alloc::zeros("frames", &[rows, width])?;
    for_each_row(
        rows,
        width,
        &mut out,
        || Kinematics::scratch(robot),
        |kin, r, o| {
            kin.update(robot, row(qs, n, r))?;
            for (k, f) in kin.frames.iter().enumerate() {
                write_transform(f, &mut o[16 * k..16 * (k + 1)]);
            }
            Ok(())
        },
    )?;
    Ok(out)
}

/// Geometric Jacobians of the tool point, `rows × 6 × n`, rows `[v; ω]` in the world frame.
pub fn jacob0(robot: &Robot, qs: &[f64], rows: usize) -> Result<Vec<f64>> {
    check_batch(robot, qs, rows)?;
    let n = robot.n();
    let mut out = alloc::zeros("Jacobians", &[rows, 6, n])?;
    for_each_row(
        rows,
        6 * n,
        &mut out,
        || (Kinematics::scratch(robot), vec![0.0; 6 * n]),
        |(kin, colmajor), r, o| {
            kin.update(robot, row(qs, n, r))?;
            kin.jacob0_into(robot, colmajor);
            for c in 0..n {
                for rr in 0..6 {
                    o[rr * n + c] = colmajor[6 * c + rr];
                }
            }
            Ok(())
        },
    )?;
    Ok(out)
}

/// Joint errors `q̃_i(q)` of a failure mode, `rows × n`.
pub fn errors(robot: &Robot, qs: &[f64], rows: usize, failure: &FailureMode) -> Result<Vec<f64>> {
    check_batch_and_mode(robot, qs, rows, failure)?;
    let n = robot.n();
    let mut out = alloc::zeros("joint errors", &[rows, n])?;
    for_each_row(
        rows,
        n,
        &mut out,
        || (Kinematics::scratch(robot), OutboardComs::scratch(robot)),
        |(kin, coms), r, o| {
            let q = row(qs, n, r);
            kin.update(robot, q)?;
            failure.errors_into(robot, kin, q, r, coms, o)
        },
    )?;
    Ok(out)
}

/// Jacobians of the joint errors, `rows × n × n`, `[i][j] = ∂q̃_i/∂q_j`.
pub fn error_jacobian(
    robot: &Robot,
    qs: &[f64],
    rows: usize,
    failure: &FailureMode,
) -> Result<Vec<f64>> {
    check_batch_and_mode(robot, qs, rows, failure)?;
    let n = robot.n();
    let mut out = alloc::zeros("error Jacobians", &[rows, n, n])?;
    for_each_row(
        rows,
        n * n,
        &mut out,
        || Evaluator::new(robot),
        |ev, r, o| {
            ev.update_error_jacobian(robot, row(qs, n, r), failure, r)?;
            o.copy_from_slice(&ev.error_jacobian);
            Ok(())
        },
    )?;
    Ok(out)
}

/// ô_i for all joints (EM eq. 22), `rows × n`: batches on the SIMD kernel, a single
/// configuration on the scalar path with a per-thread workspace (`simd::measures`).
pub fn measures(
    robot: &Robot,
    qs: &[f64],
    rows: usize,
    failure: &FailureMode,
    objects: &[Moments],
    phi: Phi,
) -> Result<Vec<f64>> {
    let values = simd::measures(robot, qs, rows, failure, objects, phi)?;
    check_overflow("measures", &values)?;
    Ok(values)
}

/// Finite inputs can still overflow (EM eq. 22 squares lengths and weights: a link offset of
/// 1e155 gives NaN); an infinite or NaN measure is refused rather than returned.
pub fn check_overflow(what: &str, values: &[f64]) -> Result<()> {
    match first_non_finite(values) {
        None => Ok(()),
        Some(i) => Err(FaultkinError::NotFinite {
            what: format!("{what}[{i}] (an overflow: rescale the robot or the weights)"),
            value: values[i],
        }),
    }
}

/// [`check_overflow`] of measures and their gradients (empty when not asked for).
pub fn check_overflows(values: &[f64], grads: &[f64]) -> Result<()> {
    check_overflow("measures", values)?;
    check_overflow("measure gradients", grads)
}

/// [`measures`] on the scalar reference path (`Evaluator`), one configuration at a time.
pub fn measures_scalar(
    robot: &Robot,
    qs: &[f64],
    rows: usize,
    failure: &FailureMode,
    objects: &[Moments],
    phi: Phi,
) -> Result<Vec<f64>> {
    Ok(scalar(robot, qs, rows, failure, objects, phi, false)?.0)
}

/// ô and, with `gradient`, ∇ô (else an empty vector) on the scalar reference path.
fn scalar(
    robot: &Robot,
    qs: &[f64],
    rows: usize,
    failure: &FailureMode,
    objects: &[Moments],
    phi: Phi,
    gradient: bool,
) -> Result<(Vec<f64>, Vec<f64>)> {
    check_batch(robot, qs, rows)?;
    check_model(robot, failure, objects, rows)?;
    let n = robot.n();
    let mut values = vec![0.0; rows * n];
    let mut grads = vec![0.0; if gradient { rows * n * n } else { 0 }];
    let step = |ev: &mut Evaluator, r, v: &mut [f64], g: Option<&mut [f64]>| {
        ev.evaluate_row(robot, row(qs, n, r), failure, r, (objects, phi), v, g)
    };
    let widths = (n, n * n);
    let new = || Evaluator::new(robot);
    if gradient {
        let (v, g) = ((widths.0, &mut values[..]), (widths.1, &mut grads[..]));
        for_each_row2(rows, v, g, new, |ev, r, v, g| step(ev, r, v, Some(g)))?;
    } else {
        for_each_row(rows, n, &mut values, new, |ev, r, v| step(ev, r, v, None))?;
    }
    check_overflows(&values, &grads)?;
    Ok((values, grads))
}

/// ô (`rows × n`) and its gradients (`rows × n × n`, `[i][j] = ∂ô_i/∂q_j`), on the SIMD
/// kernel (as [`measures`]).
pub fn measures_gradient(
    robot: &Robot,
    qs: &[f64],
    rows: usize,
    failure: &FailureMode,
    objects: &[Moments],
    phi: Phi,
) -> Result<(Vec<f64>, Vec<f64>)> {
    let (values, grads) = simd::measures_gradient(robot, qs, rows, failure, objects, phi)?;
    check_overflows(&values, &grads)?;
    Ok((values, grads))
}

/// [`measures_gradient`] on the scalar reference path (`Evaluator`).
pub fn measures_gradient_scalar(
    robot: &Robot,
    qs: &[f64],
    rows: usize,
    failure: &FailureMode,
    objects: &[Moments],
    phi: Phi,
) -> Result<(Vec<f64>, Vec<f64>)> {
    scalar(robot, qs, rows, failure, objects, phi, true)
}

/// `rows` rows of `width` values about joint `i` and link `k` (both checked), row `r` written by
/// `f(evaluator, r, out)` on a per-thread evaluator: the batches of the object measures and
/// point errors.
fn joint_link_rows<F>(
    robot: &Robot,
    (qs, rows): (&[f64], usize),
    failure: &FailureMode,
    (i, k): (usize, usize),
    width: usize,
    f: F,
) -> Result<Vec<f64>>
where
    F: Fn(&mut Evaluator, usize, &mut [f64]) -> Result<()> + Sync + Send,
{
    check_batch_and_mode(robot, qs, rows, failure)?;
    measure::check_joint(robot, "joint", i)?;
    measure::check_joint(robot, "link", k)?;
    let mut out = alloc::zeros("results", &[rows, width])?;
    for_each_row(rows, width, &mut out, || Evaluator::new(robot), f)?;
    Ok(out)
}

/// o_i (EM eq. 6) of one object on link `k` for joint `i`, `rows` values.
pub fn object_measure(
    robot: &Robot,
    qs: &[f64],
    rows: usize,
    i: usize,
    k: usize,
    obj: &Moments,
    failure: &FailureMode,
    phi: Phi,
) -> Result<Vec<f64>> {
    let n = robot.n();
    joint_link_rows(robot, (qs, rows), failure, (i, k), 1, |ev, r, o| {
        ev.update_errors(robot, row(qs, n, r), failure, r)?;
        o[0] = measure::object_measure(robot, &ev.kin, i, k, obj, ev.errors[i], phi)?;
        Ok(())
    })
}

/// ∂o_i/∂q_j for all j (EM eqs. 16–21), `rows × n`.
pub fn object_measure_gradient(
    robot: &Robot,
    qs: &[f64],
    rows: usize,
    i: usize,
    k: usize,
    obj: &Moments,
    failure: &FailureMode,
    phi: Phi,
) -> Result<Vec<f64>> {
    let n = robot.n();
    joint_link_rows(robot, (qs, rows), failure, (i, k), n, |ev, r, o| {
        ev.update_error_jacobian(robot, row(qs, n, r), failure, r)?;
        let err_grad = &ev.error_jacobian[i * n..(i + 1) * n];
        let e = ev.errors[i];
        measure::object_measure_gradient(robot, &ev.kin, i, k, obj, e, err_grad, phi, o)
    })
}

/// e_i of EM eq. (1) for the point `r` in the frame of link `k`, `rows` values.
pub fn point_error(
    robot: &Robot,
    qs: &[f64],
    rows: usize,
    i: usize,
    k: usize,
    r: &Vector3<f64>,
    failure: &FailureMode,
    phi: Phi,
) -> Result<Vec<f64>> {
    let n = robot.n();
    joint_link_rows(robot, (qs, rows), failure, (i, k), 1, |ev, row_i, o| {
        ev.update_errors(robot, row(qs, n, row_i), failure, row_i)?;
        o[0] = measure::point_error(robot, &ev.kin, i, k, r, ev.errors[i], phi)?;
        Ok(())
    })
}
