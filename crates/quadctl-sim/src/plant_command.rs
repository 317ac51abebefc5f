//! A command given to the plant from outside the built-in controllers: rotor speeds squared or
//! a wrench, as an open-loop user ([`crate::OpenLoopPlant::step`]) or a foreign controller
//! ([`crate::ExternalController`]) gives it.
//!
//! The plant models read different halves of a [`Command`]: the paper model applies the wrench,
//! the rigid body's rotors track the rotor speeds. [`PlantCommand::to_command`] fills in the
//! other half with the controller's allocator (the design vehicle's [`Mixer`], the one every
//! built-in controller uses), so a command means the same to both models:
//!
//! ```text
//! RotorSpeedSquared(W):  wrench = E W                    (52), forward, W as given
//! Wrench(u):             W = mix(u)                      the allocator with rotor limits
//! ```
//!
//! The rigid body's rotors then track `sqrt(W_i)` clamped to `[Omega_min, Omega_max]`; the paper
//! model applies the wrench as it is.

use crate::error::{SimError, component_names};
use nalgebra::{Vector2, Vector3, Vector4};
use quadctl_core::mixer::Mixer;
use quadctl_core::{Command, Diagnostics, Flags, PositionOutput, Wrench};

/// A command to the plant. See the [module](self) docs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PlantCommand {
    /// Rotor speeds squared `(W1, W2, W3, W4) = Omega_i^2` [rad^2/s^2], each finite and >= 0.
    RotorSpeedSquared([f64; 4]),
    /// Thrust `u1` [N] and torques `(u2, u3, u4)` [N m], each finite.
    Wrench(Wrench<f64>),
}

impl PlantCommand {
    /// A wrench command: thrust [N], torques [N m].
    pub fn wrench(thrust: f64, torque: [f64; 3]) -> Self {
        Self::Wrench(Wrench {
            thrust,
            torque: Vector3::from(torque),
        })
    }

    /// Checks the values; the error ([`SimError::InvalidArgument`]) names
    /// `"command.rotor_speed_sq[i]"` (finite, >= 0), `"command.thrust"` or `"command.torque[i]"`
    /// (finite).
    pub fn validate(&self) -> Result<(), SimError> {
        const W: [&str; 4] = component_names!("command.rotor_speed_sq"; 0, 1, 2, 3);
        const T: [&str; 3] = component_names!("command.torque");
        let check = |name, value: f64, lo: f64, valid| {
            if value.is_finite() && value >= lo {
                Ok(())
            } else {
                Err(SimError::InvalidArgument { name, value, valid })
            }
        };
        match self {
            Self::RotorSpeedSquared(w) => {
                for (name, &x) in W.iter().zip(w) {
                    check(name, x, 0.0, "finite and >= 0 [rad^2/s^2]")?;
                }
            }
            Self::Wrench(u) => {
                check("command.thrust", u.thrust, f64::MIN, "finite [N]")?;
                for (name, &x) in T.iter().zip(u.torque.iter()) {
                    check(name, x, f64::MIN, "finite [N m]")?;
                }
            }
        }
        Ok(())
    }

    /// The full command (both halves, see the [module](self) docs) through `mixer`, with empty
    /// controller diagnostics except what the mixer reports (achieved wrench, residual,
    /// [`Flags::ROTOR_SATURATED`]).
    pub fn to_command(&self, mixer: &Mixer<f64>) -> Command<f64> {
        let (wrench, rotor_speed_sq, achieved, residual, saturated) = match *self {
            Self::RotorSpeedSquared(w) => {
                let w = Vector4::from(w);
                let u = mixer.wrench(&w);
                (u, w, u, Wrench::zero(), false)
            }
            Self::Wrench(u) => {
                let mix = mixer.mix(&u);
                (
                    u,
                    mix.rotor_speed_sq,
                    mix.achieved,
                    mix.residual,
                    mix.saturated,
                )
            }
        };
        let mut flags = Flags::default();
        if saturated {
            flags.insert(Flags::ROTOR_SATURATED);
        }
        Command {
            wrench,
            rotor_speed_sq,
            diagnostics: Diagnostics {
                position: empty_position_output(wrench.thrust),
                attitude_ref: Vector3::zeros(),
                attitude_error: Vector3::zeros(),
                achieved,
                residual,
                flags,
            },
        }
    }
}

/// The position law's output of a command that no built-in law computed: the thrust, zeros
/// elsewhere.
fn empty_position_output(thrust: f64) -> PositionOutput<f64> {
    PositionOutput {
        thrust,
        roll_ref: 0.0,
        pitch_ref: 0.0,
        chi_z: Vector2::zeros(),
        chi_p: Vector4::zeros(),
        lyapunov_z: 0.0,
        lyapunov_p: 0.0,
        v1: 0.0,
        u_p: Vector2::zeros(),
        gamma_alt: 0.0,
        gamma_pos: 0.0,
        integral: Vector3::zeros(),
        flags: Flags::default(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use quadctl_core::Vehicle;

    #[test]
    fn both_halves_agree_through_the_mixer() {
        let mixer = Mixer::new(&Vehicle::<f64>::paper());
        let hover = PlantCommand::wrench(9.806, [0.0; 3]).to_command(&mixer);
        let w = hover.rotor_speed_sq;
        assert!(w.iter().all(|&x| (x - w[0]).abs() <= 1e-9 * w[0]), "{w}");
        let back = PlantCommand::RotorSpeedSquared(w.into()).to_command(&mixer);
        assert!((back.wrench.thrust - 9.806).abs() < 1e-12);
        assert_eq!(back.rotor_speed_sq, w);
        assert_eq!(back.diagnostics.flags, Flags::default());
        // Beyond the rotors: the allocator saturates and says so.
        let big = PlantCommand::wrench(1e3, [0.0; 3]).to_command(&mixer);
        assert!(big.diagnostics.flags.intersects(Flags::ROTOR_SATURATED));
        assert_eq!(big.wrench.thrust, 1e3);
    }

    #[test]
    fn validation_names_the_component() {
        let name = |c: PlantCommand| match c.validate() {
            Err(SimError::InvalidArgument { name, .. }) => name,
            other => panic!("{other:?}"),
        };
        assert_eq!(
            name(PlantCommand::RotorSpeedSquared([1.0, -1.0, 1.0, 1.0])),
            "command.rotor_speed_sq[1]"
        );
        assert_eq!(
            name(PlantCommand::wrench(f64::NAN, [0.0; 3])),
            "command.thrust"
        );
        assert_eq!(
            name(PlantCommand::wrench(1.0, [0.0, 0.0, f64::INFINITY])),
            "command.torque[2]"
        );
        assert!(PlantCommand::RotorSpeedSquared([0.0; 4]).validate().is_ok());
    }
}
