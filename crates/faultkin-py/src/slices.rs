//! Long batched core calls in slices of rows, with Ctrl-C checked between slices.
//!
//! A core call runs with the GIL released ([`detached`]) and cannot see a signal, so one call
//! over 10⁷ configurations ignored Ctrl-C for 17 s. Here a batch of independent rows is cut
//! into slices of about [`SLICE_SECONDS`] of work; between slices `py.check_signals()` lets
//! KeyboardInterrupt (or any signal handler's exception) through. Every row of these batches
//! depends on its own inputs only — the SIMD kernel gives each lane the same instructions, and
//! IK restarts are keyed by the target — so the slices concatenate to the bits of the
//! unsliced call.

use std::cell::Cell;
use std::time::Instant;

use faultkin::failure::FailureMode;
use faultkin::FaultkinError;
use pyo3::prelude::*;

use crate::errors::{detached, ok};

/// Target duration of one slice: short enough for Ctrl-C to act within a second.
const SLICE_SECONDS: f64 = 0.1;
/// Rows of the first slice, before its duration sizes the next (small: an IK row on an
/// unreachable target takes milliseconds); every slice is a multiple of this except the last.
const STEP: usize = 64;

/// Results that slices concatenate into.
pub trait Concat: Send {
    fn append(&mut self, other: Self);
    /// Makes room for `rows_left` more rows at the size per row of the `rows_done` so far, so
    /// that appending copies each value once (growing by doubling copied a batch's ∇ô, 49
    /// values a row for n = 7, about twice more) and never reallocates: a batch whose results
    /// do not fit is an allocation error here, not an abort in the middle of appending.
    fn reserve_rows(&mut self, rows_done: usize, rows_left: usize) -> faultkin::Result<()>;
}

impl<T: Send> Concat for Vec<T> {
    fn append(&mut self, other: Self) {
        self.extend(other);
    }

    fn reserve_rows(&mut self, rows_done: usize, rows_left: usize) -> faultkin::Result<()> {
        let per_row = self.len() / rows_done.max(1);
        match per_row.checked_mul(rows_left) {
            Some(more) if self.try_reserve_exact(more).is_ok() => Ok(()),
            _ => Err(FaultkinError::AllocationFailed {
                what: "the batch's results".into(),
                count: per_row as u128 * (rows_done as u128 + rows_left as u128),
            }),
        }
    }
}

impl<A: Send, B: Send> Concat for (Vec<A>, Vec<B>) {
    fn append(&mut self, other: Self) {
        self.0.extend(other.0);
        self.1.extend(other.1);
    }

    fn reserve_rows(&mut self, rows_done: usize, rows_left: usize) -> faultkin::Result<()> {
        self.0.reserve_rows(rows_done, rows_left)?;
        self.1.reserve_rows(rows_done, rows_left)
    }
}

