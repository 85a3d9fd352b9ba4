//! Crossflow drag integrals of Eq. (1):
//! `∫ b(x) u|u| dx` and `∫ x b(x) u|u| dx` with `u = w - x q`, tail to nose.
//!
//! The breadth `b(x)` is piecewise linear between stations, so on every piece where
//! `u` keeps its sign the integrand is a polynomial of degree at most 4. Splitting
//! each piece at the root `x = w/q` and using 3-point Gauss-Legendre (exact to
//! degree 5) makes the integral exact up to round-off, and differentiable through
//! dual numbers (the moving split point contributes nothing: the integrand and its
//! first derivative vanish there).

use crate::math::dual::Scalar;

/// The most stations a profile holds: it is a fixed-size table, so the vehicle computer needs
/// no allocator (each station is integrated at every evaluation).
pub const MAX_STATIONS: usize = 1000;

/// Gauss-Legendre nodes and weights on [-1, 1], 3 points.
const GAUSS3: [(f64, f64); 3] =
    [(-0.774_596_669_241_483_4, 5.0 / 9.0), (0.0, 8.0 / 9.0), (0.774_596_669_241_483_4, 5.0 / 9.0)];

/// Pieces whose whole-piece moments are formed once (the rest are formed at each call).
const CACHED_PIECES: usize = 16;

/// A breadth profile `b(x)` (m) along the body axis `x` (m) (positive towards the nose).
#[derive(Clone, PartialEq)]
pub struct BreadthProfile {
    /// Stations `(x, b)`, sorted by strictly increasing `x`, at least two; `len` in use.
    table: [(f64, f64); MAX_STATIONS],
    len: usize,
    /// For the first [`CACHED_PIECES`] pieces: `∫ b x^k dx`, k = 0..3, over the whole piece, and
    /// its midpoint, as [`BreadthProfile::moments`] would form them (the same bits).
    whole: [([f64; 4], f64); CACHED_PIECES],
}

impl core::fmt::Debug for BreadthProfile {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("BreadthProfile").field("stations", &self.stations()).finish()
    }
}

/// Why a breadth profile was refused.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ProfileError {
    /// Fewer than two stations.
    #[error("a breadth profile needs at least two stations, got {0}")]
    TooFewStations(usize),
    /// Stations not strictly increasing in x.
    #[error("station x values must increase strictly (station {0})")]
    NotIncreasing(usize),
    /// A negative or non-finite breadth or position.
    #[error("station {0} has a negative or non-finite value")]
    BadValue(usize),
    /// More stations than the fixed table holds.
    #[error("{0} stations, above the limit of {MAX_STATIONS}")]
    TooManyStations(usize),
}

impl BreadthProfile {
    /// A profile from `(x (m), b (m))` stations, tail first.
    pub fn from_stations(stations: &[(f64, f64)]) -> Result<Self, ProfileError> {
        if stations.len() < 2 {
            return Err(ProfileError::TooFewStations(stations.len()));
        }
        if stations.len() > MAX_STATIONS {
            return Err(ProfileError::TooManyStations(stations.len()));
        }
        for (i, &(x, b)) in stations.iter().enumerate() {
            if !x.is_finite() || !b.is_finite() || b < 0.0 {
                return Err(ProfileError::BadValue(i));
            }
            if i > 0 && x <= stations[i - 1].0 {
                return Err(ProfileError::NotIncreasing(i));
            }
        }
        let mut table = [(0.0, 0.0); MAX_STATIONS];
        table[..stations.len()].copy_from_slice(stations);
        let mut whole = [([0.0; 4], 0.0); CACHED_PIECES];
        for (cache, seg) in whole.iter_mut().zip(stations.windows(2)) {
            let ((xa, ba), (xb, bb)) = (seg[0], seg[1]);
            let (c0, slope) = line(xa, ba, xb, bb);
            *cache = (piece_moments(xa, xb, c0, slope), (xb + xa) * 0.5);
        }
        Ok(Self { table, len: stations.len(), whole })
    }

