//! Forward-mode dual numbers for the exact Lie derivatives of Eq. (47)-(50).
//!
//! `Dual<T>` carries a value and one directional derivative. Nesting
//! (`Dual<Dual<f64>>`) gives second directional derivatives, which is what
//! `L_f^3(C~x)` needs. Only the handful of operations the vehicle model uses are
//! provided; a general crate (num-dual) would do the same with more compile time.

use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub};

/// The arithmetic the vehicle model is generic over: `f64` and nested duals.
pub trait Scalar:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + Add<f64, Output = Self>
    + Mul<f64, Output = Self>
{
    /// A constant (zero derivative part).
    fn cst(v: f64) -> Self;
    /// The innermost real value, used for branching (signs, interval splits).
    fn value(&self) -> f64;
    /// Sine.
    fn sin(self) -> Self;
    /// Cosine.
    fn cos(self) -> Self;
    /// Exponential.
    fn exp(self) -> Self;
    /// Absolute value; its derivative is taken as `sign(value) * d`.
    fn abs(self) -> Self {
        if self.value() < 0.0 {
            -self
        } else {
            self
        }
    }
}

impl Scalar for f64 {
    fn cst(v: f64) -> Self {
        v
    }
    fn value(&self) -> f64 {
        *self
    }
    fn sin(self) -> Self {
        f64::sin(self)
    }
    fn cos(self) -> Self {
        f64::cos(self)
    }
    fn exp(self) -> Self {
        f64::exp(self)
    }
}

/// A dual number `re + eps * ε` with `ε² = 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual<T> {
    /// Value part.
    pub re: T,
    /// Derivative part.
    pub eps: T,
}

impl<T: Scalar> Dual<T> {
    /// A dual with the given value and derivative.
    pub fn new(re: T, eps: T) -> Self {
        Self { re, eps }
    }
}

impl<T: Scalar> Add for Dual<T> {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self::new(self.re + o.re, self.eps + o.eps)
    }
}
impl<T: Scalar> Sub for Dual<T> {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Self::new(self.re - o.re, self.eps - o.eps)
    }
}
impl<T: Scalar> Mul for Dual<T> {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        Self::new(self.re * o.re, self.re * o.eps + self.eps * o.re)
    }
}
impl<T: Scalar> Div for Dual<T> {
    type Output = Self;
    fn div(self, o: Self) -> Self {
        let re = self.re / o.re;
        Self::new(re, (self.eps - re * o.eps) / o.re)
    }
}
impl<T: Scalar> Neg for Dual<T> {
    type Output = Self;
    fn neg(self) -> Self {
        Self::new(-self.re, -self.eps)
    }
}
impl<T: Scalar> AddAssign for Dual<T> {
    fn add_assign(&mut self, o: Self) {
        self.re += o.re;
        self.eps += o.eps;
    }
}
impl<T: Scalar> Add<f64> for Dual<T> {
    type Output = Self;
    fn add(self, o: f64) -> Self {
        Self::new(self.re + o, self.eps)
    }
}
impl<T: Scalar> Mul<f64> for Dual<T> {
    type Output = Self;
    fn mul(self, o: f64) -> Self {
        Self::new(self.re * o, self.eps * o)
    }
}

impl<T: Scalar> Scalar for Dual<T> {
    fn cst(v: f64) -> Self {
        Self::new(T::cst(v), T::cst(0.0))
    }
    fn value(&self) -> f64 {
        self.re.value()
    }
    fn sin(self) -> Self {
        Self::new(self.re.sin(), self.eps * self.re.cos())
    }
    fn cos(self) -> Self {
        Self::new(self.re.cos(), -(self.eps * self.re.sin()))
    }
    fn exp(self) -> Self {
        let e = self.re.exp();
        Self::new(e, self.eps * e)
    }
}

/// Lifts a point `x` to the dual point `x + ε v` (the seed of a directional derivative).
pub fn seed<T: Scalar, const N: usize>(x: [T; N], v: [T; N]) -> [Dual<T>; N] {
    std::array::from_fn(|i| Dual::new(x[i], v[i]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nested_dual_gives_second_derivative_of_sin_times_exp() {
        // g(x) = sin(x) e^x; g' = e^x (sin + cos); g'' = 2 e^x cos.
        let x0 = 0.7_f64;
        let x = Dual::new(Dual::new(x0, 1.0), Dual::new(1.0, 0.0));
        let g = x.sin() * x.exp();
        assert!((g.re.re - x0.sin() * x0.exp()).abs() < 1e-14);
        assert!((g.re.eps - x0.exp() * (x0.sin() + x0.cos())).abs() < 1e-14);
        assert!((g.eps.eps - 2.0 * x0.exp() * x0.cos()).abs() < 1e-13);
    }

    #[test]
    fn division_and_abs_derivatives() {
        let x = Dual::new(-2.0_f64, 1.0);
        let g = (x * x).abs() / x; // = x^2/x = x for x<0 with |x^2| = x^2
        assert!((g.re + 2.0).abs() < 1e-15);
        assert!((g.eps - 1.0).abs() < 1e-15);
        let a = x.abs();
        assert!((a.eps + 1.0).abs() < 1e-15);
    }
}
