//! Validation errors shared by every configuration struct.

/// A configuration value that is missing, out of range or inconsistent.
///
/// `field` is the dotted path of the offending value as a user wrote it
/// (for example `grid.sigma` or `obstacles[3].radius`).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("invalid `{field}`: {message}")]
pub struct ConfigError {
    /// Dotted path of the field.
    pub field: String,
    /// What is wrong and which values are allowed.
    pub message: String,
}

impl ConfigError {
    /// Builds an error for `field` with a message naming the allowed range.
    pub fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        Self { field: field.into(), message: message.into() }
    }

    /// Prefixes the field path, e.g. `radius` inside `obstacles[2]` becomes `obstacles[2].radius`.
    pub fn within(mut self, parent: &str) -> Self {
        self.field =
            if self.field.is_empty() { parent.to_string() } else { format!("{parent}.{}", self.field) };
        self
    }
}

/// Checks that `value` is finite and inside `[lo, hi]`; the error names `field` and the range.
pub fn check_range(field: &str, value: f64, lo: f64, hi: f64) -> Result<(), ConfigError> {
    if !value.is_finite() || value < lo || value > hi {
        return Err(ConfigError::new(
            field,
            format!("{} is outside the allowed range [{lo}, {hi}]", shown(value)),
        ));
    }
    Ok(())
}

/// A value as a message shows it: exponent notation when plain digits would run long
/// (`5e-324`, not 324 digits).
fn shown(value: f64) -> String {
    let a = value.abs();
    if a != 0.0 && a.is_finite() && !(1e-4..1e9).contains(&a) {
        format!("{value:e}")
    } else {
        format!("{value}")
    }
}

#[test]
fn tiny_values_are_shown_in_exponent_notation() {
    let e = check_range("a", 5e-324, 1e-3, 100.0).unwrap_err();
    assert_eq!(e.message, "5e-324 is outside the allowed range [0.001, 100]");
    assert_eq!(shown(0.25), "0.25");
}

/// Checks that `value` is finite and strictly positive.
pub fn check_positive(field: &str, value: f64) -> Result<(), ConfigError> {
    if !value.is_finite() || value <= 0.0 {
        return Err(ConfigError::new(field, format!("{} must be a finite number > 0", shown(value))));
    }
    Ok(())
}

/// Checks that `value` is finite and inside `(0, hi]`; the error names `field` and the range.
pub fn check_positive_at_most(field: &str, value: f64, hi: f64) -> Result<(), ConfigError> {
    if !value.is_finite() || value <= 0.0 || value > hi {
        return Err(ConfigError::new(
            field,
            format!("{} is outside the allowed range (0, {hi}]", shown(value)),
        ));
    }
    Ok(())
}

/// Checks that `value` is finite (any sign).
pub fn check_finite(field: &str, value: f64) -> Result<(), ConfigError> {
    if !value.is_finite() {
        return Err(ConfigError::new(field, format!("{} must be a finite number", shown(value))));
    }
    Ok(())
}
