//! Validation helpers shared by every configuration type and by the run-time checks of the
//! model and the controllers: each names the field (a dotted scenario path such as
//! `robot.link_mass`) or the argument it rejects.

use crate::error::SnakeError;
use crate::real::Real;

/// `Ok` if `value` is finite and `> 0`.
pub(crate) fn check_positive(field: &'static str, value: f64) -> Result<(), SnakeError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(SnakeError::invalid(field, value, "must be finite and > 0"))
    }
}

/// `Ok` if `value` is finite and `>= 0`.
pub(crate) fn check_non_negative(field: &'static str, value: f64) -> Result<(), SnakeError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(SnakeError::invalid(field, value, "must be finite and >= 0"))
    }
}

/// `Ok` if `value` is finite.
pub(crate) fn check_finite(field: &'static str, value: f64) -> Result<(), SnakeError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(SnakeError::invalid(field, value, "must be finite"))
    }
}

/// Applies `check` to every entry of the list `field`; the error names the entry's index.
pub(crate) fn check_each(
    field: &'static str,
    values: &[f64],
    check: fn(&'static str, f64) -> Result<(), SnakeError>,
) -> Result<(), SnakeError> {
    for (i, &value) in values.iter().enumerate() {
        if let Err(SnakeError::InvalidParameter { reason, .. }) = check(field, value) {
            return Err(SnakeError::invalid_entry(field, i, value, reason));
        }
    }
    Ok(())
}

/// `Err(NonFiniteInput)` naming `argument` if any value is NaN or infinite. Called on error
/// paths only, so kept out of the hot functions.
#[cold]
#[inline(never)]
pub(crate) fn ensure_finite<T: Real>(
    argument: &'static str,
    values: &[T],
) -> Result<(), SnakeError> {
    if values.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(SnakeError::NonFiniteInput { argument })
    }
}
