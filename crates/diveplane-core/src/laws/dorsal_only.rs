//! The dorsal-fin-only sliding-mode controller for the non-minimum-phase vehicle,
//! Eq. (44)-(57).
//!
//! The output `z_a = C~ x` (Eq. 44) has no unstable zero. Its Lie derivatives along
//! the nominal drift `f(x) = A x + g(x)` (Eq. 47-49), `xi_1 = C~x`, `xi_2 = L_f xi_1`,
//! `xi_3 = L_f² xi_1`, and `a*(x) = L_f³ xi_1`, `b*(x) = L_b L_f² xi_1` (Eq. 50) are exact,
//! crossflow and restoring terms included. They are evaluated in closed form
//! ([`DorsalOnlyLaw::lie_terms`]): with `phi = xi_2 = C~ f(x)`,
//! ```text
//! xi_3 = grad(phi) . f,   a* = f' Hess(phi) f + grad(phi) . J_f f,
//! b*   = f' Hess(phi) b + grad(phi) . J_f b,   psi_u = grad(phi) . b,
//! ```
//! where the crossflow integrals and their first and second derivatives in (w, q) come
//! from the signed breadth moments of [`crate::model::BreadthProfile::moments`]. The
//! nested forward-mode dual numbers through the full nonlinear model
//! ([`DorsalOnlyLaw::lie_terms_dual`]) are kept as the reference the tests compare
//! against. The surface is Eq. (52) and the law Eq. (56).

use crate::law::{
    DepthCommand, DepthInput, DepthLaw, Diagnostic, LawError, MAX_SWITCHING, SAMPLE_BATCH, SLIDING_VARIABLE,
};
use crate::math::dual::{seed, Dual2, Scalar};
use crate::math::lanes::{F64x4, Lanes};
use crate::model::{BreadthProfile, PlantModel};
use core::ops::{Add, Mul, Sub};

/// The switching function of Eq. (56).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Switching {
    /// `sgn(S)` as derived.
    Sign,
    /// `sat(S / epsilon)`, the boundary layer the paper's simulations use.
    Saturation {
        /// Boundary-layer width epsilon > 0 (units of S, m/s²).
        epsilon: f64,
    },
}

impl Switching {
    fn apply(&self, s: f64) -> f64 {
        match *self {
            Self::Sign => {
                if s > 0.0 {
                    1.0
                } else if s < 0.0 {
                    -1.0
                } else {
                    0.0
                }
            }
            Self::Saturation { epsilon } => (s / epsilon).clamp(-1.0, 1.0),
        }
    }

    /// Where the term stops being smooth in S, as values whose zeros mark it: the corners
    /// S = -epsilon and S = +epsilon of sat, or the jump of sgn at S = 0. Returns how many.
    pub fn corners(&self, s: f64, out: &mut [f64]) -> usize {
        match *self {
            Self::Sign => {
                out[0] = s;
                1
            }
            Self::Saturation { epsilon } => {
                out[0] = s + epsilon;
                out[1] = s - epsilon;
                2
            }
        }
    }
}

/// Gains and options of the dorsal-only law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DorsalOnlyGains {
    /// `[lambda_0, lambda_1, lambda_2]` of Pi(s) = s³ + lambda_2 s² + lambda_1 s + lambda_0 (Eq. 54).
    pub lambda: [f64; 3],
    /// k_1 [1/s], the linear reaching gain of Eq. (56).
    pub k1: f64,
    /// k_2 [m/s³], the switching gain of Eq. (56).
    pub k2: f64,
    /// sgn or sat.
    pub switching: Switching,
    /// Anti-windup: hold the integral of Eq. (52) while the camber actuator is at its
    /// limit and integrating would push it further (conditional integration).
    pub anti_windup: bool,
    /// The run stops if |b*(x)| falls below this fraction of |b*(0)|.
    pub min_b_star_fraction: f64,
}

impl Default for DorsalOnlyGains {
    /// The paper's Fig. 3 settings.
    fn default() -> Self {
        Self {
            lambda: [20.0, 64.0, 17.0],
            k1: 1.0,
            k2: 0.0101,
            switching: Switching::Saturation { epsilon: 0.01 },
            anti_windup: true,
            min_b_star_fraction: 1e-3,
        }
    }
}

