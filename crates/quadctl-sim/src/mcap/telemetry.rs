//! `/telemetry` (`quadctl.Telemetry`): one message per control tick, whose JSON Schema is
//! derived from the message type `TelemetryMsg` itself (the doc comment of each field is its
//! description, with the unit and the paper's equation), and [`TRACE_PATHS`]: where each column
//! of the trace ([`crate::TRACE_COLUMNS`]) is in the message.
//!
//! A new trace column is one line in `trace.rs`; a test here fails until the message carries it
//! (a field below and its line in [`TRACE_PATHS`]). The table is written into every file's
//! metadata ([`super::TRACE_PATHS_KEY`]), so a reader rebuilds the trace from `/telemetry` without
//! a table of its own (`python/tests/_mcap_io.py` does).

use super::parts::{Rotors, Rpy, StateMsg, WrenchMsg, Xyz};
use crate::sink::TickRecord;
use quadctl_core::Flags;
use schemars::{JsonSchema, Schema, SchemaGenerator};
use serde::ser::SerializeStruct;
use serde::{Serialize, Serializer};
use serde_json::{Map, Value, json};
use std::borrow::Cow;

/// The guard and limit bits of [`Flags`], with the names the telemetry uses for them.
const FLAG_NAMES: [(&str, Flags); 11] = Flags::NAMED;

/// Where one trace column is in a `/telemetry` message.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TracePath {
    /// The column's name in [`crate::TRACE_COLUMNS`], e.g. `"position"`.
    pub column: &'static str,
    /// The dotted path of each of its components, in order, e.g. `"state.position.x"`; one path
    /// for a scalar column.
    pub paths: &'static [&'static str],
}

/// Every column of [`crate::TRACE_COLUMNS`] in the same order, with its place in `/telemetry`.
pub const TRACE_PATHS: &[TracePath] = &[
    at("t", &["t"]),
    at(
        "position",
        &["state.position.x", "state.position.y", "state.position.z"],
    ),
    at(
        "velocity",
        &["state.velocity.x", "state.velocity.y", "state.velocity.z"],
    ),
    at(
        "attitude",
        &[
            "state.attitude.roll",
            "state.attitude.pitch",
            "state.attitude.yaw",
        ],
    ),
    at(
        "attitude_rate",
        &[
            "state.attitude_rate.roll",
            "state.attitude_rate.pitch",
            "state.attitude_rate.yaw",
        ],
    ),
    at(
        "position_ref",
        &[
            "reference.position.x",
            "reference.position.y",
            "reference.position.z",
        ],
    ),
    at(
        "velocity_ref",
        &[
            "reference.velocity.x",
            "reference.velocity.y",
            "reference.velocity.z",
        ],
    ),
    at(
        "attitude_ref",
        &[
            "diagnostics.attitude_ref.roll",
            "diagnostics.attitude_ref.pitch",
            "diagnostics.attitude_ref.yaw",
        ],
    ),
    at("thrust", &["command.u1"]),
    at("torque", &["command.u2", "command.u3", "command.u4"]),
    at(
        "rotor_speed",
        &[
            "command.rotor_speed.r1",
            "command.rotor_speed.r2",
            "command.rotor_speed.r3",
            "command.rotor_speed.r4",
        ],
    ),
    at("chi_z", &["diagnostics.chi_z.z", "diagnostics.chi_z.vz"]),
    at(
        "chi_p",
        &[
            "diagnostics.chi_p.x",
            "diagnostics.chi_p.y",
            "diagnostics.chi_p.vx",
            "diagnostics.chi_p.vy",
        ],
    ),
    at(
        "integral",
        &[
            "diagnostics.integral.x",
            "diagnostics.integral.y",
            "diagnostics.integral.z",
        ],
    ),
    at("lyapunov_z", &["diagnostics.V_z"]),
    at("lyapunov_p", &["diagnostics.V_p"]),
    at("v1", &["diagnostics.v1"]),
    at("gamma_alt", &["diagnostics.gamma_alt"]),
    at("u_p", &["diagnostics.u_p.u11", "diagnostics.u_p.u22"]),
    at("gamma_pos", &["diagnostics.gamma_pos"]),
    at("flags", &["diagnostics.flags"]),
];

