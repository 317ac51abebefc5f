//! Why a list-based reference ([`crate::waypoints::Waypoints`], [`crate::sampled::Sampled`]) was
//! rejected. Unlike [`crate::DesignError`], each error about an entry carries the entry's index.

use core::fmt;

/// Why a waypoint list or a sampled trajectory was rejected. Every variant names the argument as
/// it is spelled in the API, e.g. `"waypoints"` or `"sampled.position (y)"`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TrajectoryError {
    /// A list holds fewer entries than it needs.
    TooShort {
        /// The list.
        name: &'static str,
        /// Its length.
        len: usize,
        /// The least length it may have.
        min: usize,
    },
    /// A list holds more entries than the fixed capacity.
    TooLong {
        /// The list.
        name: &'static str,
        /// Its length.
        len: usize,
        /// The capacity (the const parameter `N`).
        capacity: usize,
    },
    /// Two lists that must be as long as each other are not.
    LengthMismatch {
        /// The list whose length is wrong.
        name: &'static str,
        /// Its length.
        len: usize,
        /// The list it must match, e.g. `"sampled.t"`.
        reference: &'static str,
        /// That list's length.
        expected: usize,
    },
    /// An entry is outside its valid range.
    InvalidEntry {
        /// The list (and component), e.g. `"waypoints.position (z)"`.
        name: &'static str,
        /// The entry's index in the list.
        index: usize,
        /// The value that was given (NaN is reported as NaN).
        value: f64,
        /// The valid range, in words, e.g. `"finite [m]"`.
        valid: &'static str,
    },
}

impl fmt::Display for TrajectoryError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::TooShort { name, len, min } => {
                write!(f, "{name} has {len} entries: must have at least {min}")
            }
            Self::TooLong {
                name,
                len,
                capacity,
            } => write!(f, "{name} has {len} entries: must have at most {capacity}"),
            Self::LengthMismatch {
                name,
                len,
                reference,
                expected,
            } => write!(
                f,
                "{name} has {len} entries: must have as many as {reference} ({expected})"
            ),
            Self::InvalidEntry {
                name,
                index,
                value,
                valid,
            } => write!(f, "{name} at index {index} = {value}: must be {valid}"),
        }
    }
}

impl core::error::Error for TrajectoryError {}

impl TrajectoryError {
    /// Checks that entry `index` of list `name` is finite.
    pub(crate) fn finite(
        name: &'static str,
        index: usize,
        value: f64,
        valid: &'static str,
    ) -> Result<(), Self> {
        if value.is_finite() {
            Ok(())
        } else {
            Err(Self::InvalidEntry {
                name,
                index,
                value,
                valid,
            })
        }
    }

    /// Checks that the three components of entry `index` are finite; `names` name the list and
    /// component, e.g. `["waypoints.position (x)", ...]`.
    pub(crate) fn finite3(
        names: &[&'static str; 3],
        index: usize,
        v: [f64; 3],
        valid: &'static str,
    ) -> Result<(), Self> {
        for (name, x) in names.iter().zip(v) {
            Self::finite(name, index, x, valid)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util::fmt;

    #[test]
    fn messages_name_the_argument_index_and_range() {
        let cases = [
            (
                TrajectoryError::InvalidEntry {
                    name: "sampled.t",
                    index: 3,
                    value: 1.0,
                    valid: "finite and > the previous time [s]",
                },
                "sampled.t at index 3 = 1: must be finite and > the previous time [s]",
            ),
            (
                TrajectoryError::TooShort {
                    name: "waypoints",
                    len: 0,
                    min: 1,
                },
                "waypoints has 0 entries: must have at least 1",
            ),
            (
                TrajectoryError::LengthMismatch {
                    name: "sampled.yaw",
                    len: 2,
                    reference: "sampled.t",
                    expected: 3,
                },
                "sampled.yaw has 2 entries: must have as many as sampled.t (3)",
            ),
            (
                TrajectoryError::TooLong {
                    name: "waypoints",
                    len: 9,
                    capacity: 8,
                },
                "waypoints has 9 entries: must have at most 8",
            ),
        ];
        let mut buf = [0u8; 160];
        for (e, want) in cases {
            assert_eq!(fmt(&mut buf, &e), want);
        }
    }
}
