//! A seeded, bounded, derivative-free minimiser for the law tuning of `diveplane tune`: a
//! Latin-hypercube stage followed by Nelder-Mead (Nelder & Mead, *Comput. J.* 7, 1965,
//! with the standard coefficients reflection 1, expansion 2, contraction 1/2, shrink 1/2;
//! Lagarias et al., *SIAM J. Optim.* 9, 1998), restarted around the best point when the
//! simplex collapses, all on the unit box `[0, 1]^n` (points are clamped onto it).
//!
//! The budget counts evaluations of `f`, the start point included; the stages split it
//! as: the start point, then `min(4 n, budget / 4)` Latin-hypercube points, then
//! Nelder-Mead from the best point so far until the budget is spent. The best point is
//! never worse than the start point (it is the first evaluation). The sequence of points
//! depends only on `seed` and on the values `f` returns (SplitMix64 draws).

/// SplitMix64 (Steele, Lea & Flood 2014): the generator the sweeps use.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The outcome of [`minimise`].
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Minimum {
    /// The best point found (unit box).
    pub x: Vec<f64>,
    /// f there.
    pub value: f64,
    /// f at the start point.
    pub start_value: f64,
    /// Evaluations spent (= the budget, unless it was below 1).
    pub evaluations: usize,
}

/// Keeps the evaluation count and the best point.
struct Counter<'a, F> {
    f: &'a mut F,
    left: usize,
    used: usize,
    best: Option<(Vec<f64>, f64)>,
}

impl<F: FnMut(&[f64]) -> f64> Counter<'_, F> {
    /// f at `x` (clamped onto the box), or None once the budget is spent. A NaN counts as +inf.
    fn eval(&mut self, x: &mut [f64]) -> Option<f64> {
        if self.left == 0 {
            return None;
        }
        for v in x.iter_mut() {
            *v = v.clamp(0.0, 1.0);
        }
        self.left -= 1;
        self.used += 1;
        let y = (self.f)(x);
        let y = if y.is_nan() { f64::INFINITY } else { y };
        if self.best.as_ref().is_none_or(|(_, b)| y < *b) {
            self.best = Some((x.to_vec(), y));
        }
        Some(y)
    }
}

/// Minimises `f` over `[0, 1]^n` from `start`, with at most `budget` evaluations.
pub(crate) fn minimise<F: FnMut(&[f64]) -> f64>(mut f: F, start: &[f64], budget: usize, seed: u64) -> Minimum {
    let n = start.len();
    let mut rng = SplitMix64(seed);
    let mut c = Counter { f: &mut f, left: budget.max(1), used: 0, best: None };
    let mut x0 = start.to_vec();
    let start_value = c.eval(&mut x0).expect("budget >= 1");
    // Latin hypercube: one point per stratum of each coordinate, strata shuffled per axis.
    let m = (4 * n).min(budget / 4);
    let mut strata: Vec<Vec<usize>> = (0..n).map(|_| (0..m).collect()).collect();
    for s in strata.iter_mut() {
        for i in (1..s.len()).rev() {
            let j = (rng.next_u64() % (i as u64 + 1)) as usize;
            s.swap(i, j);
        }
    }
    #[allow(clippy::needless_range_loop)] // k is the stratum on every axis
    for k in 0..m {
        let mut x: Vec<f64> = (0..n).map(|d| (strata[d][k] as f64 + rng.unit()) / m as f64).collect();
        if c.eval(&mut x).is_none() {
            break;
        }
    }
    // Nelder-Mead from the best point, restarted with a smaller simplex when it collapses.
    let mut step = 0.15;
    while c.left > 0 {
        let (centre, centre_value) = c.best.clone().expect("evaluated");
        nelder_mead(&mut c, &centre, centre_value, step);
        step = (step * 0.5).max(1e-3);
    }
    let (x, value) = c.best.expect("evaluated");
    Minimum { x, value, start_value, evaluations: c.used }
}

