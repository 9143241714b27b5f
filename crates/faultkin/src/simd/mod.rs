//! Batched failure measures on a structure-of-arrays kernel: configurations are taken in blocks
//! of `L` (4 with AVX2 + FMA, 8 with AVX-512, 1 on the portable path), one per SIMD lane, and
//! the composite recursion of `measure::Evaluator` (EM eqs. 22, 26, 31) runs on the lanes with
//! a vectorised `sin_cos` and `atan2`. The instruction set is chosen at run time
//! ([`pulp::Arch`]), so one build runs everywhere. The scalar `Evaluator` stays the reference:
//! the tests hold this path to it on random chains, every failure mode and both φ.
//!
//! A single configuration takes the scalar path instead, on a workspace cached per thread.
//! Results do not depend on the thread count: a row's block and its lane are fixed by its
//! index, and every lane runs the same instructions. The last block is padded with copies of
//! the last row.

mod gradient;
mod kernel;
mod lanes;
mod math;
mod plan;
mod single;

use std::sync::atomic::{AtomicBool, Ordering};

use pulp::{Arch, Simd, WithSimd};

use crate::alloc;
use crate::batch::{for_each_row, for_each_row2};
use crate::batched::{check_batch, check_model};
use crate::error::{first_non_finite, FaultkinError, Result};
use crate::failure::FailureMode;
use crate::measure::{Evaluator, Phi};
use crate::moments::Moments;
use crate::robot::Robot;
use plan::{ErrorPlan, Plan};

/// Which instruction set the kernel runs on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Isa {
    /// The widest this CPU has (AVX-512, else AVX2 + FMA, else portable).
    Best,
    /// AVX2 + FMA, 4 lanes.
    Avx2Fma,
    /// Portable scalar code, 1 lane.
    Portable,
}

impl Isa {
    /// The dispatcher for this instruction set, `None` where the CPU lacks it.
    fn arch(self) -> Option<Arch> {
        match self {
            Isa::Best => Some(Arch::new()),
            Isa::Portable => Some(Arch::Scalar),
            #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
            Isa::Avx2Fma => pulp::x86::V3::try_new().map(Arch::V3),
            #[cfg(not(any(target_arch = "x86", target_arch = "x86_64")))]
            Isa::Avx2Fma => None,
        }
    }

    /// Configurations per block (SIMD lanes), `None` where the CPU lacks this instruction set.
    pub fn lanes(self) -> Option<usize> {
        struct Lanes;
        impl WithSimd for Lanes {
            type Output = usize;
            #[inline(always)]
            fn with_simd<S: Simd>(self, _: S) -> usize {
                S::F64_LANES
            }
        }
        self.arch().map(|a| a.dispatch(Lanes))
    }
}

/// ô_i for all joints (EM eq. 22), `rows × n`, on the widest instruction set of this CPU.
/// Same contract and results (to rounding) as `batched::measures_scalar`. A single
/// configuration takes the scalar path on this thread's cached workspace (see [`evaluate_on`]).
pub fn measures(
    robot: &Robot,
    qs: &[f64],
    rows: usize,
    failure: &FailureMode,
    objects: &[Moments],
    phi: Phi,
) -> Result<Vec<f64>> {
    Ok(evaluate(robot, qs, rows, failure, objects, phi, false)?.0)
}

/// [`measures`] on a chosen instruction set (an `InvalidArgument` error where the CPU lacks it).
pub fn measures_on(
    isa: Isa,
    robot: &Robot,
    qs: &[f64],
    rows: usize,
    failure: &FailureMode,
    objects: &[Moments],
    phi: Phi,
) -> Result<Vec<f64>> {
    Ok(evaluate_on(isa, robot, qs, rows, failure, objects, phi, false)?.0)
}

/// ô (`rows × n`) and ∇ô (`rows × n × n`, `[i][j] = ∂ô_i/∂q_j`, EM eqs. 32–36) on the widest
/// instruction set of this CPU. Same contract and results (to rounding) as
/// `batched::measures_gradient_scalar`.
pub fn measures_gradient(
    robot: &Robot,
    qs: &[f64],
    rows: usize,
    failure: &FailureMode,
    objects: &[Moments],
    phi: Phi,
) -> Result<(Vec<f64>, Vec<f64>)> {
    evaluate(robot, qs, rows, failure, objects, phi, true)
}

