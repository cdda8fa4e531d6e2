//! Checks of configuration values, shared by every crate of the workspace: each names the field
//! and says what it expected, as a [`CoreError::InvalidParameter`].

use crate::error::{CoreError, Result};

/// A closed range [lo, hi] [unit of its field]; lo = hi fixes the value.
pub type Range = [f64; 2];

/// An invalid value of `field`.
pub fn invalid(field: &str, value: impl ToString, reason: impl Into<String>) -> CoreError {
    CoreError::InvalidParameter { field: field.into(), value: value.to_string(), reason: reason.into() }
}

/// `v` is finite and > 0.
pub fn check_positive(field: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(invalid(field, v, "must be finite and > 0"))
    }
}

/// `v` is finite and ≥ 0.
pub fn check_non_negative(field: &str, v: f64) -> Result<()> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(invalid(field, v, "must be finite and ≥ 0"))
    }
}

/// `v` is finite and lies in `within`.
pub fn check_in(field: &str, v: f64, [lo, hi]: Range) -> Result<()> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(invalid(field, v, format!("must be finite and lie in [{lo}, {hi}]")))
    }
}

/// `r` is a range (lo ≤ hi) whose ends lie in `within`.
pub fn check_range(field: &str, r: Range, within: Range) -> Result<()> {
    check_in(field, r[0], within)?;
    check_in(field, r[1], within)?;
    if r[0] > r[1] {
        return Err(invalid(field, format!("{r:?}"), "low exceeds high"));
    }
    Ok(())
}

/// `r` is a range of counts (lo ≤ hi) within `within`.
pub fn check_count(field: &str, r: [u32; 2], [lo, hi]: [u32; 2]) -> Result<()> {
    if r[0] > r[1] {
        return Err(invalid(field, format!("{r:?}"), "low exceeds high"));
    }
    if r[0] < lo || r[1] > hi {
        return Err(invalid(field, format!("{r:?}"), format!("must lie in [{lo}, {hi}]")));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reason(r: Result<()>) -> String {
        match r {
            Err(CoreError::InvalidParameter { reason, .. }) => reason,
            other => format!("{other:?}"),
        }
    }

    #[test]
    fn each_check_accepts_its_domain_and_names_what_it_expected() {
        assert!(check_positive("a", 1e-9).is_ok() && check_non_negative("a", 0.0).is_ok());
        assert_eq!(reason(check_positive("a", 0.0)), "must be finite and > 0");
        assert_eq!(reason(check_non_negative("a", f64::NAN)), "must be finite and ≥ 0");
        assert!(check_in("a", 1.0, [1.0, 2.0]).is_ok() && check_in("a", 2.5, [1.0, 2.0]).is_err());
        assert!(check_range("a", [1.0, 1.0], [0.0, 2.0]).is_ok());
        assert_eq!(reason(check_range("a", [1.5, 1.0], [0.0, 2.0])), "low exceeds high");
        assert!(check_range("a", [f64::NEG_INFINITY, 1.0], [f64::MIN, 2.0]).is_err());
        assert!(check_count("a", [0, 3], [0, 10]).is_ok() && check_count("a", [0, 11], [0, 10]).is_err());
    }
}