const fn at(column: &'static str, paths: &'static [&'static str]) -> TracePath {
    TracePath { column, paths }
}

/// [`TRACE_PATHS`] as JSON: `{column: [path, ...]}`.
pub(super) fn trace_paths_json() -> Value {
    let columns: Map<String, Value> = TRACE_PATHS
        .iter()
        .map(|c| (c.column.to_owned(), json!(c.paths)))
        .collect();
    Value::Object(columns)
}

/// `quadctl.Telemetry`: one simulation tick of quadctl: plant state, measured state, reference,
/// command and controller diagnostics. Equation numbers refer to 'Inverse Optimal Design for
/// Position Control of a Quadrotor'. A null number is a non-finite value.
#[derive(Debug, Clone, Copy, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(title = "quadctl.Telemetry")]
pub(super) struct TelemetryMsg {
    /// Simulation time [s]
    t: f64,
    /// True plant state
    state: StateMsg,
    /// State seen by the controller
    measured: StateMsg,
    /// Reference at t
    reference: ReferenceMsg,
    /// True position minus reference position [m]
    tracking_error: TrackingErrorMsg,
    /// Command applied during the tick
    command: CommandMsg,
    /// Controller diagnostics (quadctl_core::Diagnostics)
    diagnostics: DiagnosticsMsg,
}

/// The reference of (8)-(9) at `t`.
#[derive(Debug, Clone, Copy, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
struct ReferenceMsg {
    /// Reference position [m]
    position: Xyz,
    /// Reference velocity [m/s]
    velocity: Xyz,
    /// Reference acceleration [m/s^2]
    acceleration: Xyz,
    /// Reference yaw psi_d [rad]
    yaw: f64,
}

/// True position minus reference position.
#[derive(Debug, Clone, Copy, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
struct TrackingErrorMsg {
    /// x [m]
    x: f64,
    /// y [m]
    y: f64,
    /// z [m]
    z: f64,
    /// Euclidean norm [m]
    norm: f64,
}

/// The command of the tick: the law's wrench and the mixer's rotor speeds (52).
#[derive(Debug, Clone, Copy, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
struct CommandMsg {
    /// Commanded thrust u1 [N], before rotor limits
    u1: f64,
    /// Commanded roll torque u2 [N m]
    u2: f64,
    /// Commanded pitch torque u3 [N m]
    u3: f64,
    /// Commanded yaw torque u4 [N m]
    u4: f64,
    /// Actual rotor speeds Omega_i [rad/s]
    rotor_speed: Rotors,
    /// Commanded Omega_i^2 from the mixer (52) [rad^2/s^2]
    rotor_speed_sq: Rotors,
}

/// Altitude error state chi_z (14).
#[derive(Debug, Clone, Copy, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
struct ChiZ {
    /// z - z_d [m]
    z: f64,
    /// zdot - zdot_d [m/s]
    vz: f64,
}

/// Horizontal error state chi_p (36).
#[derive(Debug, Clone, Copy, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
struct ChiP {
    /// x - x_d [m]
    x: f64,
    /// y - y_d [m]
    y: f64,
    /// xdot - xdot_d [m/s]
    vx: f64,
    /// ydot - ydot_d [m/s]
    vy: f64,
}

/// Position input u_p (39), (42).
#[derive(Debug, Clone, Copy, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
struct Up {
    /// u11
    u11: f64,
    /// u22
    u22: f64,
}

/// The controller's diagnostics of the tick.
#[derive(Debug, Clone, Copy, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
struct DiagnosticsMsg {
    /// Thrust u1 of the position law (21) [N]
    thrust: f64,
    /// Reference roll phi_d (44) [rad]
    roll_ref: f64,
    /// Reference pitch theta_d (43) [rad]
    pitch_ref: f64,
    /// Altitude error state chi_z (14)
    chi_z: ChiZ,
    /// Horizontal error state chi_p (36)
    chi_p: ChiP,
    /// Integral of the position error (int e_x, int e_y, int e_z) the law used [m s]; zero
    /// without integral action
    integral: Xyz,
    /// Lyapunov value V_z = chi_z^T P_z chi_z (Theorem 1)
    #[serde(rename = "V_z")]
    lyapunov_z: f64,
    /// Lyapunov value V_p = chi_p^T P_p chi_p (Theorem 2)
    #[serde(rename = "V_p")]
    lyapunov_p: f64,
    /// Pseudo altitude input v1 (17) [N]
    v1: f64,
    /// Position input u_p (39), (42)
    u_p: Up,
    /// gamma_alt = T1^2 gamma_z (19)
    gamma_alt: f64,
    /// gamma_p u1~^2, the scalar of Gamma_p (41)
    gamma_pos: f64,
    /// Reference attitude after the tilt limit [rad]
    attitude_ref: Rpy,
    /// Attitude error, yaw wrapped to (-pi, pi] [rad]
    attitude_error: Rpy,
    /// Wrench the rotors produce after rotor limits
    achieved: WrenchMsg,
    /// Commanded minus achieved wrench
    residual: WrenchMsg,
    /// Every guard and limit that acted this tick (bit set)
    flags: u32,
    /// The bits of flags by name
    flag: FlagBits,
    /// Guards that acted in the position law (bit set)
    position_flags: u32,
}

/// [`Flags`] as one boolean per named bit, in [`FLAG_NAMES`] order.
#[derive(Debug, Clone, Copy)]
struct FlagBits(Flags);

impl Serialize for FlagBits {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut s = serializer.serialize_struct("Flags", FLAG_NAMES.len())?;
        for (name, bit) in FLAG_NAMES {
            s.serialize_field(name, &self.0.contains(bit))?;
        }
        s.end()
    }
}