/// [`measures_gradient`] on a chosen instruction set.
pub fn measures_gradient_on(
    isa: Isa,
    robot: &Robot,
    qs: &[f64],
    rows: usize,
    failure: &FailureMode,
    objects: &[Moments],
    phi: Phi,
) -> Result<(Vec<f64>, Vec<f64>)> {
    evaluate_on(isa, robot, qs, rows, failure, objects, phi, true)
}

/// [`measures`] (an empty gradient) or, with `gradient`, [`measures_gradient`]: one entry
/// point for callers that serve both.
pub fn evaluate(
    robot: &Robot,
    qs: &[f64],
    rows: usize,
    failure: &FailureMode,
    objects: &[Moments],
    phi: Phi,
    gradient: bool,
) -> Result<(Vec<f64>, Vec<f64>)> {
    evaluate_on(Isa::Best, robot, qs, rows, failure, objects, phi, gradient)
}

/// [`evaluate`] on a chosen instruction set.
pub fn evaluate_on(
    isa: Isa,
    robot: &Robot,
    qs: &[f64],
    rows: usize,
    failure: &FailureMode,
    objects: &[Moments],
    phi: Phi,
    gradient: bool,
) -> Result<(Vec<f64>, Vec<f64>)> {
    let n = robot.n();
    let mut values = alloc::zeros("measures", &[rows, n])?;
    let mut grads = alloc::zeros(
        "measure gradients",
        &[if gradient { rows } else { 0 }, n, n],
    )?;
    let inputs = Inputs {
        robot,
        qs,
        rows,
        failure,
        objects,
        phi,
    };
    // the callers that take vectors check them for overflow themselves
    run_into(
        isa,
        &inputs,
        &mut values,
        gradient.then_some(&mut grads[..]),
    )?;
    Ok((values, grads))
}

/// ô into `values` (`rows × n`) and, when given, ∇ô into `grads` (`rows × n × n`), on the
/// widest instruction set of this CPU: [`evaluate`] for a caller that holds the arrays the
/// results end in (the Python bindings' numpy arrays), so that every value is written once,
/// where it stays. `Ok(false)` when a value is not finite (an overflow, which
/// `batched::check_overflow` then names); a buffer of the wrong length is an `InvalidArgument`
/// error.
#[allow(clippy::too_many_arguments)]
pub fn evaluate_into(
    robot: &Robot,
    qs: &[f64],
    rows: usize,
    failure: &FailureMode,
    objects: &[Moments],
    phi: Phi,
    values: &mut [f64],
    grads: Option<&mut [f64]>,
) -> Result<bool> {
    let inputs = Inputs {
        robot,
        qs,
        rows,
        failure,
        objects,
        phi,
    };
    run_into(Isa::Best, &inputs, values, grads)
}

/// The arguments of every entry point.
struct Inputs<'a> {
    robot: &'a Robot,
    qs: &'a [f64],
    rows: usize,
    failure: &'a FailureMode,
    objects: &'a [Moments],
    phi: Phi,
}

