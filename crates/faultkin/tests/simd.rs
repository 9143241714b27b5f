//! The SIMD kernel of the batched measures against the scalar reference (`Evaluator`), row by
//! row: random chains n = 1..12 of mixed revolute and prismatic joints in the generic placement
//! form (random axes, placements before and after the motion), random masses, limits that make
//! free swings clip, objects on some links only, every failure mode, both φ, every instruction
//! set this CPU has, batch sizes that leave a partial last block and batches large enough to
//! run in parallel. Fixed seeds; no timing.

use faultkin::simd::{self, Isa};
use faultkin::{Evaluator, FailureMode, Inertial, Joint, JointType, Moments, Phi, Robot};
use nalgebra::{IsometryMatrix3, Matrix3, Rotation3, Translation3, Unit, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

const PHIS: [Phi; 2] = [Phi::PathLength, Phi::Euclidean];
const ISAS: [Isa; 3] = [Isa::Best, Isa::Avx2Fma, Isa::Portable];

fn vec3(rng: &mut ChaCha8Rng, s: f64) -> Vector3<f64> {
    Vector3::from_fn(|_, _| rng.random_range(-s..s))
}

fn placement(rng: &mut ChaCha8Rng) -> IsometryMatrix3<f64> {
    IsometryMatrix3::from_parts(
        Translation3::from(vec3(rng, 0.5)),
        Rotation3::from_scaled_axis(vec3(rng, PI)),
    )
}

/// A random chain in the generic form. Some joints turn about ±z with identity placements (the
/// DH shape the kernel short-cuts), the others about random axes; prismatic joints have finite
/// limits, and some revolute joints limits a free swing can hit.
fn random_robot(rng: &mut ChaCha8Rng, n: usize) -> Robot {
    let mut joints: Vec<Joint> = (0..n)
        .map(|k| {
            let prismatic = rng.random::<f64>() < 0.3;
            let dh_like = rng.random::<f64>() < 0.4;
            let axis = if dh_like {
                Vector3::z_axis()
            } else if rng.random::<f64>() < 0.1 {
                -Vector3::z_axis()
            } else {
                Unit::new_normalize(vec3(rng, 1.0))
            };
            let limits = if prismatic {
                [-1.5, 1.5]
            } else if rng.random::<f64>() < 0.5 {
                [-rng.random_range(0.1..2.0), rng.random_range(0.1..2.0)]
            } else {
                [f64::NEG_INFINITY, f64::INFINITY]
            };
            Joint {
                name: format!("j{k}"),
                kind: if prismatic {
                    JointType::Prismatic
                } else {
                    JointType::Revolute
                },
                before: if dh_like {
                    IsometryMatrix3::identity()
                } else {
                    placement(rng)
                },
                axis,
                after: placement(rng),
                limits,
                inertial: Inertial {
                    mass: if rng.random::<f64>() < 0.15 {
                        0.0
                    } else {
                        rng.random_range(0.5..3.0)
                    },
                    com: vec3(rng, 0.3),
                    inertia: Matrix3::zeros(),
                },
            }
        })
        .collect();
    let mut rng_base = || placement(rng);
    let (base, tool) = (rng_base(), rng_base());
    // at least one mass, so that free swinging is defined
    joints[n - 1].inertial.mass = 1.0;
    Robot::new("random", joints, base, tool).expect("a valid random robot")
}

/// `robot` rebuilt with its joints and base edited (a robot is immutable once built).
fn edited(robot: &Robot, edit: impl FnOnce(&mut Vec<Joint>, &mut IsometryMatrix3<f64>)) -> Robot {
    let (mut joints, mut base) = (robot.joints().to_vec(), *robot.base());
    edit(&mut joints, &mut base);
    Robot::new(robot.name(), joints, base, *robot.tool()).expect("a valid edited robot")
}

/// A posed box on most links, nothing on the others.
fn random_objects(rng: &mut ChaCha8Rng, n: usize) -> Vec<Moments> {
    (0..n)
        .map(|_| {
            if rng.random::<f64>() < 0.25 {
                return Moments::zero();
            }
            let size = Vector3::from_fn(|_, _| rng.random_range(0.05..0.5));
            Moments::cuboid(size, vec3(rng, 0.3), rng.random_range(0.5..5.0))
                .expect("a valid box")
                .transformed(&placement(rng))
        })
        .collect()
}

fn random_qs(rng: &mut ChaCha8Rng, rows: usize, n: usize) -> Vec<f64> {
    (0..rows * n).map(|_| rng.random_range(-4.0..4.0)).collect()
}

fn failure_modes(rng: &mut ChaCha8Rng, rows: usize, n: usize) -> Vec<FailureMode> {
    let jacobian = (0..rows * n * n)
        .map(|_| rng.random_range(-1.0..1.0))
        .collect();
    vec![
        FailureMode::Given {
            rows,
            errors: random_qs(rng, rows, n),
            jacobian: Some(jacobian),
        },
        FailureMode::Calibration {
            offsets: (0..n).map(|_| rng.random_range(-2.5..2.5)).collect(),
        },
        FailureMode::Locked {
            q_locked: random_qs(rng, 1, n),
        },
        FailureMode::FreeSwinging {
            gravity: vec3(rng, 9.0),
        },
        FailureMode::Given {
            rows,
            errors: random_qs(rng, rows, n),
            jacobian: None,
        },
        FailureMode::Given {
            rows: 1,
            errors: random_qs(rng, 1, n),
            jacobian: None,
        },
    ]
}

/// ô row by row on the scalar reference path.
fn reference(
    robot: &Robot,
    qs: &[f64],
    rows: usize,
    failure: &FailureMode,
    objects: &[Moments],
    phi: Phi,
) -> Vec<f64> {
    let n = robot.n();
    let mut ev = Evaluator::new(robot);
    let mut out = vec![0.0; rows * n];
    for r in 0..rows {
        ev.update_errors(robot, &qs[r * n..(r + 1) * n], failure, r)
            .expect("valid input");
        ev.measures_into(robot, objects, phi, &mut out[r * n..(r + 1) * n]);
    }
    out
}

/// ô and ∇ô row by row on the scalar reference path.
fn reference_gradient(
    robot: &Robot,
    qs: &[f64],
    rows: usize,
    failure: &FailureMode,
    objects: &[Moments],
    phi: Phi,
) -> (Vec<f64>, Vec<f64>) {
    let n = robot.n();
    let mut ev = Evaluator::new(robot);
    let (mut values, mut grads) = (vec![0.0; rows * n], vec![0.0; rows * n * n]);
    for r in 0..rows {
        ev.update_error_jacobian(robot, &qs[r * n..(r + 1) * n], failure, r)
            .expect("valid input");
        ev.measures_gradient_into(
            robot,
            objects,
            phi,
            &mut values[r * n..(r + 1) * n],
            &mut grads[r * n * n..(r + 1) * n * n],
        );
    }
    (values, grads)
}

/// Largest difference relative to the largest value of its row.
fn rel_diff(got: &[f64], want: &[f64], n: usize) -> f64 {
    got.chunks(n)
        .zip(want.chunks(n))
        .map(|(g, w)| {
            let scale = w.iter().fold(1e-300_f64, |m, v| m.max(v.abs()));
            g.iter()
                .zip(w)
                .map(|(a, b)| (a - b).abs() / scale)
                .fold(0.0, f64::max)
        })
        .fold(0.0, f64::max)
}

#[test]
fn simd_measures_match_the_scalar_path_on_random_chains() {
    let mut rng = ChaCha8Rng::seed_from_u64(15);
    let mut checked = 0;
    for n in 1..=12 {
        for _ in 0..3 {
            let robot = random_robot(&mut rng, n);
            let objects = random_objects(&mut rng, n);
            let rows = rng.random_range(2..40);
            let qs = random_qs(&mut rng, rows, n);
            for failure in failure_modes(&mut rng, rows, n) {
                for phi in PHIS {
                    let want = reference(&robot, &qs, rows, &failure, &objects, phi);
                    for isa in ISAS.into_iter().filter(|i| i.lanes().is_some()) {
                        let got =
                            simd::measures_on(isa, &robot, &qs, rows, &failure, &objects, phi)
                                .expect("valid input");
                        let d = rel_diff(&got, &want, n);
                        assert!(
                            d <= 1e-12,
                            "n = {n}, {failure:?}, {phi:?}, {isa:?}: relative difference {d:e}"
                        );
                        checked += 1;
                    }
                }
            }
        }
    }
    assert!(checked >= 12 * 3 * 5 * 2, "only {checked} cases ran");
}

#[test]
fn simd_gradients_match_the_scalar_path_on_random_chains() {
    let mut rng = ChaCha8Rng::seed_from_u64(16);
    let mut checked = 0;
    for n in 1..=12 {
        for _ in 0..2 {
            let robot = random_robot(&mut rng, n);
            let objects = random_objects(&mut rng, n);
            let rows = rng.random_range(2..30);
            let qs = random_qs(&mut rng, rows, n);
            for failure in failure_modes(&mut rng, rows, n) {
                if matches!(failure, FailureMode::Given { jacobian: None, .. }) {
                    continue;
                }
                for phi in PHIS {
                    let (want_v, want_g) =
                        reference_gradient(&robot, &qs, rows, &failure, &objects, phi);
                    for isa in ISAS.into_iter().filter(|i| i.lanes().is_some()) {
                        let (v, g) = simd::measures_gradient_on(
                            isa, &robot, &qs, rows, &failure, &objects, phi,
                        )
                        .expect("valid input");
                        let (dv, dg) = (rel_diff(&v, &want_v, n), rel_diff(&g, &want_g, n * n));
                        assert!(
                            dv <= 1e-12 && dg <= 1e-12,
                            "n = {n}, {failure:?}, {phi:?}, {isa:?}: ô {dv:e}, ∇ô {dg:e}"
                        );
                        checked += 1;
                    }
                }
            }
        }
    }
    assert!(checked >= 12 * 2 * 4 * 2, "only {checked} cases ran");
}

#[test]
fn gradients_without_the_given_jacobian_are_refused_as_by_the_scalar_path() {
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let robot = random_robot(&mut rng, 4);
    let objects = random_objects(&mut rng, 4);
    let qs = random_qs(&mut rng, 9, 4);
    let failure = FailureMode::Given {
        rows: 1,
        errors: vec![0.1; 4],
        jacobian: None,
    };
    let err = simd::measures_gradient(&robot, &qs, 9, &failure, &objects, Phi::Euclidean)
        .expect_err("no Jacobian, no gradient");
    assert!(err.to_string().contains("jacobian"), "{err}");
}

#[test]
fn free_swings_that_clip_at_limits_and_swing_past_pi_match() {
    // A 3R arm hanging along gravity from tight limits: most swings clip, some lanes swing by
    // nearly ±π (the centre of mass above the axis), all in the same blocks.
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let robot = edited(&random_robot(&mut rng, 3), |joints, _| {
        for j in joints.iter_mut() {
            j.kind = JointType::Revolute;
            j.limits = [-0.3, 0.4];
            j.inertial.mass = 2.0;
        }
    });
    let objects = random_objects(&mut rng, 3);
    let rows = 301;
    let qs = random_qs(&mut rng, rows, 3);
    let failure = FailureMode::FreeSwinging {
        gravity: Vector3::new(0.0, 0.0, -9.81),
    };
    for phi in PHIS {
        let want = reference(&robot, &qs, rows, &failure, &objects, phi);
        let got = simd::measures(&robot, &qs, rows, &failure, &objects, phi).expect("valid");
        assert!(rel_diff(&got, &want, 3) <= 1e-12);
        let (want_v, want_g) = reference_gradient(&robot, &qs, rows, &failure, &objects, phi);
        let (v, g) =
            simd::measures_gradient(&robot, &qs, rows, &failure, &objects, phi).expect("valid");
        assert!(rel_diff(&v, &want_v, 3) <= 1e-12 && rel_diff(&g, &want_g, 9) <= 1e-12);
    }
}

#[test]
fn gravity_along_a_joint_axis_gives_no_swing_in_every_lane() {
    // Joint 0 turns about the world z; gravity along z exerts no torque on it.
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let robot = edited(&random_robot(&mut rng, 4), |joints, base| {
        *base = IsometryMatrix3::identity();
        joints[0].before = IsometryMatrix3::identity();
        joints[0].axis = Vector3::z_axis();
        joints[0].kind = JointType::Revolute;
    });
    let objects = random_objects(&mut rng, 4);
    let rows = 64;
    let qs = random_qs(&mut rng, rows, 4);
    let failure = FailureMode::FreeSwinging {
        gravity: Vector3::new(0.0, 0.0, -9.81),
    };
    let got = simd::measures(&robot, &qs, rows, &failure, &objects, Phi::PathLength)
        .expect("valid input");
    let want = reference(&robot, &qs, rows, &failure, &objects, Phi::PathLength);
    assert!(got.chunks(4).all(|row| row[0] == 0.0));
    assert!(rel_diff(&got, &want, 4) <= 1e-12);
}

#[test]
fn an_unbounded_prismatic_slide_is_reported_as_by_the_scalar_path() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let robot = edited(&random_robot(&mut rng, 3), |joints, _| {
        joints[1].kind = JointType::Prismatic;
        joints[1].limits = [f64::NEG_INFINITY, f64::INFINITY];
    });
    let objects = random_objects(&mut rng, 3);
    let qs = random_qs(&mut rng, 20, 3);
    let failure = FailureMode::FreeSwinging {
        gravity: Vector3::new(0.3, -2.0, -9.81),
    };
    let err = simd::measures(&robot, &qs, 20, &failure, &objects, Phi::PathLength)
        .expect_err("an unbounded slide has no measure");
    assert!(err.to_string().contains("prismatic joint 1"), "{err}");
}