/// The Lie-derivative terms of Eq. (49)-(50) at one state (or, with `T` = `F64x4`, at the
/// states of four runs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LieTerms<T = f64> {
    /// `[xi_1, xi_2, xi_3]` = `[z_a, z_a', z_a'']` of the design model.
    pub xi: [T; 3],
    /// a*(x) = L_f³ (C~x).
    pub a_star: T,
    /// b*(x) = L_b L_f² (C~x).
    pub b_star: T,
    /// psi_u(x) = L_b L_f (C~x), neglected by the design (Eq. 51).
    pub psi_u: T,
}

/// One evaluation of the law (per lane with `T` = `F64x4`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DorsalOutput<T = f64> {
    /// Camber the law asks for (m).
    pub delta: T,
    /// Sliding variable S of Eq. (52).
    pub s: T,
    /// The Lie terms used.
    pub lie: LieTerms<T>,
}

/// The run-time law of Eq. (56) on a nominal model. The `diveplane` crate designs it (C~ and
/// b from the linear analysis of Eq. 40-46) and checks its gains.
#[derive(Clone, Debug, PartialEq)]
pub struct DorsalOnlyLaw {
    model: PlantModel,
    c_tilde: [f64; 4],
    b: [f64; 4],
    gains: DorsalOnlyGains,
    b_star_threshold: f64,
    cf: ClosedForm,
}

/// The nominal model's SI coefficients, gathered once for the closed-form Lie terms.
#[derive(Clone, Copy, Debug, PartialEq)]
struct ClosedForm {
    /// Forward speed U.
    speed: f64,
    /// Weight W.
    weight: f64,
    /// x_GB.
    x_gb: f64,
    /// z_GB.
    z_gb: f64,
    /// m z_G.
    mzg: f64,
    /// Z_w, Z_q + m U, M_w, M_q - m x_G U.
    z_w: f64,
    z_q: f64,
    m_w: f64,
    m_q: f64,
    /// Inverse mass matrix.
    mi: [[f64; 2]; 2],
    /// ½ ρ C_D.
    k: f64,
    /// 2 m z_G and 2 k, formed once (the generic closed form cannot write f64 products).
    two_mzg: f64,
    two_k: f64,
    /// `phi = c0 f0 + alpha H + beta P + c3 q`: alpha = C~ (0, Mi00, Mi10, 0), beta = C~ (0, Mi01, Mi11, 0).
    alpha: f64,
    beta: f64,
}

impl ClosedForm {
    fn new(model: &PlantModel, c: &[f64; 4]) -> Self {
        let mi = model.mass_inv;
        Self {
            speed: model.speed,
            weight: model.weight,
            x_gb: model.x_gb,
            z_gb: model.z_gb,
            mzg: model.mass * model.z_gb,
            z_w: model.z_w,
            z_q: model.z_q_net,
            m_w: model.m_w,
            m_q: model.m_q_net,
            mi,
            k: model.half_rho_cd,
            two_mzg: 2.0 * (model.mass * model.z_gb),
            two_k: 2.0 * model.half_rho_cd,
            alpha: c[1] * mi[0][0] + c[2] * mi[1][0],
            beta: c[1] * mi[0][1] + c[2] * mi[1][1],
        }
    }
}

impl DorsalOnlyLaw {
    /// The law on the nominal `model`, with output row `c_tilde` = C~ (Eq. 44) and camber
    /// column `b` (Eq. 6), both in state order. The gains are taken as given: the `diveplane`
    /// crate's `DorsalOnlyController::new` checks them (Pi(s) Hurwitz, epsilon > 0).
    pub fn new(model: PlantModel, c_tilde: [f64; 4], b: [f64; 4], gains: DorsalOnlyGains) -> Self {
        let cf = ClosedForm::new(&model, &c_tilde);
        let mut law = Self { model, c_tilde, b, gains, b_star_threshold: 0.0, cf };
        law.b_star_threshold = gains.min_b_star_fraction * law.lie_terms([0.0; 4]).b_star.abs();
        law
    }

    /// The nominal model.
    pub fn model(&self) -> &PlantModel {
        &self.model
    }

    /// The camber column b (state order).
    pub fn b(&self) -> [f64; 4] {
        self.b
    }

