//! Linear analysis of the design model, Eq. (40)-(43): the matrices A and b with
//! g(x) removed, the poles, the zeros of z/δ, the factorisation
//! `H(s) = k_p (s - mu1)(s + mu2) / d_p(s)`, and the row vector C~ of Eq. (43).
//!
//! C~ is computed from Eq. (46): `z = z_a - z_a'/mu1` for every trajectory of the
//! linear model means `C = C~ (I - A/mu1)`, so `C~ = C (I - A/mu1)^{-1}`. This is the
//! same vector as Eq. (43) (it satisfies `C~b = C~Ab = 0`, `C~A²b = -mu1 k_p`, which a
//! test checks) without the garbled basis matrix.

use crate::math::poly;
use crate::vehicle::{idx, VehicleModel};
use nalgebra::{Complex, Matrix4, Vector4};

/// Why the dorsal-only design cannot be built for a vehicle.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum AnalysisError {
    /// (A, b) is not controllable.
    #[error("(A, b) is not controllable: smallest/largest singular value of the normalised controllability matrix is {ratio:.3e}")]
    NotControllable {
        /// sigma_min / sigma_max.
        ratio: f64,
    },
    /// z/δ has no right-half-plane zero, so the dorsal-only design (Eq. 42) does not apply.
    #[error("z/delta has no right-half-plane zero (zeros: {zeros}): the vehicle is minimum phase, so the dorsal-only law of Eq. (42)-(57), which redefines the output around the unstable zero mu1, does not apply; use the sliding-mode law of Eq. (13) (combined, pitch law \"held\" if need be), pid or lqi")]
    NoRightHalfPlaneZero {
        /// The zeros found, formatted.
        zeros: String,
    },
    /// The zeros are not one positive and one negative real zero as in Eq. (41).
    #[error("z/delta must have exactly one positive and one negative real zero as in Eq. (41), found: {zeros}")]
    UnexpectedZeros {
        /// The zeros found, formatted.
        zeros: String,
    },
    /// A or b holds a value that is not finite or beyond `MAX_ENTRY` (1e12).
    #[error("the linear model holds {value:e}, beyond the limit of {MAX_ENTRY:e} (the vehicle's scales or coefficients are implausible)")]
    Implausible {
        /// The offending entry.
        value: f64,
    },
    /// An iterative decomposition did not converge within `MAX_ITERATIONS` (10,000).
    #[error("the {what} of the linear model did not converge in {MAX_ITERATIONS} iterations")]
    NotConverged {
        /// Which decomposition.
        what: &'static str,
    },
    /// mu1 is an eigenvalue of A, so (I - A/mu1) is singular.
    #[error("I - A/mu1 is singular: mu1 = {mu1} is also a pole")]
    SingularCTilde {
        /// The zero.
        mu1: f64,
    },
}

/// The results of Eq. (40)-(43) for one vehicle.
#[derive(Clone, Debug)]
pub struct LinearAnalysis {
    /// Design matrix A (state order z, w, q, theta).
    pub a: Matrix4<f64>,
    /// Camber column b of B.
    pub b: Vector4<f64>,
    /// Eigenvalues of A [rad/s], sorted by real part.
    pub poles: Vec<Complex<f64>>,
    /// Zeros of z/δ [rad/s], sorted by real part.
    pub zeros: Vec<Complex<f64>>,
    /// Numerator of z/δ, lowest power first.
    pub numerator: Vec<f64>,
    /// Denominator d_p(s), monic, lowest power first.
    pub denominator: Vec<f64>,
    /// The unstable zero mu1 [rad/s].
    pub mu1: f64,
    /// Minus the stable zero, mu2 [rad/s].
    pub mu2: f64,
    /// High-frequency gain k_p [m/s² per m of camber].
    pub k_p: f64,
    /// C~ of Eq. (43), in state order (z, w, q, theta).
    pub c_tilde: Vector4<f64>,
    /// True when no zero of z/δ lies in the right half-plane.
    pub minimum_phase: bool,
    /// Why the dorsal-only design (Eq. 42-46) does not apply to this vehicle, if it does not;
    /// mu1, mu2 and C~ are then NaN (see [`analyze_plant`]).
    pub design_error: Option<AnalysisError>,
}

/// Matrices as rows, complex numbers as `[re, im]`, C~ keyed by state.
impl serde::Serialize for LinearAnalysis {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        #[derive(serde::Serialize)]
        struct CTilde {
            z: f64,
            w: f64,
            q: f64,
            theta: f64,
        }
        #[derive(serde::Serialize)]
        struct View<'a> {
            state_order: [&'static str; 4],
            a: [[f64; 4]; 4],
            b: [f64; 4],
            poles: Vec<[f64; 2]>,
            zeros: Vec<[f64; 2]>,
            numerator_ascending: &'a [f64],
            denominator_ascending: &'a [f64],
            mu1: f64,
            mu2: f64,
            k_p: f64,
            c_tilde: CTilde,
            minimum_phase: bool,
            dorsal_only_design: Option<String>,
        }
        let pairs = |v: &[Complex<f64>]| v.iter().map(|c| [c.re, c.im]).collect();
        let c = &self.c_tilde;
        View {
            state_order: crate::vehicle::STATE_NAMES,
            a: std::array::from_fn(|i| std::array::from_fn(|j| self.a[(i, j)])),
            b: self.b.into(),
            poles: pairs(&self.poles),
            zeros: pairs(&self.zeros),
            numerator_ascending: &self.numerator,
            denominator_ascending: &self.denominator,
            mu1: self.mu1,
            mu2: self.mu2,
            k_p: self.k_p,
            c_tilde: CTilde { z: c[idx::Z], w: c[idx::W], q: c[idx::Q], theta: c[idx::THETA] },
            minimum_phase: self.minimum_phase,
            dorsal_only_design: self.design_error.as_ref().map(|e| e.to_string()),
        }
        .serialize(s)
    }
}

