//! Equivalent degrees of freedom and χ² confidence intervals of the overlapping Allan variance.
//!
//! The EDF depends on the noise type: power-law noise of the rate (the "frequency" of time and frequency
//! work) with spectrum ∝ f^α, α = 2 white angle noise (quantization), 1 flicker angle noise, 0 white rate
//! noise (angle random walk), −1 flicker rate noise (bias instability), −2 rate random walk. It is computed
//! by the algorithm of Greenhall & Riley ("Uncertainty of stability variances based on finite differences",
//! 35th PTTI, 2003), which Stable32 uses; the noise type at each τ by the lag-1 autocorrelation method of
//! Riley & Greenhall (2004).

use statrs::distribution::{ChiSquared, ContinuousCDF, Normal};

/// Which variant of Greenhall & Riley's EDF the intervals use for the rate noises (α ≤ 0).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CiModel {
    /// Variant (b), F → ∞: the phase sampled at the sample times, which is what rate samples are.
    #[default]
    Exact,
    /// Variant (a), F = m, as Stable32 and AllanTools compute it, so that their printed bounds are reproduced.
    Stable32,
}

impl CiModel {
    pub fn from_name(name: &str) -> Result<Self, crate::OptionError> {
        match name {
            "exact" => Ok(Self::Exact),
            "stable32" => Ok(Self::Stable32),
            other => Err(crate::OptionError::new(
                "ciModel",
                format!("unknown model \"{other}\"; expected \"exact\" or \"stable32\""),
            )),
        }
    }
}

/// Two-sided probability of the default interval reported as `adevLo..adevHi`: one sigma of a normal law.
pub const CONFIDENCE: f64 = 0.682_689_492_137_085_9;

/// EDF of the overlapping AVAR for white rate noise by the classic closed form (Howe, Allan & Barnes 1981;
/// NIST SP 1065 Table 5): `edf = [3(N−1)/2m − 2(N−2)/N]·4m²/(4m²+5)`, `N` phase points; with gaps
/// `N = C + 2m` from the `C` valid terms. Used where the noise type is not identified (DAVAR windows).
pub fn edf_white_rate(m: u32, valid_terms: u64) -> f64 {
    if valid_terms == 0 {
        return f64::NAN;
    }
    let m = m as f64;
    let n = valid_terms as f64 + 2.0 * m;
    let edf =
        (3.0 * (n - 1.0) / (2.0 * m) - 2.0 * (n - 2.0) / n) * 4.0 * m * m / (4.0 * m * m + 5.0);
    // With very few terms the formula can dip below one degree of freedom, which a single term always has.
    edf.max(1.0)
}

/// Greenhall & Riley's `sw(t)` (their eq. 7) for noise exponent `alpha` (−2…2 here, −4…2 in general).
fn sw(t: f64, alpha: i32) -> f64 {
    let log_term = |power: i32| {
        if t == 0.0 {
            0.0
        } else {
            t.powi(power) * t.abs().ln()
        }
    };
    match alpha {
        2 => -t.abs(),
        1 => log_term(2),
        0 => t.abs().powi(3),
        -1 => log_term(4),
        -2 => t.abs().powi(5),
        -3 => log_term(6),
        _ => t.abs().powi(7),
    }
}

/// `sx(t)` (eq. 8); `f = None` is the limit F → ∞.
fn sx(t: f64, f: Option<f64>, alpha: i32) -> f64 {
    match f {
        None => sw(t, alpha + 2),
        Some(f) => f * f * (2.0 * sw(t, alpha) - sw(t - 1.0 / f, alpha) - sw(t + 1.0 / f, alpha)),
    }
}

/// `sz(t)` (eq. 9) for differences of order `d` (1 frequency, 2 Allan, 3 Hadamard): Σ_k (−1)^k C(2d, d+k) sx(t+k).
fn sz(t: f64, f: Option<f64>, alpha: i32, d: u32) -> f64 {
    let d = d as i32;
    (-d..=d)
        .map(|k| {
            let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
            sign * binomial(2 * d, d + k) * sx(t + k as f64, f, alpha)
        })
        .sum()
}

