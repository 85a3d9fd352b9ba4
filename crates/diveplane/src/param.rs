//! One error for a parameter outside its range, and the checks that produce it. Laws,
//! actuators, foils and disturbances check their settings with these, naming the field as
//! the file spells it below its table (`hs_m`, `k1`); the scenario adds the table's prefix.

use std::fmt;

/// A parameter that cannot be used: `field` is its name in the file, below its table.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub struct ParamError {
    /// The field.
    pub field: &'static str,
    /// What is wrong, as a phrase that follows the field's name ("must be positive, got -1").
    pub problem: String,
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} {}", self.field, self.problem)
    }
}

impl ParamError {
    /// `field` with a free-form `problem`.
    pub fn new(field: &'static str, problem: impl Into<String>) -> Self {
        Self { field, problem: problem.into() }
    }

    /// `field must be {requirement}, got {value}`.
    pub fn requires(field: &'static str, requirement: &str, value: f64) -> Self {
        Self::new(field, format!("must be {requirement}, got {value}"))
    }
}

/// `Ok` if `ok`, else [`ParamError::requires`].
pub fn check(field: &'static str, ok: bool, requirement: &str, value: f64) -> Result<(), ParamError> {
    if ok {
        Ok(())
    } else {
        Err(ParamError::requires(field, requirement, value))
    }
}

/// `value` if it is finite.
pub fn finite(field: &'static str, value: f64) -> Result<f64, ParamError> {
    check(field, value.is_finite(), "finite", value).map(|()| value)
}

/// `value` if it is positive and finite.
///
/// ```
/// use diveplane::param::positive;
/// assert_eq!(positive("k1", 0.5), Ok(0.5));
/// assert_eq!(positive("k1", -1.0).unwrap_err().to_string(), "k1 must be positive and finite, got -1");
/// ```
pub fn positive(field: &'static str, value: f64) -> Result<f64, ParamError> {
    check(field, value > 0.0 && value.is_finite(), "positive and finite", value).map(|()| value)
}

/// `value` if it is non-negative and finite.
pub fn non_negative(field: &'static str, value: f64) -> Result<f64, ParamError> {
    check(field, value >= 0.0 && value.is_finite(), "non-negative and finite", value).map(|()| value)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_name_the_field_and_the_value() {
        assert_eq!(positive("k1", -1.0).unwrap_err().to_string(), "k1 must be positive and finite, got -1");
        assert_eq!(non_negative("lag_s", f64::NAN).unwrap_err().field, "lag_s");
        assert_eq!(finite("x", 2.5), Ok(2.5));
        assert_eq!(non_negative("x", 0.0), Ok(0.0));
        assert!(positive("x", 0.0).is_err() && positive("x", f64::INFINITY).is_err());
        assert_eq!(ParamError::new("height_m", "is required").to_string(), "height_m is required");
    }
}