    /// A constant breadth `b` from `x_tail` to `x_nose`.
    pub fn constant(breadth: f64, x_tail: f64, x_nose: f64) -> Result<Self, ProfileError> {
        Self::from_stations(&[(x_tail, breadth), (x_nose, breadth)])
    }

    /// The stations `(x, b)`.
    pub fn stations(&self) -> &[(f64, f64)] {
        &self.table[..self.len]
    }

    /// Linear interpolation of the breadth (m) at `x` (zero outside the body).
    pub fn breadth_at(&self, x: f64) -> f64 {
        let s = self.stations();
        if x < s[0].0 || x > s[s.len() - 1].0 {
            return 0.0;
        }
        let i = s.partition_point(|p| p.0 <= x).clamp(1, s.len() - 1);
        let (xa, ba) = s[i - 1];
        let (xb, bb) = s[i];
        ba + (bb - ba) * (x - xa) / (xb - xa)
    }

    /// `∫ b² x² dx / ∫ b² dx` (m²): the squared radius of gyration about x = 0 of a body
    /// whose section area goes as b(x)² (circular sections), L²/12 for a constant breadth.
    /// Exact: b² x² is a polynomial of degree 4 on every piece. Zero for a body of no breadth.
    pub fn area_weighted_second_moment(&self) -> f64 {
        let (mut area, mut second) = (0.0, 0.0);
        for pair in self.stations().windows(2) {
            let ((xa, ba), (xb, bb)) = (pair[0], pair[1]);
            let (mid, half) = (0.5 * (xa + xb), 0.5 * (xb - xa));
            for (node, weight) in GAUSS3 {
                let x = mid + half * node;
                let b = ba + (bb - ba) * (x - xa) / (xb - xa);
                area += weight * half * b * b;
                second += weight * half * b * b * x * x;
            }
        }
        if area > 0.0 {
            second / area
        } else {
            0.0
        }
    }

    /// `(∫ b u|u| dx, ∫ x b u|u| dx)` [m^4/s^2, m^5/s^2] for heave velocity `w` [m/s]
    /// and pitch rate `q` [rad/s].
    pub fn integrals<T: Scalar>(&self, w: T, q: T) -> (T, T) {
        let mut force = T::cst(0.0);
        let mut moment = T::cst(0.0);
        let root = if q.value() != 0.0 { Some(w / q) } else { None };
        for seg in self.stations().windows(2) {
            let (xa, ba) = seg[0];
            let (xb, bb) = seg[1];
            let slope = (bb - ba) / (xb - xa);
            let lo = T::cst(xa);
            let hi = T::cst(xb);
            match root {
                Some(r) if r.value() > xa && r.value() < xb => {
                    piece(w, q, lo, r, xa, ba, slope, &mut force, &mut moment);
                    piece(w, q, r, hi, xa, ba, slope, &mut force, &mut moment);
                }
                _ => piece(w, q, lo, hi, xa, ba, slope, &mut force, &mut moment),
            }
        }
        (force, moment)
    }