fn binomial(n: i32, k: i32) -> f64 {
    (0..k).fold(1.0, |c, i| c * (n - i) as f64 / (i + 1) as f64)
}

/// The basic sum (eq. 10).
fn basic_sum(j: f64, m_terms: f64, s: f64, f: Option<f64>, alpha: i32, d: u32) -> f64 {
    let term = |k: f64| sz(k / s, f, alpha, d).powi(2);
    let mut sum = term(0.0) + (1.0 - j / m_terms) * term(j);
    let mut k = 1.0;
    while k < j {
        sum += 2.0 * (1.0 - k / m_terms) * term(k);
        k += 1.0;
    }
    sum
}

/// Beyond this many lags the sum is replaced by Greenhall & Riley's asymptotic forms.
const J_MAX: f64 = 100.0;

/// Greenhall & Riley's Table 1 (modified variances) and Table 2 (unmodified), (a0, a1) by α = 2 … −2 and d = 1 … 3;
/// NaN where the variance does not converge.
const TABLE1: [[(f64, f64); 3]; 5] = [
    [
        (2.0 / 3.0, 1.0 / 3.0),
        (7.0 / 9.0, 0.5),
        (22.0 / 25.0, 2.0 / 3.0),
    ],
    [(0.840, 0.345), (0.997, 0.616), (1.141, 0.843)],
    [(1.079, 0.368), (1.033, 0.607), (1.184, 0.848)],
    [(f64::NAN, f64::NAN), (1.048, 0.534), (1.180, 0.816)],
    [(f64::NAN, f64::NAN), (1.302, 0.535), (1.175, 0.777)],
];
const TABLE2: [[(f64, f64); 3]; 5] = [
    [(1.5, 0.5), (35.0 / 18.0, 1.0), (231.0 / 100.0, 1.5)],
    [(78.6, 25.2), (790.0, 410.0), (9950.0, 6520.0)],
    [
        (2.0 / 3.0, 1.0 / 6.0),
        (2.0 / 3.0, 1.0 / 3.0),
        (7.0 / 9.0, 0.5),
    ],
    [(f64::NAN, f64::NAN), (0.852, 0.375), (0.997, 0.617)],
    [(f64::NAN, f64::NAN), (1.079, 0.368), (1.033, 0.607)],
];
/// Table 3, (b0, b1) for flicker angle noise by d.
const TABLE3: [(f64, f64); 3] = [(6.0, 4.0), (15.23, 12.0), (47.8, 40.0)];

/// Which variance an EDF is for: differences of order `d` (2 Allan, 3 Hadamard), overlapping (stride S = m) or
/// not (S = 1), modified (filter F = 1) or not (F = m).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Variance {
    pub d: u32,
    pub overlapping: bool,
    pub modified: bool,
}

impl Variance {
    const fn new(d: u32, overlapping: bool, modified: bool) -> Self {
        Self {
            d,
            overlapping,
            modified,
        }
    }
}

/// The Allan variance, non-overlapping.
pub const ALLAN: Variance = Variance::new(2, false, false);
/// The overlapping Allan variance.
pub const OVERLAPPING_ALLAN: Variance = Variance::new(2, true, false);
/// The modified Allan variance (overlapping).
pub const MODIFIED_ALLAN: Variance = Variance::new(2, true, true);
/// The Hadamard variance, non-overlapping.
pub const HADAMARD: Variance = Variance::new(3, false, false);
/// The overlapping Hadamard variance.
pub const OVERLAPPING_HADAMARD: Variance = Variance::new(3, true, false);

/// EDF of the overlapping Allan variance (d = 2, F = S = m) at averaging factor `m` with `terms` valid second
/// differences, for noise exponent `alpha`, by Greenhall & Riley (2003), their cases 2–4 and Tables 2–3.
pub fn edf_overlapping_allan(alpha: i32, m: u32, terms: u64) -> f64 {
    edf_overlapping_allan_model(alpha, m, terms, CiModel::Exact)
}

