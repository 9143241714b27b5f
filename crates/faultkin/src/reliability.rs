//! Reliability of fault-tolerant (k-out-of-n) systems, PK section 2.
//!
//! A module reliability `r` is the probability that the module works throughout `[t0, t]`.
//! A series system (a non-redundant arm) works when every module works (PK eqs. 1–2); an
//! m-out-of-n system (an arm that needs m of its n joints) works when at least m work (PK eq. 3).

use crate::error::{FaultkinError, Result};

fn check_probability(what: &str, r: f64) -> Result<()> {
    if !r.is_finite() {
        return Err(FaultkinError::NotFinite {
            what: what.into(),
            value: r,
        });
    }
    if !(0.0..=1.0).contains(&r) {
        return Err(FaultkinError::invalid(format!(
            "{what} must be a probability in [0, 1], got {r}"
        )));
    }
    Ok(())
}

fn check_m(n: usize, m: usize) -> Result<()> {
    if m > n {
        return Err(FaultkinError::invalid(format!(
            "m (modules required) must not exceed n (modules present): m = {m}, n = {n}"
        )));
    }
    Ok(())
}

/// Series system of modules with reliabilities `rs` (PK eq. 1): `R_1 R_2 … R_n`.
pub fn series(rs: &[f64]) -> Result<f64> {
    for (i, &r) in rs.iter().enumerate() {
        check_probability(&format!("r[{i}]"), r)?;
    }
    Ok(rs.iter().product())
}

/// Binomial coefficient as f64 (exact for the sizes of arms).
pub fn binomial(n: usize, k: usize) -> f64 {
    if k > n {
        return 0.0;
    }
    let k = k.min(n - k);
    let mut c = 1.0;
    for i in 0..k {
        c = c * (n - i) as f64 / (i + 1) as f64;
    }
    c.round()
}

/// m-out-of-n system of equally reliable modules (PK eq. 3):
/// `Σ_{i=0}^{n−m} C(n, i) r^{n−i} (1 − r)^i`. With `m = n` it is the series system (eq. 2).
pub fn k_out_of_n_equal(r: f64, n: usize, m: usize) -> Result<f64> {
    check_probability("r", r)?;
    check_m(n, m)?;
    let q = 1.0 - r;
    Ok((0..=n - m)
        .map(|i| binomial(n, i) * r.powi((n - i) as i32) * q.powi(i as i32))
        .sum())
}

/// m-out-of-n system of modules with unequal reliabilities `rs`: the probability that at least
/// `m` work, exactly, by dynamic programming over the modules (`p[j]` = probability that exactly
/// `j` of the modules seen so far work). O(n²).
pub fn k_out_of_n(rs: &[f64], m: usize) -> Result<f64> {
    let n = rs.len();
    check_m(n, m)?;
    let mut p = vec![0.0; n + 1];
    p[0] = 1.0;
    for (i, &r) in rs.iter().enumerate() {
        check_probability(&format!("r[{i}]"), r)?;
        for j in (0..=i + 1).rev() {
            let works = if j > 0 { p[j - 1] * r } else { 0.0 };
            p[j] = p[j] * (1.0 - r) + works;
        }
    }
    Ok(p[m..].iter().sum())
}

/// Relative reliability of an m-out-of-n design against a series system of `n_base` modules of
/// the same reliability `r` (PK eq. 5 for n = 8, m = 7, n_base = 6: `r (8 − 7r)`).
pub fn relative_reliability(r: f64, n: usize, m: usize, n_base: usize) -> Result<f64> {
    let ft = k_out_of_n_equal(r, n, m)?;
    let base = r.powi(n_base as i32);
    if base == 0.0 {
        return Err(FaultkinError::invalid(
            "relative reliability is undefined at r = 0 (both systems surely fail)",
        ));
    }
    Ok(ft / base)
}

