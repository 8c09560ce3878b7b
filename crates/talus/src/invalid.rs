//! A setting out of its range, as each settings type's `check` reports it.

use crate::math::Vector;

/// A setting out of its range: its key within its table and what is wrong.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{key}: {message}")]
pub struct Invalid {
    /// The key, within its table (`theta` of `[solver]`).
    pub key: String,
    /// What is wrong.
    pub message: String,
}

impl Invalid {
    /// `Err` at `key` unless `ok`, with `message`.
    pub(crate) fn unless(
        ok: bool,
        key: &str,
        message: impl FnOnce() -> String,
    ) -> Result<(), Invalid> {
        if ok {
            Ok(())
        } else {
            Err(Invalid {
                key: key.into(),
                message: message(),
            })
        }
    }

    /// `Err` at `key` unless `value` is positive and finite.
    pub(crate) fn positive(key: &str, value: f64) -> Result<(), Invalid> {
        let ok = value.is_finite() && value > 0.0;
        Invalid::unless(ok, key, || {
            format!("must be a positive number, not {value}")
        })
    }

    /// `Err` at `key` unless `value` is non-negative and finite.
    pub(crate) fn non_negative(key: &str, value: f64) -> Result<(), Invalid> {
        let ok = value.is_finite() && value >= 0.0;
        Invalid::unless(ok, key, || {
            format!("must be a non-negative number, not {value}")
        })
    }

    /// `Err` at `key` unless every component of `v` is finite.
    pub(crate) fn finite(key: &str, v: Vector) -> Result<(), Invalid> {
        Invalid::unless(v.is_finite(), key, || format!("must be finite, not {v}"))
    }
}
