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
        return Err(ConfigError::new(field, format!("{value} is outside the allowed range [{lo}, {hi}]")));
    }
    Ok(())
}

/// Checks that `value` is finite and strictly positive.
pub fn check_positive(field: &str, value: f64) -> Result<(), ConfigError> {
    if !value.is_finite() || value <= 0.0 {
        return Err(ConfigError::new(field, format!("{value} must be a finite number > 0")));
    }
    Ok(())
}

/// Checks that `value` is finite and inside `(0, hi]`; the error names `field` and the range.
pub fn check_positive_at_most(field: &str, value: f64, hi: f64) -> Result<(), ConfigError> {
    if !value.is_finite() || value <= 0.0 || value > hi {
        return Err(ConfigError::new(field, format!("{value} is outside the allowed range (0, {hi}]")));
    }
    Ok(())
}

/// Checks that `value` is finite (any sign).
pub fn check_finite(field: &str, value: f64) -> Result<(), ConfigError> {
    if !value.is_finite() {
        return Err(ConfigError::new(field, format!("{value} must be a finite number")));
    }
    Ok(())
}