/// [`edf_overlapping_allan`] in the chosen variant for α ≤ 0.
pub fn edf_overlapping_allan_model(alpha: i32, m: u32, terms: u64, model: CiModel) -> f64 {
    edf_greenhall(alpha, OVERLAPPING_ALLAN, m, terms, model)
}

/// EDF of `variance` at averaging factor `m` from its `terms` (Greenhall & Riley's M) for noise exponent `alpha`
/// (Greenhall & Riley, "Uncertainty of stability variances based on finite differences", PTTI 2003: cases 1–4,
/// Tables 1–3).
pub fn edf_greenhall(alpha: i32, variance: Variance, m: u32, terms: u64, model: CiModel) -> f64 {
    if terms == 0 {
        return f64::NAN;
    }
    let alpha = alpha.clamp(-2, 2);
    let d = variance.d.clamp(1, 3);
    let row = (2 - alpha) as usize;
    let col = (d - 1) as usize;
    let (m, big_m) = (m as f64, terms as f64);
    let s = if variance.overlapping { m } else { 1.0 };
    let df = d as f64;
    let j = big_m.min((df + 1.0) * s);
    let r = big_m / s;
    let inverse = if variance.modified {
        // Case 1, modified variances (F = 1), every α.
        let f = Some(1.0);
        if j <= J_MAX {
            basic_sum(j, big_m, s, f, alpha, d) / (sz(0.0, f, alpha, d).powi(2) * big_m)
        } else if r > df + 1.0 {
            let (a0, a1) = TABLE1[row][col];
            (a0 - a1 / r) / r
        } else {
            let m_prime = J_MAX / r;
            basic_sum(J_MAX, J_MAX, m_prime, f, alpha, d) / (sz(0.0, f, alpha, d).powi(2) * J_MAX)
        }
    } else {
        match alpha {
            // Case 4, white angle noise: closed form, a0 = C(4d, 2d)/C(2d, d)², a1 = d/2.
            2 => {
                if r.ceil() <= df && d == 2 {
                    // Not covered by the paper's closed form: the classic formula (NIST SP 1065 Table 5).
                    let n = big_m + 2.0 * m;
                    return ((n + 1.0) * (n - 2.0 * m) / (2.0 * (n - m))).max(1.0);
                }
                let a0 =
                    binomial(4 * d as i32, 2 * d as i32) / binomial(2 * d as i32, d as i32).powi(2);
                (a0 - (df / 2.0) / r) / big_m
            }
            // Case 3, flicker angle noise.
            1 => {
                let (a0, a1) = TABLE2[row][col];
                let (b0, b1) = TABLE3[col];
                if j <= J_MAX {
                    basic_sum(j, big_m, s, Some(m), 1, d) / (sz(0.0, Some(m), 1, d).powi(2) * big_m)
                } else if r > df + 1.0 {
                    (a0 - a1 / r) / ((b0 + b1 * m.ln()).powi(2) * r)
                } else {
                    let m_prime = J_MAX / r;
                    basic_sum(J_MAX, J_MAX, m_prime, Some(m_prime), 1, d)
                        / ((b0 + b1 * m.ln()).powi(2) * J_MAX)
                }
            }
            // Case 2, α ≤ 0: rate noises.
            _ => {
                // Greenhall & Riley's variant (b), F → ∞: the phase sampled at the sample times, which is what a
                // rate sample (the average over its interval) makes of it. Their variant (a), F = m, models an
                // extra averaging a gyro's samples do not have: on white rate noise at m = 1 it gives 782 degrees
                // of freedom where the exact value is 4n²/(6n−2) = 666 (n = 999 terms). Stable32 uses (a).
                let filter = |f: f64| match model {
                    CiModel::Exact => None,
                    CiModel::Stable32 => Some(f),
                };
                if j <= J_MAX {
                    basic_sum(j, big_m, s, filter(m), alpha, d)
                        / (sz(0.0, filter(m), alpha, d).powi(2) * big_m)
                } else if r > df + 1.0 {
                    let (a0, a1) = TABLE2[row][col];
                    (a0 - a1 / r) / r
                } else {
                    let m_prime = J_MAX / r;
                    basic_sum(J_MAX, J_MAX, m_prime, filter(m_prime), alpha, d)
                        / (sz(0.0, filter(m), alpha, d).powi(2) * J_MAX)
                }
            }
        }
    };
    if inverse.is_finite() && inverse > 0.0 {
        (1.0 / inverse).max(1.0)
    } else {
        f64::NAN
    }
}

