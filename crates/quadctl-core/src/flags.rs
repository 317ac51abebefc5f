//! The bit set of guards and limits that acted during one tick.

/// Guards and limits that acted during one tick. A small bit set; `Flags::NONE` is a clean tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
pub struct Flags(pub u32);

impl Flags {
    /// Nothing acted.
    pub const NONE: Self = Self(0);
    /// An input (state, reference or dt) was NaN or infinite: the safe command was returned.
    /// A non-finite `dt` also raises [`Flags::BAD_DT`].
    pub const NON_FINITE_INPUT: Self = Self(1 << 0);
    /// An input exceeded the documented magnitude bounds ([`crate::Limits`]): safe command returned.
    pub const INPUT_OUT_OF_BOUNDS: Self = Self(1 << 1);
    /// `dt` was not in `(0, max_dt]` (NaN and infinities included, which also raise
    /// [`Flags::NON_FINITE_INPUT`]): safe command returned.
    pub const BAD_DT: Self = Self(1 << 2);
    /// Assumption 2 guard: `cos(phi) cos(theta)` was below the guard and was clamped, so that
    /// `T1` (13) stays invertible.
    pub const TILT_GUARD: Self = Self(1 << 3);
    /// `u1~` (30) was below its positive floor and was clamped, so that `T2` (34) stays invertible.
    pub const THRUST_GUARD: Self = Self(1 << 4);
    /// The reference roll/pitch was clamped to the configured tilt limit.
    pub const TILT_LIMIT: Self = Self(1 << 5);
    /// The thrust `u1` was clamped to the configured thrust range.
    pub const THRUST_LIMIT: Self = Self(1 << 6);
    /// A rotor speed hit its limit in the mixer: the achieved wrench differs from the command.
    pub const ROTOR_SATURATED: Self = Self(1 << 7);
    /// An attitude PID integrator was clamped (anti-windup).
    pub const INTEGRATOR_CLAMPED: Self = Self(1 << 8);
    /// The safe command was returned instead of the law's output.
    pub const SAFE_COMMAND: Self = Self(1 << 9);
    /// The position-error integrator (integral action) held its value because the previous
    /// tick hit a limit, or sat at its bound (anti-windup).
    pub const POSITION_INTEGRAL_HELD: Self = Self(1 << 10);

    /// Every flag with its telemetry name (the constant's name in snake case), in bit order: the
    /// one table the MCAP telemetry and the Python bindings name flags from.
    pub const NAMED: [(&'static str, Self); 11] = [
        ("non_finite_input", Self::NON_FINITE_INPUT),
        ("input_out_of_bounds", Self::INPUT_OUT_OF_BOUNDS),
        ("bad_dt", Self::BAD_DT),
        ("tilt_guard", Self::TILT_GUARD),
        ("thrust_guard", Self::THRUST_GUARD),
        ("tilt_limit", Self::TILT_LIMIT),
        ("thrust_limit", Self::THRUST_LIMIT),
        ("rotor_saturated", Self::ROTOR_SATURATED),
        ("integrator_clamped", Self::INTEGRATOR_CLAMPED),
        ("safe_command", Self::SAFE_COMMAND),
        ("position_integral_held", Self::POSITION_INTEGRAL_HELD),
    ];

    /// True if every bit of `other` is set.
    #[inline]
    pub const fn contains(self, other: Self) -> bool {
        self.0 & other.0 == other.0
    }
    /// True if any bit of `other` is set.
    #[inline]
    pub const fn intersects(self, other: Self) -> bool {
        self.0 & other.0 != 0
    }
    /// Sets the bits of `other`.
    #[inline]
    pub fn insert(&mut self, other: Self) {
        self.0 |= other.0;
    }
    /// True if no bit is set.
    #[inline]
    pub const fn is_empty(self) -> bool {
        self.0 == 0
    }
}

impl core::ops::BitOr for Flags {
    type Output = Self;
    fn bitor(self, rhs: Self) -> Self {
        Self(self.0 | rhs.0)
    }
}

impl core::ops::BitOrAssign for Flags {
    fn bitor_assign(&mut self, rhs: Self) {
        self.0 |= rhs.0;
    }
}