#[test]
fn results_do_not_depend_on_the_thread_count_or_the_block_a_row_falls_in() {
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let robot = random_robot(&mut rng, 7);
    let objects = random_objects(&mut rng, 7);
    let rows = 2003; // > 64 blocks: runs in parallel
    let qs = random_qs(&mut rng, rows, 7);
    let failure = FailureMode::FreeSwinging {
        gravity: Vector3::new(0.0, -1.0, -9.81),
    };
    let run = |threads: usize, qs: &[f64], rows: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("a pool")
            .install(|| simd::measures(&robot, qs, rows, &failure, &objects, Phi::Euclidean))
            .expect("valid input")
    };
    let one = run(1, &qs, rows);
    assert_eq!(one, run(2, &qs, rows));
    assert_eq!(one, run(5, &qs, rows));
    // a row gives the same bits wherever it sits in a block
    let lanes = Isa::Best.lanes().expect("the best set always runs");
    let shifted = run(2, &qs[7..], rows - 1);
    if lanes > 1 {
        assert!(one[7..].iter().zip(&shifted).all(|(a, b)| a == b));
    }
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let robot = random_robot(&mut rng, 3);
    let objects = random_objects(&mut rng, 3);
    let failure = FailureMode::Locked {
        q_locked: vec![0.0; 3],
    };
    let mut qs = random_qs(&mut rng, 4, 3);
    assert!(simd::measures(&robot, &qs[..11], 4, &failure, &objects, Phi::PathLength).is_err());
    assert!(simd::measures(&robot, &qs, 4, &failure, &objects[..2], Phi::PathLength).is_err());
    qs[5] = f64::NAN;
    let err = simd::measures(&robot, &qs, 4, &failure, &objects, Phi::PathLength)
        .expect_err("q is not finite");
    assert!(err.to_string().contains("q[1, 2]"), "{err}");
}

