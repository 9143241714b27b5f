//! The one error type of the core. Every variant carries the data that names the culprit, so the
//! bindings can turn it into a typed Python exception with a useful message.

use thiserror::Error;

/// Errors raised by the faultkin core. No function of the core panics on user input.
///
/// Not `#[non_exhaustive]`: the bindings map every variant onto its Python exception with an
/// exhaustive match, so a new variant cannot go unmapped.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum FaultkinError {
    /// An array or sequence has the wrong length or shape.
    #[error("{what}: expected {expected}, got {got}")]
    DimensionMismatch {
        what: String,
        expected: String,
        got: String,
    },
    /// A value is NaN or infinite where a finite number is needed.
    #[error("{what} must be finite, got {value}")]
    NotFinite { what: String, value: f64 },
    /// An argument is outside its domain (an index out of range, an unknown name, ...).
    #[error("{reason}")]
    InvalidArgument { reason: String },
    /// The robot model is inconsistent (zero-length axis, lower limit above upper limit, ...).
    #[error("invalid robot model: {reason}")]
    InvalidModel { reason: String },
    /// A buffer sized from the input cannot be allocated: its element count overflows or the
    /// memory is short.
    #[error("cannot allocate {count} elements for {what}")]
    AllocationFailed { what: String, count: u128 },
    /// An iterative method stopped before it met its tolerance.
    #[error("did not converge after {iterations} iterations (residual {residual:e})")]
    NotConverged { iterations: usize, residual: f64 },
    /// The call was stopped through its [`crate::Cancel`] token before it finished (the
    /// bindings raise KeyboardInterrupt).
    #[error("cancelled before completion")]
    Cancelled,
}

/// Result type of the core.
pub type Result<T> = std::result::Result<T, FaultkinError>;

impl FaultkinError {
    pub fn dimension(what: impl Into<String>, expected: impl ToString, got: impl ToString) -> Self {
        Self::DimensionMismatch {
            what: what.into(),
            expected: expected.to_string(),
            got: got.to_string(),
        }
    }

    pub fn invalid(reason: impl Into<String>) -> Self {
        Self::InvalidArgument {
            reason: reason.into(),
        }
    }

    pub fn model(reason: impl Into<String>) -> Self {
        Self::InvalidModel {
            reason: reason.into(),
        }
    }
}

/// Fails with [`FaultkinError::NotFinite`] naming the first non-finite entry of `values`.
pub fn check_finite(what: &str, values: &[f64]) -> Result<()> {
    match first_non_finite(values) {
        None => Ok(()),
        Some(i) => Err(FaultkinError::NotFinite {
            what: format!("{what}[{i}]"),
            value: values[i],
        }),
    }
}

/// The index of the first value that is not finite. A branch-free pass over each chunk, which
/// vectorises, then a search of the chunk that holds one: an early exit per value made the
/// check of a batch's configurations cost about a tenth of its ô.
pub fn first_non_finite(values: &[f64]) -> Option<usize> {
    const CHUNK: usize = 256;
    let bad = |c: &[f64]| c.iter().fold(false, |bad, v| bad | !v.is_finite());
    let start = values.chunks(CHUNK).position(bad)? * CHUNK;
    values[start..]
        .iter()
        .position(|v| !v.is_finite())
        .map(|i| start + i)
}

/// Fails with [`FaultkinError::DimensionMismatch`] unless `got == expected`.
pub fn check_len(what: &str, expected: usize, got: usize) -> Result<()> {
    if expected == got {
        Ok(())
    } else {
        Err(FaultkinError::dimension(
            what,
            format!("length {expected}"),
            format!("length {got}"),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::first_non_finite;

    #[test]
    fn first_non_finite_finds_what_a_plain_search_finds() {
        // lengths around the chunk size, a bad value at every place of interest
        for len in [0, 1, 255, 256, 257, 1000] {
            let clean = vec![1.5; len];
            assert_eq!(first_non_finite(&clean), None);
            for at in [0, 1, 254, 255, 256, 511, 512, 999] {
                for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                    let mut v = clean.clone();
                    if at < len {
                        v[at] = bad;
                        v[len - 1] = bad; // a later one must not be the answer
                    }
                    let want = v.iter().position(|x| !x.is_finite());
                    assert_eq!(first_non_finite(&v), want, "len {len}, at {at}");
                }
            }
        }
    }
}