    /// The signed breadth moments `[S_0, S_1, S_2, S_3]`, `S_k = ∫ b(x) sgn(u) x^k dx`
    /// [m^(k+2)] with `u = w - x q`, for heave velocity `w` [m/s] and pitch rate `q` [rad/s].
    ///
    /// Segments are split exactly as in [`Self::integrals`] (at the root `x = w/q` when it
    /// falls strictly inside a segment, with the sign of `u` taken at each piece's middle),
    /// and each piece is integrated in closed form. On every piece `u|u| = sgn(u) u²`, so
    /// ```text
    /// ∫ b u|u| dx   = w² S_0 - 2 w q S_1 + q² S_2
    /// ∫ x b u|u| dx = w² S_1 - 2 w q S_2 + q² S_3
    /// ```
    /// and, holding the `S_k` fixed (the moving split point adds nothing to the first and
    /// second derivatives, because `u` vanishes there), the derivatives of the integrals in
    /// `(w, q)` follow as polynomials in `w`, `q` and the `S_k`.
    #[inline]
    pub fn moments(&self, w: f64, q: f64) -> [f64; 4] {
        let mut acc = [0.0; 4];
        let root = if q != 0.0 { Some(w / q) } else { None };
        for (i, seg) in self.stations().windows(2).enumerate() {
            let (xa, ba) = seg[0];
            let (xb, bb) = seg[1];
            match root {
                Some(r) if r > xa && r < xb => {
                    let (c0, slope) = line(xa, ba, xb, bb);
                    moment_piece(w, q, xa, r, c0, slope, &mut acc);
                    moment_piece(w, q, r, xb, c0, slope, &mut acc);
                }
                _ if i < CACHED_PIECES => {
                    let (piece, mid) = &self.whole[i];
                    let sign = if w - mid * q < 0.0 { -1.0 } else { 1.0 };
                    for (a, p) in acc.iter_mut().zip(piece) {
                        *a += sign * p;
                    }
                }
                _ => {
                    let (c0, slope) = line(xa, ba, xb, bb);
                    moment_piece(w, q, xa, xb, c0, slope, &mut acc);
                }
            }
        }
        acc
    }
}

/// `(c0, slope)` of the breadth `c0 + slope x` between stations `(xa, ba)` and `(xb, bb)`.
#[inline]
fn line(xa: f64, ba: f64, xb: f64, bb: f64) -> (f64, f64) {
    let slope = (bb - ba) / (xb - xa);
    (ba - slope * xa, slope)
}

/// Adds `sgn(u) ∫_lo^hi (c0 + slope x) x^k dx`, k = 0..3, over `[lo, hi]`, on which
/// `u = w - x q` keeps one sign.
#[inline]
fn moment_piece(w: f64, q: f64, lo: f64, hi: f64, c0: f64, slope: f64, acc: &mut [f64; 4]) {
    let mid = (hi + lo) * 0.5;
    let sign = if w - mid * q < 0.0 { -1.0 } else { 1.0 };
    for (a, p) in acc.iter_mut().zip(piece_moments(lo, hi, c0, slope)) {
        *a += sign * p;
    }
}

/// `∫_lo^hi (c0 + slope x) x^k dx`, k = 0..3.
#[inline]
fn piece_moments(lo: f64, hi: f64, c0: f64, slope: f64) -> [f64; 4] {
    let (l2, h2) = (lo * lo, hi * hi);
    let (l3, h3) = (l2 * lo, h2 * hi);
    let (l4, h4) = (l3 * lo, h3 * hi);
    let (l5, h5) = (l4 * lo, h4 * hi);
    // ∫ x^j dx for j = 0..4
    let d = [hi - lo, (h2 - l2) * 0.5, (h3 - l3) * (1.0 / 3.0), (h4 - l4) * 0.25, (h5 - l5) * 0.2];
    core::array::from_fn(|k| c0 * d[k] + slope * d[k + 1])
}

