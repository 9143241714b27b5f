//! The structure-of-arrays kernel of ∇ô (EM eqs. 32–36) for one block of configurations, the
//! lane form of `Evaluator::measures_gradient_into`: after the forward pass of ô, a backward
//! pass keeps every outboard sum `C_j` (and `C_j` about the axis point of joint j), the joint
//! errors and, for a free swing, what its Jacobian needs; then row i of the gradient is
//! `φ(q̃_i) ∂(∫ρ‖r*_i‖²)/∂q_j + φ'(q̃_i) ∂q̃_i/∂q_j ∫ρ‖r*_i‖²` (eq. 32), the first term the rate
//! at which joint j > i moves `C_j` about axis i (eqs. 33–35).

use pulp::Simd;

use super::kernel::{
    axis, forward, get3, get_sym, joint_error, put3, put_sym, swing_revolute, Outboard,
};
use super::lanes::{Mask, F, V3};
use super::math::sin_cos;
use super::plan::{ErrorPlan, Plan};
use crate::measure::Phi;

/// Per-joint slots of the backward pass, in lanes.
pub(crate) const GRAD_SLOTS: usize = 21;
/// `C_j.h`, and `C_j` about the axis point `a_j`: `h − m a_j` and `S_a` (revolute j only).
const OUTBOARD_H: usize = 0;
const ABOUT_H: usize = 3;
const ABOUT_S: usize = 6;
/// The outboard centre of mass (free swing only).
const COM: usize = 12;
const ERR: usize = 15;
/// `∫ρ‖r*_j‖²` over `C_j` (revolute j).
const INTEGRAL: usize = 16;
/// The free swing of revolute joint j: `z·(d × g)`, `d·g − (d·z)(g·z)`, and its lane masks
/// stored as 1.0 / 0.0.
const SWING_SIN: usize = 17;
const SWING_COS: usize = 18;
const TORQUE: usize = 19;
const CLIPPED: usize = 20;

#[inline(always)]
fn flag<S: Simd>(s: S, m: Mask<S>) -> S::f64s {
    m.select(F::splat(s, 1.0), F::splat(s, 0.0)).v
}

#[inline(always)]
fn is_set<S: Simd>(s: S, v: S::f64s) -> Mask<S> {
    F::new(s, v).gt(F::splat(s, 0.5))
}

/// `(φ(q̃), φ'(q̃))` of EM eqs. (2)–(3).
#[inline(always)]
fn phi_and_derivative<S: Simd>(phi: Phi, e: F<S>) -> (F<S>, F<S>) {
    match phi {
        Phi::PathLength => (e * e, e.scale(2.0)),
        // 4 sin²(e/2) and 2 sin e = 4 sin(e/2) cos(e/2)
        Phi::Euclidean => {
            let (sn, cs) = sin_cos(e.scale(0.5));
            ((sn * sn).scale(4.0), (sn * cs).scale(4.0))
        }
    }
}

/// Backward pass: the outboard sums, errors and swings of every joint into `gws`; `false` where
/// a lane needs the scalar path.
#[inline(always)]
fn backward<S: Simd>(
    s: S,
    plan: &Plan,
    mode: &ErrorPlan,
    q: &[S::f64s],
    given: &[S::f64s],
    ws: &[S::f64s],
    gws: &mut [S::f64s],
) -> bool {
    let coms = mode.is_free_swinging();
    let mut ob = Outboard::zero(s);
    for j in (0..plan.n()).rev() {
        ob.add_link(s, plan, ws, j, coms);
        let at = j * GRAD_SLOTS;
        let (a, z) = axis(s, ws, j);
        let m = plan.joints[j].outboard_m;
        let joint = &plan.joints[j];
        put3(gws, at + OUTBOARD_H, &ob.h);
        if joint.revolute {
            // C_j about a_j: h − m a, S − h aᵀ − a hᵀ + m a aᵀ (Moments::about)
            let ha = a.mul_add(F::splat(s, -m), &ob.h);
            put3(gws, at + ABOUT_H, &ha);
            let u = a.scale_c(0.5 * m) - ob.h;
            put_sym(gws, at + ABOUT_S, &ob.s.add_sym_outer(&u, &a));
            gws[at + INTEGRAL] = ob.line_second_moment(m, &a, &z).v;
        }
        let mass = plan.joints[j].outboard_mass;
        if let (ErrorPlan::FreeSwinging { g, .. }, true) = (mode, mass > 0.0) {
            let c = ob.com_moment.scale_c(1.0 / mass);
            put3(gws, at + COM, &c);
            if joint.revolute {
                let sw = swing_revolute(s, g, F::new(s, q[j]), joint.limits, (&a, &z), &c);
                gws[at + ERR] = sw.err.v;
                gws[at + SWING_SIN] = sw.sin.v;
                gws[at + SWING_COS] = sw.cos.v;
                gws[at + TORQUE] = flag(s, sw.torque);
                gws[at + CLIPPED] = flag(s, sw.clipped);
                continue;
            }
        }
        match joint_error(s, plan, mode, j, q, given, (&a, &z), &ob) {
            Some(e) => gws[at + ERR] = e.v,
            None => return false,
        }
    }
    true
}

