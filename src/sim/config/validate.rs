//! The one error of the simulator's options and the range checks that build it.

use thiserror::Error;
/// A configuration value the simulator refuses.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimConfigError {
    /// One field is out of its admissible range.
    #[error("{field} {requirement}, got {value}")]
    OutOfRange {
        /// Dotted path of the field, e.g. `object.mass_kg`.
        field: String,
        /// What the field must satisfy, e.g. "must be positive and finite".
        requirement: &'static str,
        /// The value found, formatted.
        value: String,
    },
}

pub(super) fn bad(
    field: impl Into<String>,
    requirement: &'static str,
    value: impl ToString,
) -> SimConfigError {
    SimConfigError::OutOfRange {
        field: field.into(),
        requirement,
        value: value.to_string(),
    }
}

/// `value` must be finite and inside `[lo, hi]` (with `lo > 0` this also means positive).
pub(super) fn check_range(
    field: &str,
    value: f64,
    lo: f64,
    hi: f64,
    requirement: &'static str,
) -> Result<(), SimConfigError> {
    if value.is_finite() && value >= lo && value <= hi {
        Ok(())
    } else {
        Err(bad(field, requirement, value))
    }
}

pub(super) fn check_positive(field: &str, value: f64, hi: f64) -> Result<(), SimConfigError> {
    if value.is_finite() && value > 0.0 && value <= hi {
        Ok(())
    } else {
        Err(bad(
            field,
            "must be positive and finite (and not absurdly large)",
            value,
        ))
    }
}