/// ô into `values`, and ∇ô into `grads` when given: blocks of `lanes` rows in parallel, each
/// written straight into its rows; the last block, when the batch does not fill it, through a
/// block-sized buffer. A single configuration takes the scalar path on this thread's cached
/// workspace instead: one block of lanes takes longer than one row (measured: 1.2–1.5× for ô,
/// 2–4× for ∇ô).
fn run_into(
    isa: Isa,
    inputs: &Inputs,
    values: &mut [f64],
    grads: Option<&mut [f64]>,
) -> Result<bool> {
    let Inputs {
        robot,
        qs,
        rows,
        failure,
        objects,
        phi,
    } = *inputs;
    let n = robot.n();
    let gradient = grads.is_some();
    let grads = grads.unwrap_or_default();
    if values.len() != rows * n || grads.len() != if gradient { rows * n * n } else { 0 } {
        return Err(FaultkinError::invalid(format!(
            "result buffers of {} and {} values for {rows} configurations of {n} joints",
            values.len(),
            grads.len()
        )));
    }
    if rows == 1 {
        check_model(robot, failure, objects, rows)?; // q: by the evaluator, once
        return single::with_evaluator(robot, |ev| {
            let g = gradient.then_some(&mut *grads);
            ev.evaluate_row(robot, qs, failure, 0, (objects, phi), values, g)?;
            Ok(all_finite(values) && all_finite(grads))
        });
    }
    check_batch(robot, qs, rows)?;
    check_model(robot, failure, objects, rows)?;
    let (Some(arch), Some(lanes)) = (isa.arch(), isa.lanes()) else {
        return Err(FaultkinError::invalid(format!(
            "this CPU cannot run the {isa:?} instruction set"
        )));
    };
    let mode = ErrorPlan::new(failure);
    let plan = Plan::new(robot, objects);
    let job = Job::new(inputs, &plan, mode, (arch, lanes), gradient);
    let (width, grad_width) = (lanes * n, lanes * n * n);
    let full = rows / lanes; // blocks with no padding
    let (values, values_tail) = values.split_at_mut(full * width);
    let (grads, grads_tail) = grads.split_at_mut(if gradient { full * grad_width } else { 0 });
    let workspace = || Block::workspace(n, lanes, &mode, gradient);
    if gradient {
        for_each_row2(
            full,
            (width, values),
            (grad_width, grads),
            workspace,
            |w, b, v, g| job.block(w, b, v, g),
        )?;
    } else {
        for_each_row(full, width, values, workspace, |w, b, v| {
            job.block(w, b, v, &mut [])
        })?;
    }
    if values_tail.is_empty() {
        return Ok(job.finite());
    }
    let mut v = vec![0.0; width];
    let mut g = vec![0.0; if gradient { grad_width } else { 0 }];
    job.block(&mut workspace(), full, &mut v, &mut g)?;
    values_tail.copy_from_slice(&v[..values_tail.len()]);
    grads_tail.copy_from_slice(&g[..grads_tail.len()]);
    Ok(job.finite())
}

/// The constants of one evaluation, shared by its blocks.
struct Job<'a> {
    inputs: &'a Inputs<'a>,
    batch: Batch<'a>,
    plan: &'a Plan,
    mode: ErrorPlan<'a>,
    arch: Arch,
    gradient: bool,
    /// Set by a block with a value that is not finite.
    overflowed: AtomicBool,
}

impl<'a> Job<'a> {
    fn new(
        inputs: &'a Inputs<'a>,
        plan: &'a Plan,
        mode: ErrorPlan<'a>,
        (arch, lanes): (Arch, usize),
        gradient: bool,
    ) -> Self {
        let (qs, rows, n) = (inputs.qs, inputs.rows, inputs.robot.n());
        Self {
            inputs,
            batch: Batch { qs, rows, n, lanes },
            plan,
            mode,
            arch,
            gradient,
            overflowed: AtomicBool::new(false),
        }
    }

    /// Block `b` into its rows of `v` (n values a row) and, for gradients, of `g` (n × n a
    /// row): on the kernel, or, where a lane needs it, on the reference path (which names the
    /// culprit).
    fn block(&self, w: &mut Block, b: usize, v: &mut [f64], g: &mut [f64]) -> Result<()> {
        let (batch, n) = (&self.batch, self.batch.n);
        w.load(batch, b, &self.mode);
        if self.arch.dispatch(BlockOp {
            plan: self.plan,
            mode: &self.mode,
            phi: self.inputs.phi,
            gradient: self.gradient,
            parts: w.parts(),
        }) {
            batch.scatter(w.part(VALUES), n, v);
            let mut finite = all_finite(w.part(VALUES));
            if self.gradient {
                batch.scatter(w.part(GRADS), n * n, g);
                finite &= all_finite(w.part(GRADS));
            }
            self.note_finite(finite);
            return Ok(());
        }
        let Inputs {
            robot,
            failure,
            objects,
            phi,
            ..
        } = *self.inputs;
        let ev = w.scalar.get_or_insert_with(|| Evaluator::new(robot));
        for (lane, r) in batch.block_rows(b).enumerate() {
            let q = &batch.qs[r * n..(r + 1) * n];
            let v = &mut v[lane * n..(lane + 1) * n];
            let g = self
                .gradient
                .then(|| &mut g[lane * n * n..(lane + 1) * n * n]);
            ev.evaluate_row(robot, q, failure, r, (objects, phi), v, g)?;
        }
        self.note_finite(all_finite(v) && all_finite(g));
        Ok(())
    }

