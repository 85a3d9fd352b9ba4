//! f64 math for `no_std`: through the platform library with the `std` feature, through
//! `libm` without it; sine and cosine, the hot ones, through `libm` in both (see [`sin_cos`]).

pub mod dual;
pub mod lanes;
pub mod libm_lanes;

macro_rules! unary {
    ($($name:ident),*) => {$(
        #[doc = concat!("`", stringify!($name), "(x)`.")]
        #[inline]
        pub fn $name(x: f64) -> f64 {
            #[cfg(feature = "std")]
            {
                f64::$name(x)
            }
            #[cfg(not(feature = "std"))]
            {
                libm::$name(x)
            }
        }
    )*};
}

unary!(exp, sqrt, tanh, tan, atan);

/// `sin(x)`, through `libm` in every build, as [`sin_cos`].
#[inline]
pub fn sin(x: f64) -> f64 {
    libm::sin(x)
}

/// `cos(x)`, through `libm` in every build, as [`sin_cos`].
#[inline]
pub fn cos(x: f64) -> f64 {
    libm::cos(x)
}

/// `(sin x, cos x)`, through `libm` in every build: about 2.3 times faster than glibc's
/// `sincos` in a loop of small angles (11 against 27 ns), and the same bits on every
/// platform and in the vehicle computer's `no_std` build. The law and the plant call it at
/// every evaluation.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

/// `atan2(y, x)`.
#[inline]
pub fn atan2(y: f64, x: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        f64::atan2(y, x)
    }
    #[cfg(not(feature = "std"))]
    {
        libm::atan2(y, x)
    }
}

/// `x^y`.
#[inline]
pub fn powf(x: f64, y: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        f64::powf(x, y)
    }
    #[cfg(not(feature = "std"))]
    {
        libm::pow(x, y)
    }
}

/// `x^n` for an integer `n`.
#[inline]
pub fn powi(x: f64, n: i32) -> f64 {
    #[cfg(feature = "std")]
    {
        f64::powi(x, n)
    }
    #[cfg(not(feature = "std"))]
    {
        // Square-and-multiply; the std build uses the platform's powi.
        let mut base = if n < 0 { 1.0 / x } else { x };
        let mut e = n.unsigned_abs();
        let mut acc = 1.0;
        while e > 0 {
            if e & 1 == 1 {
                acc *= base;
            }
            base *= base;
            e >>= 1;
        }
        acc
    }
}