/// Rate of `∫ρ‖(r − a) × z‖²` over `C_j` as joint j moves, the axis (a, z) held still
/// (`Evaluator::moving_rate`, the role of eqs. 34–35).
#[inline(always)]
fn moving_rate<S: Simd>(
    s: S,
    plan: &Plan,
    ws: &[S::f64s],
    gws: &[S::f64s],
    j: usize,
    a: &V3<S>,
    z: &V3<S>,
) -> F<S> {
    let (b, w) = axis(s, ws, j);
    let at = j * GRAD_SLOTS;
    if plan.joints[j].revolute {
        let hs = get3(s, gws, at + ABOUT_H);
        let sb = get_sym(s, gws, at + ABOUT_S);
        let e = b - *a;
        let zxw = z.cross(&w);
        (hs.dot(&e.cross(&w)) - z.dot(&sb.apply(&zxw)) - e.dot(z) * hs.dot(&zxw)).scale(2.0)
    } else {
        let ha = a.mul_add(
            F::splat(s, -plan.joints[j].outboard_m),
            &get3(s, gws, at + OUTBOARD_H),
        );
        (ha.dot(&w) - ha.dot(z) * w.dot(z)).scale(2.0)
    }
}

/// Row i of `∂q̃_i/∂q_j` for a free-swinging revolute joint i (`failure::swing_jacobian`, with
/// the clipped and torque-free lanes of `failure::free_swing`).
struct SwingRow<S: Simd> {
    z: V3<S>,
    d: V3<S>,
    d_x_g: V3<S>,
    g_x_z: V3<S>,
    g: [f64; 3],
    gz: F<S>,
    dz: F<S>,
    sin: F<S>,
    cos: F<S>,
    inv_denom: F<S>,
    torque: Mask<S>,
    clipped: Mask<S>,
    moved: Mask<S>,
}

impl<S: Simd> SwingRow<S> {
    #[inline(always)]
    fn new(s: S, g: &[f64; 3], ws: &[S::f64s], gws: &[S::f64s], k: usize) -> Self {
        let at = k * GRAD_SLOTS;
        let (a, z) = axis(s, ws, k);
        let d = get3(s, gws, at + COM) - a;
        let gv = V3::splat(s, g);
        let (sin, cos) = (
            F::new(s, gws[at + SWING_SIN]),
            F::new(s, gws[at + SWING_COS]),
        );
        let one = F::splat(s, 1.0);
        Self {
            z,
            d,
            d_x_g: d.cross(&gv),
            g_x_z: gv.cross(&z),
            g: *g,
            gz: z.dot_c(g),
            dz: d.dot(&z),
            sin,
            cos,
            inv_denom: one.div(sin.mul_add(sin, cos * cos)),
            torque: is_set(s, gws[at + TORQUE]),
            clipped: is_set(s, gws[at + CLIPPED]),
            moved: F::new(s, gws[at + ERR]).eq(F::splat(s, 0.0)).not(),
        }
    }

