//! Small statistics for the tolerance report: Wilson interval, quantiles, the
//! point-biserial correlation and a one-threshold split.

/// z for a two-sided 95 % interval.
pub const Z95: f64 = 1.959_963_984_540_054;

/// Wilson score interval for `k` successes in `n` trials at `z` (Wilson 1927; Newcombe
/// 1998, method 3). `[0, 1]` for `n = 0`.
pub fn wilson(k: u64, n: u64, z: f64) -> [f64; 2] {
    if n == 0 {
        return [0.0, 1.0];
    }
    let n_f = n as f64;
    let p = k as f64 / n_f;
    let z2 = z * z;
    let denom = 1.0 + z2 / n_f;
    let centre = (p + z2 / (2.0 * n_f)) / denom;
    let half = z * (p * (1.0 - p) / n_f + z2 / (4.0 * n_f * n_f)).sqrt() / denom;
    [(centre - half).max(0.0), (centre + half).min(1.0)]
}

/// The `q`-quantile (0–1) of sorted values, linear between order statistics (R's type 7).
pub fn quantile_sorted(sorted: &[f64], q: f64) -> Option<f64> {
    if sorted.is_empty() {
        return None;
    }
    let h = (sorted.len() - 1) as f64 * q.clamp(0.0, 1.0);
    let lo = h.floor() as usize;
    let hi = h.ceil() as usize;
    Some(sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo]))
}

/// Pearson correlation of `x` with the 0/1 indicator `y`: the point-biserial
/// correlation. `None` when either is constant.
pub fn point_biserial(x: &[f64], y: &[bool]) -> Option<f64> {
    let n = x.len() as f64;
    if x.is_empty() {
        return None;
    }
    let mx = x.iter().sum::<f64>() / n;
    let my = y.iter().filter(|b| **b).count() as f64 / n;
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (xi, yi) in x.iter().zip(y) {
        let dx = xi - mx;
        let dy = f64::from(u8::from(*yi)) - my;
        sxy += dx * dy;
        sxx += dx * dx;
        syy += dy * dy;
    }
    if sxx <= 0.0 || syy <= 0.0 {
        return None;
    }
    Some(sxy / (sxx * syy).sqrt())
}

/// The threshold `t` that best separates `fail` by "fails when `x > t`" (most samples
/// classified right; ties: the smallest `t`), over midpoints between sorted values.
pub fn split(x: &[f64], fail: &[bool]) -> Option<f64> {
    if x.is_empty() {
        return None;
    }
    let mut idx: Vec<usize> = (0..x.len()).collect();
    idx.sort_by(|a, b| x[*a].total_cmp(&x[*b]).then(a.cmp(b)));
    let total_fail = fail.iter().filter(|f| **f).count() as i64;
    // t below everything: every sample predicted to fail.
    let mut right = total_fail;
    let mut best = (right, x[idx[0]] - 1e-12);
    let mut k = 0;
    while k < idx.len() {
        // Move every sample with this x to "predicted pass".
        let v = x[idx[k]];
        while k < idx.len() && x[idx[k]] == v {
            right += if fail[idx[k]] { -1 } else { 1 };
            k += 1;
        }
        let t = if k < idx.len() {
            0.5 * (v + x[idx[k]])
        } else {
            v
        };
        if right > best.0 {
            best = (right, t);
        }
    }
    Some(best.1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_matches_published_values() {
        // Newcombe (1998), table I: 81/263 → 0.2553–0.3662; 0/10 → 0–0.2775.
        let [lo, hi] = wilson(81, 263, Z95);
        assert!(
            (lo - 0.2553).abs() < 5e-5 && (hi - 0.3662).abs() < 5e-5,
            "{lo} {hi}"
        );
        let [lo, hi] = wilson(0, 10, Z95);
        assert!(lo == 0.0 && (hi - 0.2775).abs() < 5e-5, "{hi}");
        let [lo, hi] = wilson(15, 148, Z95);
        assert!(
            (lo - 0.0624).abs() < 5e-5 && (hi - 0.1605).abs() < 5e-5,
            "{lo} {hi}"
        );
    }

    #[test]
    fn quantiles_interpolate() {
        let v = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(quantile_sorted(&v, 0.5), Some(3.0));
        assert_eq!(quantile_sorted(&v, 0.05), Some(1.2));
        assert_eq!(quantile_sorted(&[], 0.5), None);
    }

    #[test]
    fn point_biserial_of_a_perfect_split_is_high() {
        let x: Vec<f64> = (0..100).map(f64::from).collect();
        let y: Vec<bool> = (0..100).map(|i| i >= 50).collect();
        let r = point_biserial(&x, &y).unwrap();
        // x uniform on 0..99, split at the median: r = (75 − 25)·0.5 / σx = 0.866.
        assert!((r - 0.866).abs() < 0.01, "{r}");
        assert_eq!(point_biserial(&x, &[false; 100]), None);
    }

    #[test]
    fn split_finds_the_threshold() {
        let x: Vec<f64> = (0..100).map(|i| f64::from(i) * 0.1).collect();
        let y: Vec<bool> = x.iter().map(|v| *v > 3.05).collect();
        let t = split(&x, &y).unwrap();
        assert!((t - 3.05).abs() < 1e-9, "{t}");
    }
}