/// The noise exponent α at averaging factor `m`, from the data at that τ alone (as Stable32 does, so that α never
/// depends on which other τ are asked): the lag-1 autocorrelation where at least 30 blocks of m complete samples
/// remain; below, the B1 ratio of the same block means, with the R(n) ratio telling white from flicker angle
/// noise; with fewer than `MIN_B1_BLOCKS` blocks, the identification at the largest m that still has that many.
/// `model` chooses the N of the B1 expectations: the block means measured (exact), or `terms(m)`, the number of
/// terms of the estimator the type is for at the m identified, as Stable32 counts them.
pub fn identify_noise(
    rate: &[f64],
    m: usize,
    model: CiModel,
    terms: &dyn Fn(usize) -> u64,
) -> Option<i32> {
    let requested = m.max(1);
    let m = if rate.len() / requested < MIN_B1_BLOCKS && rate.len() >= MIN_B1_BLOCKS {
        rate.len() / MIN_B1_BLOCKS
    } else {
        requested
    };
    let blocks = block_means(rate, m);
    identify_noise_acf(&blocks).or_else(|| {
        let count = match model {
            CiModel::Exact => blocks.len(),
            CiModel::Stable32 => terms(m).max(2) as usize,
        };
        identify_noise_b1(&blocks, count).map(|alpha| {
            if alpha == 2 {
                identify_angle_noise(rate, m).unwrap_or(2)
            } else {
                alpha
            }
        })
    })
}

/// White (α = 2) or flicker (α = 1) angle noise by R(n) = Mod σ²/σ² at averaging factor n = m (Riley, Handbook
/// of Frequency Stability Analysis, NIST SP 1065 §5.6): 1/n for white, 3.37/(1.038 + 3 ln(πn)) for flicker
/// (bandwidth 1/(2τ0)); the boundary is their geometric mean. `None` with missing samples or too few of them.
fn identify_angle_noise(rate: &[f64], m: usize) -> Option<i32> {
    if rate.iter().any(|w| w.is_nan()) || rate.len() < 3 * m + 1 {
        return None;
    }
    // Phase x[k] = Σ_{j<k} w[j] (τ0 cancels in the ratio), its second differences over m, and their sums over
    // m consecutive starts for the modified variance (NIST SP 1065 eq. 14).
    let mut x = Vec::with_capacity(rate.len() + 1);
    x.push(0.0);
    for w in rate {
        x.push(x.last().unwrap() + w);
    }
    let d: Vec<f64> = (0..x.len() - 2 * m)
        .map(|i| x[i + 2 * m] - 2.0 * x[i + m] + x[i])
        .collect();
    let avar = d.iter().map(|v| v * v).sum::<f64>() / d.len() as f64;
    let mut window: f64 = d[..m].iter().sum();
    let mut mod_sum = window * window;
    for i in m..d.len() {
        window += d[i] - d[i - m];
        mod_sum += window * window;
    }
    let mvar = mod_sum / (d.len() - m + 1) as f64 / (m * m) as f64;
    if !(avar > 0.0) {
        return None;
    }
    let n = m as f64;
    let (white, flicker) = (
        1.0 / n,
        3.37 / (1.038 + 3.0 * (std::f64::consts::PI * n).ln()),
    );
    Some(if mvar / avar < (white * flicker).sqrt() {
        2
    } else {
        1
    })
}

/// Means of the consecutive blocks of `m` samples that have no missing sample.
fn block_means(rate: &[f64], m: usize) -> Vec<f64> {
    rate.chunks_exact(m.max(1))
        .filter(|b| b.iter().all(|v| !v.is_nan()))
        .map(|b| b.iter().sum::<f64>() / m as f64)
        .collect()
}

