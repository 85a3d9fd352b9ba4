//! Forward-mode dual numbers for the exact Lie derivatives of Eq. (47)-(50).
//!
//! `Dual<T>` carries a value and one directional derivative. Nesting
//! (`Dual<Dual<f64>>`) gives second directional derivatives, which is what
//! `L_f^3(C~x)` needs. Only the handful of operations the vehicle model uses are
//! provided; a general crate (num-dual) would do the same with more compile time.

use super::lanes::Arith;
use core::ops::{Add, AddAssign, Div, Mul, Neg, Sub};

/// The arithmetic the vehicle model is generic over: `f64` and nested duals.
pub trait Scalar: Arith + AddAssign {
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
    /// `(sin, cos)` together: one real `sin_cos` at the innermost level, however deep
    /// the nesting (separate `sin` and `cos` would double the work at every level).
    fn sin_cos(self) -> (Self, Self);
    /// Absolute value; its derivative is taken as `sign(value) * d`.
    fn abs(self) -> Self {
        if self.value() < 0.0 {
            -self
        } else {
            self
        }
    }
}

impl Arith for f64 {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        v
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
        super::sin(self)
    }
    fn cos(self) -> Self {
        super::cos(self)
    }
    fn exp(self) -> Self {
        super::exp(self)
    }
    fn sin_cos(self) -> (Self, Self) {
        super::sin_cos(self)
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

impl<T: Scalar> Arith for Dual<T> {
    fn splat(v: f64) -> Self {
        Self::cst(v)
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
        self.sin_cos().0
    }
    fn cos(self) -> Self {
        self.sin_cos().1
    }
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = self.re.sin_cos();
        (Self::new(s, self.eps * c), Self::new(c, -(self.eps * s)))
    }
    fn exp(self) -> Self {
        let e = self.re.exp();
        Self::new(e, self.eps * e)
    }
}

/// A dual number with two independent infinitesimal directions: `re + e1 ε_1 + e2 ε_2`.
/// It carries two directional derivatives through one evaluation (a* and b* at once).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual2<T> {
    /// Value part.
    pub re: T,
    /// Derivative parts.
    pub eps: [T; 2],
}

impl<T: Scalar> Dual2<T> {
    /// A value with two derivative parts.
    pub fn new(re: T, eps: [T; 2]) -> Self {
        Self { re, eps }
    }
    fn scale(self, k: T) -> [T; 2] {
        [self.eps[0] * k, self.eps[1] * k]
    }
}

impl<T: Scalar> Add for Dual2<T> {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self::new(self.re + o.re, [self.eps[0] + o.eps[0], self.eps[1] + o.eps[1]])
    }
}
impl<T: Scalar> Sub for Dual2<T> {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Self::new(self.re - o.re, [self.eps[0] - o.eps[0], self.eps[1] - o.eps[1]])
    }
}
impl<T: Scalar> Mul for Dual2<T> {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        let (a, b) = (self.scale(o.re), o.scale(self.re));
        Self::new(self.re * o.re, [a[0] + b[0], a[1] + b[1]])
    }
}
impl<T: Scalar> Div for Dual2<T> {
    type Output = Self;
    fn div(self, o: Self) -> Self {
        let re = self.re / o.re;
        let k = o.scale(re);
        Self::new(re, [(self.eps[0] - k[0]) / o.re, (self.eps[1] - k[1]) / o.re])
    }
}
impl<T: Scalar> Neg for Dual2<T> {
    type Output = Self;
    fn neg(self) -> Self {
        Self::new(-self.re, [-self.eps[0], -self.eps[1]])
    }
}
impl<T: Scalar> AddAssign for Dual2<T> {
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}
impl<T: Scalar> Add<f64> for Dual2<T> {
    type Output = Self;
    fn add(self, o: f64) -> Self {
        Self::new(self.re + o, self.eps)
    }
}
impl<T: Scalar> Mul<f64> for Dual2<T> {
    type Output = Self;
    fn mul(self, o: f64) -> Self {
        Self::new(self.re * o, [self.eps[0] * o, self.eps[1] * o])
    }
}

impl<T: Scalar> Arith for Dual2<T> {
    fn splat(v: f64) -> Self {
        Self::cst(v)
    }
}

impl<T: Scalar> Scalar for Dual2<T> {
    fn cst(v: f64) -> Self {
        Self::new(T::cst(v), [T::cst(0.0), T::cst(0.0)])
    }
    fn value(&self) -> f64 {
        self.re.value()
    }
    fn sin(self) -> Self {
        self.sin_cos().0
    }
    fn cos(self) -> Self {
        self.sin_cos().1
    }
    fn exp(self) -> Self {
        let e = self.re.exp();
        Self::new(e, self.scale(e))
    }
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = self.re.sin_cos();
        let ds = self.scale(c);
        let dc = self.scale(s);
        (Self::new(s, ds), Self::new(c, [-dc[0], -dc[1]]))
    }
}

/// Lifts a point `x` to the dual point `x + ε v` (the seed of a directional derivative).
pub fn seed<T: Scalar, const N: usize>(x: [T; N], v: [T; N]) -> [Dual<T>; N] {
    core::array::from_fn(|i| Dual::new(x[i], v[i]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dual2_carries_two_directions_through_nesting() {
        // g(x, y) = sin(x y) / y at (0.4, 1.3): dg/dx = cos(xy), dg/dy = (x y cos(xy) - sin(xy)) / y^2.
        let (x0, y0) = (0.4_f64, 1.3_f64);
        let x = Dual2::new(x0, [1.0, 0.0]);
        let y = Dual2::new(y0, [0.0, 1.0]);
        let g = (x * y).sin() / y;
        assert!((g.eps[0] - (x0 * y0).cos()).abs() < 1e-14);
        assert!((g.eps[1] - (x0 * y0 * (x0 * y0).cos() - (x0 * y0).sin()) / (y0 * y0)).abs() < 1e-14);
        // Nested under Dual: d/dt of dg/dx along x gives -y sin(xy).
        let xn = Dual::new(Dual2::new(x0, [1.0, 0.0]), Dual2::new(1.0, [0.0, 0.0]));
        let yn = Dual::new(Dual2::new(y0, [0.0, 1.0]), Dual2::new(0.0, [0.0, 0.0]));
        let gn = (xn * yn).sin() / yn;
        assert!((gn.eps.eps[0] + y0 * (x0 * y0).sin()).abs() < 1e-13);
    }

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