    /// Records a block with a value that is not finite (an overflow), for [`Job::finite`].
    fn note_finite(&self, finite: bool) {
        if !finite {
            self.overflowed.store(true, Ordering::Relaxed);
        }
    }

    /// Whether every value written so far is finite.
    fn finite(&self) -> bool {
        !self.overflowed.load(Ordering::Relaxed)
    }
}

/// Whether every value is finite: checked on a block while it is in cache (a pass over the
/// whole batch's results afterwards cost a twentieth of a ∇ô batch, read back from memory).
fn all_finite(values: &[f64]) -> bool {
    first_non_finite(values).is_none()
}

/// The configurations of a batch, cut into blocks of `lanes`.
struct Batch<'a> {
    qs: &'a [f64],
    rows: usize,
    n: usize,
    lanes: usize,
}

impl Batch<'_> {
    /// The rows of block `b` (fewer than `lanes` in the last block).
    fn block_rows(&self, b: usize) -> std::ops::Range<usize> {
        b * self.lanes..((b + 1) * self.lanes).min(self.rows)
    }

    /// The row in lane `lane` of block `b`: the last row pads the last block.
    fn lane_row(&self, b: usize, lane: usize) -> usize {
        (b * self.lanes + lane).min(self.rows - 1)
    }

    /// Writes `width` values per lane from the lane-major `values` (`[k][lane]`) into the
    /// block's row-major output `o` (`[lane][k]`).
    fn scatter(&self, values: &[f64], width: usize, o: &mut [f64]) {
        // iterators rather than indices: no bounds check per value (this transposition took
        // a tenth of a ∇ô batch)
        for (lane, row) in o.chunks_exact_mut(width).take(self.lanes).enumerate() {
            let column = values[lane..].iter().step_by(self.lanes);
            for (dst, v) in row.iter_mut().zip(column) {
                *dst = *v;
            }
        }
    }
}

/// The parts of a worker's buffer, lane-major (`[k][lane]`) so that they view as SIMD
/// vectors: configurations, given errors and Jacobians, the forward pass (`kernel::SLOTS` per
/// joint), the gradient's backward pass, ô and ∇ô.
const Q: usize = 0;
const GIVEN: usize = 1;
const GIVEN_JAC: usize = 2;
const FORWARD: usize = 3;
const BACKWARD: usize = 4;
const VALUES: usize = 5;
const GRADS: usize = 6;
const PARTS: usize = 7;

/// Bytes of a cache line (and of an AVX-512 vector).
const CACHE_LINE: usize = 64;

/// One worker's buffer (a single allocation) and the reference path for a block with a lane
/// the kernel leaves to it.
struct Block {
    buf: Vec<f64>,
    /// Where the parts begin in `buf` (its first cache-line boundary), and where each ends.
    start: usize,
    ends: [usize; PARTS],
    scalar: Option<Evaluator>,
}

impl Block {
    fn workspace(n: usize, lanes: usize, mode: &ErrorPlan, gradient: bool) -> Self {
        let sizes = Self::sizes(n, mode, gradient);
        let len: usize = sizes.iter().map(|size| size * lanes).sum();
        // The parts start on a cache line (each is a whole number of vectors): the SIMD types
        // are loaded unaligned, and in a buffer that starts mid-line every AVX-512 load and
        // store of the kernel would straddle two lines.
        let buf = vec![0.0; len + CACHE_LINE / 8];
        let start = buf.as_ptr().align_offset(CACHE_LINE).min(CACHE_LINE / 8);
        let mut ends = [0; PARTS];
        let mut end = start;
        for (e, size) in ends.iter_mut().zip(sizes) {
            end += size * lanes;
            *e = end;
        }
        Self {
            buf,
            start,
            ends,
            scalar: None,
        }
    }