/// α from the block means by their lag-1 autocorrelation (Riley & Greenhall 2004): detrend, difference d times
/// until ρ = r1/(1+r1) < 0.25 (at most twice), then α = −2ρ − 2d rounded. `None` below 30 blocks.
fn identify_noise_acf(blocks: &[f64]) -> Option<i32> {
    if blocks.len() < 30 {
        return None;
    }
    let mut x = blocks.to_vec();
    detrend_linear(&mut x);
    let mut d = 0;
    loop {
        let r1 = lag1_autocorrelation(&x);
        let rho = r1 / (1.0 + r1);
        if rho < 0.25 || d >= 2 {
            return Some(((-2.0 * rho).round() as i32 - 2 * d).clamp(-2, 2));
        }
        x = x.windows(2).map(|p| p[1] - p[0]).collect();
        d += 1;
    }
}

/// Fewest block means the B1 ratio is read from. With fewer, its scatter spans the neighbouring noise types; the
/// longest τ then take the type identified at the largest m that still leaves this many. (This rule reproduces
/// 65 of the 66 noise types Stable32 printed in the peer OADEV tables; four blocks reproduced 59.)
const MIN_B1_BLOCKS: usize = 10;

/// α where too few blocks remain for the autocorrelation: the B1 ratio (Barnes), the sample variance of the
/// block means over their own (non-overlapping) Allan variance, against its expectation for each power law
/// AVAR ∝ τ^μ with N = `count` (Howe, Beard, Greenhall & Riley, PTTI 2000, Table 3: N(N+1)/6, N/2,
/// N ln N/(2(N−1) ln 2), 1, (N²−1)/(1.5 N(N−1)) for μ = 2 … −2). The measured ratio is tested from the largest μ
/// down against the boundaries between neighbours (their geometric mean; the arithmetic one between μ = 2 and
/// 1), as Stable32 does. White and flicker angle noise share μ = −2 and come out as α = 2 here. `None` below
/// 4 blocks.
fn identify_noise_b1(blocks: &[f64], count: usize) -> Option<i32> {
    let n = blocks.len() as f64;
    if blocks.len() < 4 {
        return None;
    }
    let mean = blocks.iter().sum::<f64>() / n;
    let variance = blocks.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    let avar = blocks
        .windows(2)
        .map(|p| (p[1] - p[0]).powi(2))
        .sum::<f64>()
        / (2.0 * (n - 1.0));
    if !(avar > 0.0 && avar.is_finite()) {
        return None;
    }
    let b1 = variance / avar;
    let n = count as f64;
    let expected = |mu: i32| -> f64 {
        match mu {
            2 => n * (n + 1.0) / 6.0,
            1 => n / 2.0,
            0 => n * n.ln() / (2.0 * (n - 1.0) * 2f64.ln()),
            -1 => 1.0,
            _ => (n * n - 1.0) / (1.5 * n * (n - 1.0)),
        }
    };
    // (α, μ = −α − 1) from the top; μ = 2 (flicker walk of frequency) is reported as the nearest α, −2.
    const TYPES: [(i32, i32); 5] = [(-2, 2), (-2, 1), (-1, 0), (0, -1), (2, -2)];
    let found = TYPES.windows(2).find(|pair| {
        let (above, below) = (expected(pair[0].1), expected(pair[1].1));
        let boundary = if pair[0].1 == 2 {
            0.5 * (above + below)
        } else {
            (above * below).sqrt()
        };
        b1 > boundary
    });
    Some(found.map_or(2, |pair| pair[0].0))
}

fn lag1_autocorrelation(x: &[f64]) -> f64 {
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    let num: f64 = x.windows(2).map(|p| (p[0] - mean) * (p[1] - mean)).sum();
    let den: f64 = x.iter().map(|v| (v - mean).powi(2)).sum();
    if den > 0.0 {
        num / den
    } else {
        0.0
    }
}