fn format_roots(r: &[Complex<f64>]) -> String {
    let v: Vec<String> = r.iter().map(|c| format!("{:.4}{:+.4}i", c.re, c.im)).collect();
    format!("[{}]", v.join(", "))
}

/// The largest entry of A or b accepted (SI, 1/s and 1/s^2 scales): far beyond any
/// vehicle within the plausible ranges, and far from overflow in A^4 (Cayley-Hamilton).
pub(crate) const MAX_ENTRY: f64 = 1e12;

/// Iterations allowed to the SVD and the Schur decomposition of a 4x4 matrix; they
/// converge in tens, so this only stops a pathological input spinning forever.
pub(crate) const MAX_ITERATIONS: usize = 10_000;

/// Runs the linear analysis of Eq. (40)-(43) on the design model; an error when the
/// dorsal-only design does not apply (see [`analyze_plant`] for the plant alone).
pub fn analyze(model: &VehicleModel) -> Result<LinearAnalysis, AnalysisError> {
    let r = analyze_plant(model)?;
    match r.design_error {
        Some(e) => Err(e),
        None => Ok(r),
    }
}

/// The linear analysis of the plant: A, b, poles, zeros and the transfer function always,
/// and mu1, mu2, C~ where the zeros have the structure of Eq. (41) (one positive, one
/// negative real zero). A vehicle whose tail lift makes M_w negative has both zeros in the
/// left half-plane: it is minimum phase, `design_error` says so, and mu1, mu2 and C~ are NaN.
/// Errors are only those that make A and b themselves unusable.
///
/// ```
/// use diveplane::analysis::analyze_plant;
/// use diveplane::vehicle::{VehicleModel, VehicleParams};
/// let p = VehicleParams::load("../../vehicles/paper.toml".as_ref()).unwrap();
/// let a = analyze_plant(&VehicleModel::new(&p)).unwrap();
/// // The paper vehicle is non-minimum phase: a zero at +mu1 (Eq. 42, 4.53 in the paper).
/// assert!(a.mu1 > 4.0 && a.mu1 < 5.0);
/// ```
pub fn analyze_plant(model: &VehicleModel) -> Result<LinearAnalysis, AnalysisError> {
    let (a, bfull) = model.linear_design();
    let b: Vector4<f64> = bfull.column(0).into_owned();
    if let Some(&value) = a.iter().chain(b.iter()).find(|v| !(v.abs() <= MAX_ENTRY)) {
        return Err(AnalysisError::Implausible { value });
    }
    let mut ctrb = Matrix4::zeros();
    let mut col = b;
    for k in 0..4 {
        let n = col.norm();
        ctrb.set_column(k, &if n > 0.0 { col / n } else { col });
        col = a * col;
    }
    // The same SVD as `singular_values()`, with an iteration cap.
    let sv = ctrb
        .try_svd(false, false, f64::EPSILON, MAX_ITERATIONS)
        .ok_or(AnalysisError::NotConverged { what: "SVD" })?
        .singular_values;
    let ratio = sv.min() / sv.max().max(f64::MIN_POSITIVE);
    if !(ratio > 1e-10) {
        return Err(AnalysisError::NotControllable { ratio });
    }
    let c = Vector4::from_fn(|i, _| if i == idx::Z { 1.0 } else { 0.0 });
    let (numerator, denominator) = poly::transfer_function(&a, &b, &c);
    let zeros = poly::try_roots(&numerator, MAX_ITERATIONS).ok_or(AnalysisError::NotConverged { what: "zeros" })?;
    let mut poles: Vec<Complex<f64>> = nalgebra::Schur::try_new(a, f64::EPSILON, MAX_ITERATIONS)
        .ok_or(AnalysisError::NotConverged { what: "poles" })?
        .complex_eigenvalues()
        .iter()
        .copied()
        .collect();
    poles.sort_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)));
    let tol = 1e-9;
    let k_p = *numerator.last().unwrap_or(&f64::NAN);
    let minimum_phase = !zeros.iter().any(|z| z.re > 0.0);
    let rhp: Vec<f64> = zeros.iter().filter(|z| z.im.abs() < tol && z.re > 0.0).map(|z| z.re).collect();
    let lhp: Vec<f64> = zeros.iter().filter(|z| z.im.abs() < tol && z.re < 0.0).map(|z| z.re).collect();
    let design = if minimum_phase {
        Err(AnalysisError::NoRightHalfPlaneZero { zeros: format_roots(&zeros) })
    } else if zeros.len() != 2 || rhp.len() != 1 || lhp.len() != 1 {
        Err(AnalysisError::UnexpectedZeros { zeros: format_roots(&zeros) })
    } else {
        let mu1 = rhp[0];
        let m = Matrix4::identity() - a / mu1;
        match m.transpose().lu().solve(&c) {
            Some(c_tilde) => Ok((mu1, -lhp[0], c_tilde)),
            None => Err(AnalysisError::SingularCTilde { mu1 }),
        }
    };
    let (mu1, mu2, c_tilde, design_error) = match design {
        Ok((mu1, mu2, c_tilde)) => (mu1, mu2, c_tilde, None),
        Err(e) => (f64::NAN, f64::NAN, Vector4::repeat(f64::NAN), Some(e)),
    };
    Ok(LinearAnalysis {
        a,
        b,
        poles,
        zeros,
        numerator,
        denominator,
        mu1,
        mu2,
        k_p,
        c_tilde,
        minimum_phase,
        design_error,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::VehicleParams;
    use std::path::Path;

    fn paper() -> VehicleModel {
        VehicleModel::new(
            &VehicleParams::load(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../vehicles/paper.toml"))).unwrap(),
        )
    }

    #[test]
    fn c_tilde_satisfies_the_markov_conditions_of_eq_43() {
        let r = analyze(&paper()).unwrap();
        let scale = r.k_p.abs() * r.mu1;
        assert!((r.c_tilde.dot(&r.b)).abs() < 1e-12 * scale);
        assert!((r.c_tilde.dot(&(r.a * r.b))).abs() < 1e-10 * scale);
        let third = r.c_tilde.dot(&(r.a * r.a * r.b));
        assert!((third + r.mu1 * r.k_p).abs() < 1e-9 * scale, "{third} vs {}", -r.mu1 * r.k_p);
        assert!((r.c_tilde[idx::Z] - 1.0).abs() < 1e-12);
    }

    fn physical() -> VehicleModel {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../vehicles/physical.toml");
        VehicleModel::new(&VehicleParams::load(Path::new(path)).unwrap())
    }

    #[test]
    fn the_paper_vehicle_is_non_minimum_phase_and_the_physical_one_is_not() {
        let paper = analyze_plant(&paper()).unwrap();
        assert!(!paper.minimum_phase && paper.design_error.is_none());
        assert!(paper.mu1 > 0.0 && paper.mu2 > 0.0);
        // The fins' and foils' own derivatives make M_w negative: both zeros in the LHP.
        let r = analyze_plant(&physical()).unwrap();
        assert!(r.minimum_phase);
        assert!(r.zeros.iter().all(|z| z.re < 0.0), "{:?}", r.zeros);
        assert!(r.poles.iter().all(|p| p.re < 1e-9), "{:?}", r.poles);
        assert!(matches!(r.design_error, Some(AnalysisError::NoRightHalfPlaneZero { .. })));
        assert!(r.mu1.is_nan() && r.c_tilde[0].is_nan());
        let e = analyze(&physical()).unwrap_err();
        assert!(e.to_string().contains("minimum phase"), "{e}");
        // Zeros -37.94 and -3.396 rad/s (docs/vehicles.md); without the foils' M_wdot coupling
        // (b3 = 0) they would be the roots of s^2 - a6 s - U a5, which also lie in the LHP.
        let mut zs: Vec<f64> = r.zeros.iter().map(|z| z.re).collect();
        zs.sort_by(f64::total_cmp);
        assert!((zs[0] + 37.941).abs() < 1e-2 && (zs[1] + 3.396).abs() < 1e-2, "{zs:?}");
        let (a5, a6) = (r.a[(idx::Q, idx::W)], r.a[(idx::Q, idx::Q)]);
        assert!(a5 < 0.0 && a6 < 0.0 && a6 * a6 + 4.0 * 3.6 * a5 > 0.0);
    }

    #[test]
    fn the_dorsal_only_law_refuses_a_minimum_phase_vehicle() {
        use crate::control::{ControlError, DorsalOnlyController, DorsalOnlyGains};
        let model = physical();
        let r = analyze_plant(&model).unwrap();
        let e = DorsalOnlyController::new(model, &r, DorsalOnlyGains::default()).unwrap_err();
        assert!(matches!(e, ControlError::NotApplicable { .. }));
        assert!(!e.to_string().contains('\n') && e.to_string().contains("minimum phase"), "{e}");
    }

    #[test]
    fn numerator_depends_only_on_the_pitch_row() {
        // mu1 - mu2 = a6 and mu1 mu2 = U a5 (docs/reconstruction.md).
        let r = analyze(&paper()).unwrap();
        let a5 = r.a[(idx::Q, idx::W)];
        let a6 = r.a[(idx::Q, idx::Q)];
        assert!((r.mu1 - r.mu2 - a6).abs() < 1e-9);
        assert!((r.mu1 * r.mu2 - 3.6 * a5).abs() < 1e-8);
    }
}
