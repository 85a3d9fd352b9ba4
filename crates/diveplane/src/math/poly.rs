//! Polynomials for the transfer function of Eq. (40)-(41): the Faddeev-LeVerrier
//! expansion of `C (sI - A)^{-1} b`, and roots by companion-matrix eigenvalues.
//!
//! Coefficients are stored lowest power first: `c[k]` multiplies `s^k`.

use nalgebra::{Complex, DMatrix, SMatrix, SVector};

/// `C (sI - A)^{-1} b = num(s) / den(s)`, with `den` monic of degree N.
pub(crate) fn transfer_function<const N: usize>(
    a: &SMatrix<f64, N, N>,
    b: &SVector<f64, N>,
    c: &SVector<f64, N>,
) -> (Vec<f64>, Vec<f64>) {
    // M_k = A M_{k-1} + c_{N-k+1} I, c_{N-k} = -tr(A M_k)/k; adj(sI - A) = Σ M_k s^{N-k}.
    let mut den = vec![0.0; N + 1];
    den[N] = 1.0;
    let mut num = vec![0.0; N];
    let mut m = SMatrix::<f64, N, N>::zeros();
    for k in 1..=N {
        m = a * m + SMatrix::<f64, N, N>::identity() * den[N - k + 1];
        den[N - k] = -(a * m).trace() / k as f64;
        num[N - k] = (c.transpose() * m * b)[(0, 0)];
    }
    (trim(num), den)
}

/// Drops leading (highest-power) coefficients that are negligible against the largest.
pub(crate) fn trim(mut p: Vec<f64>) -> Vec<f64> {
    let scale = p.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    while p.len() > 1 && p.last().is_some_and(|v| v.abs() <= 1e-12 * scale) {
        p.pop();
    }
    p
}

/// All complex roots of `p` (degree >= 1), from the companion matrix.
#[cfg(test)]
pub(crate) fn roots(p: &[f64]) -> Vec<Complex<f64>> {
    try_roots(p, 0).unwrap_or_default()
}

/// [`roots`] with at most `max_niter` QR iterations (0: no limit); `None` if they do not converge.
pub(crate) fn try_roots(p: &[f64], max_niter: usize) -> Option<Vec<Complex<f64>>> {
    let Some(n) = p.len().checked_sub(1).filter(|&n| n > 0) else {
        return Some(Vec::new());
    };
    let lead = p[n];
    let mut comp = DMatrix::<f64>::zeros(n, n);
    for i in 1..n {
        comp[(i, i - 1)] = 1.0;
    }
    for i in 0..n {
        comp[(i, n - 1)] = -p[i] / lead;
    }
    let mut r: Vec<_> =
        nalgebra::Schur::try_new(comp, f64::EPSILON, max_niter)?.complex_eigenvalues().iter().copied().collect();
    r.sort_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)));
    Some(r)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, Vector3};

    #[test]
    fn transfer_function_of_a_known_system() {
        // x1' = x2, x2' = x3, x3' = -6 x1 - 11 x2 - 6 x3 + u, y = 2 x1 + x2:
        // H(s) = (s + 2) / ((s+1)(s+2)(s+3)).
        let a = Matrix3::new(0.0, 1.0, 0.0, 0.0, 0.0, 1.0, -6.0, -11.0, -6.0);
        let b = Vector3::new(0.0, 0.0, 1.0);
        let c = Vector3::new(2.0, 1.0, 0.0);
        let (num, den) = transfer_function(&a, &b, &c);
        assert_eq!(num.len(), 2);
        for (x, y) in num.iter().zip([2.0, 1.0]) {
            assert!((x - y).abs() < 1e-12);
        }
        for (x, y) in den.iter().zip([6.0, 11.0, 6.0, 1.0]) {
            assert!((x - y).abs() < 1e-12);
        }
        let r = roots(&den);
        for (x, y) in r.iter().zip([-3.0, -2.0, -1.0]) {
            assert!((x.re - y).abs() < 1e-9 && x.im.abs() < 1e-9);
        }
    }
}