    /// The gains.
    pub fn gains(&self) -> &DorsalOnlyGains {
        &self.gains
    }

    /// C~ in state order (z, w, q, theta).
    pub fn c_tilde(&self) -> [f64; 4] {
        self.c_tilde
    }

    /// `z_a = C~ x`.
    pub fn output(&self, x: &[f64; 4]) -> f64 {
        dot(&self.c_tilde, x)
    }

    /// xi_2 = L_f (C~x) = C~ f(x).
    pub fn xi2(&self, x: [f64; 4]) -> f64 {
        dot(&self.c_tilde, &self.model.drift(x))
    }

    /// All Lie terms at `x`, exact to round-off, in closed form (plain `f64`, no allocation).
    ///
    /// With `H` the heave force and `P` the pitch moment of the drift, `f = (-U sin θ +
    /// w cos θ, Mi00 H + Mi01 P, Mi10 H + Mi11 P, q)` and `phi = C~ f = c0 f0 + alpha H +
    /// beta P + c3 q`. The crossflow integrals `F = ∫ b u|u|`, `G = ∫ x b u|u|` and their
    /// first and second (w, q) derivatives are polynomials in the signed breadth moments
    /// `S_0..S_3` ([`crate::model::BreadthProfile::moments`]); then
    /// `xi_3 = grad(phi) . f`, `a* = f' Hess(phi) f + grad(phi) . J_f f`,
    /// `b* = f' Hess(phi) b + grad(phi) . J_f b` and `psi_u = grad(phi) . b`.
    /// Agrees with [`Self::lie_terms_dual`] to round-off.
    pub fn lie_terms(&self, x: [f64; 4]) -> LieTerms {
        self.lie_terms_trig(x, crate::math::sin_cos(x[3]))
    }

    /// [`Self::lie_terms`] with `(sin theta, cos theta)` of `x[3]` given.
    #[inline]
    pub fn lie_terms_trig(&self, x: [f64; 4], trig: (f64, f64)) -> LieTerms {
        self.lie_terms_moments(x, trig, self.model.profile().moments(x[1], x[2]))
    }

