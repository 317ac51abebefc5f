//! The building blocks of the JSON messages (`/telemetry`, `/events`, the metadata's initial
//! state): plain structs of numbers, serialized by serde, whose JSON Schema schemars derives
//! from the same definition (each field's doc comment is its description). Every object is
//! strict: all of its fields are required and no other is allowed, so a validator catches any
//! drift between a message and its schema.

use nalgebra::{Vector3, Vector4};
use quadctl_core::{State, Wrench};
use schemars::JsonSchema;
use serde::Serialize;

/// A vector `(x, y, z)`; its unit is the field's.
#[derive(Debug, Clone, Copy, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(super) struct Xyz {
    /// x component
    pub x: f64,
    /// y component
    pub y: f64,
    /// z component
    pub z: f64,
}

impl From<&Vector3<f64>> for Xyz {
    fn from(v: &Vector3<f64>) -> Self {
        Self {
            x: v.x,
            y: v.y,
            z: v.z,
        }
    }
}

impl From<[f64; 3]> for Xyz {
    fn from([x, y, z]: [f64; 3]) -> Self {
        Self { x, y, z }
    }
}

/// Euler angles `(phi, theta, psi)` (or their rates), ZYX as in the paper's Section 2.
#[derive(Debug, Clone, Copy, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(super) struct Rpy {
    /// roll phi
    pub roll: f64,
    /// pitch theta
    pub pitch: f64,
    /// yaw psi
    pub yaw: f64,
}

impl From<&Vector3<f64>> for Rpy {
    fn from(v: &Vector3<f64>) -> Self {
        Self {
            roll: v.x,
            pitch: v.y,
            yaw: v.z,
        }
    }
}

/// One value per rotor `i = 1..4`.
#[derive(Debug, Clone, Copy, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(super) struct Rotors {
    /// rotor 1
    pub r1: f64,
    /// rotor 2
    pub r2: f64,
    /// rotor 3
    pub r3: f64,
    /// rotor 4
    pub r4: f64,
}

impl From<&Vector4<f64>> for Rotors {
    fn from(v: &Vector4<f64>) -> Self {
        Self {
            r1: v.x,
            r2: v.y,
            r3: v.z,
            r4: v.w,
        }
    }
}

/// A wrench: collective thrust and the three body torques of (1)-(3).
#[derive(Debug, Clone, Copy, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(super) struct WrenchMsg {
    /// Collective thrust u1 [N]
    pub u1: f64,
    /// Roll torque u2 [N m]
    pub u2: f64,
    /// Pitch torque u3 [N m]
    pub u3: f64,
    /// Yaw torque u4 [N m]
    pub u4: f64,
}

impl From<&Wrench<f64>> for WrenchMsg {
    fn from(w: &Wrench<f64>) -> Self {
        Self {
            u1: w.thrust,
            u2: w.torque.x,
            u3: w.torque.y,
            u4: w.torque.z,
        }
    }
}

/// A plant state: earth frame, z up.
#[derive(Debug, Clone, Copy, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub(super) struct StateMsg {
    /// Position (X, Y, Z) [m]
    pub position: Xyz,
    /// Velocity [m/s]
    pub velocity: Xyz,
    /// Euler angles (phi, theta, psi) [rad]
    pub attitude: Rpy,
    /// Euler angle rates [rad/s]
    pub attitude_rate: Rpy,
}

impl From<&State<f64>> for StateMsg {
    fn from(s: &State<f64>) -> Self {
        Self {
            position: (&s.position).into(),
            velocity: (&s.velocity).into(),
            attitude: (&s.attitude).into(),
            attitude_rate: (&s.attitude_rate).into(),
        }
    }
}