/// Removes the least-squares straight line (a frequency drift, in time-and-frequency terms).
fn detrend_linear(x: &mut [f64]) {
    let n = x.len() as f64;
    let t_mean = (n - 1.0) / 2.0;
    let x_mean = x.iter().sum::<f64>() / n;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (i, v) in x.iter().enumerate() {
        let dt = i as f64 - t_mean;
        sxy += dt * (v - x_mean);
        sxx += dt * dt;
    }
    let slope = if sxx > 0.0 { sxy / sxx } else { 0.0 };
    for (i, v) in x.iter_mut().enumerate() {
        *v -= x_mean + slope * (i as f64 - t_mean);
    }
}

/// Confidence surfaces of a DAVAR (`avar`, `valid` row-major `[window][tau]` at averaging factors `m`): each
/// cell's EDF from its own valid-term count (white-rate closed form) and its `confidence` interval of ADEV.
pub fn davar_intervals(
    m: &[u32],
    avar: &[f64],
    valid: &[u32],
    confidence: f64,
) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let cells = avar.len();
    let (mut edf, mut lo, mut hi) = (
        Vec::with_capacity(cells),
        Vec::with_capacity(cells),
        Vec::with_capacity(cells),
    );
    // The EDF and the χ² quantiles depend on (m, valid terms) only, which rarely change from one window to the
    // next: each τ keeps the last ones it computed.
    let mut last: Vec<Option<(u32, f64, Option<(f64, f64)>)>> = vec![None; m.len()];
    for (cell, (&a, &v)) in avar.iter().zip(valid).enumerate() {
        let j = cell % m.len();
        if !a.is_finite() {
            edf.push(f64::NAN);
            lo.push(f64::NAN);
            hi.push(f64::NAN);
            continue;
        }
        let (e, tails) = match last[j] {
            Some((seen, e, tails)) if seen == v => (e, tails),
            _ => {
                let e = edf_white_rate(m[j], v as u64);
                let tails = chi2_tails(e, confidence);
                last[j] = Some((v, e, tails));
                (e, tails)
            }
        };
        let (l, h) = interval_from_tails(a, e, tails);
        edf.push(e);
        lo.push(l);
        hi.push(h);
    }
    (edf, lo, hi)
}

/// The χ² quantiles `(χ²_{(1+p)/2}, χ²_{(1−p)/2})` of `edf` degrees of freedom, if `edf` is usable.
fn chi2_tails(edf: f64, confidence: f64) -> Option<(f64, f64)> {
    if !(edf.is_finite() && edf > 0.0) {
        return None;
    }
    let chi2 = ChiSquared::new(edf).ok()?;
    let quantile = |p: f64| {
        let q = chi2.inverse_cdf(p);
        // statrs' inversion can fail for very large EDF (hundreds of thousands): there the Wilson–Hilferty
        // form k(1 − 2/9k + z·√(2/9k))³ is exact to far better than the interval needs.
        if q.is_finite() && q > 0.0 {
            q
        } else {
            let z = Normal::new(0.0, 1.0)
                .expect("the standard normal")
                .inverse_cdf(p);
            let c = 2.0 / (9.0 * edf);
            edf * (1.0 - c + z * c.sqrt()).powi(3)
        }
    };
    Some((
        quantile((1.0 + confidence) / 2.0),
        quantile((1.0 - confidence) / 2.0),
    ))
}

fn interval_from_tails(avar: f64, edf: f64, tails: Option<(f64, f64)>) -> (f64, f64) {
    match tails {
        Some((upper_tail, lower_tail)) if avar.is_finite() => (
            (avar * edf / upper_tail).sqrt(),
            (avar * edf / lower_tail).sqrt(),
        ),
        _ => (f64::NAN, f64::NAN),
    }
}