    /// [`Self::lie_terms_trig`] with the signed breadth moments at `(w, q)` given.
    /// Generic over the lanes: `f64` for one run, `F64x4` for four, with the same bits per lane.
    #[inline]
    fn lie_terms_moments<T: Lanes>(&self, x: [T; 4], (sn, cs): (T, T), [s0, s1, s2, s3]: [T; 4]) -> LieTerms<T>
    where
        f64: Add<T, Output = T> + Sub<T, Output = T> + Mul<T, Output = T>,
    {
        let k = &self.cf;
        let [c0, c1, c2, c3] = self.c_tilde;
        let [_, b1, b2, b3] = self.b;
        let [z, w, q, th] = x;
        // Crossflow integrals and their first derivatives (second: 2 S_k with signs below).
        let cf_f = w * w * s0 - 2.0 * w * q * s1 + q * q * s2;
        let cf_g = w * w * s1 - 2.0 * w * q * s2 + q * q * s3;
        let f_w = 2.0 * (w * s0 - q * s1);
        let f_q = -2.0 * (w * s1 - q * s2);
        let g_w = -f_q;
        let g_q = -2.0 * (w * s2 - q * s3);
        // The drift f(x).
        let heave = w * k.z_w + q * k.z_q + q * q * k.mzg - cf_f * k.k;
        let restoring = cs * k.x_gb + sn * k.z_gb;
        let pitch = w * k.m_w + q * k.m_q - w * q * k.mzg + cf_g * k.k - restoring * k.weight;
        let mi = &k.mi;
        let f0 = -(sn * k.speed) + w * cs;
        let f1 = heave * mi[0][0] + pitch * mi[0][1];
        let f2 = heave * mi[1][0] + pitch * mi[1][1];
        let f3 = q;
        // First derivatives of H, P and f0 (nothing depends on z; H not on θ).
        let h_w = k.z_w - k.k * f_w;
        let h_q = k.z_q + k.two_mzg * q - k.k * f_q;
        let p_w = k.m_w - k.mzg * q + k.k * g_w;
        let p_q = k.m_q - k.mzg * w + k.k * g_q;
        let p_th = k.weight * (k.x_gb * sn - k.z_gb * cs);
        let f0_w = cs;
        let f0_th = -k.speed * cs - w * sn;
        // Second derivatives.
        let h_ww = -k.two_k * s0;
        let h_wq = k.two_k * s1;
        let h_qq = k.two_mzg - k.two_k * s2;
        let p_ww = k.two_k * s1;
        let p_wq = -k.mzg - k.two_k * s2;
        let p_qq = k.two_k * s3;
        let p_thth = k.weight * restoring;
        let f0_wth = -sn;
        let f0_thth = k.speed * sn - w * cs;
        // Gradient and Hessian of phi in (w, q, θ).
        let (al, be) = (k.alpha, k.beta);
        let g1 = c0 * f0_w + al * h_w + be * p_w;
        let g2 = al * h_q + be * p_q + c3;
        let g3 = c0 * f0_th + be * p_th;
        let hww = al * h_ww + be * p_ww;
        let hwq = al * h_wq + be * p_wq;
        let hqq = al * h_qq + be * p_qq;
        let hwth = c0 * f0_wth;
        let hthth = c0 * f0_thth + be * p_thth;
        // grad(phi) . J_f v, for v = f and v = b.
        let grad_jf = |v1: T, v2: T, v3: T| {
            let hv = h_w * v1 + h_q * v2;
            let pv = p_w * v1 + p_q * v2 + p_th * v3;
            g1 * (mi[0][0] * hv + mi[0][1] * pv) + g2 * (mi[1][0] * hv + mi[1][1] * pv) + g3 * v2
        };
        // f' Hess(phi) v.
        let hess_f = |v1: T, v2: T, v3: T| {
            hww * f1 * v1 + hwq * (f1 * v2 + f2 * v1) + hqq * f2 * v2 + hwth * (f1 * v3 + f3 * v1) + hthth * f3 * v3
        };
        LieTerms {
            xi: [
                c0 * z + c1 * w + c2 * q + c3 * th,
                c0 * f0 + c1 * f1 + c2 * f2 + c3 * f3,
                g1 * f1 + g2 * f2 + g3 * f3,
            ],
            a_star: hess_f(f1, f2, f3) + grad_jf(f1, f2, f3),
            b_star: hess_f(T::splat(b1), T::splat(b2), T::splat(b3))
                + grad_jf(T::splat(b1), T::splat(b2), T::splat(b3)),
            psi_u: g1 * b1 + g2 * b2 + g3 * b3,
        }
    }

    /// The same Lie terms by nested forward-mode dual numbers through the full nonlinear
    /// drift [`PlantModel::drift`]: the reference [`Self::lie_terms`] is tested against.
    /// One pass at the point `x + ε_1 f + ε_2 b` (two-direction duals) gives xi_3 and, as its
    /// two derivative parts, a* = L_f xi_3 and b* = L_b xi_3; psi_u = L_b xi_2 comes from the
    /// same pass.
    pub fn lie_terms_dual(&self, x: [f64; 4]) -> LieTerms {
        let f = self.model.drift(x);
        let y: [Dual2<f64>; 4] = core::array::from_fn(|i| Dual2::new(x[i], [f[i], self.b[i]]));
        let fy = self.model.drift(y);
        let along = dot_dual(&self.c_tilde, &self.model.drift(seed(y, fy))).eps;
        let psi_u = dot_dual(&self.c_tilde, &fy).eps[1];
        LieTerms {
            xi: [dot(&self.c_tilde, &x), dot(&self.c_tilde, &f), along.re],
            a_star: along.eps[0],
            b_star: along.eps[1],
            psi_u,
        }
    }

    /// The camber of Eq. (56) at state `x`, integral `∫ (xi_1 - y_r) dt`, and
    /// reference `[y_r, y_r', y_r'', y_r''']`.
    pub fn camber(&self, x: &[f64; 4], integral: f64, reference: &[f64; 4]) -> Result<DorsalOutput, LawError> {
        self.camber_trig(x, crate::math::sin_cos(x[3]), integral, reference)
    }

    /// [`Self::camber`] with `(sin theta, cos theta)` of `x[3]` given.
    #[inline]
    pub fn camber_trig(
        &self,
        x: &[f64; 4],
        sin_cos_theta: (f64, f64),
        integral: f64,
        reference: &[f64; 4],
    ) -> Result<DorsalOutput, LawError> {
        self.camber_moments(x, sin_cos_theta, self.model.profile().moments(x[1], x[2]), integral, reference)
    }