    /// Values per lane of each part.
    fn sizes(n: usize, mode: &ErrorPlan, gradient: bool) -> [usize; PARTS] {
        let given = matches!(mode, ErrorPlan::Given { .. });
        let given_jac = matches!(
            mode,
            ErrorPlan::Given {
                jacobian: Some(_),
                ..
            }
        ) && gradient;
        let mut sizes = [0; PARTS];
        sizes[Q] = n;
        sizes[GIVEN] = if given { n } else { 0 };
        sizes[GIVEN_JAC] = if given_jac { n * n } else { 0 };
        sizes[FORWARD] = n * kernel::SLOTS;
        sizes[BACKWARD] = if gradient {
            n * gradient::GRAD_SLOTS
        } else {
            0
        };
        sizes[VALUES] = n;
        sizes[GRADS] = if gradient { n * n } else { 0 };
        sizes
    }

    fn range(&self, part: usize) -> std::ops::Range<usize> {
        (if part == 0 {
            self.start
        } else {
            self.ends[part - 1]
        })..self.ends[part]
    }

    fn part(&self, part: usize) -> &[f64] {
        &self.buf[self.range(part)]
    }

    fn part_mut(&mut self, part: usize) -> &mut [f64] {
        let r = self.range(part);
        &mut self.buf[r]
    }

    /// All parts at once, each borrowed on its own.
    fn parts(&mut self) -> [&mut [f64]; PARTS] {
        let mut rest: &mut [f64] = &mut self.buf[self.start..];
        let mut start = self.start;
        self.ends.map(|end| {
            let (head, tail) = std::mem::take(&mut rest).split_at_mut(end - start);
            (rest, start) = (tail, end);
            head
        })
    }

    /// Transposes the configurations (and given joint errors and Jacobians) of block `b` into
    /// lanes.
    fn load(&mut self, batch: &Batch, b: usize, mode: &ErrorPlan) {
        let (n, lanes) = (batch.n, batch.lanes);
        let q = self.part_mut(Q);
        for lane in 0..lanes {
            let r = batch.lane_row(b, lane);
            for k in 0..n {
                q[k * lanes + lane] = batch.qs[r * n + k];
            }
        }
        let ErrorPlan::Given {
            rows,
            errors,
            jacobian,
        } = mode
        else {
            return;
        };
        for (part, values, width) in [(GIVEN, Some(*errors), n), (GIVEN_JAC, *jacobian, n * n)] {
            let dst = self.part_mut(part);
            let Some(values) = values.filter(|_| !dst.is_empty()) else {
                continue; // a Jacobian that ô alone does not read
            };
            for lane in 0..lanes {
                let r = if *rows == 1 {
                    0
                } else {
                    batch.lane_row(b, lane)
                };
                for k in 0..width {
                    dst[k * lanes + lane] = values[r * width + k];
                }
            }
        }
    }
}

/// One block of ô, or of ô and ∇ô, on the instruction set `S` chosen by the dispatcher.
struct BlockOp<'a> {
    plan: &'a Plan,
    mode: &'a ErrorPlan<'a>,
    phi: Phi,
    gradient: bool,
    parts: [&'a mut [f64]; PARTS],
}

impl WithSimd for BlockOp<'_> {
    /// `false` when a lane needs the scalar path.
    type Output = bool;
    #[inline(always)]
    fn with_simd<S: Simd>(self, s: S) -> bool {
        let [q, given, given_jac, ws, gws, values, grads] = self.parts;
        let (q, _) = S::as_simd_f64s(q);
        let (given, _) = S::as_simd_f64s(given);
        let (ws, _) = S::as_mut_simd_f64s(ws);
        let (values, _) = S::as_mut_simd_f64s(values);
        let (plan, mode, phi) = (self.plan, self.mode, self.phi);
        if !self.gradient {
            return kernel::measures_block(s, plan, mode, phi, q, given, ws, values);
        }
        if let ErrorPlan::Given { jacobian: None, .. } = mode {
            return false; // the scalar path says that gradients need the Jacobian
        }
        let (given_jac, _) = S::as_simd_f64s(given_jac);
        let (gws, _) = S::as_mut_simd_f64s(gws);
        let (grads, _) = S::as_mut_simd_f64s(grads);
        gradient::gradient_block(
            s, plan, mode, phi, q, given, given_jac, ws, gws, values, grads,
        )
    }
}