/// One Nelder-Mead run from `centre` with an axis simplex of side `step`, until the
/// simplex's spread in f and in x is below 1e-9 or the budget is spent.
fn nelder_mead<F: FnMut(&[f64]) -> f64>(c: &mut Counter<'_, F>, centre: &[f64], centre_value: f64, step: f64) {
    let n = centre.len();
    let mut simplex: Vec<(Vec<f64>, f64)> = vec![(centre.to_vec(), centre_value)];
    for d in 0..n {
        let mut x = centre.to_vec();
        // Step inward when the centre is near the upper face.
        x[d] += if x[d] + step <= 1.0 { step } else { -step };
        let Some(y) = c.eval(&mut x) else { return };
        simplex.push((x, y));
    }
    loop {
        simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
        let spread_f = simplex[n].1 - simplex[0].1;
        let spread_x = simplex[1..]
            .iter()
            .flat_map(|(x, _)| x.iter().zip(&simplex[0].0).map(|(a, b)| (a - b).abs()))
            .fold(0.0, f64::max);
        if (spread_f.is_finite() && spread_f <= 1e-9 * (1.0 + simplex[0].1.abs())) || spread_x <= 1e-9 {
            return;
        }
        let mut mean = vec![0.0; n];
        for (x, _) in &simplex[..n] {
            for (m, v) in mean.iter_mut().zip(x) {
                *m += v / n as f64;
            }
        }
        let worst = simplex[n].clone();
        let along = |t: f64| -> Vec<f64> { mean.iter().zip(&worst.0).map(|(m, w)| m + t * (m - w)).collect() };
        let mut xr = along(1.0);
        let Some(yr) = c.eval(&mut xr) else { return };
        if yr < simplex[0].1 {
            let mut xe = along(2.0);
            let Some(ye) = c.eval(&mut xe) else { return };
            simplex[n] = if ye < yr { (xe, ye) } else { (xr, yr) };
        } else if yr < simplex[n - 1].1 {
            simplex[n] = (xr, yr);
        } else {
            let (mut xk, outside) = if yr < worst.1 { (along(0.5), true) } else { (along(-0.5), false) };
            let Some(yk) = c.eval(&mut xk) else { return };
            if (outside && yk <= yr) || (!outside && yk < worst.1) {
                simplex[n] = (xk, yk);
            } else {
                let best = simplex[0].0.clone();
                for (x, y) in simplex[1..].iter_mut() {
                    for (v, b) in x.iter_mut().zip(&best) {
                        *v = b + 0.5 * (*v - b);
                    }
                    let Some(yy) = c.eval(x) else { return };
                    *y = yy;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rosenbrock on [-2, 2]^2 through the unit box; minimum 0 at (1, 1).
    fn rosenbrock(u: &[f64]) -> f64 {
        let (x, y) = (4.0 * u[0] - 2.0, 4.0 * u[1] - 2.0);
        (1.0 - x).powi(2) + 100.0 * (y - x * x).powi(2)
    }

    #[test]
    fn optimiser_finds_the_rosenbrock_minimum() {
        let m = minimise(rosenbrock, &[0.1, 0.9], 1500, 7);
        let (x, y) = (4.0 * m.x[0] - 2.0, 4.0 * m.x[1] - 2.0);
        assert!((x - 1.0).abs() < 1e-3 && (y - 1.0).abs() < 2e-3, "({x}, {y}), f = {}", m.value);
        assert_eq!(m.evaluations, 1500);
    }

    #[test]
    fn optimiser_finds_a_shifted_quadratic_in_six_dimensions() {
        let target = [0.2, 0.7, 0.5, 0.9, 0.1, 0.35];
        let f = |u: &[f64]| u.iter().zip(&target).enumerate().map(|(i, (a, b))| (i + 1) as f64 * (a - b).powi(2)).sum();
        let m = minimise(f, &[0.5; 6], 3000, 1);
        for (a, b) in m.x.iter().zip(&target) {
            assert!((a - b).abs() < 1e-3, "{:?}", m.x);
        }
    }

    #[test]
    fn optimiser_is_deterministic_for_a_seed_and_never_worse_than_the_start() {
        let a = minimise(rosenbrock, &[0.3, 0.3], 40, 11);
        let b = minimise(rosenbrock, &[0.3, 0.3], 40, 11);
        assert_eq!(a, b);
        assert!(a.value <= a.start_value);
        for budget in [1, 2, 3, 5] {
            let m = minimise(rosenbrock, &[0.3, 0.3], budget, 3);
            assert!(m.value <= m.start_value && m.evaluations == budget, "{m:?}");
        }
        let c = minimise(rosenbrock, &[0.3, 0.3], 40, 12);
        assert_ne!(a.x, c.x, "the seed should matter");
    }
}