/// Adds the integrals over `[lo, hi]`, on which `u = w - x q` keeps one sign.
#[allow(clippy::too_many_arguments)]
fn piece<T: Scalar>(w: T, q: T, lo: T, hi: T, xa: f64, ba: f64, slope: f64, force: &mut T, moment: &mut T) {
    let half = (hi - lo) * 0.5;
    let mid = (hi + lo) * 0.5;
    let sign = if (w - mid * q).value() < 0.0 { -1.0 } else { 1.0 };
    for &(node, weight) in &GAUSS3 {
        let x = mid + half * node;
        let b = (x + (-xa)) * slope + ba;
        let u = w - x * q;
        let term = b * u * u * (sign * weight) * half;
        *force += term;
        *moment += x * term;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cached_pieces_give_the_bits_of_pieces_formed_at_each_call() {
        // 20 pieces: the first 16 cached, the rest formed at each call; states with the
        // split point w/q on and off the body.
        let stations: Vec<(f64, f64)> =
            (0..21).map(|i| (-0.65 + 0.065 * i as f64, 0.02 + 0.004 * ((i * 7) % 5) as f64)).collect();
        let profile = BreadthProfile::from_stations(&stations).unwrap();
        let mut seed = 7u64;
        let mut next = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for _ in 0..2000 {
            let (w, q) = (next(), next() * 4.0);
            let mut want = [0.0; 4];
            let root = if q != 0.0 { Some(w / q) } else { None };
            for seg in stations.windows(2) {
                let ((xa, ba), (xb, bb)) = (seg[0], seg[1]);
                let (c0, slope) = line(xa, ba, xb, bb);
                match root {
                    Some(r) if r > xa && r < xb => {
                        moment_piece(w, q, xa, r, c0, slope, &mut want);
                        moment_piece(w, q, r, xb, c0, slope, &mut want);
                    }
                    _ => moment_piece(w, q, xa, xb, c0, slope, &mut want),
                }
            }
            assert_eq!(profile.moments(w, q).map(f64::to_bits), want.map(f64::to_bits), "w {w} q {q}");
        }
    }

    /// Composite Simpson over a fine grid: the brute-force reference.
    fn simpson(profile: &BreadthProfile, w: f64, q: f64, n: usize) -> (f64, f64) {
        let s = profile.stations();
        let (a, b) = (s[0].0, s[s.len() - 1].0);
        let h = (b - a) / n as f64;
        let (mut f, mut m) = (0.0, 0.0);
        for i in 0..=n {
            let x = a + i as f64 * h;
            let c = if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            let u = w - x * q;
            let v = profile.breadth_at(x) * u * u.abs();
            f += c * v;
            m += c * x * v;
        }
        (f * h / 3.0, m * h / 3.0)
    }

    #[test]
    fn constant_breadth_without_pitch_rate_is_closed_form() {
        let p = BreadthProfile::constant(0.1, -0.6, 0.6).unwrap();
        let (f, m) = p.integrals(0.5_f64, 0.0);
        assert!((f - 0.1 * 1.2 * 0.25).abs() < 1e-15);
        assert!(m.abs() < 1e-15);
    }

    #[test]
    fn table_profile_matches_fine_quadrature_with_sign_change() {
        let p = BreadthProfile::from_stations(&[(-0.64, 0.0), (-0.4, 0.06), (0.3, 0.1), (0.55, 0.08), (0.64, 0.0)])
            .unwrap();
        for &(w, q) in &[(0.1, 0.5), (-0.2, 0.9), (0.05, -0.3), (0.3, 0.01), (0.0, 1.0)] {
            let (f, m) = p.integrals(w, q);
            let (fr, mr) = simpson(&p, w, q, 400_000);
            assert!((f - fr).abs() < 1e-10, "force {f} vs {fr}");
            assert!((m - mr).abs() < 1e-10, "moment {m} vs {mr}");
        }
    }

    #[test]
    fn moments_reproduce_the_integrals() {
        let p = BreadthProfile::from_stations(&[(-0.64, 0.0), (-0.4, 0.06), (0.3, 0.1), (0.55, 0.08), (0.64, 0.0)])
            .unwrap();
        for &(w, q) in &[(0.1, 0.5), (-0.2, 0.9), (0.05, -0.3), (0.3, 0.01), (0.0, 1.0), (0.2, 0.0), (-0.1, 0.0)] {
            let (f, m) = p.integrals(w, q);
            let [s0, s1, s2, s3] = p.moments(w, q);
            let fc = w * w * s0 - 2.0 * w * q * s1 + q * q * s2;
            let mc = w * w * s1 - 2.0 * w * q * s2 + q * q * s3;
            assert!((f - fc).abs() < 1e-15, "force {f} vs {fc}");
            assert!((m - mc).abs() < 1e-15, "moment {m} vs {mc}");
        }
    }

    #[test]
    fn rejects_bad_profiles() {
        assert!(BreadthProfile::from_stations(&[(0.0, 1.0)]).is_err());
        assert!(BreadthProfile::from_stations(&[(0.0, 1.0), (0.0, 1.0)]).is_err());
        assert!(BreadthProfile::from_stations(&[(0.0, -1.0), (1.0, 1.0)]).is_err());
    }
}