    /// `∂q̃_k/∂q_j` from the rates `ddz` of the axis and `ddd` of the offset `d`.
    #[inline(always)]
    fn rate(&self, ddz: Option<&V3<S>>, ddd: &V3<S>) -> F<S> {
        // d(atan2(s, c)) = (c ds − s dc)/(s² + c²), s = z·(d × g), c = d·g − (d·z)(g·z)
        let mut ds = ddd.dot(&self.g_x_z);
        let mut dc = ddd.dot_c(&self.g) - ddd.dot(&self.z) * self.gz;
        if let Some(ddz) = ddz {
            ds = ddz.dot(&self.d_x_g) + ds;
            dc = dc - self.d.dot(ddz) * self.gz - self.dz * ddz.dot_c(&self.g);
        }
        (self.cos * ds - self.sin * dc) * self.inv_denom
    }

    #[inline(always)]
    fn at(&self, s: S, plan: &Plan, ws: &[S::f64s], gws: &[S::f64s], k: usize, j: usize) -> F<S> {
        let zero = F::splat(s, 0.0);
        let joint = &plan.joints[j];
        let free = if j < k {
            // inboard joints turn the axis and the offset together
            if !joint.revolute {
                return zero;
            }
            let w = axis(s, ws, j).1;
            self.rate(Some(&w.cross(&self.z)), &w.cross(&self.d))
        } else if j == k {
            self.rate(None, &self.z.cross(&self.d))
        } else {
            // outboard joints move the centre of mass of the links they carry
            let mass_j = plan.joints[j].outboard_mass;
            if mass_j <= 0.0 {
                return zero;
            }
            let share = mass_j / plan.joints[k].outboard_mass;
            let (b, w) = axis(s, ws, j);
            let ddd = if joint.revolute {
                w.cross(&(get3(s, gws, j * GRAD_SLOTS + COM) - b))
                    .scale_c(share)
            } else {
                w.scale_c(share)
            };
            self.rate(None, &ddd)
        };
        let stopped = if j == k {
            self.moved.select(F::splat(s, -1.0), zero)
        } else {
            zero
        };
        self.torque.select(self.clipped.select(stopped, free), zero)
    }
}

/// The forward pass, the backward pass and the given error Jacobians of a block, in lanes.
type Passes<'a, S> = (
    &'a [<S as Simd>::f64s],
    &'a [<S as Simd>::f64s],
    &'a [<S as Simd>::f64s],
);

/// A consumer of one row of `∂q̃_i/∂q_j`, given as `rate(j)`: a row of ∇ô to fill.
trait RowSink<S: Simd> {
    fn fill<R: Fn(usize) -> F<S>>(self, rate: R);
}

/// Calls `sink.fill(rate)` with `rate(j) = ∂q̃_i/∂q_j` in every lane, one closure per failure
/// mode (a free swing's from `failure::swing_jacobian`, with its clipped and torque-free
/// lanes). Each loop over j then holds its own mode's arithmetic only: with one loop for all
/// modes the compiler computed a free swing's rates speculatively in the locked case too, on
/// whatever the stack held, and subnormal garbage there made ∇ô locked run up to 4× slower.
#[inline(always)]
fn with_error_rates<S: Simd, K: RowSink<S>>(
    s: S,
    (plan, mode): (&Plan, &ErrorPlan),
    (ws, gws, given_jac): Passes<'_, S>,
    i: usize,
    e: F<S>,
    sink: K,
) {
    let zero = F::splat(s, 0.0);
    let minus_one = F::splat(s, -1.0);
    let n = plan.n();
    match mode {
        ErrorPlan::Calibration(_) => sink.fill(|_| zero),
        ErrorPlan::Locked(_) => sink.fill(|j| if j == i { minus_one } else { zero }),
        ErrorPlan::Given { .. } => sink.fill(|j| F::new(s, given_jac[i * n + j])),
        ErrorPlan::FreeSwinging { g, .. } => {
            let joint = &plan.joints[i];
            if joint.revolute && joint.outboard_mass > 0.0 {
                let row = SwingRow::new(s, g, ws, gws, i);
                sink.fill(|j| row.at(s, plan, ws, gws, i, j))
            } else if !joint.revolute {
                // a prismatic joint that slid follows −q_i; one without torque stays
                let slid = e.eq(zero).not().select(minus_one, zero);
                sink.fill(|j| if j == i { slid } else { zero })
            } else {
                sink.fill(|_| zero) // no mass outboard: no swing
            }
        }
    }
}

