//! The right-hand side of Eq. (5)-(6), in SI units and dimensional time.
//!
//! State `x = (z, w, q, theta)`: depth [m, positive down], heave velocity [m/s,
//! positive down], pitch rate [rad/s, positive nose up], pitch angle (rad).
//!
//! ```text
//! (m - Z_wdot) w' - (Z_qdot + m x_G) q' = Z_w w + (Z_q + m U) q + m z_G q²
//!                                          - ½ρC_D ∫ b u|u| dx + Z_δ δ + f_p + f_d
//! -(M_wdot + m x_G) w' + (I_y - M_qdot) q' = M_w w + (M_q - m x_G U) q - m z_G w q
//!                                          + ½ρC_D ∫ x b u|u| dx
//!                                          - W (x_GB cos θ + z_GB sin θ) + M_δ δ + m_p + m_d
//! z' = -U sin θ + w cos θ + z'_f,   θ' = q,   u = w - x q
//! ```
//! The `diveplane` crate builds a [`PlantModel`] from a vehicle file (hull, fins and foils
//! summed); the coefficients here are the sums.

use super::profile::BreadthProfile;
use crate::math::dual::Scalar;
use crate::math::lanes::Arith;

/// External forcing of the body, all in SI.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Forcing<T> {
    /// Net heave force other than hydrodynamic reactions (N) (Z_δ δ + f_p + f_d).
    pub heave: T,
    /// Net pitch moment other than hydrodynamic reactions [N m] (M_δ δ + m_p + m_d).
    pub pitch: T,
    /// Vertical fluid velocity z'_f [m/s] in the depth kinematics.
    pub zdot_fluid: T,
}

/// The SI coefficients of Eq. (5)-(6) and the crossflow profile.
#[derive(Clone, Debug, PartialEq)]
pub struct PlantModel {
    /// Forward speed U [m/s].
    pub speed: f64,
    /// Mass m (kg).
    pub mass: f64,
    /// Weight W = m g (N) (neutrally buoyant).
    pub weight: f64,
    /// x_GB (m).
    pub x_gb: f64,
    /// z_GB (m).
    pub z_gb: f64,
    /// Camber force derivative Z_δ [N/m].
    pub z_delta: f64,
    /// Camber moment derivative M_δ [N m/m].
    pub m_delta: f64,
    /// Pitch limit theta_m (rad).
    pub theta_max: f64,
    /// Z_w [N s/m].
    pub z_w: f64,
    /// Z_q + m U [N s].
    pub z_q_net: f64,
    /// M_w [N s].
    pub m_w: f64,
    /// M_q - m x_G U [N m s].
    pub m_q_net: f64,
    /// Inverse of the 2x2 mass matrix, mapping (heave force, pitch moment) to (w', q').
    pub mass_inv: [[f64; 2]; 2],
    /// ½ ρ C_D [kg/m³].
    pub half_rho_cd: f64,
    /// The breadth profile of the crossflow integral.
    pub profile: BreadthProfile,
}

impl PlantModel {
    /// The breadth profile of the crossflow integral.
    pub fn profile(&self) -> &BreadthProfile {
        &self.profile
    }

    /// Maps a heave force and a pitch moment to (w', q') through the inverse mass matrix.
    pub fn accelerations<T: Arith>(&self, heave: T, pitch: T) -> (T, T) {
        let mi = &self.mass_inv;
        (heave * mi[0][0] + pitch * mi[0][1], heave * mi[1][0] + pitch * mi[1][1])
    }

    /// The full right-hand side `x' = f(x) + forcing` of Eq. (5).
    pub fn rhs<T: Scalar>(&self, x: [T; 4], forcing: Forcing<T>) -> [T; 4] {
        self.rhs_with_crossflow(x, forcing, x[1], x[2])
    }

    /// The right-hand side with the crossflow integral evaluated at the velocities
    /// `(cf_w, cf_q)` of the body relative to the water (the state's own `w`, `q` in calm
    /// water and in the paper's reading of the waves).
    pub fn rhs_with_crossflow<T: Scalar>(&self, x: [T; 4], forcing: Forcing<T>, cf_w: T, cf_q: T) -> [T; 4] {
        let crossflow = self.profile.integrals(cf_w, cf_q);
        self.assemble(x, forcing, crossflow, x[3].sin_cos())
    }

    /// The `f64` right-hand side of [`Self::rhs_with_crossflow`] with `(sin theta, cos theta)`
    /// given, and the crossflow integrals from the signed breadth moments `S_k = ∫ b sgn(u)
    /// x^k dx` ([`BreadthProfile::moments`]): `∫ b u|u| = w² S_0 - 2 w q S_1 + q² S_2` and
    /// `∫ x b u|u| = w² S_1 - 2 w q S_2 + q² S_3`. The same integrals as the Gauss rule, exact
    /// to round-off, in about half the work; the closed loop's path.
    #[inline]
    pub fn rhs_moments(
        &self,
        x: [f64; 4],
        forcing: Forcing<f64>,
        cf_w: f64,
        cf_q: f64,
        sin_cos_theta: (f64, f64),
    ) -> [f64; 4] {
        self.rhs_given_moments(x, forcing, (cf_w, cf_q), self.profile.moments(cf_w, cf_q), sin_cos_theta)
    }

