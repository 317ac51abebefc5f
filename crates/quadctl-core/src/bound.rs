//! The valid range of one design parameter, described once: its name as spelled in the API, its
//! range and its unit. The check and the words of the error message both come from that
//! description ([`bound!`](crate::bound!) builds the words at compile time, so the core needs no allocation).

use crate::error::DesignError;

/// Which values a [`Bound`] accepts. Every range also requires a finite value (NaN is rejected).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Range {
    /// `> 0`.
    Positive,
    /// `>= 0`.
    NonNegative,
    /// `lo < value < hi`; the words may name the nominal interval (e.g. `(0, pi/2)`) while `lo`
    /// and `hi` keep a margin inside it.
    Open {
        /// The largest value rejected from below.
        lo: f64,
        /// The smallest value rejected from above.
        hi: f64,
    },
    /// `> other`, where `other` is another field's value (named in the words).
    Above,
    /// `0 <= value < other`, where `other` is another field's value (named in the words).
    NonNegativeBelow,
}

/// The description of one scalar parameter's valid range. Build it with [`bound!`](crate::bound!), which makes
/// `valid` (the words of the range and unit in error messages) from the range and the unit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bound {
    /// The parameter's name as spelled in the API, e.g. `"vehicle.mass"`.
    pub name: &'static str,
    /// The values it accepts.
    pub range: Range,
    /// Its unit, e.g. `"kg"`; empty for a pure number.
    pub unit: &'static str,
    /// The range and unit in words, e.g. `"finite and > 0 [kg]"`.
    pub valid: &'static str,
}

impl Bound {
    /// Checks `value`. `other` is the value of the field a relative range ([`Range::Above`],
    /// [`Range::NonNegativeBelow`]) compares with; the absolute ranges ignore it.
    pub fn check(&self, value: f64, other: f64) -> Result<(), DesignError> {
        let ok = value.is_finite()
            && match self.range {
                Range::Positive => value > 0.0,
                Range::NonNegative => value >= 0.0,
                Range::Open { lo, hi } => value > lo && value < hi,
                Range::Above => value > other,
                Range::NonNegativeBelow => value >= 0.0 && value < other,
            };
        if ok {
            Ok(())
        } else {
            Err(DesignError::InvalidParameter {
                name: self.name,
                value,
                valid: self.valid,
            })
        }
    }

    /// Checks a table of bounds against the values of its fields, in order, and returns the
    /// first violation. A relative range compares with the value at its `other` index (see
    /// [`Bounds`]).
    pub fn check_all<const N: usize>(
        table: &Bounds<N>,
        values: [f64; N],
    ) -> Result<(), DesignError> {
        for (i, (bound, other)) in table.iter().enumerate() {
            bound.check(values[i], other.map_or(f64::NAN, |j| values[j]))?;
        }
        Ok(())
    }
}

/// The bounds of a struct's scalar fields, in field order, each with the index of the field a
/// relative range compares with (`None` for an absolute range).
pub type Bounds<const N: usize> = [(Bound, Option<usize>); N];

/// A [`Bound`] from its name, range and unit; the words of the range come from the same tokens.
///
/// ```text
/// bound!("vehicle.mass", > 0, "kg")                  finite and > 0 [kg]
/// bound!("gamma_z", > 0)                             finite and > 0
/// bound!("min_thrust", >= 0, "N")                  finite and >= 0 [N]
/// bound!("x", in ("0", "pi/2") = (lo, hi), "rad")    in (0, pi/2) [rad]; checks lo < x < hi
/// bound!("x", > "y", "N")                            finite and > y [N]
/// bound!("x", 0.."y", "rad/s")                       finite, in [0, y) [rad/s]
/// ```
#[macro_export]
macro_rules! bound {
    (@make $name:expr, $range:expr, $words:expr $(, $unit:literal)?) => {
        $crate::bound::Bound {
            name: $name,
            range: $range,
            unit: $crate::bound!(@unit $($unit)?),
            valid: concat!($words $(, " [", $unit, "]")?),
        }
    };
    (@unit) => { "" };
    (@unit $unit:literal) => { $unit };
    ($name:expr, > 0 $(, $unit:literal)?) => {
        $crate::bound!(@make $name, $crate::bound::Range::Positive, "finite and > 0" $(, $unit)?)
    };
    ($name:expr, >= 0 $(, $unit:literal)?) => {
        $crate::bound!(@make $name, $crate::bound::Range::NonNegative, "finite and >= 0" $(, $unit)?)
    };
    ($name:expr, in ($lo_words:literal, $hi_words:literal) = ($lo:expr, $hi:expr) $(, $unit:literal)?) => {
        $crate::bound!(@make $name, $crate::bound::Range::Open { lo: $lo, hi: $hi },
            concat!("in (", $lo_words, ", ", $hi_words, ")") $(, $unit)?)
    };
    ($name:expr, > $other:literal $(, $unit:literal)?) => {
        $crate::bound!(@make $name, $crate::bound::Range::Above,
            concat!("finite and > ", $other) $(, $unit)?)
    };
    ($name:expr, 0..$other:literal $(, $unit:literal)?) => {
        $crate::bound!(@make $name, $crate::bound::Range::NonNegativeBelow,
            concat!("finite, in [0, ", $other, ")") $(, $unit)?)
    };
}

