//! Bounded linear algebra for the design paths: every eigenvalue, Schur, symmetric
//! eigenvalue and SVD call of the controller designs goes through here, with an iteration
//! cap and a non-finite guard. nalgebra's plain `complex_eigenvalues`, `symmetric_eigenvalues`,
//! `singular_values` and `svd` iterate without a cap, and on a matrix with entries near
//! 1e20 or beyond (a PID bandwidth of 1e20 rad/s places poles there) the Schur iteration
//! never converges: the process hung. Here it stops after [`MAX_ITERATIONS`] sweeps and the
//! design is refused with a [`ControlError::Design`] naming what did not converge.

use super::ControlError;
use nalgebra::{Complex, DMatrix};

/// The iteration cap of every decomposition here (as the linear analysis's).
pub const MAX_ITERATIONS: usize = 10_000;

fn not_finite(what: &str) -> ControlError {
    ControlError::Design { reason: format!("the {what} has an entry that is not a finite number") }
}

fn not_converged(what: &str) -> ControlError {
    ControlError::Design { reason: format!("the {what} did not converge in {MAX_ITERATIONS} iterations") }
}

/// The eigenvalues of the square `m` (real Schur form, capped), `what` naming the matrix.
pub fn eigenvalues(m: &DMatrix<f64>, what: &str) -> Result<Vec<Complex<f64>>, ControlError> {
    if !m.iter().all(|v| v.is_finite()) {
        return Err(not_finite(what));
    }
    let schur = nalgebra::Schur::try_new(m.clone(), f64::EPSILON, MAX_ITERATIONS)
        .ok_or_else(|| not_converged(&format!("eigenvalues of the {what}")))?;
    let ev: Vec<Complex<f64>> = schur.complex_eigenvalues().iter().copied().collect();
    if !ev.iter().all(|c| c.re.is_finite() && c.im.is_finite()) {
        return Err(not_finite(&format!("eigenvalues of the {what}")));
    }
    Ok(ev)
}

/// [`eigenvalues`] of a fixed-size matrix given by its column-major entries.
pub fn eigenvalues_of(n: usize, column_major: &[f64], what: &str) -> Result<Vec<Complex<f64>>, ControlError> {
    eigenvalues(&DMatrix::from_column_slice(n, n, column_major), what)
}

/// The largest real part of the eigenvalues of `m` (1/s); negative for a Hurwitz matrix.
pub fn spectral_abscissa(m: &DMatrix<f64>, what: &str) -> Result<f64, ControlError> {
    Ok(eigenvalues(m, what)?.iter().map(|c| c.re).fold(f64::NEG_INFINITY, f64::max))
}

/// The smallest eigenvalue of the symmetric `m` (capped).
pub fn symmetric_min_eigenvalue(m: &DMatrix<f64>, what: &str) -> Result<f64, ControlError> {
    if !m.iter().all(|v| v.is_finite()) {
        return Err(not_finite(what));
    }
    let e = nalgebra::SymmetricEigen::try_new(m.clone(), f64::EPSILON, MAX_ITERATIONS)
        .ok_or_else(|| not_converged(&format!("eigenvalues of the {what}")))?;
    Ok(e.eigenvalues.min())
}

/// The singular values of `m` (real or complex entries, capped).
pub fn singular_values<T: nalgebra::ComplexField<RealField = f64>>(
    m: &DMatrix<T>,
    what: &str,
) -> Result<nalgebra::DVector<f64>, ControlError> {
    if !m.iter().all(|v| v.clone().is_finite()) {
        return Err(not_finite(what));
    }
    Ok(m.clone()
        .try_svd(false, false, f64::EPSILON, MAX_ITERATIONS)
        .ok_or_else(|| not_converged(&format!("SVD of the {what}")))?
        .singular_values)
}

/// The least-squares solution of `m x = rhs` by SVD (capped); `None` if it does not converge
/// or the system is not finite.
pub fn svd_solve(m: &DMatrix<f64>, rhs: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    if !m.iter().chain(rhs.iter()).all(|v| v.is_finite()) {
        return None;
    }
    m.clone().try_svd(true, true, f64::EPSILON, MAX_ITERATIONS)?.solve(rhs, 1e-14).ok()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::analyze;
    use crate::control::lqr::{solve_care, LqiDepth, LqiSettings};
    use crate::control::pid::{CascadedPid, DepthPid};
    use crate::vehicle::{VehicleModel, VehicleParams};
    use nalgebra::{Matrix4, Vector4};
    use proptest::prelude::*;
    use std::path::Path;

    fn paper_analysis() -> crate::analysis::LinearAnalysis {
        let model = VehicleModel::new(
            &VehicleParams::load(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../vehicles/paper.toml"))).unwrap(),
        );
        analyze(&model).unwrap()
    }

    /// An entry of an extreme design model: huge, tiny, zero, or not finite.
    fn extreme() -> impl Strategy<Value = f64> {
        prop_oneof![
            Just(f64::NAN),
            Just(f64::INFINITY),
            Just(f64::NEG_INFINITY),
            Just(0.0),
            Just(f64::MAX),
            Just(-f64::MAX),
            Just(f64::MIN_POSITIVE),
            Just(5e-324),
            (-300i32..=300, -1.0f64..1.0).prop_map(|(e, m)| m * 10f64.powi(e)),
            -10.0f64..10.0,
        ]
    }

    #[test]
    fn eigenvalues_of_a_non_finite_matrix_are_refused() {
        let m = DMatrix::from_row_slice(2, 2, &[1.0, f64::NAN, 0.0, 1.0]);
        assert!(matches!(eigenvalues(&m, "m"), Err(ControlError::Design { .. })));
        let m = DMatrix::from_row_slice(2, 2, &[1e300, 1e300, -1e300, 1e300]);
        // Either converges (finite eigenvalues) or is refused: never hangs.
        let _ = eigenvalues(&m, "m");
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

        /// Extreme A and b (huge, tiny, NaN) and bandwidths reach every design's eigenvalue,
        /// Schur, Riccati and SVD calls: each returns a design or an error, and none hangs
        /// (the uncapped Schur iteration of `pid::tuned_feedback` never returned at 1e20).
        #[test]
        fn extreme_design_models_give_a_result_or_an_error_never_a_hang(
            a in proptest::collection::vec(extreme(), 16),
            b in proptest::collection::vec(extreme(), 4),
            bandwidth in prop_oneof![Just(1e20), Just(1e300), Just(0.5), 1e-3f64..1e3],
        ) {
            let mut analysis = paper_analysis();
            analysis.a = Matrix4::from_column_slice(&a);
            analysis.b = Vector4::from_column_slice(&b);
            let _ = DepthPid::tuned(&analysis, bandwidth);
            let _ = CascadedPid::tuned(&analysis, bandwidth, 0.35);
            let _ = LqiDepth::new(&analysis, LqiSettings::default());
            let ad = DMatrix::from_column_slice(4, 4, &a);
            let bd = DMatrix::from_column_slice(4, 1, &b);
            let _ = solve_care(&ad, &bd, &DMatrix::identity(4, 4), &DMatrix::identity(1, 1));
            let _ = eigenvalues(&ad, "A");
            let _ = singular_values(&ad, "A");
        }

        /// The paper's own model at any bandwidth up to 1e300 rad/s: a design or an error.
        #[test]
        fn huge_bandwidths_on_the_paper_model_give_a_result_or_an_error(exp in -3i32..=300) {
            let analysis = paper_analysis();
            let w = 10f64.powi(exp);
            let _ = DepthPid::tuned(&analysis, w);
            let _ = CascadedPid::tuned(&analysis, w, 0.35);
        }
    }
}