    /// [`Self::rhs_moments`] with the signed breadth moments at `(cf_w, cf_q)` given (a law
    /// on the same profile evaluated them at the same velocities).
    #[inline]
    pub fn rhs_given_moments<T: Arith>(
        &self,
        x: [T; 4],
        forcing: Forcing<T>,
        (cf_w, cf_q): (T, T),
        [s0, s1, s2, s3]: [T; 4],
        sin_cos_theta: (T, T),
    ) -> [T; 4] {
        // cf_w * 2.0 is 2.0 * cf_w to the bit: one rounded product either way.
        let (w2, wq, q2) = (cf_w * cf_w, cf_w * 2.0 * cf_q, cf_q * cf_q);
        let crossflow = (w2 * s0 - wq * s1 + q2 * s2, w2 * s1 - wq * s2 + q2 * s3);
        self.assemble(x, forcing, crossflow, sin_cos_theta)
    }

    /// Eq. (5) from the crossflow integrals `(∫ b u|u|, ∫ x b u|u|)` and `(sin theta, cos theta)`.
    fn assemble<T: Arith>(
        &self,
        x: [T; 4],
        forcing: Forcing<T>,
        (cf_force, cf_moment): (T, T),
        (sin_t, cos_t): (T, T),
    ) -> [T; 4] {
        let [_, w, q, _] = x;
        let zg = self.z_gb;
        let heave =
            w * self.z_w + q * self.z_q_net + q * q * (self.mass * zg) - cf_force * self.half_rho_cd + forcing.heave;
        let restoring = cos_t * self.x_gb + sin_t * self.z_gb;
        let pitch = w * self.m_w + q * self.m_q_net - w * q * (self.mass * zg) + cf_moment * self.half_rho_cd
            - restoring * self.weight
            + forcing.pitch;
        let (wdot, qdot) = self.accelerations(heave, pitch);
        let zdot = -(sin_t * self.speed) + w * cos_t + forcing.zdot_fluid;
        [zdot, wdot, qdot, q]
    }

    /// The unforced drift `f(x) = A x + g(x)` of Eq. (6).
    pub fn drift<T: Scalar>(&self, x: [T; 4]) -> [T; 4] {
        let zero = T::cst(0.0);
        self.rhs(x, Forcing { heave: zero, pitch: zero, zdot_fluid: zero })
    }

    /// The camber column `b` of `B` in Eq. (6) [per m of camber]: (0, w', q', 0) per unit δ.
    pub fn camber_vector(&self) -> [f64; 4] {
        let (w, q) = self.accelerations(self.z_delta, self.m_delta);
        [0.0, w, q, 0.0]
    }

    /// Forcing from camber δ (m) and disturbance/foil terms.
    pub fn camber_forcing<T: Arith>(&self, delta: T, extra: Forcing<T>) -> Forcing<T> {
        Forcing {
            heave: delta * self.z_delta + extra.heave,
            pitch: delta * self.m_delta + extra.pitch,
            zdot_fluid: extra.zdot_fluid,
        }
    }

    /// The camber (m) that holds a steady level run, from the linearised trim of Eq. (1):
    /// q = 0, z' = 0 (so w = U theta), with the heave and pitch rows in balance. Zero for a
    /// vehicle with x_GB = 0; NaN when the trim equations are singular.
    pub fn trim_camber(&self) -> f64 {
        let u = self.speed;
        let det = self.z_w * u * self.m_delta - self.z_delta * (self.m_w * u - self.weight * self.z_gb);
        if det == 0.0 {
            return f64::NAN;
        }
        self.z_w * u * self.weight * self.x_gb / det
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The moment path gives the Gauss rule's right-hand side to round-off, with the root of
    /// u = w - x q inside the hull, outside it, and at q = 0.
    #[test]
    fn crossflow_from_moments_matches_the_gauss_rule() {
        let profile = BreadthProfile::from_stations(&[(-0.65, 0.02), (-0.2, 0.1), (0.4, 0.09), (0.65, 0.0)]).unwrap();
        let m = PlantModel {
            speed: 1.0,
            mass: 9.4,
            weight: 92.2,
            x_gb: 0.001,
            z_gb: 0.0058,
            z_delta: 4.2,
            m_delta: 0.0,
            theta_max: 1.0,
            z_w: -25.0,
            z_q_net: 3.0,
            m_w: 9.0,
            m_q_net: -4.0,
            mass_inv: [[0.05, 0.001], [0.002, 0.9]],
            half_rho_cd: 512.0,
            profile,
        };
        let forcing = Forcing { heave: 0.3, pitch: -0.1, zdot_fluid: 0.02 };
        for (w, q, th) in [(0.05, 0.2, 0.1), (0.05, 0.01, -0.2), (-0.3, 0.0, 0.0), (0.0, -0.4, 0.3), (0.1, 0.3, 0.0)] {
            let x = [1.0, w, q, th];
            let gauss = m.rhs(x, forcing);
            let moments = m.rhs_moments(x, forcing, w, q, th.sin_cos());
            for (g, v) in gauss.iter().zip(moments) {
                assert!((g - v).abs() <= 1e-13 * g.abs().max(1.0), "{gauss:?} {moments:?}");
            }
        }
    }
}
