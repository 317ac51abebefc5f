//! Baseline 2 of the paper's comparison (Figures 11-15): PD position control on the hover
//! linearisation.
//!
//! The paper's rule for its gains: "the range of the reference attitude angle and the magnitude
//! of the altitude input were selected in comparison with the other two control methods". The
//! defaults of [`PdGains::paper`] follow that rule (see there); the acceleration command
//! `a = -(k_p e + k_d ev)` per axis becomes thrust and attitude with the small-angle map of
//! `position::hover`, as for the LQR baseline.

use super::hover::impl_hover_law;
use crate::bound::{Bound, Bounds};
use crate::chi::ErrorState;
use crate::design::{Design, Gains};
use crate::error::DesignError;
use crate::real::Real;
use nalgebra::Vector3;

/// PD gains of the position baseline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PdGains<T> {
    /// Horizontal proportional gain [1/s^2], finite and > 0.
    pub kp_xy: T,
    /// Horizontal derivative gain [1/s], finite and > 0.
    pub kd_xy: T,
    /// Vertical proportional gain [1/s^2], finite and > 0.
    pub kp_z: T,
    /// Vertical derivative gain [1/s], finite and > 0.
    pub kd_z: T,
}

impl<T: Real> PdGains<T> {
    /// Defaults chosen by the paper's rule (comparable attitude range and thrust on the circle):
    /// critically damped axes, horizontal natural frequency 4 rad/s (`k_p = 16, k_d = 8`) and
    /// vertical 2.5 rad/s (`k_p = 6.25, k_d = 5`). For comparison the inverse optimal law at
    /// hover is `k_p = 31.6, k_d = 32.6` horizontally and `5.77, 6.71` vertically (heavily damped).
    pub fn paper() -> Self {
        Self {
            kp_xy: T::c(16.0),
            kd_xy: T::c(8.0),
            kp_z: T::c(6.25),
            kd_z: T::c(5.0),
        }
    }

    /// The valid ranges, in field order.
    pub const BOUNDS: Bounds<4> = [
        (crate::bound!("pd.kp_xy", > 0, "1/s^2"), None),
        (crate::bound!("pd.kd_xy", > 0, "1/s"), None),
        (crate::bound!("pd.kp_z", > 0, "1/s^2"), None),
        (crate::bound!("pd.kd_z", > 0, "1/s"), None),
    ];

    /// Checks every gain against [`Self::BOUNDS`].
    pub fn validate(&self) -> Result<(), DesignError> {
        let values = [self.kp_xy, self.kd_xy, self.kp_z, self.kd_z];
        Bound::check_all(&Self::BOUNDS, values.map(Real::to_f64))
    }
}

/// PD position law on the hover linearisation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PdPosition<T> {
    design: Design<T>,
    gains: Gains<T>,
    pd: PdGains<T>,
}

impl<T: Real> PdPosition<T> {
    /// `design` supplies the vehicle, limits and the `P` matrices used for comparable Lyapunov
    /// diagnostics; `pd` the gains.
    pub fn new(design: &Design<T>, pd: PdGains<T>) -> Result<Self, DesignError> {
        pd.validate()?;
        Self::from_parts(design, design.build()?, pd)
    }

    /// The PD law for `design`, whose inverse optimal `gains` are already built (no second
    /// solve).
    pub fn from_parts(
        design: &Design<T>,
        gains: Gains<T>,
        pd: PdGains<T>,
    ) -> Result<Self, DesignError> {
        pd.validate()?;
        Ok(Self {
            design: *design,
            gains,
            pd,
        })
    }

    /// The PD gains.
    pub fn pd_gains(&self) -> &PdGains<T> {
        &self.pd
    }

    /// The commanded acceleration `a = -(k_p e + k_d ev)` per axis (before feed-forward).
    fn feedback(&self, err: &ErrorState<T>) -> Vector3<T> {
        let (p, z) = (&err.chi_p, &err.chi_z);
        let pd = &self.pd;
        Vector3::new(
            -(pd.kp_xy * p[0] + pd.kd_xy * p[2]),
            -(pd.kp_xy * p[1] + pd.kd_xy * p[3]),
            -(pd.kp_z * z[0] + pd.kd_z * z[1]),
        )
    }

    /// The PD baseline's thrust is the hover linearisation's, never tilt-compensated.
    fn is_tilt_compensated(&self) -> bool {
        false
    }
}

impl_hover_law!(PdPosition);
