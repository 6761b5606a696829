//! Computed numbers in messages, rounded so that they read as written.

use std::fmt;

/// Displays a computed number rounded to 6 significant digits, in its shortest form: `0.2`, not
/// `0.19999999999999998` (5 frames at 25 fps, as `5 x 1e6 / 25 x 1e-6`); `3703.7`, not
/// `3703.703703703704`; `0.000000005`. Whole numbers of up to 6 digits and the non-finite values
/// print as `{}` does.
///
/// ```
/// use evtrack_core::Rounded;
/// assert_eq!(Rounded(5e6 / 25.0 * 1e-6).to_string(), "0.2");
/// assert_eq!(Rounded(1e5 / 27.0).to_string(), "3703.7");
/// assert_eq!(Rounded(7.6).to_string(), "7.6");
/// assert_eq!(Rounded(5e-9).to_string(), "0.000000005");
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rounded(pub f64);

impl fmt::Display for Rounded {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if !self.0.is_finite() {
            return write!(f, "{}", self.0);
        }
        // (the scientific form's text parses back to the nearest double of the rounded decimal)
        let rounded: f64 = format!("{:.5e}", self.0).parse().map_err(|_| fmt::Error)?;
        write!(f, "{rounded}")
    }
}