    /// [`Self::camber_trig`] with the signed breadth moments at `(w, q)` given.
    #[inline]
    fn camber_moments(
        &self,
        x: &[f64; 4],
        sin_cos_theta: (f64, f64),
        moments: [f64; 4],
        integral: f64,
        reference: &[f64; 4],
    ) -> Result<DorsalOutput, LawError> {
        self.camber_lanes(*x, sin_cos_theta, moments, integral, *reference)
    }

    /// Eq. (56) for several runs at once (`T` = `F64x4`, four lanes; `f64` is one): lane `i`
    /// gets the bits of [`Self::camber_trig`] at lane `i`'s state, `(sin theta, cos theta)`,
    /// integral and reference, with `moments` the signed breadth moments of the law's profile
    /// at its `(w, q)`. Fails where any lane's b* is too small.
    #[inline]
    pub fn camber_lanes<T: Lanes>(
        &self,
        x: [T; 4],
        sin_cos_theta: (T, T),
        moments: [T; 4],
        integral: T,
        reference: [T; 4],
    ) -> Result<DorsalOutput<T>, LawError>
    where
        f64: Add<T, Output = T> + Sub<T, Output = T> + Mul<T, Output = T>,
    {
        let lie = self.lie_terms_moments(x, sin_cos_theta, moments);
        if let Some(b_star) = (0..T::COUNT).map(|i| lie.b_star.lane(i)).find(|b| !(b.abs() > self.b_star_threshold)) {
            return Err(LawError::BStarTooSmall { b_star, threshold: self.b_star_threshold });
        }
        let [l0, l1, l2] = self.gains.lambda;
        let e = [lie.xi[0] - reference[0], lie.xi[1] - reference[1], lie.xi[2] - reference[2]];
        let s = e[2] + l2 * e[1] + l1 * e[0] + l0 * integral;
        let v = -lie.a_star + reference[3]
            - l2 * e[2]
            - l1 * e[1]
            - l0 * e[0]
            - self.gains.k1 * s
            - self.gains.k2 * s.map(|s| self.gains.switching.apply(s));
        Ok(DorsalOutput { delta: v / lie.b_star, s, lie })
    }

    /// The signed breadth moments of the law's profile at `(w, q)` ([`BreadthProfile::moments`]).
    pub fn moments(&self, w: f64, q: f64) -> [f64; 4] {
        self.model.profile().moments(w, q)
    }
}

/// Eq. (56)'s command: camber `delta` for output `z_a`, with S and b* as its diagnostics and
/// the breadth moments it used.
fn depth_command(delta: f64, z_a: f64, s: f64, b_star: f64, moments: [f64; 4]) -> DepthCommand {
    DepthCommand { breadth_moments: Some(moments), ..DepthCommand::new(delta, z_a).with_diagnostics(&[s, b_star]) }
}

fn dot(c: &[f64; 4], x: &[f64; 4]) -> f64 {
    c.iter().zip(x).map(|(a, b)| a * b).sum()
}

fn dot_dual<T: Scalar>(c: &[f64; 4], x: &[T; 4]) -> T {
    let mut acc = T::cst(0.0);
    for (ci, xi) in c.iter().zip(x) {
        acc += *xi * *ci;
    }
    acc
}