impl JsonSchema for FlagBits {
    fn inline_schema() -> bool {
        true
    }

    fn schema_name() -> Cow<'static, str> {
        "FlagBits".into()
    }

    /// A strict object of one boolean per name of [`FLAG_NAMES`], as [`FlagBits`] serializes.
    fn json_schema(_: &mut SchemaGenerator) -> Schema {
        let bit = |bit: Flags| json!({"type": "boolean", "description": format!("Flags bit {:#x}", bit.0)});
        let properties: Map<String, Value> = FLAG_NAMES
            .iter()
            .map(|(name, flag)| ((*name).to_owned(), bit(*flag)))
            .collect();
        let required: Vec<&str> = FLAG_NAMES.iter().map(|(name, _)| *name).collect();
        let mut schema = Map::new();
        schema.insert("type".into(), "object".into());
        schema.insert("properties".into(), properties.into());
        schema.insert("required".into(), required.into());
        schema.insert("additionalProperties".into(), false.into());
        Schema::from(schema)
    }
}

impl TelemetryMsg {
    /// The message of one tick.
    pub(super) fn new(rec: &TickRecord<'_>) -> Self {
        let reference = rec.reference;
        let command = rec.command;
        let d = &command.diagnostics;
        let p = &d.position;
        let e = rec.state.position - reference.position;
        Self {
            t: rec.t,
            state: rec.state.into(),
            measured: rec.measured.into(),
            reference: ReferenceMsg {
                position: (&reference.position).into(),
                velocity: (&reference.velocity).into(),
                acceleration: (&reference.acceleration).into(),
                yaw: reference.yaw,
            },
            tracking_error: TrackingErrorMsg {
                x: e.x,
                y: e.y,
                z: e.z,
                norm: e.norm(),
            },
            command: CommandMsg {
                u1: command.wrench.thrust,
                u2: command.wrench.torque.x,
                u3: command.wrench.torque.y,
                u4: command.wrench.torque.z,
                rotor_speed: rec.rotor_speed.into(),
                rotor_speed_sq: (&command.rotor_speed_sq).into(),
            },
            diagnostics: DiagnosticsMsg {
                thrust: p.thrust,
                roll_ref: p.roll_ref,
                pitch_ref: p.pitch_ref,
                chi_z: ChiZ {
                    z: p.chi_z.x,
                    vz: p.chi_z.y,
                },
                chi_p: ChiP {
                    x: p.chi_p.x,
                    y: p.chi_p.y,
                    vx: p.chi_p.z,
                    vy: p.chi_p.w,
                },
                integral: (&p.integral).into(),
                lyapunov_z: p.lyapunov_z,
                lyapunov_p: p.lyapunov_p,
                v1: p.v1,
                u_p: Up {
                    u11: p.u_p.x,
                    u22: p.u_p.y,
                },
                gamma_alt: p.gamma_alt,
                gamma_pos: p.gamma_pos,
                attitude_ref: (&d.attitude_ref).into(),
                attitude_error: (&d.attitude_error).into(),
                achieved: (&d.achieved).into(),
                residual: (&d.residual).into(),
                flags: d.flags.0,
                flag: FlagBits(d.flags),
                position_flags: p.flags.0,
            },
        }
    }
}
