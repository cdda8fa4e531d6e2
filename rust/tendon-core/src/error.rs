//! The crate's one error type.
//!
//! Adding a variant: give it named fields that say *what* and *which* (a field path, an index,
//! a value), add its line to `Display`, and map it in the binding crate's single error-mapping
//! module (configuration problems → `ConfigError`, runtime problems → `SimulationError`,
//! caller input → `ValueError`).

use std::fmt;

/// Everything that can go wrong in `tendon-core`. Variants carry the offending field or value.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum CoreError {
    /// A routing matrix needs more tendons than joints (m > n).
    TooFewTendons {
        /// Number of tendons m (rows).
        tendons: usize,
        /// Number of joints n (columns).
        joints: usize,
    },
    /// The routing matrix does not have full column rank n.
    RankDeficient {
        /// Numerical rank found.
        rank: usize,
        /// Required rank (number of joints).
        joints: usize,
    },
    /// No strictly positive tendon-force vector lies in the null space of Rᵀ, so the tendons
    /// cannot all be kept in tension: not a *controllable tendon driven mechanism*.
    NoPositiveNullVector {
        /// The best achievable min_i f_i of a unit-bounded null-space vector (≤ 0 here).
        best_margin: f64,
    },
    /// A parameter is out of its valid range.
    InvalidParameter {
        /// Dotted path of the field, e.g. `tension.f_min_n`.
        field: String,
        /// The rejected value, as text.
        value: String,
        /// What a valid value looks like.
        reason: String,
    },
    /// A parameter file could not be parsed (syntax, unknown key, wrong type).
    ConfigParse {
        /// The parser's message, including the offending key where known.
        message: String,
    },
    /// A name does not denote a known control law, plant, mode or preset.
    UnknownName {
        /// What kind of name was expected (e.g. `joint law`).
        kind: &'static str,
        /// The name given.
        name: String,
        /// The accepted names.
        expected: &'static [&'static str],
    },
    /// An input vector has the wrong length.
    DimensionMismatch {
        /// Which input.
        quantity: &'static str,
        /// Expected length.
        expected: usize,
        /// Length given.
        got: usize,
    },
    /// An input contains NaN or ±inf.
    NonFinite {
        /// Which input.
        quantity: &'static str,
        /// Index of the first offending entry.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// Targets of one kind (joint or Cartesian) were given to a law of the other kind.
    TargetMismatch {
        /// The law's kind.
        law: &'static str,
        /// The kind of targets given.
        targets: &'static str,
    },
    /// A simulated state became invalid (non-finite, or beyond a hard limit).
    Diverged {
        /// Which quantity.
        quantity: &'static str,
        /// Index of the offending entry.
        index: usize,
        /// Its value.
        value: f64,
        /// The step or tick at which it was detected.
        tick: u64,
    },
}

impl fmt::Display for CoreError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::TooFewTendons { tendons, joints } => write!(
                f,
                "routing matrix has {tendons} tendons for {joints} joints; at least {} are needed (m > n)",
                joints + 1
            ),
            Self::RankDeficient { rank, joints } => {
                write!(f, "routing matrix has rank {rank}, needs full column rank {joints}")
            }
            Self::NoPositiveNullVector { best_margin } => write!(
                f,
                "routing admits no strictly positive null-space tendon-force vector \
                 (best min component {best_margin:.3e}): not a controllable tendon-driven mechanism"
            ),
            Self::InvalidParameter { field, value, reason } => {
                write!(f, "invalid parameter `{field}` = {value}: {reason}")
            }
            Self::ConfigParse { message } => write!(f, "cannot parse parameters: {message}"),
            Self::UnknownName { kind, name, expected } => {
                write!(f, "unknown {kind} `{name}`; expected one of {}", expected.join(", "))
            }
            Self::DimensionMismatch { quantity, expected, got } => {
                write!(f, "`{quantity}` has length {got}, expected {expected}")
            }
            Self::NonFinite { quantity, index, value } => {
                write!(f, "`{quantity}[{index}]` is not finite ({value})")
            }
            Self::TargetMismatch { law, targets } => {
                write!(f, "{targets} targets given to a {law} law")
            }
            Self::Diverged { quantity, index, value, tick } => {
                write!(f, "simulation diverged at tick {tick}: `{quantity}[{index}]` = {value}")
            }
        }
    }
}

impl std::error::Error for CoreError {}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, CoreError>;

/// Checks that every entry of `values` is finite; names the first offender.
pub fn check_finite(quantity: &'static str, values: &[f64]) -> Result<()> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(index) => Err(CoreError::NonFinite { quantity, index, value: values[index] }),
    }
}

/// Checks a length.
pub fn check_len(quantity: &'static str, expected: usize, got: usize) -> Result<()> {
    if expected == got {
        Ok(())
    } else {
        Err(CoreError::DimensionMismatch { quantity, expected, got })
    }
}

/// Checks a slice's length and finiteness at once.
pub fn check_input(quantity: &'static str, expected: usize, values: &[f64]) -> Result<()> {
    check_len(quantity, expected, values.len())?;
    check_finite(quantity, values)
}