/// The crossover module reliability in (0, 1) at which the m-out-of-n design and the series
/// system of `n_base` modules are equally reliable (PK: 1/7 for 8, 7, 6), or `None` when the
/// design is better (or worse) for every r in (0, 1). Roots of `R_ft(r) − r^{n_base}` are found
/// by scanning for a sign change and bisecting to machine precision; the largest root below 1 is
/// returned (above it the fault-tolerant design wins).
pub fn crossover(n: usize, m: usize, n_base: usize) -> Result<Option<f64>> {
    check_m(n, m)?;
    // R_ft / r^{n_base} − 1 is smooth on (0, 1); divide out the common factor r^{n_base} so
    // that the function does not vanish to rounding near r = 0.
    let f = |r: f64| -> f64 {
        let q = 1.0 - r;
        let s: f64 = (0..=n - m)
            .map(|i| {
                binomial(n, i) * r.powi(n as i32 - i as i32 - n_base as i32) * q.powi(i as i32)
            })
            .sum();
        s - 1.0
    };
    let steps = 4096;
    let hi_limit = 1.0 - 1e-9;
    let mut best = None;
    let mut a = 1e-9;
    let mut fa = f(a);
    for s in 1..=steps {
        let b = 1e-9 + (hi_limit - 1e-9) * s as f64 / steps as f64;
        let fb = f(b);
        if fa == 0.0 || fa.signum() != fb.signum() {
            let (mut lo, mut hi, mut flo) = (a, b, fa);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                let fm = f(mid);
                if (fm > 0.0) == (flo > 0.0) && fm != 0.0 {
                    lo = mid;
                    flo = fm;
                } else {
                    hi = mid;
                }
                if hi - lo < 1e-16 {
                    break;
                }
            }
            let root = 0.5 * (lo + hi);
            // Roots converging on r = 1 are the trivial one (both systems perfect).
            if 1.0 - root > 1e-6 {
                best = Some(root);
            }
        }
        a = b;
        fa = fb;
    }
    Ok(best)
}

/// Exact integer coefficients `c_p` of the unreliability `Q_s = 1 − R_s = Σ_p c_p Q_mod^p` of an
/// m-out-of-n system of equal modules (PK eqs. 6–7 are its first two terms for (8, 7) and
/// (6, 6)). Returned for p = 0..=n; the lowest non-zero power is `n − m + 1` (a system that
/// sustains k = n − m faults has unreliability `O(Q_mod^{k+1})`).
///
/// `Q_s = Σ_{i=n−m+1}^{n} C(n, i) (1 − Q)^{n−i} Q^i`, so
/// `c_p = Σ_{i=n−m+1}^{p} (−1)^{p−i} C(n, i) C(n − i, p − i)`.
pub fn unreliability_coefficients(n: usize, m: usize) -> Result<Vec<i128>> {
    check_m(n, m)?;
    if n > 100 {
        return Err(FaultkinError::invalid(format!(
            "unreliability coefficients are computed exactly for n <= 100 modules, got n = {n}"
        )));
    }
    let binom = |a: usize, b: usize| -> i128 {
        if b > a {
            return 0;
        }
        let b = b.min(a - b);
        let mut c: i128 = 1;
        for i in 0..b {
            c = c * (a - i) as i128 / (i + 1) as i128;
        }
        c
    };
    let mut out = vec![0i128; n + 1];
    for (p, slot) in out.iter_mut().enumerate() {
        let mut c: i128 = 0;
        for i in (n - m + 1)..=p {
            let term = binom(n, i)
                .checked_mul(binom(n - i, p - i))
                .ok_or_else(|| FaultkinError::invalid("unreliability coefficient overflows"))?;
            c = if (p - i) % 2 == 0 { c + term } else { c - term };
        }
        *slot = c;
    }
    Ok(out)
}

/// Module reliability at time `t` for a constant failure rate `lambda`: `R(t) = e^{−λt}`.
pub fn exponential(lambda: f64, t: f64) -> Result<f64> {
    if !(lambda.is_finite() && lambda >= 0.0) {
        return Err(FaultkinError::invalid(format!(
            "failure rate must be finite and non-negative, got {lambda}"
        )));
    }
    if !(t.is_finite() && t >= 0.0) {
        return Err(FaultkinError::invalid(format!(
            "time must be finite and non-negative, got {t}"
        )));
    }
    Ok((-lambda * t).exp())
}

