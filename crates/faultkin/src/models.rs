//! Built-in robots of the papers.

// The tables are kept exactly as printed (1.5708 for π/2, 3.1410 and 6.28 for limits): the
// reproductions are of those robots, not of rounded-up ones.
#![allow(clippy::approx_constant)]

use std::f64::consts::FRAC_PI_2;

use nalgebra::{Matrix3, Vector3};

use crate::error::Result;
use crate::robot::{DhConvention, DhRow, Inertial, JointType, Robot};

fn dh(a: f64, d: f64, alpha: f64) -> DhRow {
    DhRow {
        a,
        d,
        alpha,
        theta: 0.0,
    }
}

fn all_revolute(n: usize) -> Vec<JointType> {
    vec![JointType::Revolute; n]
}

/// The Robotics Research Corporation K-1207i of EM section V: DH parameters of Table I (Paul's
/// convention), software joint limits of Table II (printed there upper-then-lower), link masses
/// and centres of mass of Table III (point masses: the paper gives no inertia tensors).
pub fn rrc_k1207i() -> Result<Robot> {
    let rows = [
        dh(-0.1016, 0.0, -1.5708),
        dh(0.1016, 0.0, 1.5708),
        dh(-0.0857, 0.5461, -1.5708),
        dh(0.0857, 0.0, 1.5708),
        dh(-0.0591, 0.5461, -1.5708),
        dh(0.0591, 0.0, 1.5708),
        dh(0.0, 0.1778, 0.0),
    ];
    let lower = [
        -3.1410, -3.0510, -6.2800, -3.0510, -6.2800, -2.9670, -6.2800,
    ];
    let upper = [3.1410, -0.0543, 0.0000, 0.0000, 6.2800, 0.6100, 6.2800];
    let masses = [19.051, 9.299, 11.113, 5.897, 4.536, 2.381, 0.325];
    let com_z = [-0.0030, 0.3239, 0.0064, 0.3200, 0.0127, 0.1219, -0.0200];
    let inertials: Vec<Inertial> = masses
        .iter()
        .zip(com_z)
        .map(|(&mass, cz)| Inertial {
            mass,
            com: Vector3::new(0.0, 0.0, cz),
            inertia: Matrix3::zeros(),
        })
        .collect();
    Robot::from_dh(
        "RRC K-1207i",
        &rows,
        &all_revolute(7),
        DhConvention::Standard,
    )?
    .with_limits(&lower, &upper)?
    .with_inertials(&inertials)
}

/// PK Table 1: the 5-DOF first-order fault-tolerant positional template (all revolute).
pub fn paredis_5dof(a: f64, b: f64) -> Result<Robot> {
    let rows = [
        dh(1.0, 0.0, FRAC_PI_2),
        dh(1.0, a, 0.0),
        dh(1.0, -a, FRAC_PI_2),
        dh(1.0, b, 0.0),
        dh(1.0, -b, 0.0),
    ];
    Robot::from_dh(
        "Paredis-Khosla 5-DOF",
        &rows,
        &all_revolute(5),
        DhConvention::Standard,
    )
}

/// PK Table 2: the 5-DOF template with a zero-length 3-roll wrist (8-DOF, all revolute).
pub fn paredis_8dof(a: f64, b: f64) -> Result<Robot> {
    let rows = [
        dh(1.0, 0.0, FRAC_PI_2),
        dh(1.0, a, 0.0),
        dh(1.0, -a, FRAC_PI_2),
        dh(1.0, b, 0.0),
        dh(0.0, -b, FRAC_PI_2),
        dh(0.0, 1.0, FRAC_PI_2),
        dh(0.0, 0.0, FRAC_PI_2),
        dh(0.0, 0.0, 0.0),
    ];
    Robot::from_dh(
        "Paredis-Khosla 8-DOF",
        &rows,
        &all_revolute(8),
        DhConvention::Standard,
    )
}

/// Planar revolute chain with the given link lengths, every axis along the base z.
pub fn planar(lengths: &[f64]) -> Result<Robot> {
    let rows: Vec<DhRow> = lengths.iter().map(|&l| dh(l, 0.0, 0.0)).collect();
    Robot::from_dh(
        format!("planar {}R", lengths.len()),
        &rows,
        &all_revolute(lengths.len()),
        DhConvention::Standard,
    )
}