/// The three [`Bound`]s of a per-axis field (a `Vector3` ordered roll, pitch, yaw), named
/// `name[0] (roll)`, `name[1] (pitch)`, `name[2] (yaw)`, with the range and unit of [`bound!`](crate::bound!).
///
/// ```text
/// bound_axes!("attitude_pid.gains.kp", >= 0, "N m/rad")
/// ```
#[macro_export]
macro_rules! bound_axes {
    ($name:literal, $($range:tt)+) => {
        [
            ($crate::bound!(concat!($name, "[0] (roll)"), $($range)+), None),
            ($crate::bound!(concat!($name, "[1] (pitch)"), $($range)+), None),
            ($crate::bound!(concat!($name, "[2] (yaw)"), $($range)+), None),
        ]
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    const TABLE: Bounds<4> = [
        (bound!("a", > 0, "kg"), None),
        (bound!("b", in ("0", "pi/2") = (0.0, 1.5), "rad"), None),
        (bound!("c", >= 0), None),
        (bound!("d", > "c", "N"), Some(2)),
    ];

    #[test]
    fn words_come_from_the_range_and_the_unit() {
        let words: [&str; 4] = core::array::from_fn(|i| TABLE[i].0.valid);
        assert_eq!(
            words,
            [
                "finite and > 0 [kg]",
                "in (0, pi/2) [rad]",
                "finite and >= 0",
                "finite and > c [N]"
            ]
        );
        assert_eq!((TABLE[0].0.unit, TABLE[2].0.unit), ("kg", ""));
        let below = bound!("e", 0.."d", "rad/s");
        assert_eq!(below.valid, "finite, in [0, d) [rad/s]");
        assert_eq!(below.range, Range::NonNegativeBelow);
        let axes: Bounds<3> = bound_axes!("k", >= 0, "N m");
        assert_eq!(
            axes.map(|(b, _)| b.name),
            ["k[0] (roll)", "k[1] (pitch)", "k[2] (yaw)"]
        );
        assert!(axes.iter().all(|(b, _)| b.valid == "finite and >= 0 [N m]"));
    }

    #[test]
    fn every_range_rejects_its_edges_and_nan() {
        assert!(Bound::check_all(&TABLE, [1.0, 0.5, 0.0, 1e-9]).is_ok());
        let first_bad = |values| match Bound::check_all(&TABLE, values) {
            Err(DesignError::InvalidParameter { name, .. }) => name,
            other => panic!("expected InvalidParameter, got {other:?}"),
        };
        assert_eq!(first_bad([0.0, 0.5, 0.0, 1.0]), "a");
        assert_eq!(first_bad([f64::INFINITY, 0.5, 0.0, 1.0]), "a");
        assert_eq!(first_bad([1.0, 0.0, 0.0, 1.0]), "b");
        assert_eq!(first_bad([1.0, 1.5, 0.0, 1.0]), "b");
        assert_eq!(first_bad([1.0, 0.5, -1e-300, 1.0]), "c");
        assert_eq!(first_bad([1.0, 0.5, 2.0, 2.0]), "d");
        assert_eq!(first_bad([1.0, 0.5, 0.0, f64::NAN]), "d");
        let below = bound!("e", 0.."d", "rad/s");
        assert!(below.check(0.0, 1.0).is_ok());
        assert!(below.check(1.0, 1.0).is_err() && below.check(-0.5, 1.0).is_err());
    }
}