/// System reliability at time `t` of an m-out-of-n system whose modules have constant failure
/// rates `rates` (`R_i(t) = e^{−λ_i t}`).
pub fn system_reliability_at(rates: &[f64], m: usize, t: f64) -> Result<f64> {
    let rs = rates
        .iter()
        .map(|&l| exponential(l, t))
        .collect::<Result<Vec<f64>>>()?;
    k_out_of_n(&rs, m)
}

/// Mean time to failure `∫_0^∞ R_s(t) dt` of an m-out-of-n system of modules with constant
/// failure rates `rates`. Equal rates use the exact result `Σ_{i=m}^{n} 1/(i λ)`; unequal ones
/// integrate numerically (t = τ s/(1 − s), composite Simpson with 20 000 panels, relative error
/// below 1e-9 for the sizes of arms).
pub fn mttf(rates: &[f64], m: usize) -> Result<f64> {
    let n = rates.len();
    check_m(n, m)?;
    if m == 0 {
        return Ok(f64::INFINITY);
    }
    for (i, &l) in rates.iter().enumerate() {
        if !(l.is_finite() && l > 0.0) {
            return Err(FaultkinError::invalid(format!(
                "failure rate rates[{i}] must be finite and positive, got {l}"
            )));
        }
    }
    let l0 = rates[0];
    if rates.iter().all(|&l| (l - l0).abs() <= 1e-15 * l0) {
        return Ok((m..=n).map(|i| 1.0 / (i as f64 * l0)).sum());
    }
    let tau = n as f64 / rates.iter().sum::<f64>();
    let panels = 20_000usize;
    let h = 1.0 / panels as f64;
    let g = |s: f64| -> Result<f64> {
        if s >= 1.0 {
            return Ok(0.0);
        }
        let t = tau * s / (1.0 - s);
        let jac = tau / ((1.0 - s) * (1.0 - s));
        Ok(system_reliability_at(rates, m, t)? * jac)
    };
    let mut sum = g(0.0)? + g(1.0)?;
    for i in 1..panels {
        let w = if i % 2 == 1 { 4.0 } else { 2.0 };
        sum += w * g(i as f64 * h)?;
    }
    Ok(sum * h / 3.0)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    /// Direct enumeration of all 2^n failure sets.
    fn enumerate(rs: &[f64], m: usize) -> f64 {
        let n = rs.len();
        (0u32..(1 << n))
            .filter(|mask| mask.count_ones() as usize >= m)
            .map(|mask| {
                (0..n)
                    .map(|i| {
                        if mask & (1 << i) != 0 {
                            rs[i]
                        } else {
                            1.0 - rs[i]
                        }
                    })
                    .product::<f64>()
            })
            .sum()
    }

    #[test]
    fn dp_matches_enumeration() {
        let rs = [0.9, 0.5, 0.77, 0.99, 0.3, 0.61, 0.85];
        for m in 0..=rs.len() {
            let a = k_out_of_n(&rs, m).unwrap();
            let b = enumerate(&rs, m);
            assert!((a - b).abs() < 1e-14, "m = {m}: {a} vs {b}");
        }
    }

    #[test]
    fn eq4_and_crossover() {
        for r in [0.1, 0.5, 0.9] {
            let a = k_out_of_n_equal(r, 8, 7).unwrap();
            let b = r.powi(7) * (8.0 - 7.0 * r);
            assert!((a - b).abs() < 1e-14);
        }
        let c = crossover(8, 7, 6).unwrap().unwrap();
        assert!((c - 1.0 / 7.0).abs() < 1e-12, "{c}");
    }

    #[test]
    fn eq6_eq7_coefficients() {
        let ft = unreliability_coefficients(8, 7).unwrap();
        assert_eq!(&ft[..4], &[0, 0, 28, -112]);
        let base = unreliability_coefficients(6, 6).unwrap();
        assert_eq!(&base[..3], &[0, 6, -15]);
        assert_eq!(
            k_out_of_n(&[0.5], 2),
            Err(FaultkinError::invalid(
                "m (modules required) must not exceed n (modules present): m = 2, n = 1"
            ))
        );
    }
}
