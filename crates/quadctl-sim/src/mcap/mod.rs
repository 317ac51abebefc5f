//! An MCAP file [`Sink`](crate::Sink) for viewing runs in Foxglove.
//!
//! [`McapSink`] writes a chunked, zstd-compressed MCAP file. The 3-D topics carry Foxglove's
//! published message types (the `foxglove` crate's [`foxglove::messages`], protobuf, with the
//! schemas Foxglove publishes); quadctl's own topics are JSON (message encoding `json`) whose
//! JSON Schema is generated from the message type (schemars; `/telemetry`'s from the trace's
//! column list and schemars types, see [`telemetry`]; every definition inlined since Foxglove
//! resolves no `$ref`).
//!
//! | topic | schema | when | what |
//! |---|---|---|---|
//! | [`TOPIC_TF`] `/tf` | `foxglove.FrameTransform` (protobuf) | every tick | `world` -> `body`: true position and attitude |
//! | [`TOPIC_TELEMETRY`] `/telemetry` | `quadctl.Telemetry` (JSON) | every tick | state, measured state, reference, command, diagnostics |
//! | [`TOPIC_REFERENCE_PATH`] `/reference_path` | `foxglove.SceneUpdate` (protobuf) | once, at `begin` | the reference path as a `LINE_STRIP` in `world` |
//! | [`TOPIC_VEHICLE`] `/vehicle` | `foxglove.SceneUpdate` (protobuf) | once, at `begin` | the simulated airframe (arms to each rotor, rotor discs) in `body`, frame-locked, so it follows `/tf` |
//! | [`TOPIC_EVENTS`] `/events` | `quadctl.Event` (JSON) | at each timed event (channel made at the first) | kind, times, description, and the plant's mass, inertia and thrust-factor scales, external force and mean wind after it |
//!
//! Log time and publish time of a tick's messages are both the simulation time `t` in
//! nanoseconds (rounded), so they are monotonic when `t` is; the messages written at `begin` have
//! log time 0. A metadata record named [`METADATA_NAME`] holds the [`RunInfo`](crate::RunInfo),
//! the quadctl version and [`TRACE_PATHS_KEY`], where each trace column is in `/telemetry`
//! ([`metadata`]).
//!
//! Numbers that are not finite (a diverged simulation) are written as JSON `null` in the JSON
//! topics, since JSON has no NaN; a `null` where the schema says `number` marks exactly those
//! values (protobuf carries them as they are).
//!
//! `/telemetry` holds every trace column ([`crate::TRACE_COLUMNS`]) at the place its line in
//! `trace.rs` gives ([`TRACE_PATHS`]), and the parts the trace does not carry; Plot paths are
//! `/telemetry.<field>`, vectors are objects with `x, y, z` or `roll, pitch, yaw` members, rotor
//! values have `r1..r4`. The message's JSON Schema ([`telemetry`]) has each field's meaning,
//! unit and equation. At the time of writing (the schema, written into every file, is
//! the reference):
//!
//! ```text
//! t                                   simulation time [s]
//! state, measured                     position, velocity [m, m/s], attitude, attitude_rate [rad, rad/s]
//!                                     (state also tilt [rad])
//! reference                           position, velocity, acceleration, yaw
//! tracking_error                      x, y, z, norm of state.position - reference.position [m]
//! command                             u1 [N], u2..u4 [N m], rotor_speed [rad/s], rotor_speed_sq [rad^2/s^2]
//! diagnostics                         thrust, roll_ref, pitch_ref, chi_z {z, vz}, chi_p {x, y, vx, vy},
//!                                     integral {x, y, z}, V_z, V_p, v1, u_p {u11, u22}, gamma_alt,
//!                                     gamma_pos, attitude_ref, attitude_error, achieved,
//!                                     residual {u1..u4}, flags (integer), flag.<name> (booleans),
//!                                     position_flags
//! ```
//!
//! Per tick, `record` serializes straight into one reused byte buffer (no `String` per message
//! or field) and hands it to the MCAP writer, which reuses its compressor between chunks.
//!
//! ```text
//! Foxglove: File > Open local file > run.mcap; 3D panel, display frame "world";
//! Plot panel paths such as /telemetry.state.position.x and /telemetry.reference.position.x.
//! ```
//!
//! | file | what |
//! |---|---|
//! | `sink.rs` | [`McapSink`]: life cycle, validation, finishing on drop |
//! | `channel.rs` | one channel per message type: its schema, encoding and the write of a message |
//! | `file_error.rs` | I/O errors that name the file |
//! | `log_time.rs` | tick time -> log time and `foxglove.Time` |
//! | `transform.rs` | `/tf`: the ZYX attitude as a quaternion |
//! | `scene.rs` | `/reference_path` and `/vehicle` |
//! | `parts.rs` | the vectors and state of the JSON messages |
//! | `telemetry.rs` | `/telemetry`: the trace's columns and the other parts, merged; [`TRACE_PATHS`] |
//! | `event.rs` | `/events` |
//! | `metadata.rs` | the `quadctl.run` metadata record |

mod channel;
mod event;
mod file_error;
mod log_time;
pub mod metadata;
mod parts;
mod scene;
mod sink;
pub mod telemetry;
mod transform;

#[cfg(test)]
mod tests;

pub use metadata::{METADATA_NAME, TRACE_PATHS_KEY};
pub use sink::McapSink;
pub use telemetry::{TRACE_PATHS, TracePath};

/// Topic of the `world` -> `body` transform, one per tick.
pub const TOPIC_TF: &str = "/tf";
/// Topic of the telemetry message, one per tick.
pub const TOPIC_TELEMETRY: &str = "/telemetry";
/// Topic of the reference path scene update, written once at `begin`.
pub const TOPIC_REFERENCE_PATH: &str = "/reference_path";
/// Topic of the vehicle model scene update, written once at `begin`.
pub const TOPIC_VEHICLE: &str = "/vehicle";
/// Topic of the timed events ([`crate::events`]), one message per event; the channel is added at
/// the first event, so a run without events has no `/events` channel.
pub const TOPIC_EVENTS: &str = "/events";
/// Schema name of the events topic.
pub const EVENT_SCHEMA_NAME: &str = "quadctl.Event";
/// Fixed frame: the earth frame `E` of the paper's Section 2, z up.
pub const FRAME_WORLD: &str = "world";
/// Body frame of the vehicle.
pub const FRAME_BODY: &str = "body";
/// Schema name of the telemetry topic.
pub const TELEMETRY_SCHEMA_NAME: &str = "quadctl.Telemetry";

/// Version of quadctl that wrote the file (the workspace version).
const QUADCTL_VERSION: &str = env!("CARGO_PKG_VERSION");