impl DepthLaw for DorsalOnlyLaw {
    fn name(&self) -> &'static str {
        "dorsal_only"
    }
    fn aux_names(&self) -> &'static [&'static str] {
        &["int_xi1"]
    }
    fn diagnostics(&self) -> &'static [Diagnostic] {
        &[
            SLIDING_VARIABLE,
            Diagnostic { name: "b_star_m_s3_per_m", meaning: "b*(x) of Eq. (50), m/s³ per m of camber" },
        ]
    }
    #[inline]
    fn command(&self, input: &DepthInput, aux_rates: &mut [f64]) -> Result<DepthCommand, LawError> {
        let trig = input.sin_cos_theta.unwrap_or_else(|| crate::math::sin_cos(input.x[3]));
        let moments = self.model.profile().moments(input.x[1], input.x[2]);
        let out = self.camber_moments(&input.x, trig, moments, input.aux[0], &input.reference)?;
        let rate = out.lie.xi[0] - input.reference[0];
        // A larger integral lowers delta by k1 lambda_0 / b* per unit: hold it while the
        // camber is past its limit and integrating would push it further out.
        let pushes_out = out.delta.abs() > input.camber_max && out.delta * rate / out.lie.b_star < 0.0;
        aux_rates[0] = if self.gains.anti_windup && pushes_out { 0.0 } else { rate };
        Ok(depth_command(out.delta, out.lie.xi[0], out.s, out.lie.b_star, moments))
    }
    /// [`SAMPLE_BATCH`] inputs at a time in one pass of [`Self::camber_lanes`] on `F64x4`,
    /// which gives each lane the bits of [`DepthLaw::command`]; a short last batch repeats its
    /// last input, and a single input is evaluated alone. A batch where any lane fails is
    /// evaluated one input at a time, so that each gets its own result.
    fn commands(&self, inputs: &[DepthInput], out: &mut [DepthCommand]) -> Result<(), (usize, LawError)> {
        debug_assert!(out.len() >= inputs.len());
        for (chunk, (batch, out)) in inputs.chunks(SAMPLE_BATCH).zip(out.chunks_mut(SAMPLE_BATCH)).enumerate() {
            let alone = |(i, (input, out)): (usize, (&DepthInput, &mut DepthCommand))| {
                *out = self.command(input, &mut [0.0]).map_err(|e| (chunk * SAMPLE_BATCH + i, e))?;
                Ok(())
            };
            if batch.len() == 1 {
                batch.iter().zip(out.iter_mut()).enumerate().try_for_each(alone)?;
                continue;
            }
            let input = |i: usize| &batch[i.min(batch.len() - 1)];
            let trig: [(f64, f64); SAMPLE_BATCH] =
                core::array::from_fn(|i| input(i).sin_cos_theta.unwrap_or_else(|| crate::math::sin_cos(input(i).x[3])));
            let moments: [[f64; 4]; SAMPLE_BATCH] =
                core::array::from_fn(|i| self.model.profile().moments(input(i).x[1], input(i).x[2]));
            let x = core::array::from_fn(|j| F64x4::from_fn(|i| input(i).x[j]));
            let reference = core::array::from_fn(|j| F64x4::from_fn(|i| input(i).reference[j]));
            let integral = F64x4::from_fn(|i| input(i).aux[0]);
            let sin_cos = (F64x4::from_fn(|i| trig[i].0), F64x4::from_fn(|i| trig[i].1));
            let m = core::array::from_fn(|j| F64x4::from_fn(|i| moments[i][j]));
            match self.camber_lanes(x, sin_cos, m, integral, reference) {
                Ok(law) => {
                    for (i, out) in out.iter_mut().take(batch.len()).enumerate() {
                        let (delta, z_a, s, b_star) = (law.delta, law.lie.xi[0], law.s, law.lie.b_star);
                        *out = depth_command(delta.lane(i), z_a.lane(i), s.lane(i), b_star.lane(i), moments[i]);
                    }
                }
                Err(_) => batch.iter().zip(out.iter_mut()).enumerate().try_for_each(alone)?,
            }
        }
        Ok(())
    }
    fn crossflow_profile(&self) -> Option<&BreadthProfile> {
        Some(self.model.profile())
    }
    /// The corners of the switching term in S, and the crossflow's split point w/q passing
    /// an end of the hull (u = w - x q = 0 at the first or last station): there the signed
    /// breadth moments in a*, b* and xi_3 stop being differentiable.
    fn switching(&self, input: &DepthInput, out: &mut [f64; MAX_SWITCHING]) -> usize {
        let trig = input.sin_cos_theta.unwrap_or_else(|| crate::math::sin_cos(input.x[3]));
        let Ok(law) = self.camber_trig(&input.x, trig, input.aux[0], &input.reference) else { return 0 };
        let n = self.gains.switching.corners(law.s, out);
        let stations = self.model.profile().stations();
        let [_, w, q, _] = input.x;
        for (k, &(x, _)) in [stations[0], stations[stations.len() - 1]].iter().enumerate() {
            out[n + k] = w - x * q;
        }
        n + 2
    }
}