/// Row i of ∇ô for a revolute joint i (eq. 32): `weight · ∂q̃_i/∂q_j` plus, for j > i, the rate
/// at which joint j moves the outboard objects about axis i, times `φ(q̃_i)`.
struct RevoluteRow<'a, S: Simd> {
    s: S,
    plan: &'a Plan,
    ws: &'a [S::f64s],
    gws: &'a [S::f64s],
    axis: (V3<S>, V3<S>),
    phi_i: F<S>,
    weight: F<S>,
    i: usize,
    row: &'a mut [S::f64s],
}

impl<S: Simd> RowSink<S> for RevoluteRow<'_, S> {
    #[inline(always)]
    fn fill<R: Fn(usize) -> F<S>>(self, rate: R) {
        let Self {
            s,
            plan,
            ws,
            gws,
            axis: (a, z),
            phi_i,
            weight,
            i,
            row,
        } = self;
        let zero = F::splat(s, 0.0);
        for (j, g) in row.iter_mut().enumerate() {
            // joints j ≤ i move axis i and its outboard objects rigidly (eq. 33)
            let geometric = if j > i {
                phi_i * moving_rate(s, plan, ws, gws, j, &a, &z)
            } else {
                zero
            };
            *g = weight.mul_add(rate(j), geometric).v; // eq. (32)
        }
    }
}

/// Row i of ∇ô for a prismatic joint i: `2 m q̃_i ∂q̃_i/∂q_j` (eq. 36).
struct PrismaticRow<'a, S: Simd> {
    coef: F<S>,
    row: &'a mut [S::f64s],
}

impl<S: Simd> RowSink<S> for PrismaticRow<'_, S> {
    #[inline(always)]
    fn fill<R: Fn(usize) -> F<S>>(self, rate: R) {
        for (j, g) in self.row.iter_mut().enumerate() {
            *g = (self.coef * rate(j)).v;
        }
    }
}

/// ô (n lanes) and ∇ô (n × n lanes, `[i][j]`) of one block; `false` when a lane needs the
/// scalar path.
#[inline(always)]
pub(crate) fn gradient_block<S: Simd>(
    s: S,
    plan: &Plan,
    mode: &ErrorPlan,
    phi: Phi,
    q: &[S::f64s],
    given: &[S::f64s],
    given_jac: &[S::f64s],
    ws: &mut [S::f64s],
    gws: &mut [S::f64s],
    values: &mut [S::f64s],
    grads: &mut [S::f64s],
) -> bool {
    let n = plan.n();
    if !forward(s, plan, q, ws, mode.is_free_swinging()) {
        return false;
    }
    if !backward(s, plan, mode, q, given, ws, gws) {
        return false;
    }
    for i in 0..n {
        let at = i * GRAD_SLOTS;
        let e = F::new(s, gws[at + ERR]);
        let joint = &plan.joints[i];
        let row = &mut grads[i * n..(i + 1) * n];
        let parts = (&ws[..], &gws[..], given_jac);
        if !joint.revolute {
            let m = joint.outboard_m;
            values[i] = (e * e).scale(m).v; // eq. (31)
            let sink = PrismaticRow {
                coef: e.scale(2.0 * m),
                row,
            };
            with_error_rates(s, (plan, mode), parts, i, e, sink);
            continue;
        }
        let integral = F::new(s, gws[at + INTEGRAL]);
        let (phi_i, dphi_i) = phi_and_derivative(phi, e);
        values[i] = (phi_i * integral).v;
        let sink = RevoluteRow {
            s,
            plan,
            ws,
            gws,
            axis: axis(s, ws, i),
            phi_i,
            weight: dphi_i * integral,
            i,
            row,
        };
        with_error_rates(s, (plan, mode), parts, i, e, sink);
    }
    true
}
