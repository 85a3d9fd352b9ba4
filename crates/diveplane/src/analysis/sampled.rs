//! The sampling-period stability limit that the linear design model predicts for the
//! dorsal-only law of Eq. (56) run on a vehicle computer: the plant linearised at level
//! flight (its exact Jacobian J by dual numbers, camber column b), sampled with a zero-order
//! hold at period T, under the law linearised there with its integral updated by forward
//! Euler and its command delayed by n periods.
//!
//! At x = 0 the Lie terms of Eq. (49)-(50) are linear, `xi_i = C~ J^(i-1) x`,
//! `a* = C~ J^3 x`, `b* = C~ J^2 b`, and within the boundary layer sat(S/eps) = S/eps, so
//! Eq. (56) is `delta = K_x x + K_I I` with
//! ```text
//! K_x = -(C~J^3 + l2 C~J^2 + l1 C~J + l0 C~ + (k1 + k2/eps)(C~J^2 + l2 C~J + l1 C~)) / b*
//! K_I = -(k1 + k2/eps) l0 / b*
//! ```
//! and the loop `x(k+1) = Phi x(k) + Gamma u(k-n)`, `I(k+1) = I(k) + T C~ x(k)`, with
//! `Phi = e^(J T)`, `Gamma = int_0^T e^(J s) ds b` (one exponential of `[[J, b], [0, 0]] T`),
//! is stable when its spectral radius is below 1. The actuator's own lag is not modelled.

use super::plant_jacobian;
use crate::control::{DorsalOnlyController, Switching};
use crate::vehicle::VehicleModel;
use diveplane_core::estimation::linalg::expm;
use nalgebra::{DMatrix, Matrix4};

/// The sampled loop of Eq. (56) on the plant linearised at level flight.
#[derive(Clone, Debug)]
pub struct SampledDesign {
    j: Matrix4<f64>,
    b: [f64; 4],
    c_tilde: [f64; 4],
    kx: [f64; 4],
    ki: f64,
}

impl SampledDesign {
    /// The linearised Eq. (56) on `model`; none for sgn(S), whose gain at S = 0 is unbounded.
    pub fn dorsal_only(model: &VehicleModel, law: &DorsalOnlyController) -> Option<Self> {
        let g = law.gains();
        let Switching::Saturation { epsilon } = g.switching else { return None };
        let j = plant_jacobian(model);
        let c = nalgebra::RowVector4::from(law.c_tilde());
        let b = nalgebra::Vector4::from(law.b());
        let (cj, cj2) = (c * j, c * j * j);
        let cj3 = cj2 * j;
        let b_star = (cj2 * b)[0];
        let [l0, l1, l2] = g.lambda;
        let k = g.k1 + g.k2 / epsilon;
        let row = (cj3 + cj2 * l2 + cj * l1 + c * l0 + (cj2 + cj * l2 + c * l1) * k) * (-1.0 / b_star);
        Some(Self { j, b: law.b(), c_tilde: law.c_tilde(), kx: [row[0], row[1], row[2], row[3]], ki: -k * l0 / b_star })
    }

    /// The linear law's gains `(K_x, K_I)`.
    pub fn gains(&self) -> ([f64; 4], f64) {
        (self.kx, self.ki)
    }

    /// Spectral radius of the loop at period `period` (s) with `delay` periods of delay.
    pub fn spectral_radius(&self, period: f64, delay: usize) -> f64 {
        let mut aug = [[0.0; 5]; 5];
        for (r, row) in aug.iter_mut().enumerate().take(4) {
            for (col, v) in row.iter_mut().enumerate().take(4) {
                *v = self.j[(r, col)] * period;
            }
            row[4] = self.b[r] * period;
        }
        let e = expm(&aug);
        let n = 5 + delay;
        let mut m = DMatrix::<f64>::zeros(n, n);
        // The camber that acts over the period: u(k) without delay, else the oldest queued.
        let (applied, gain_row) = if delay == 0 { (None, 0) } else { (Some(4 + delay), 5) };
        for r in 0..4 {
            for col in 0..4 {
                m[(r, col)] = e[r][col];
            }
            match applied {
                None => {
                    for col in 0..4 {
                        m[(r, col)] += e[r][4] * self.kx[col];
                    }
                    m[(r, 4)] += e[r][4] * self.ki;
                }
                Some(slot) => m[(r, slot)] += e[r][4],
            }
        }
        // The integral of Eq. (52) by forward Euler.
        m[(4, 4)] = 1.0;
        for col in 0..4 {
            m[(4, col)] = period * self.c_tilde[col];
        }
        if delay > 0 {
            // The queue: slot 5 takes u(k), slot 5 + i the one before.
            for col in 0..4 {
                m[(gain_row, col)] = self.kx[col];
            }
            m[(gain_row, 4)] = self.ki;
            for i in 1..delay {
                m[(5 + i, 4 + i)] = 1.0;
            }
        }
        // Capped: NaN (read as unstable by every `< 1.0` test) when it does not converge.
        crate::control::bounded::eigenvalues(&m, "sampled loop matrix")
            .map_or(f64::NAN, |ev| ev.iter().map(|z| z.norm()).fold(0.0, f64::max))
    }

    /// The shortest period (s) at which the loop with `delay` periods of delay loses
    /// stability, searched from 1 ms to 1 s; none if it is stable throughout or already
    /// unstable at 1 ms.
    pub fn period_limit(&self, delay: usize) -> Option<f64> {
        let stable = |t: f64| self.spectral_radius(t, delay) < 1.0;
        if !stable(1e-3) {
            return None;
        }
        let grid: Vec<f64> = (0..=300).map(|i| 1e-3 * 1000f64.powf(i as f64 / 300.0)).collect();
        let k = grid.iter().position(|&t| !stable(t))?;
        let (mut lo, mut hi) = (grid[k - 1], grid[k]);
        for _ in 0..40 {
            let mid = 0.5 * (lo + hi);
            if stable(mid) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some(lo)
    }
}