/// Runs `f(start, end)` for consecutive slices `start..end` of `rows` independent rows with the
/// GIL released, checking for signals between slices, and concatenates the results. The
/// caller validates the whole batch first, so that an error naming a row names it in the
/// batch, not in a slice.
pub fn sliced<T, F>(py: Python<'_>, rows: usize, f: F) -> PyResult<T>
where
    T: Concat,
    F: Fn(usize, usize) -> faultkin::Result<T> + Sync,
{
    let mut out: Option<T> = None;
    for_slices(py, rows, |start, end| {
        let part = detached(py, || f(start, end))?;
        match out.as_mut() {
            Some(o) => o.append(part),
            None => {
                let mut first = part;
                ok(py, first.reserve_rows(end - start, rows - end))?;
                out = Some(first);
            }
        }
        Ok(())
    })?;
    Ok(out.expect("one slice ran"))
}

/// [`sliced`] for results written in place: `f(start, end, rows, a, b)` takes the
/// configurations `rows` (`start..end` of `qs`, `width_q` values a row) and fills the same rows
/// of `a` (`width_a` values a row) and, when given, of `b` (`width_b` a row), so that a batch's
/// results are written once, into the arrays returned to Python. Each slice's rows are copied
/// under the GIL into one buffer that the slices reuse: `qs` may be a numpy array's memory,
/// which Python threads may write while the GIL is released, and a copy of the whole batch
/// cost page faults a tenth of its ô.
pub fn sliced_into<F>(
    py: Python<'_>,
    (width_q, qs): (usize, &[f64]),
    (width_a, a): (usize, &mut [f64]),
    b: Option<(usize, &mut [f64])>,
    f: F,
) -> PyResult<()>
where
    F: Fn(usize, usize, &[f64], &mut [f64], Option<&mut [f64]>) -> faultkin::Result<()> + Sync,
{
    let rows = qs.len() / width_q.max(1);
    let (width_b, mut b) = match b {
        Some((w, data)) => (w, Some(data)),
        None => (0, None),
    };
    let mut buffer = SLICE_ROWS.take();
    let done = for_slices(py, rows, |start, end| {
        let rows = &qs[start * width_q..end * width_q];
        buffer.clear();
        if buffer.try_reserve(rows.len()).is_err() {
            let failed = FaultkinError::AllocationFailed {
                what: "a slice of the batch's configurations".into(),
                count: rows.len() as u128,
            };
            return ok(py, Err(failed));
        }
        buffer.extend_from_slice(rows);
        let a = &mut a[start * width_a..end * width_a];
        let b = b
            .as_deref_mut()
            .map(|b| &mut b[start * width_b..end * width_b]);
        let rows = &buffer[..];
        detached(py, || f(start, end, rows, a, b))
    });
    if buffer.capacity() <= KEPT_SLICE_VALUES {
        SLICE_ROWS.set(buffer);
    }
    done
}

/// Most values of the slice buffer that a thread keeps for its next batch (4 MiB): a buffer
/// made anew for every call faulted in fresh pages each time.
const KEPT_SLICE_VALUES: usize = 1 << 19;

thread_local! {
    static SLICE_ROWS: Cell<Vec<f64>> = const { Cell::new(Vec::new()) };
}

/// Calls `step(start, end)` for consecutive slices of `rows`, sized to about
/// [`SLICE_SECONDS`] each by the rate of the slice before, and checks for signals between them.
fn for_slices(
    py: Python<'_>,
    rows: usize,
    mut step: impl FnMut(usize, usize) -> PyResult<()>,
) -> PyResult<()> {
    let mut size = STEP;
    let mut start: usize = 0;
    loop {
        let mut end = start.saturating_add(size).min(rows);
        // A lone last row would take the single-configuration path, whose rounding differs
        // from the batched kernel's: keep it with the slice before.
        if rows - end == 1 {
            end = rows;
        }
        let began = Instant::now();
        step(start, end)?;
        if end >= rows {
            return Ok(());
        }
        py.check_signals()?;
        // Next slice: about SLICE_SECONDS at the rate of this one, growing at most 4× (so a
        // run of cheap slices does not jump to one that takes seconds).
        let rate = (end - start) as f64 / began.elapsed().as_secs_f64().max(1e-6);
        let want = (rate * SLICE_SECONDS).min(4.0 * size as f64) as usize;
        size = (want / STEP).max(1) * STEP;
        start = end;
    }
}

/// The rows `start..end` of a failure mode (a `Given` mode with one row per configuration;
/// every other mode broadcasts and is returned whole).
pub fn failure_rows(mode: &FailureMode, n: usize, start: usize, end: usize) -> FailureMode {
    match mode {
        FailureMode::Given {
            rows,
            errors,
            jacobian,
        } if *rows != 1 => FailureMode::Given {
            rows: end - start,
            errors: errors[start * n..end * n].to_vec(),
            jacobian: jacobian
                .as_ref()
                .map(|j| j[start * n * n..end * n * n].to_vec()),
        },
        other => other.clone(),
    }
}
