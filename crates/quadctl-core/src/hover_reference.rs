//! Hover: hold a position and a yaw. It is [`Setpoint`] under the name a flight plan uses, with
//! a validating constructor; there is no second implementation.

use crate::error::DesignError;
use crate::real::Real;
use crate::reference::Setpoint;
use nalgebra::Vector3;

/// Hover at a position with a yaw: the same type as [`Setpoint`] (zero velocity and
/// acceleration at every `t`).
pub type Hover<T> = Setpoint<T>;

impl<T: Real> Setpoint<T> {
    /// A validated hover at `position` [m] (each finite) with `yaw` [rad] (finite). The error
    /// names the field, e.g. `"setpoint.position[2] (z)"`.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use quadctl_core::hover_reference::Hover;
    /// use quadctl_core::reference::Trajectory;
    /// let hover = Hover::hover(Vector3::new(0.0, 0.0, 1.5), 0.5).unwrap();
    /// assert_eq!(hover.sample(3.0).position.z, 1.5);
    /// assert!(Hover::hover(Vector3::new(0.0, f64::NAN, 1.5), 0.5).is_err());
    /// ```
    pub fn hover(position: Vector3<T>, yaw: T) -> Result<Self, DesignError> {
        let s = Self { position, yaw };
        s.validate()?;
        Ok(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::Trajectory;

    fn hover_is_a_validated_setpoint<T: Real>() {
        let p = Vector3::new(T::c(1.0), T::c(-2.0), T::c(3.0));
        let h = Hover::hover(p, T::c(0.25)).unwrap();
        assert_eq!(
            h,
            Setpoint {
                position: p,
                yaw: T::c(0.25)
            }
        );
        for t in [0.0, 5.0, f64::NAN] {
            let r = h.sample(T::c(t));
            assert_eq!((r.position, r.yaw), (p, T::c(0.25)));
            assert_eq!(
                (r.velocity, r.acceleration),
                (Vector3::zeros(), Vector3::zeros())
            );
        }
        assert!(matches!(
            Hover::hover(p, T::c(f64::INFINITY)),
            Err(DesignError::InvalidParameter {
                name: "setpoint.yaw",
                ..
            })
        ));
        let mut q = p;
        q.x = T::c(f64::NAN);
        assert!(matches!(
            Hover::hover(q, T::zero()),
            Err(DesignError::InvalidParameter {
                name: "setpoint.position[0] (x)",
                ..
            })
        ));
    }

    #[test]
    fn hover_is_a_validated_setpoint_f32() {
        hover_is_a_validated_setpoint::<f32>()
    }

    #[test]
    fn hover_is_a_validated_setpoint_f64() {
        hover_is_a_validated_setpoint::<f64>()
    }
}
