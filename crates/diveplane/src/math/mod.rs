//! Numerical building blocks: dual numbers, polynomials, quadrature weights, and the one
//! pseudorandom generator (SplitMix64).

pub mod dual;
pub mod poly;
pub mod rng;

/// Composite Simpson weight of node `j` of `n` (even) intervals: 1, 4, 2, 4, ..., 4, 1.
pub(crate) fn simpson_weight(j: usize, n: usize) -> f64 {
    if j == 0 || j == n {
        1.0
    } else if j % 2 == 1 {
        4.0
    } else {
        2.0
    }
}