/// The `confidence` interval of σ from σ̂² and its EDF: `σ̂²·edf/χ²_{(1±p)/2}(edf)` (NIST SP 1065 eq. 42).
pub fn adev_interval(avar: f64, edf: f64, confidence: f64) -> (f64, f64) {
    interval_from_tails(avar, edf, chi2_tails(edf, confidence))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::simulate;

    #[test]
    fn edf_grows_with_terms_and_shrinks_with_m() {
        assert!(edf_white_rate(1, 1000) > edf_white_rate(1, 100));
        assert!(edf_white_rate(1, 1000) > edf_white_rate(10, 1000));
        let e = edf_white_rate(1, 999);
        assert!(
            (e - (1500.0 - 2.0 * 999.0 / 1001.0) * 4.0 / 9.0).abs() < 1e-9,
            "{e}"
        );
    }

    #[test]
    fn greenhall_edf_agrees_with_the_closed_forms_where_they_hold() {
        // White rate noise, many terms: Greenhall's asymptote (1/r)(2/3 − 1/3r), r = C/m, against NIST's
        // closed form; and the exact sum at small m against the same closed form.
        for (m, terms) in [
            (1u32, 999u64),
            (4, 993),
            (16, 969),
            (64, 5000),
            (256, 100_000),
        ] {
            let greenhall = edf_overlapping_allan(0, m, terms);
            let classic = edf_white_rate(m, terms);
            assert!(
                (greenhall / classic - 1.0).abs() < 0.05,
                "m = {m}: {greenhall} vs {classic}"
            );
        }
        // Rate random walk has far fewer degrees of freedom than white noise at the same τ.
        assert!(edf_overlapping_allan(-2, 64, 5000) < 0.7 * edf_overlapping_allan(0, 64, 5000));
        // Continuous across the case boundaries (J = 100 and r = 3).
        for alpha in [-2, -1, 0, 1] {
            let below = edf_overlapping_allan(alpha, 33, 2000);
            let above = edf_overlapping_allan(alpha, 34, 2000);
            assert!(
                (below / above - 1.0).abs() < 0.15,
                "α = {alpha}: {below} vs {above}"
            );
        }
    }

    #[test]
    fn greenhall_edf_equals_allantools_where_both_use_the_same_variant() {
        // AllanTools 2019 `edf_greenhall(alpha, d=2, m, N, overlapping=True)`, N = 100001 phase points (1001 for
        // α = 2). Below m = 34 AllanTools uses variant (a) for α ≤ 0, which this crate replaces (see above).
        let reference = [
            (1, 34, 12322.95369326853),
            (1, 1000, 1200.7473374792703),
            (0, 34, 4409.5589511366015),
            (0, 100, 1497.765375936081),
            (0, 1000, 147.75534611439883),
            (-1, 64, 1832.1078521374293),
            (-1, 1000, 115.54357572543017),
            (-2, 34, 2724.32528124794),
            (-2, 1000, 91.14295421785638),
        ];
        for (alpha, m, want) in reference {
            let got = edf_overlapping_allan(alpha, m, 100_001 - 2 * m as u64);
            assert!(
                (got / want - 1.0).abs() < 1e-9,
                "α = {alpha}, m = {m}: {got} vs {want}"
            );
        }
        for (m, want) in [
            (1, 514.0360545969612),
            (16, 502.610937639397),
            (64, 466.5619834710743),
        ] {
            let got = edf_overlapping_allan(2, m, 1001 - 2 * m as u64);
            assert!(
                (got / want - 1.0).abs() < 1e-9,
                "α = 2, m = {m}: {got} vs {want}"
            );
        }
    }

    #[test]
    fn noise_types_are_identified() {
        let white = simulate::white(20_000, 1.0, 1);
        let walk: Vec<f64> = white
            .iter()
            .scan(0.0, |s, v| {
                *s += v;
                Some(*s)
            })
            .collect();
        let angle: Vec<f64> = white.windows(2).map(|p| p[1] - p[0]).collect();
        for m in [1, 4, 16, 64] {
            assert_eq!(
                identify_noise_acf(&block_means(&white, m)),
                Some(0),
                "white, m = {m}"
            );
            assert_eq!(
                identify_noise_acf(&block_means(&walk, m)),
                Some(-2),
                "walk, m = {m}"
            );
        }
        assert_eq!(identify_noise_acf(&block_means(&angle, 1)), Some(2));
        assert_eq!(
            identify_noise_acf(&block_means(&white, 1000)),
            None,
            "20 blocks are too few"
        );
        // B1 for the few-block cases (20 blocks), over 40 records each: white rate
        // noise, a rate random walk, and white angle noise told from flicker by R(n). With 20 blocks B1 is a
        // noisy statistic: most, not all, records are typed right.
        let share = |make: &dyn Fn(u64) -> Vec<f64>, m: usize, alpha: i32| {
            (0..40)
                .filter(|&s| identify_noise(&make(s), m, CiModel::Exact, &|_| 0) == Some(alpha))
                .count()
        };
        let white_of = |s: u64| simulate::white(20_000, 1.0, 300 + s);
        let walk_of = |s: u64| {
            white_of(s)
                .iter()
                .scan(0.0, |acc, v| {
                    *acc += v;
                    Some(*acc)
                })
                .collect()
        };
        let angle_of = |s: u64| {
            let x = simulate::white(200_001, 1.0, 400 + s);
            x.windows(2).map(|p| p[1] - p[0]).collect()
        };
        assert!(share(&white_of, 1000, 0) >= 28, "white");
        assert!(share(&walk_of, 1000, -2) >= 28, "walk");
        assert!(share(&angle_of, 10_000, 2) >= 28, "white angle noise");
    }

    #[test]
    fn davar_surfaces_cover_the_true_adev_of_white_noise() {
        // 200 records × 16 windows of white noise σ = 1 (true ADEV(m) = 1/√m): the 68.3 % cells cover it in
        // 65–71.6 % of cells at each τ.
        use crate::stats::{Davar, DavarConfig, TauGrid};
        let cfg = DavarConfig {
            taus: TauGrid::Explicit(vec![1, 8, 64]),
            ..DavarConfig::new(1.0, 2000, 2000)
        };
        let mut covered = [0u32; 3];
        let mut cells = 0;
        for seed in 0..200 {
            let w = Davar::run(&cfg, &simulate::white(32_000, 1.0, 40_000 + seed)).unwrap();
            let (_, lo, hi) = davar_intervals(&[1, 8, 64], &w.avar, &w.terms_valid, CONFIDENCE);
            for (cell, (l, h)) in lo.iter().zip(&hi).enumerate() {
                let truth = (1.0 / [1.0, 8.0, 64.0][cell % 3] as f64).sqrt();
                covered[cell % 3] += (*l <= truth && truth <= *h) as u32;
            }
            cells += w.count() as u32;
        }
        for c in covered {
            let share = c as f64 / cells as f64;
            assert!((0.65..=0.716).contains(&share), "{covered:?} of {cells}");
        }
    }

    #[test]
    fn interval_brackets_the_estimate_and_narrows_with_edf() {
        let (lo, hi) = adev_interval(4.0, 10.0, CONFIDENCE);
        assert!(lo < 2.0 && 2.0 < hi);
        let (lo2, hi2) = adev_interval(4.0, 1000.0, CONFIDENCE);
        assert!(hi2 - lo2 < hi - lo);
        assert!(((hi2 - lo2) / 2.0 / 2.0 - 1.0 / (2000f64).sqrt()).abs() < 2e-3);
        let (lo95, hi95) = adev_interval(4.0, 10.0, 0.95);
        assert!(lo95 < lo && hi95 > hi);
        assert!(adev_interval(f64::NAN, 3.0, CONFIDENCE).0.is_nan());
    }

    #[test]
    fn intervals_hold_for_very_large_edf() {
        // Hundreds of thousands of degrees of freedom (a modified Allan variance at m = 2 of 720,000 samples):
        // the interval still brackets the value, by about 1/√(2·edf).
        for edf in [336_622.05, 1e6, 5e7] {
            let (lo, hi) = adev_interval(1.0, edf, CONFIDENCE);
            assert!(lo < 1.0 && 1.0 < hi, "edf {edf}: {lo}..{hi}");
            assert!(
                ((hi - lo) / 2.0 * (2.0 * edf).sqrt() - 1.0).abs() < 0.01,
                "edf {edf}: {lo}..{hi}"
            );
        }
    }
}
