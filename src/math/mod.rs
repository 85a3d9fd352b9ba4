//! Numerical building blocks: dual numbers and polynomials.

pub mod dual;
pub mod poly;