#[test]
fn results_written_in_place_fill_every_value_as_the_vector_entry_point_does() {
    // Buffers filled with NaN first: a value the kernel failed to write would stay NaN. Batch
    // sizes around the block width cover full blocks, a padded last block and a single row.
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    let (n, lanes) = (5, Isa::Best.lanes().expect("the best set always runs"));
    let robot = random_robot(&mut rng, n);
    let objects = random_objects(&mut rng, n);
    for rows in [1, 2, lanes - 1, lanes, lanes + 1, 3 * lanes + 2, 97] {
        let rows = rows.max(1);
        let qs = random_qs(&mut rng, rows, n);
        for failure in failure_modes(&mut rng, rows, n).into_iter().take(4) {
            let (want_v, want_g) =
                simd::measures_gradient(&robot, &qs, rows, &failure, &objects, Phi::Euclidean)
                    .expect("valid");
            let (mut v, mut g) = (vec![f64::NAN; rows * n], vec![f64::NAN; rows * n * n]);
            let finite = simd::evaluate_into(
                &robot,
                &qs,
                rows,
                &failure,
                &objects,
                Phi::Euclidean,
                &mut v,
                Some(&mut g),
            )
            .expect("valid");
            assert!(finite, "rows = {rows}");
            assert_eq!((v, g), (want_v.clone(), want_g), "rows = {rows}");
            let mut v = vec![f64::NAN; rows * n];
            simd::evaluate_into(
                &robot,
                &qs,
                rows,
                &failure,
                &objects,
                Phi::Euclidean,
                &mut v,
                None,
            )
            .expect("valid");
            let want = simd::measures(&robot, &qs, rows, &failure, &objects, Phi::Euclidean)
                .expect("valid");
            assert_eq!(v, want, "rows = {rows}");
        }
    }
}

#[test]
fn results_written_in_place_flag_an_overflow_and_refuse_buffers_of_the_wrong_length() {
    let mut rng = ChaCha8Rng::seed_from_u64(32);
    let n = 3;
    let robot = random_robot(&mut rng, n);
    let mut objects = random_objects(&mut rng, n);
    let rows = 19;
    let qs = random_qs(&mut rng, rows, n);
    let failure = FailureMode::Calibration {
        offsets: vec![0.5; n],
    };
    let mut v = vec![0.0; rows * n];
    let call = |objects: &[Moments], v: &mut [f64]| {
        simd::evaluate_into(
            &robot,
            &qs,
            rows,
            &failure,
            objects,
            Phi::PathLength,
            v,
            None,
        )
    };
    assert!(call(&objects, &mut v).expect("valid"));
    // a weight whose products overflow: finite input, infinite measures
    objects[n - 1] = Moments::point(1e300, Vector3::new(1e10, 0.0, 0.0));
    assert!(!call(&objects, &mut v).expect("an overflow is flagged, not an error"));
    let err = call(&objects, &mut v[1..]).expect_err("one value short");
    assert!(err.to_string().contains("result buffers"), "{err}");
}
