//! An MCAP file [`Sink`] for viewing runs in Foxglove.
//!
//! [`McapSink`] writes a chunked, zstd-compressed MCAP file with JSON messages (message encoding
//! `json`) whose channels carry JSON Schemas (schema encoding `jsonschema`). Foxglove's
//! `jsonschema` support does not resolve `$ref`, so every schema is written out inline.
//!
//! | topic | schema | when | what |
//! |---|---|---|---|
//! | [`TOPIC_TF`] `/tf` | `foxglove.FrameTransform` | every tick | `world` -> `body`: true position and attitude |
//! | [`TOPIC_TELEMETRY`] `/telemetry` | `quadctl.Telemetry` | every tick | state, measured state, reference, command, diagnostics |
//! | [`TOPIC_REFERENCE_PATH`] `/reference_path` | `foxglove.SceneUpdate` | once, at `begin` | the reference path as a `LINE_STRIP` in `world` |
//! | [`TOPIC_VEHICLE`] `/vehicle` | `foxglove.SceneUpdate` | once, at `begin` | the simulated airframe (arms to each rotor, rotor discs) in `body`, frame-locked, so it follows `/tf` |
//! | [`TOPIC_EVENTS`] `/events` | `quadctl.Event` | at each timed event (channel made at the first) | kind, times, description, and the plant's mass, inertia and thrust-factor scales, external force and mean wind after it |
//!
//! Log time and publish time of a tick's messages are both the simulation time `t` in
//! nanoseconds (rounded), so they are monotonic when `t` is; the messages written at `begin` have
//! log time 0. A metadata record named [`METADATA_NAME`] holds the [`RunInfo`] and the quadctl
//! version.
//!
//! Numbers that are not finite (a diverged simulation) are written as JSON `null`, since JSON has
//! no NaN; a `null` where the schema says `number` marks exactly those values.
//!
//! `/telemetry` fields (Plot paths are `/telemetry.<field>`; vectors are objects with `x, y, z`
//! or `roll, pitch, yaw` members, rotor values have `r1..r4`):
//!
//! ```text
//! t                                   simulation time [s]
//! state, measured                     position, velocity [m, m/s], attitude, attitude_rate [rad, rad/s]
//! reference                           position, velocity, acceleration, yaw
//! tracking_error                      x, y, z, norm of state.position - reference.position [m]
//! command                             u1 [N], u2..u4 [N m], rotor_speed [rad/s], rotor_speed_sq [rad^2/s^2]
//! diagnostics                         thrust, roll_ref, pitch_ref, chi_z {z, vz}, chi_p {x, y, vx, vy},
//!                                     V_z, V_p, v1, u_p {u11, u22}, gamma_alt, gamma_pos,
//!                                     attitude_ref, attitude_error, achieved, residual {u1..u4},
//!                                     flags (integer), flag.<name> (booleans), position_flags
//! ```
//!
//! Per tick, `record` serializes straight into one reused byte buffer (no `String` per message
//! or field) and hands it to the MCAP writer, which reuses its compressor between chunks. Measured
//! on the 2-core dev machine (release): about 9 us and 1.8 kB of JSON (+ 0.3 kB `/tf`) per tick,
//! 0.2-0.7 kB per tick after zstd.
//!
//! ```text
//! Foxglove: File > Open local file > run.mcap; 3D panel, display frame "world";
//! Plot panel paths such as /telemetry.state.position.x and /telemetry.reference.position.x.
//! ```

use crate::events::{AppliedEvent, EventKind};
use crate::sink::{LogError, RunInfo, Sink, TickRecord};
use mcap::records::{MessageHeader, Metadata};
use mcap::{Compression, McapError, WriteOptions, Writer};
use nalgebra::{Vector3, Vector4};
use quadctl_core::{Airframe, Flags, State, Wrench};
use serde::ser::SerializeStruct;
use serde::{Serialize, Serializer};
use serde_json::{Map, Value, json};
use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Seek, Write};
use std::path::{Path, PathBuf};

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
/// Name of the metadata record that holds the [`RunInfo`].
pub const METADATA_NAME: &str = "quadctl.run";

/// Version of quadctl that wrote the file (the workspace version).
const QUADCTL_VERSION: &str = env!("CARGO_PKG_VERSION");
/// Schema encoding of every channel.
const SCHEMA_ENCODING: &str = "jsonschema";
/// Message encoding of every channel.
const MESSAGE_ENCODING: &str = "json";
/// Largest tick time accepted [s]: `u64::MAX` ns is about 1.8447e10 s.
const MAX_TIME_S: f64 = 1.8e10;
/// Nanoseconds per second.
const NS_PER_S: u64 = 1_000_000_000;

/// The guard and limit bits of [`Flags`], with the names the telemetry uses for them.
const FLAG_NAMES: [(&str, Flags); 11] = Flags::NAMED;

/// Channel ids of the topics (`/events` once its first message is written).
#[derive(Debug, Clone, Copy)]
struct Channels {
    tf: u16,
    telemetry: u16,
    reference_path: u16,
    vehicle: u16,
    events: Option<u16>,
}

/// Writes a run to an MCAP file for Foxglove (see the [module docs](self) for the topics).
///
/// Life cycle: [`McapSink::create`] (or [`McapSink::new`] for any `Write + Seek`) writes the
/// header, schemas and channels; [`Sink::begin`] writes the metadata record and the two scene
/// updates; [`Sink::record`] writes `/tf` and `/telemetry`; [`Sink::finish`] writes the summary
/// (statistics, chunk and metadata indexes) and flushes.
///
/// A second `finish` is a no-op that returns `Ok(())`. `begin` or `record` after `finish` returns
/// [`LogError::Finished`]. Dropping an unfinished sink finishes it and ignores any error, so a run
/// that stops early (an error returned with `?`, a panic that unwinds) still leaves a valid file
/// with a summary; call `finish` yourself to see errors.
///
/// A `record` that fails validation ([`LogError::BadTime`], [`LogError::TimeWentBackwards`],
/// [`LogError::NotStarted`]) writes nothing, so the file stays valid. After an I/O error inside
/// the MCAP writer every later write fails too. The I/O errors of a sink made by
/// [`McapSink::create`] name the file and keep the operating system's message, e.g.
/// `log: MCAP: I/O error from writing, or reading a compression stream: /dev/full: No space left
/// on device (os error 28)`, whether they happen at `create`, mid-run or at `finish`.
///
/// # A run that is killed
///
/// A process killed before `finish` (SIGKILL, power loss) leaves a file without summary and
/// footer: the indexed readers (Foxglove's file open, `mcap.reader.make_reader(f).get_summary()`)
/// reject it, but every chunk that reached the disk is complete and CRC-checked, so a stream
/// reader still gets its messages, and `mcap recover` (the `mcap` CLI) rewrites it as a finished
/// file. See `crates/quadctl-sim/foxglove/README.md`.
pub struct McapSink<W: Write + Seek = BufWriter<File>> {
    /// The MCAP writer; `None` once finished.
    writer: Option<Writer<W>>,
    /// The underlying stream after `finish`, for [`McapSink::into_inner`].
    inner: Option<W>,
    channels: Channels,
    started: bool,
    /// Time of the last recorded tick [s], to check monotonicity.
    last_t: Option<f64>,
    /// Sequence number of the next tick (same for its `/tf` and `/telemetry` message).
    sequence: u32,
    /// Reused serialization buffer.
    buf: Vec<u8>,
    /// The file written, named in I/O errors (`None` for a sink over any stream).
    path: Option<PathBuf>,
}

impl McapSink<BufWriter<File>> {
    /// Creates (or truncates) the file at `path` and writes the MCAP header, schemas and channels.
    /// Its I/O errors, now and later, name `path`.
    pub fn create(path: impl AsRef<Path>) -> Result<Self, LogError> {
        let path = path.as_ref();
        let file = File::create(path).map_err(|e| in_file(Some(path), e.into()))?;
        Self::named(BufWriter::new(file), path)
    }
}

/// `e` with the file's name put in front of the operating system's message of an I/O error
/// (also one inside the MCAP writer), so that a message names both; other errors unchanged.
fn in_file(path: Option<&Path>, e: LogError) -> LogError {
    let Some(path) = path else {
        return e;
    };
    let named =
        |io: std::io::Error| std::io::Error::new(io.kind(), format!("{}: {io}", path.display()));
    match e {
        LogError::Io(io) => LogError::Io(named(io)),
        LogError::Mcap(McapError::Io(io)) => LogError::Mcap(McapError::Io(named(io))),
        other => other,
    }
}

impl<W: Write + Seek> McapSink<W> {
    /// Writes the MCAP header, schemas and channels to `writer` (any `Write + Seek`: a buffered
    /// file, a `Cursor<Vec<u8>>`).
    pub fn new(writer: W) -> Result<Self, LogError> {
        Self::start(writer, None)
    }

    /// [`McapSink::new`] whose I/O errors name `path` (the file behind `writer`).
    pub(crate) fn named(writer: W, path: &Path) -> Result<Self, LogError> {
        Self::start(writer, Some(path)).map_err(|e| in_file(Some(path), e))
    }

    fn start(writer: W, path: Option<&Path>) -> Result<Self, LogError> {
        let options = WriteOptions::new()
            .compression(Some(Compression::Zstd))
            // Compress on the calling thread: batch runs already use every core.
            .compression_threads(0)
            .library(format!(
                "quadctl-sim/{QUADCTL_VERSION} {}",
                mcap::LIBRARY_IDENTIFIER
            ));
        let mut writer = options.create(writer)?;
        let no_metadata = BTreeMap::new();
        let mut channel =
            |schema_name: &str, schema: &Value, topic: &str| -> Result<u16, LogError> {
                let data = serde_json::to_vec(schema)?;
                let schema_id = writer.add_schema(schema_name, SCHEMA_ENCODING, &data)?;
                Ok(writer.add_channel(schema_id, topic, MESSAGE_ENCODING, &no_metadata)?)
            };
        let scene = scene_update_schema();
        let channels = Channels {
            tf: channel(
                "foxglove.FrameTransform",
                &frame_transform_schema(),
                TOPIC_TF,
            )?,
            telemetry: channel(TELEMETRY_SCHEMA_NAME, &telemetry_schema(), TOPIC_TELEMETRY)?,
            reference_path: channel("foxglove.SceneUpdate", &scene, TOPIC_REFERENCE_PATH)?,
            vehicle: channel("foxglove.SceneUpdate", &scene, TOPIC_VEHICLE)?,
            events: None,
        };
        Ok(Self {
            writer: Some(writer),
            inner: None,
            channels,
            started: false,
            last_t: None,
            sequence: 0,
            buf: Vec::with_capacity(4096),
            path: path.map(Path::to_owned),
        })
    }

    /// True once [`Sink::finish`] has run (successfully or not).
    pub fn is_finished(&self) -> bool {
        self.writer.is_none()
    }

    /// Finishes the file if needed and returns the underlying stream (e.g. the `Cursor` whose
    /// bytes are the MCAP file).
    pub fn into_inner(mut self) -> Result<W, LogError> {
        self.finish()?;
        // `finish` always leaves the stream in `inner` when it had a writer to finish, and a sink
        // without a writer was finished before, which also left the stream there.
        self.inner.take().ok_or(LogError::Finished)
    }

    /// Serializes `msg` into the reused buffer and writes it to `channel_id` at `log_time` [ns].
    fn write_json<T: Serialize + ?Sized>(
        &mut self,
        channel_id: u16,
        log_time: u64,
        msg: &T,
    ) -> Result<(), LogError> {
        let writer = self.writer.as_mut().ok_or(LogError::Finished)?;
        self.buf.clear();
        serde_json::to_writer(&mut self.buf, msg)?;
        let header = MessageHeader {
            channel_id,
            sequence: self.sequence,
            log_time,
            publish_time: log_time,
        };
        writer.write_to_known_channel(&header, &self.buf)?;
        Ok(())
    }
}

impl<W: Write + Seek> Sink for McapSink<W> {
    fn begin(&mut self, info: &RunInfo<'_>) -> Result<(), LogError> {
        self.begin_run(info)
            .map_err(|e| in_file(self.path.as_deref(), e))
    }

    fn record(&mut self, rec: &TickRecord<'_>) -> Result<(), LogError> {
        self.record_tick(rec)
            .map_err(|e| in_file(self.path.as_deref(), e))
    }

    fn event(&mut self, event: &AppliedEvent) -> Result<(), LogError> {
        self.write_event(event)
            .map_err(|e| in_file(self.path.as_deref(), e))
    }

    fn finish(&mut self) -> Result<(), LogError> {
        self.finish_file()
            .map_err(|e| in_file(self.path.as_deref(), e))
    }
}

impl<W: Write + Seek> McapSink<W> {
    /// [`Sink::begin`]: the metadata record and the two scene updates.
    fn begin_run(&mut self, info: &RunInfo<'_>) -> Result<(), LogError> {
        let writer = self.writer.as_mut().ok_or(LogError::Finished)?;
        if self.started {
            return Err(LogError::AlreadyStarted);
        }
        self.started = true;
        let metadata: BTreeMap<String, String> = [
            ("scenario", info.scenario.to_owned()),
            ("controller", info.controller.to_owned()),
            ("model", info.model.to_owned()),
            ("dt", info.dt.to_string()),
            ("control_period", info.control_period.to_string()),
            (
                "reference_path_points",
                info.reference_path.len().to_string(),
            ),
            ("quadctl_version", QUADCTL_VERSION.to_owned()),
            (
                "initial_state",
                serde_json::to_string(&StateMsg::from(&info.initial_state))?,
            ),
            ("mass", info.vehicle.mass.to_string()),
            ("arm_span", info.vehicle.airframe.span().to_string()),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_owned(), v))
        .collect();
        writer.write_metadata(&Metadata {
            name: METADATA_NAME.to_owned(),
            metadata,
        })?;
        let path = reference_path_scene(info);
        self.write_json(self.channels.reference_path, 0, &path)?;
        let vehicle = vehicle_scene(&info.vehicle.airframe);
        self.write_json(self.channels.vehicle, 0, &vehicle)
    }

    /// [`Sink::record`]: `/tf` and `/telemetry`.
    fn record_tick(&mut self, rec: &TickRecord<'_>) -> Result<(), LogError> {
        if self.writer.is_none() {
            return Err(LogError::Finished);
        }
        if !self.started {
            return Err(LogError::NotStarted);
        }
        let log_time = time_ns(rec.t)?;
        if let Some(previous) = self.last_t {
            if rec.t < previous {
                return Err(LogError::TimeWentBackwards { t: rec.t, previous });
            }
        }
        self.last_t = Some(rec.t);
        let tf = FrameTransformMsg {
            timestamp: TimeMsg::from_ns(log_time),
            parent_frame_id: FRAME_WORLD,
            child_frame_id: FRAME_BODY,
            translation: Xyz::from(&rec.state.position),
            rotation: quaternion_zyx(&rec.state.attitude),
        };
        self.write_json(self.channels.tf, log_time, &tf)?;
        let telemetry = TelemetryMsg::new(rec);
        self.write_json(self.channels.telemetry, log_time, &telemetry)?;
        self.sequence = self.sequence.wrapping_add(1);
        Ok(())
    }

    /// [`Sink::event`]: one `/events` message (the channel is added with the first one).
    fn write_event(&mut self, event: &AppliedEvent) -> Result<(), LogError> {
        let writer = self.writer.as_mut().ok_or(LogError::Finished)?;
        if !self.started {
            return Err(LogError::NotStarted);
        }
        let log_time = time_ns(event.t)?;
        let channel = match self.channels.events {
            Some(id) => id,
            None => {
                let data = serde_json::to_vec(&event_schema())?;
                let schema = writer.add_schema(EVENT_SCHEMA_NAME, SCHEMA_ENCODING, &data)?;
                let id =
                    writer.add_channel(schema, TOPIC_EVENTS, MESSAGE_ENCODING, &BTreeMap::new())?;
                self.channels.events = Some(id);
                id
            }
        };
        self.write_json(channel, log_time, &EventMsg::new(event))
    }

    /// [`Sink::finish`]: the summary, the footer, a flush.
    fn finish_file(&mut self) -> Result<(), LogError> {
        let Some(mut writer) = self.writer.take() else {
            return Ok(());
        };
        let finished = writer.finish();
        // into_inner never panics, also after a failed finish; keep the stream either way.
        let mut inner = writer.into_inner();
        let flushed = inner.flush();
        self.inner = Some(inner);
        finished?;
        flushed?;
        Ok(())
    }
}

impl<W: Write + Seek> Drop for McapSink<W> {
    fn drop(&mut self) {
        // Best effort: an unfinished file gets its summary; errors cannot be reported from drop.
        let _ = self.finish();
    }
}

/// Log time [ns] of a tick time `t` [s], rounded to the nearest nanosecond.
fn time_ns(t: f64) -> Result<u64, LogError> {
    // NaN is in no range, so it fails too.
    if !(0.0..=MAX_TIME_S).contains(&t) {
        return Err(LogError::BadTime { t });
    }
    // In range by the check above: 1.8e19 < u64::MAX.
    Ok((t * 1e9).round() as u64)
}

/// Unit quaternion of the ZYX Euler angles `(phi, theta, psi)` = (roll, pitch, yaw): the rotation
/// `R = Rz(psi) Ry(theta) Rx(phi)` from body to earth frame of the paper's Section 2, whose third
/// column is the thrust direction of (5).
///
/// ```text
/// q = qz(psi) * qy(theta) * qx(phi)
/// w = cr cp cy + sr sp sy      x = sr cp cy - cr sp sy
/// y = cr sp cy + sr cp sy      z = cr cp sy - sr sp cy      (c. = cos(./2), s. = sin(./2))
/// ```
fn quaternion_zyx(attitude: &Vector3<f64>) -> Quat {
    let (sr, cr) = (0.5 * attitude.x).sin_cos();
    let (sp, cp) = (0.5 * attitude.y).sin_cos();
    let (sy, cy) = (0.5 * attitude.z).sin_cos();
    Quat {
        x: sr * cp * cy - cr * sp * sy,
        y: cr * sp * cy + sr * cp * sy,
        z: cr * cp * sy - sr * sp * cy,
        w: cr * cp * cy + sr * sp * sy,
    }
}

// ----------------------------------------------------------------------------------------------
// Per-tick messages: plain structs of numbers borrowed from the tick, serialized by serde.

/// `foxglove.Time` / `Duration`: `{sec, nsec}`.
#[derive(Debug, Clone, Copy, Serialize)]
struct TimeMsg {
    sec: u64,
    nsec: u32,
}

impl TimeMsg {
    fn from_ns(ns: u64) -> Self {
        // The remainder is < 1e9, so it fits in u32.
        Self {
            sec: ns / NS_PER_S,
            nsec: (ns % NS_PER_S) as u32,
        }
    }
}

#[derive(Debug, Clone, Copy, Serialize)]
struct Xyz {
    x: f64,
    y: f64,
    z: f64,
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

#[derive(Debug, Clone, Copy, Serialize)]
struct Quat {
    x: f64,
    y: f64,
    z: f64,
    w: f64,
}

#[derive(Debug, Clone, Copy, Serialize)]
struct Rpy {
    roll: f64,
    pitch: f64,
    yaw: f64,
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

/// `foxglove.FrameTransform`.
#[derive(Debug, Clone, Copy, Serialize)]
struct FrameTransformMsg {
    timestamp: TimeMsg,
    parent_frame_id: &'static str,
    child_frame_id: &'static str,
    translation: Xyz,
    rotation: Quat,
}

#[derive(Debug, Clone, Copy, Serialize)]
struct StateMsg {
    position: Xyz,
    velocity: Xyz,
    attitude: Rpy,
    attitude_rate: Rpy,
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

#[derive(Debug, Clone, Copy, Serialize)]
struct ReferenceMsg {
    position: Xyz,
    velocity: Xyz,
    acceleration: Xyz,
    yaw: f64,
}

#[derive(Debug, Clone, Copy, Serialize)]
struct TrackingErrorMsg {
    x: f64,
    y: f64,
    z: f64,
    norm: f64,
}

#[derive(Debug, Clone, Copy, Serialize)]
struct Rotors {
    r1: f64,
    r2: f64,
    r3: f64,
    r4: f64,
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

#[derive(Debug, Clone, Copy, Serialize)]
struct WrenchMsg {
    u1: f64,
    u2: f64,
    u3: f64,
    u4: f64,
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

#[derive(Debug, Clone, Copy, Serialize)]
struct CommandMsg {
    u1: f64,
    u2: f64,
    u3: f64,
    u4: f64,
    rotor_speed: Rotors,
    rotor_speed_sq: Rotors,
}

#[derive(Debug, Clone, Copy, Serialize)]
struct ChiZ {
    z: f64,
    vz: f64,
}

#[derive(Debug, Clone, Copy, Serialize)]
struct ChiP {
    x: f64,
    y: f64,
    vx: f64,
    vy: f64,
}

#[derive(Debug, Clone, Copy, Serialize)]
struct Up {
    u11: f64,
    u22: f64,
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

#[allow(non_snake_case)]
#[derive(Debug, Clone, Copy, Serialize)]
struct DiagnosticsMsg {
    thrust: f64,
    roll_ref: f64,
    pitch_ref: f64,
    chi_z: ChiZ,
    chi_p: ChiP,
    V_z: f64,
    V_p: f64,
    v1: f64,
    u_p: Up,
    gamma_alt: f64,
    gamma_pos: f64,
    attitude_ref: Rpy,
    attitude_error: Rpy,
    achieved: WrenchMsg,
    residual: WrenchMsg,
    flags: u32,
    flag: FlagBits,
    position_flags: u32,
}

/// `quadctl.Telemetry`: see [`telemetry_schema`] for every field's meaning and unit.
#[derive(Debug, Clone, Copy, Serialize)]
struct TelemetryMsg {
    t: f64,
    state: StateMsg,
    measured: StateMsg,
    reference: ReferenceMsg,
    tracking_error: TrackingErrorMsg,
    command: CommandMsg,
    diagnostics: DiagnosticsMsg,
}

impl TelemetryMsg {
    fn new(rec: &TickRecord<'_>) -> Self {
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
                V_z: p.lyapunov_z,
                V_p: p.lyapunov_p,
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

/// `quadctl.Event`: see [`event_schema`].
#[derive(Debug, Clone, Serialize)]
struct EventMsg {
    t: f64,
    tick: u64,
    scheduled_t: f64,
    kind: &'static str,
    description: String,
    mass_scale: f64,
    inertia_scale: f64,
    thrust_scale: f64,
    external_force: Xyz,
    wind_mean: Xyz,
}

impl EventMsg {
    /// The message of `e` (events are rare: a `String` is fine here).
    fn new(e: &AppliedEvent) -> Self {
        let v = |a: [f64; 3]| format!("({}, {}, {})", a[0], a[1], a[2]);
        let description = match e.event.kind {
            EventKind::MassStep {
                factor,
                scale_inertia,
            } => format!(
                "mass x{factor} (inertia {})",
                if scale_inertia { "scaled" } else { "unchanged" }
            ),
            EventKind::ThrustFactorStep { factor } => format!("thrust factor x{factor}"),
            EventKind::ExternalForce { force } => format!("external force {} N", v(force)),
            EventKind::WindStep { mean } => format!("mean wind {} m/s", v(mean)),
        };
        let fx = &e.effects;
        Self {
            t: e.t,
            tick: e.tick as u64,
            scheduled_t: e.event.t,
            kind: e.event.kind.name(),
            description,
            mass_scale: fx.mass_scale,
            inertia_scale: fx.inertia_scale,
            thrust_scale: fx.thrust_scale,
            external_force: (&Vector3::from(fx.external_force)).into(),
            wind_mean: (&Vector3::from(fx.wind_mean)).into(),
        }
    }
}

// ----------------------------------------------------------------------------------------------
// Messages written once at `begin` (allocation is fine there).

/// Identity pose.
fn identity_pose() -> Value {
    pose([0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0])
}

/// `foxglove.Pose` from a position and an `(x, y, z, w)` quaternion.
fn pose(p: [f64; 3], q: [f64; 4]) -> Value {
    json!({
        "position": {"x": p[0], "y": p[1], "z": p[2]},
        "orientation": {"x": q[0], "y": q[1], "z": q[2], "w": q[3]},
    })
}

fn color(r: f64, g: f64, b: f64, a: f64) -> Value {
    json!({"r": r, "g": g, "b": b, "a": a})
}

/// A `foxglove.SceneEntity` at time 0 that never expires, with the given primitives.
fn entity(frame_id: &str, id: &str, frame_locked: bool, primitives: &[(&str, Value)]) -> Value {
    let mut entity = json!({
        "timestamp": {"sec": 0, "nsec": 0},
        "frame_id": frame_id,
        "id": id,
        "lifetime": {"sec": 0, "nsec": 0},
        "frame_locked": frame_locked,
        "metadata": [],
        "arrows": [], "cubes": [], "spheres": [], "cylinders": [],
        "lines": [], "triangles": [], "texts": [], "models": [],
    });
    for (kind, list) in primitives {
        entity[*kind] = list.clone();
    }
    entity
}

/// `/reference_path`: the path as one `LINE_STRIP` in `world`, plus run metadata on the entity.
fn reference_path_scene(info: &RunInfo<'_>) -> Value {
    let points: Vec<Value> = info
        .reference_path
        .iter()
        .map(|p| json!({"x": p.x, "y": p.y, "z": p.z}))
        .collect();
    let line = json!({
        "type": 0, // LINE_STRIP
        "pose": identity_pose(),
        "thickness": 2.0,
        "scale_invariant": true, // thickness in screen pixels
        "points": points,
        "color": color(0.2, 0.8, 0.3, 1.0),
        "colors": [],
        "indices": [],
    });
    let mut e = entity(
        FRAME_WORLD,
        "reference_path",
        false,
        &[("lines", json!([line]))],
    );
    e["metadata"] = json!([
        {"key": "scenario", "value": info.scenario},
        {"key": "controller", "value": info.controller},
        {"key": "model", "value": info.model},
    ]);
    json!({"deletions": [], "entities": [e]})
}

/// `/vehicle`: the simulated airframe (one arm from the centre to each rotor, `+` or `x` or
/// any layout) with rotor discs and a heading arrow along body +x, locked to the `body` frame
/// so that it moves with `/tf`. The rotor disc diameter is `0.6` times the longest arm (visual
/// only).
fn vehicle_scene(airframe: &Airframe<f64>) -> Value {
    let span = airframe.span();
    let arm_color = color(0.25, 0.25, 0.3, 1.0);
    let mut cubes: Vec<Value> = airframe
        .rotors
        .iter()
        .map(|rotor| {
            let (x, y) = (rotor.position.x, rotor.position.y);
            // The arm is a thin box along its own x, turned by the rotor's bearing about z.
            let half = 0.5 * y.atan2(x);
            json!({
                "pose": pose([0.5 * x, 0.5 * y, 0.0], [0.0, 0.0, half.sin(), half.cos()]),
                "size": {"x": rotor.position.norm(), "y": 0.02, "z": 0.015},
                "color": arm_color,
            })
        })
        .collect();
    cubes.push(
        json!({"pose": identity_pose(), "size": {"x": 0.08, "y": 0.08, "z": 0.04},
                      "color": color(0.1, 0.1, 0.1, 1.0)}),
    );
    let disc = 0.6 * span;
    let rotors: Vec<Value> = airframe
        .rotors
        .iter()
        .map(|rotor| {
            json!({
                "pose": pose([rotor.position.x, rotor.position.y, 0.02], [0.0, 0.0, 0.0, 1.0]),
                "size": {"x": disc, "y": disc, "z": 0.005},
                "bottom_scale": 1.0,
                "top_scale": 1.0,
                "color": color(0.3, 0.6, 1.0, 0.5),
            })
        })
        .collect();
    let arrows = json!([{
        "pose": identity_pose(),
        "shaft_length": span,
        "shaft_diameter": 0.015,
        "head_length": 0.06,
        "head_diameter": 0.04,
        "color": color(1.0, 0.3, 0.2, 1.0),
    }]);
    let e = entity(
        FRAME_BODY,
        "vehicle",
        true,
        &[
            ("cubes", Value::Array(cubes)),
            ("cylinders", Value::Array(rotors)),
            ("arrows", arrows),
        ],
    );
    json!({"deletions": [], "entities": [e]})
}

// ----------------------------------------------------------------------------------------------
// JSON Schemas, all inline (Foxglove resolves no `$ref`). Foxglove reads `type`, `properties`,
// `items`, `oneOf` (numeric constants) and `contentEncoding`; it maps `integer` to uint32.

fn number(description: &str) -> Value {
    json!({"type": "number", "description": description})
}

fn integer(description: &str) -> Value {
    json!({"type": "integer", "minimum": 0, "description": description})
}

fn boolean(description: &str) -> Value {
    json!({"type": "boolean", "description": description})
}

fn string(description: &str) -> Value {
    json!({"type": "string", "description": description})
}

/// An object schema. `strict` (quadctl's own schema) requires every property and forbids others,
/// so a validator catches any drift between the schema and the serializer; Foxglove's own
/// schemas are written as Foxglove publishes them, without `required`.
fn object(title: &str, description: &str, strict: bool, props: Vec<(&str, Value)>) -> Value {
    let names: Vec<Value> = props.iter().map(|(k, _)| Value::from(*k)).collect();
    let properties: Map<String, Value> =
        props.into_iter().map(|(k, v)| (k.to_owned(), v)).collect();
    let mut o = json!({"type": "object", "description": description, "properties": properties});
    if !title.is_empty() {
        o["title"] = title.into();
    }
    if strict {
        o["required"] = names.into();
        o["additionalProperties"] = false.into();
    }
    o
}

fn array(description: &str, items: Value) -> Value {
    json!({"type": "array", "description": description, "items": items})
}

fn time_schema(description: &str) -> Value {
    json!({
        "type": "object",
        "title": "time",
        "description": description,
        "properties": {
            "sec": {"type": "integer", "minimum": 0},
            "nsec": {"type": "integer", "minimum": 0, "maximum": 999_999_999},
        },
    })
}

fn duration_schema(description: &str) -> Value {
    json!({
        "type": "object",
        "title": "duration",
        "description": description,
        "properties": {
            "sec": {"type": "integer"},
            "nsec": {"type": "integer", "minimum": 0, "maximum": 999_999_999},
        },
    })
}

fn fox_vector3(title: &str, description: &str) -> Value {
    let props = ["x", "y", "z"].map(|k| (k, number(&format!("{k} coordinate"))));
    object(title, description, false, props.into())
}

fn fox_quaternion(description: &str) -> Value {
    let props = ["x", "y", "z", "w"].map(|k| (k, number(&format!("{k} value"))));
    object("foxglove.Quaternion", description, false, props.into())
}

fn fox_color(description: &str) -> Value {
    let props = ["r", "g", "b", "a"].map(|k| (k, number(&format!("{k} value in [0, 1]"))));
    object("foxglove.Color", description, false, props.into())
}

fn fox_pose(description: &str) -> Value {
    object(
        "foxglove.Pose",
        description,
        false,
        vec![
            (
                "position",
                fox_vector3("foxglove.Vector3", "Position in 3D space"),
            ),
            ("orientation", fox_quaternion("Orientation in 3D space")),
        ],
    )
}

/// `foxglove.FrameTransform`.
fn frame_transform_schema() -> Value {
    object(
        "foxglove.FrameTransform",
        "A transform between two named coordinate frames in 3D space",
        false,
        vec![
            ("timestamp", time_schema("Timestamp of transform")),
            ("parent_frame_id", string("Name of the parent frame")),
            ("child_frame_id", string("Name of the child frame")),
            (
                "translation",
                fox_vector3("foxglove.Vector3", "Translation component of the transform"),
            ),
            (
                "rotation",
                fox_quaternion("Rotation component of the transform"),
            ),
        ],
    )
}

/// `foxglove.SceneUpdate`, with every primitive list of `foxglove.SceneEntity`.
fn scene_update_schema() -> Value {
    let sized = |title: &str, description: &str, extra: Vec<(&'static str, Value)>| {
        let mut props = vec![
            ("pose", fox_pose("Pose of the primitive's centre")),
            (
                "size",
                fox_vector3("foxglove.Vector3", "Size along each axis"),
            ),
        ];
        props.extend(extra);
        props.push(("color", fox_color("Color")));
        object(title, description, false, props)
    };
    let point3 = || fox_vector3("foxglove.Point3", "A point in 3D space");
    let colors = || array("Per-point colors", fox_color("A color in RGBA format"));
    let indices = || {
        array(
            "Indices into points",
            json!({"type": "integer", "minimum": 0}),
        )
    };
    let arrow = object(
        "foxglove.ArrowPrimitive",
        "An arrow",
        false,
        vec![
            (
                "pose",
                fox_pose("Tail position and orientation; identity points along +x"),
            ),
            ("shaft_length", number("Length of the arrow shaft")),
            ("shaft_diameter", number("Diameter of the arrow shaft")),
            ("head_length", number("Length of the arrow head")),
            ("head_diameter", number("Diameter of the arrow head")),
            ("color", fox_color("Color of the arrow")),
        ],
    );
    let cube = sized(
        "foxglove.CubePrimitive",
        "A cube or rectangular prism",
        vec![],
    );
    let sphere = sized("foxglove.SpherePrimitive", "A sphere or ellipsoid", vec![]);
    let cylinder = sized(
        "foxglove.CylinderPrimitive",
        "A cylinder, cone or truncated cone",
        vec![
            (
                "bottom_scale",
                number("0-1, ratio of the bottom diameter to size.x/size.y"),
            ),
            (
                "top_scale",
                number("0-1, ratio of the top diameter to size.x/size.y"),
            ),
        ],
    );
    let line_type = json!({
        "title": "foxglove.LineType",
        "description": "Drawing primitive to use for lines",
        "oneOf": [
            {"title": "LINE_STRIP", "const": 0, "description": "Connected segments 0-1, 1-2, ..."},
            {"title": "LINE_LOOP", "const": 1, "description": "Closed polygon"},
            {"title": "LINE_LIST", "const": 2, "description": "Segments 0-1, 2-3, ..."},
        ],
    });
    let line = object(
        "foxglove.LinePrimitive",
        "A series of points connected by lines",
        false,
        vec![
            ("type", line_type),
            (
                "pose",
                fox_pose("Origin of lines relative to reference frame"),
            ),
            ("thickness", number("Line thickness")),
            (
                "scale_invariant",
                boolean("Thickness in screen pixels (true) or world units"),
            ),
            ("points", array("Points along the line", point3())),
            ("color", fox_color("Solid color of the whole line")),
            ("colors", colors()),
            ("indices", indices()),
        ],
    );
    let triangles = object(
        "foxglove.TriangleListPrimitive",
        "A set of triangles",
        false,
        vec![
            (
                "pose",
                fox_pose("Origin of triangles relative to reference frame"),
            ),
            ("points", array("Vertices, three per triangle", point3())),
            ("color", fox_color("Solid color of the whole shape")),
            ("colors", colors()),
            ("indices", indices()),
        ],
    );
    let text = object(
        "foxglove.TextPrimitive",
        "A text label",
        false,
        vec![
            ("pose", fox_pose("Position of the text's centre")),
            ("billboard", boolean("Always face the camera")),
            ("font_size", number("Font size")),
            (
                "scale_invariant",
                boolean("Font size in screen pixels (true) or world units"),
            ),
            ("color", fox_color("Color of the text")),
            ("text", string("Text")),
        ],
    );
    let model = object(
        "foxglove.ModelPrimitive",
        "A 3D model file loaded from a URL or embedded data",
        false,
        vec![
            (
                "pose",
                fox_pose("Origin of model relative to reference frame"),
            ),
            (
                "scale",
                fox_vector3("foxglove.Vector3", "Scale factor along each axis"),
            ),
            ("color", fox_color("Solid color override")),
            (
                "override_color",
                boolean("Whether to use the color override"),
            ),
            ("url", string("URL pointing to model file")),
            ("media_type", string("MIME type of the embedded data")),
            (
                "data",
                json!({"type": "string", "contentEncoding": "base64",
                       "description": "Embedded model, base64"}),
            ),
        ],
    );
    let key_value = object(
        "foxglove.KeyValuePair",
        "A key with its associated value",
        false,
        vec![("key", string("Key")), ("value", string("Value"))],
    );
    let entity = object(
        "foxglove.SceneEntity",
        "A visual element in a 3D scene",
        false,
        vec![
            ("timestamp", time_schema("Timestamp of the entity")),
            ("frame_id", string("Frame of reference")),
            ("id", string("Identifier, unique per topic")),
            (
                "lifetime",
                duration_schema("Time until removal; zero means never"),
            ),
            (
                "frame_locked",
                boolean("Follow frame_id as it moves (true)"),
            ),
            ("metadata", array("Additional metadata", key_value)),
            ("arrows", array("Arrow primitives", arrow)),
            ("cubes", array("Cube primitives", cube)),
            ("spheres", array("Sphere primitives", sphere)),
            ("cylinders", array("Cylinder primitives", cylinder)),
            ("lines", array("Line primitives", line)),
            ("triangles", array("Triangle list primitives", triangles)),
            ("texts", array("Text primitives", text)),
            ("models", array("Model primitives", model)),
        ],
    );
    let deletion_type = json!({
        "title": "foxglove.SceneEntityDeletionType",
        "description": "Type of deletion action to perform",
        "oneOf": [
            {"title": "MATCHING_ID", "const": 0, "description": "Delete the entity with `id`"},
            {"title": "ALL", "const": 1, "description": "Delete all entities on the topic"},
        ],
    });
    let deletion = object(
        "foxglove.SceneEntityDeletion",
        "Command to remove previously published entities",
        false,
        vec![
            (
                "timestamp",
                time_schema("Only matching entities earlier than this are deleted"),
            ),
            ("type", deletion_type),
            ("id", string("Identifier to match if type is MATCHING_ID")),
        ],
    );
    object(
        "foxglove.SceneUpdate",
        "An update to the entities displayed in a 3D scene",
        false,
        vec![
            ("deletions", array("Scene entities to delete", deletion)),
            (
                "entities",
                array("Scene entities to add or replace", entity),
            ),
        ],
    )
}

/// Strict `(x, y, z)` object of `number`s with a unit.
fn xyz(description: &str, unit: &str) -> Value {
    let props = ["x", "y", "z"].map(|k| (k, number(&format!("{k} [{unit}]"))));
    object("", description, true, props.into())
}

/// Strict `(roll, pitch, yaw)` object of `number`s with a unit.
fn rpy(description: &str, unit: &str) -> Value {
    let props = ["roll", "pitch", "yaw"].map(|k| (k, number(&format!("{k} [{unit}]"))));
    object("", description, true, props.into())
}

fn wrench_schema(description: &str) -> Value {
    object(
        "",
        description,
        true,
        vec![
            ("u1", number("Collective thrust u1 [N]")),
            ("u2", number("Roll torque u2 [N m]")),
            ("u3", number("Pitch torque u3 [N m]")),
            ("u4", number("Yaw torque u4 [N m]")),
        ],
    )
}

fn rotors_schema(description: &str, unit: &str) -> Value {
    let props = ["r1", "r2", "r3", "r4"].map(|k| (k, number(&format!("rotor {k} [{unit}]"))));
    object("", description, true, props.into())
}

fn state_schema(description: &str) -> Value {
    object(
        "",
        description,
        true,
        vec![
            (
                "position",
                xyz("Position (X, Y, Z), earth frame, z up", "m"),
            ),
            ("velocity", xyz("Velocity, earth frame", "m/s")),
            ("attitude", rpy("Euler angles (phi, theta, psi)", "rad")),
            ("attitude_rate", rpy("Euler angle rates", "rad/s")),
        ],
    )
}

/// `quadctl.Event`: one timed event as the simulator applied it.
fn event_schema() -> Value {
    object(
        EVENT_SCHEMA_NAME,
        "A timed plant change (quadctl_sim::events::AppliedEvent) and the plant after it",
        true,
        vec![
            (
                "t",
                number("Time of the control tick at which it acted [s]"),
            ),
            ("tick", integer("Index k of that control tick")),
            ("scheduled_t", number("Configured time of the event [s]")),
            (
                "kind",
                string("mass_step, thrust_factor_step, external_force or wind_step"),
            ),
            ("description", string("The event in words, with its values")),
            ("mass_scale", number("Plant mass / mass at t = 0 after it")),
            (
                "inertia_scale",
                number("Plant inertia / inertia at t = 0 after it"),
            ),
            (
                "thrust_scale",
                number("Rotor thrust factor / thrust factor at t = 0 after it"),
            ),
            (
                "external_force",
                xyz("External force, earth frame, after it", "N"),
            ),
            ("wind_mean", xyz("Mean wind, earth frame, after it", "m/s")),
        ],
    )
}

/// `quadctl.Telemetry`: one tick of a run.
fn telemetry_schema() -> Value {
    let flag_props: Vec<(&str, Value)> = FLAG_NAMES
        .iter()
        .map(|(name, bit)| (*name, boolean(&format!("Flags bit {:#x}", bit.0))))
        .collect();
    let diagnostics = object(
        "",
        "Controller diagnostics (quadctl_core::Diagnostics)",
        true,
        vec![
            ("thrust", number("Thrust u1 of the position law (21) [N]")),
            ("roll_ref", number("Reference roll phi_d (44) [rad]")),
            ("pitch_ref", number("Reference pitch theta_d (43) [rad]")),
            (
                "chi_z",
                object(
                    "",
                    "Altitude error state chi_z (14)",
                    true,
                    vec![
                        ("z", number("z - z_d [m]")),
                        ("vz", number("zdot - zdot_d [m/s]")),
                    ],
                ),
            ),
            (
                "chi_p",
                object(
                    "",
                    "Horizontal error state chi_p (36)",
                    true,
                    vec![
                        ("x", number("x - x_d [m]")),
                        ("y", number("y - y_d [m]")),
                        ("vx", number("xdot - xdot_d [m/s]")),
                        ("vy", number("ydot - ydot_d [m/s]")),
                    ],
                ),
            ),
            (
                "V_z",
                number("Lyapunov value V_z = chi_z^T P_z chi_z (Theorem 1)"),
            ),
            (
                "V_p",
                number("Lyapunov value V_p = chi_p^T P_p chi_p (Theorem 2)"),
            ),
            ("v1", number("Pseudo altitude input v1 (17) [N]")),
            (
                "u_p",
                object(
                    "",
                    "Position input u_p (39), (42)",
                    true,
                    vec![("u11", number("u11")), ("u22", number("u22"))],
                ),
            ),
            ("gamma_alt", number("gamma_alt = T1^2 gamma_z (19)")),
            (
                "gamma_pos",
                number("gamma_p u1~^2, the scalar of Gamma_p (41)"),
            ),
            (
                "attitude_ref",
                rpy("Reference attitude after the tilt limit", "rad"),
            ),
            (
                "attitude_error",
                rpy("Attitude error, yaw wrapped to (-pi, pi]", "rad"),
            ),
            (
                "achieved",
                wrench_schema("Wrench the rotors produce after rotor limits"),
            ),
            ("residual", wrench_schema("Commanded minus achieved wrench")),
            (
                "flags",
                integer("Every guard and limit that acted this tick (bit set)"),
            ),
            (
                "flag",
                object("", "The bits of flags by name", true, flag_props),
            ),
            (
                "position_flags",
                integer("Guards that acted in the position law (bit set)"),
            ),
        ],
    );
    let mut schema = object(
        TELEMETRY_SCHEMA_NAME,
        "One simulation tick of quadctl: plant state, measured state, reference, command and \
         controller diagnostics. Equation numbers refer to 'Inverse Optimal Design for Position \
         Control of a Quadrotor'. A null number is a non-finite value.",
        true,
        vec![
            ("t", number("Simulation time [s]")),
            ("state", state_schema("True plant state")),
            ("measured", state_schema("State seen by the controller")),
            (
                "reference",
                object(
                    "",
                    "Reference at t",
                    true,
                    vec![
                        ("position", xyz("Reference position", "m")),
                        ("velocity", xyz("Reference velocity", "m/s")),
                        ("acceleration", xyz("Reference acceleration", "m/s^2")),
                        ("yaw", number("Reference yaw psi_d [rad]")),
                    ],
                ),
            ),
            (
                "tracking_error",
                object(
                    "",
                    "True position minus reference position",
                    true,
                    vec![
                        ("x", number("x [m]")),
                        ("y", number("y [m]")),
                        ("z", number("z [m]")),
                        ("norm", number("Euclidean norm [m]")),
                    ],
                ),
            ),
            (
                "command",
                object(
                    "",
                    "Command applied during the tick",
                    true,
                    vec![
                        ("u1", number("Commanded thrust u1 [N], before rotor limits")),
                        ("u2", number("Commanded roll torque u2 [N m]")),
                        ("u3", number("Commanded pitch torque u3 [N m]")),
                        ("u4", number("Commanded yaw torque u4 [N m]")),
                        (
                            "rotor_speed",
                            rotors_schema("Actual rotor speeds Omega_i", "rad/s"),
                        ),
                        (
                            "rotor_speed_sq",
                            rotors_schema("Commanded Omega_i^2 from the mixer (52)", "rad^2/s^2"),
                        ),
                    ],
                ),
            ),
            ("diagnostics", diagnostics),
        ],
    );
    schema["$comment"] = format!("Written by quadctl-sim {QUADCTL_VERSION}").into();
    schema
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sink::NullSink;
    use mcap::{MessageStream, Summary};
    use quadctl_core::{Command, Diagnostics, PositionOutput, Reference};
    use std::collections::HashMap;
    use std::io::Cursor;
    use std::path::PathBuf;

    /// Quaternion components agree with an independent construction to this [-].
    const QUAT_TOL: f64 = 1e-12;
    /// Ticks of the synthetic run.
    const TICKS: usize = 1500;
    /// Tick period of the synthetic run [s].
    const DT: f64 = 1e-3;

    /// serde_json's default float parser (without its `float_roundtrip` feature) may be off by
    /// an ulp or so; the file itself holds the shortest round-trip text of each f64 (ryu).
    const JSON_PARSE_REL_TOL: f64 = 4.0 * f64::EPSILON;

    /// `value` is a number equal to `expected` up to [`JSON_PARSE_REL_TOL`].
    #[track_caller]
    fn assert_close(value: &Value, expected: f64) {
        let got = value.as_f64().unwrap_or(f64::NAN);
        let tol = JSON_PARSE_REL_TOL * expected.abs().max(f64::MIN_POSITIVE);
        assert!((got - expected).abs() <= tol, "{value} vs {expected}");
    }

    /// A unique path in the system temp dir; removed by [`TempFile`]'s drop.
    struct TempFile(PathBuf);

    impl TempFile {
        fn new(name: &str) -> Self {
            let nanos = std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map(|d| d.subsec_nanos())
                .unwrap_or(0);
            let file = format!("quadctl-mcap-{}-{nanos}-{name}.mcap", std::process::id());
            Self(std::env::temp_dir().join(file))
        }
    }

    impl Drop for TempFile {
        fn drop(&mut self) {
            let _ = std::fs::remove_file(&self.0);
        }
    }

    fn reference_path() -> Vec<Vector3<f64>> {
        (0..=100)
            .map(|i| {
                let a = i as f64 * 0.1;
                Vector3::new(a.sin(), a.cos(), 0.05 * a)
            })
            .collect()
    }

    /// Tick `i` of a synthetic run: a vehicle spiralling in on an ascending circle, with a
    /// rotor-saturation flag every 100th tick.
    fn tick(i: usize) -> (f64, State<f64>, Reference<f64>, Command<f64>, Vector4<f64>) {
        let t = i as f64 * DT;
        let reference = Reference {
            position: Vector3::new(t.sin(), t.cos(), 0.05 * t),
            velocity: Vector3::new(t.cos(), -t.sin(), 0.05),
            acceleration: Vector3::new(-t.sin(), -t.cos(), 0.0),
            yaw: 0.0,
        };
        let decay = (-t).exp();
        let state = State {
            position: reference.position + Vector3::new(0.5, -0.2, -0.3) * decay,
            velocity: reference.velocity,
            attitude: Vector3::new(0.1 * t.sin(), -0.05 * t.cos(), 0.2 * t),
            attitude_rate: Vector3::new(0.1 * t.cos(), 0.05 * t.sin(), 0.2),
        };
        let wrench = Wrench {
            thrust: 9.806 + decay,
            torque: Vector3::new(1e-3, -2e-3, 3e-4),
        };
        let mut flags = Flags::NONE;
        if i % 100 == 0 {
            flags.insert(Flags::ROTOR_SATURATED);
        }
        let command = Command {
            wrench,
            rotor_speed_sq: Vector4::new(78_000.0, 78_100.0, 78_200.0, 78_300.0),
            diagnostics: Diagnostics {
                position: PositionOutput {
                    thrust: wrench.thrust,
                    roll_ref: 0.01,
                    pitch_ref: -0.02,
                    chi_z: nalgebra::Vector2::new(-0.3 * decay, 0.0),
                    chi_p: Vector4::new(0.5 * decay, -0.2 * decay, 0.0, 0.0),
                    integral: Vector3::zeros(),
                    lyapunov_z: 0.1 * decay,
                    lyapunov_p: 0.2 * decay,
                    v1: decay,
                    u_p: nalgebra::Vector2::new(0.01, -0.02),
                    gamma_alt: 0.03,
                    gamma_pos: 0.096,
                    flags: Flags::NONE,
                },
                attitude_ref: Vector3::new(0.01, -0.02, 0.0),
                attitude_error: Vector3::new(-0.001, 0.002, 0.0),
                achieved: wrench,
                residual: Wrench::zero(),
                flags,
            },
        };
        (
            t,
            state,
            reference,
            command,
            command.rotor_speed_sq.map(f64::sqrt),
        )
    }

    fn info(path: &[Vector3<f64>]) -> RunInfo<'_> {
        RunInfo {
            scenario: "ascending_circle",
            controller: "inverse_optimal",
            model: "paper",
            dt: DT,
            control_period: DT,
            reference_path: path,
            initial_state: State {
                velocity: Vector3::new(0.5, 0.0, 0.0),
                ..State::at_rest(Vector3::new(0.0, 1.0, 0.0))
            },
            vehicle: quadctl_core::Vehicle::paper(),
        }
    }

    /// `begin` and `ticks` ticks, without `finish`.
    fn run(sink: &mut dyn Sink, ticks: usize) -> Result<(), LogError> {
        let path = reference_path();
        sink.begin(&info(&path))?;
        for i in 0..ticks {
            let (t, state, reference, command, rotor_speed) = tick(i);
            sink.record(&TickRecord {
                t,
                state: &state,
                measured: &state,
                reference: &reference,
                command: &command,
                rotor_speed: &rotor_speed,
            })?;
        }
        Ok(())
    }

    /// Checks that `value` matches `schema` exactly: every property the schema lists is
    /// present, no other is, and leaf types agree (a stricter check than JSON Schema's, which
    /// would accept missing properties of Foxglove's schemas).
    fn conforms(value: &Value, schema: &Value, at: &str) -> Result<(), String> {
        if let Some(alternatives) = schema.get("oneOf").and_then(Value::as_array) {
            return match alternatives.iter().any(|a| a.get("const") == Some(value)) {
                true => Ok(()),
                false => Err(format!("{at}: {value} is none of the oneOf constants")),
            };
        }
        let ok = match schema["type"].as_str() {
            Some("object") => {
                let (Some(v), Some(props)) = (value.as_object(), schema["properties"].as_object())
                else {
                    return Err(format!("{at}: expected an object with properties"));
                };
                for (key, sub) in props {
                    let Some(field) = v.get(key) else {
                        return Err(format!("{at}.{key}: missing"));
                    };
                    conforms(field, sub, &format!("{at}.{key}"))?;
                }
                if let Some(extra) = v.keys().find(|k| !props.contains_key(*k)) {
                    return Err(format!("{at}.{extra}: not in the schema"));
                }
                true
            }
            Some("array") => {
                let Some(items) = value.as_array() else {
                    return Err(format!("{at}: expected an array"));
                };
                for (i, item) in items.iter().enumerate() {
                    conforms(item, &schema["items"], &format!("{at}[{i}]"))?;
                }
                true
            }
            Some("number") => value.is_number(),
            Some("integer") => value.is_u64(),
            Some("boolean") => value.is_boolean(),
            Some("string") => value.is_string(),
            other => return Err(format!("{at}: unexpected schema type {other:?}")),
        };
        if ok {
            Ok(())
        } else {
            Err(format!("{at}: {value} does not match {}", schema["type"]))
        }
    }

    /// Checks the rules of Foxglove's `jsonschema` parser: objects have `properties`, every
    /// field has one of its supported types (or numeric `oneOf` constants), array items are
    /// typed, and there is no `$ref` anywhere.
    fn foxglove_parsable(schema: &Value, at: &str) -> Result<(), String> {
        if schema.to_string().contains("$ref") {
            return Err(format!("{at}: contains $ref"));
        }
        if schema["type"] != "object" {
            return Err(format!("{at}: not an object"));
        }
        let Some(props) = schema["properties"].as_object() else {
            return Err(format!("{at}: object without properties"));
        };
        for (key, field) in props {
            let here = format!("{at}.{key}");
            if let Some(alternatives) = field.get("oneOf").and_then(Value::as_array) {
                if !alternatives.iter().all(|a| a["const"].is_number()) {
                    return Err(format!("{here}: oneOf with a non-numeric constant"));
                }
                continue;
            }
            match field["type"].as_str() {
                Some("boolean" | "string" | "number" | "integer") => {}
                Some("object") => foxglove_parsable(field, &here)?,
                Some("array") => match field["items"]["type"].as_str() {
                    Some("boolean" | "string" | "number" | "integer") => {}
                    Some("object") => foxglove_parsable(&field["items"], &here)?,
                    other => return Err(format!("{here}: array items of type {other:?}")),
                },
                other => return Err(format!("{here}: type {other:?}")),
            }
        }
        Ok(())
    }

    /// What a file holds, read back with the mcap crate.
    struct Readback {
        summary: Summary,
        /// Topic -> messages (log time, publish time, parsed JSON).
        messages: HashMap<String, Vec<(u64, u64, Value)>>,
        /// Topic -> parsed schema.
        schemas: HashMap<String, (String, Value)>,
        metadata: BTreeMap<String, String>,
    }

    fn read_back(bytes: &[u8]) -> Readback {
        let summary = Summary::read(bytes)
            .expect("summary parses")
            .expect("file has a summary");
        let mut messages: HashMap<String, Vec<(u64, u64, Value)>> = HashMap::new();
        let mut schemas = HashMap::new();
        for message in MessageStream::new(bytes).expect("stream opens") {
            let message = message.expect("message reads");
            let channel = &message.channel;
            assert_eq!(channel.message_encoding, "json");
            let schema = channel.schema.as_ref().expect("every channel has a schema");
            assert_eq!(schema.encoding, "jsonschema");
            let parsed: Value = serde_json::from_slice(&schema.data).expect("schema is JSON");
            schemas.insert(channel.topic.clone(), (schema.name.clone(), parsed));
            let value: Value = serde_json::from_slice(&message.data).expect("message is JSON");
            messages.entry(channel.topic.clone()).or_default().push((
                message.log_time,
                message.publish_time,
                value,
            ));
        }
        assert_eq!(summary.metadata_indexes.len(), 1, "one metadata record");
        let metadata =
            mcap::read::metadata(bytes, &summary.metadata_indexes[0]).expect("metadata reads");
        assert_eq!(metadata.name, METADATA_NAME);
        Readback {
            summary,
            messages,
            schemas,
            metadata: metadata.metadata,
        }
    }

    /// The checks every complete file of `ticks` ticks passes.
    fn check_file(bytes: &[u8], ticks: usize) -> Readback {
        let back = read_back(bytes);
        let stats = back.summary.stats.as_ref().expect("statistics");
        let expected = [
            (TOPIC_TF, ticks),
            (TOPIC_TELEMETRY, ticks),
            (TOPIC_REFERENCE_PATH, 1),
            (TOPIC_VEHICLE, 1),
        ];
        assert_eq!(stats.message_count as usize, 2 * ticks + 2);
        assert_eq!(stats.channel_count, 4);
        // The two scene topics share one schema.
        assert_eq!(stats.schema_count, 3);
        for (topic, count) in expected {
            let (&id, _) = back
                .summary
                .channels
                .iter()
                .find(|(_, c)| c.topic == topic)
                .unwrap_or_else(|| panic!("channel {topic} in the summary"));
            assert_eq!(
                stats.channel_message_counts.get(&id).copied().unwrap_or(0) as usize,
                count
            );
            let msgs = back.messages.get(topic).map_or(&[][..], |m| &m[..]);
            assert_eq!(msgs.len(), count, "{topic}: messages read");
            assert!(
                msgs.windows(2).all(|w| w[0].0 <= w[1].0),
                "{topic}: log times monotonic"
            );
            assert!(
                msgs.iter().all(|m| m.0 == m.1),
                "{topic}: publish time = log time"
            );
            if count > 0 {
                let (name, schema) = &back.schemas[topic];
                foxglove_parsable(schema, name).unwrap();
                for (_, _, value) in msgs {
                    conforms(value, schema, topic).unwrap();
                }
            }
        }
        assert!(!back.summary.chunk_indexes.is_empty(), "chunked");
        assert!(
            back.summary
                .chunk_indexes
                .iter()
                .all(|c| c.compression == "zstd")
        );
        back
    }

    #[test]
    fn a_run_reads_back_with_every_topic_schema_and_count() {
        let file = TempFile::new("roundtrip");
        let mut sink = McapSink::create(&file.0).unwrap();
        run(&mut sink, TICKS).unwrap();
        sink.finish().unwrap();
        let bytes = std::fs::read(&file.0).unwrap();
        let back = check_file(&bytes, TICKS);

        let names: BTreeMap<&str, &str> = back
            .schemas
            .iter()
            .map(|(topic, (name, _))| (topic.as_str(), name.as_str()))
            .collect();
        assert_eq!(names[TOPIC_TF], "foxglove.FrameTransform");
        assert_eq!(names[TOPIC_TELEMETRY], TELEMETRY_SCHEMA_NAME);
        assert_eq!(names[TOPIC_REFERENCE_PATH], "foxglove.SceneUpdate");
        assert_eq!(names[TOPIC_VEHICLE], "foxglove.SceneUpdate");

        let meta = &back.metadata;
        assert_eq!(meta["scenario"], "ascending_circle");
        assert_eq!(meta["controller"], "inverse_optimal");
        assert_eq!(meta["model"], "paper");
        assert_eq!(meta["dt"].parse::<f64>().unwrap(), DT);
        assert_eq!(meta["quadctl_version"], QUADCTL_VERSION);
        assert_eq!(meta["reference_path_points"], "101");

        // Telemetry: time, log time and the values of one tick.
        let telemetry = &back.messages[TOPIC_TELEMETRY];
        for (i, (log_time, _, value)) in telemetry.iter().enumerate() {
            let t = i as f64 * DT;
            assert_eq!(*log_time, (t * 1e9).round() as u64);
            assert_close(&value["t"], t);
        }
        let (_, state, reference, command, _) = tick(750);
        let v = &telemetry[750].2;
        assert_close(&v["state"]["position"]["y"], state.position.y);
        assert_close(
            &v["reference"]["acceleration"]["x"],
            reference.acceleration.x,
        );
        assert_close(&v["command"]["u1"], command.wrench.thrust);
        assert_close(&v["command"]["rotor_speed_sq"]["r4"], 78_300.0);
        let e = state.position - reference.position;
        assert_close(&v["tracking_error"]["norm"], e.norm());
        assert_close(
            &v["diagnostics"]["chi_p"]["y"],
            command.diagnostics.position.chi_p.y,
        );
        assert_eq!(v["diagnostics"]["flag"]["rotor_saturated"], false);
        let saturated = &telemetry[700].2["diagnostics"];
        assert_eq!(
            saturated["flags"].as_u64(),
            Some(u64::from(Flags::ROTOR_SATURATED.0))
        );
        assert_eq!(saturated["flag"]["rotor_saturated"], true);
        assert_eq!(saturated["flag"]["safe_command"], false);

        // /tf at the same tick: world -> body, position and attitude of the true state.
        let tf = &back.messages[TOPIC_TF][750].2;
        assert_eq!(tf["parent_frame_id"], FRAME_WORLD);
        assert_eq!(tf["child_frame_id"], FRAME_BODY);
        assert_close(&tf["translation"]["x"], state.position.x);
        assert_eq!(tf["timestamp"]["nsec"].as_u64(), Some(750_000_000));
        let q = quaternion_zyx(&state.attitude);
        assert_close(&tf["rotation"]["w"], q.w);

        // The reference path: one LINE_STRIP with every point.
        let scene = &back.messages[TOPIC_REFERENCE_PATH][0].2;
        let line = &scene["entities"][0]["lines"][0];
        assert_eq!(line["type"], 0);
        assert_eq!(line["points"].as_array().map(Vec::len), Some(101));
        assert_close(&line["points"][100]["z"], reference_path()[100].z);
        let vehicle = &back.messages[TOPIC_VEHICLE][0].2["entities"][0];
        assert_eq!(vehicle["frame_id"], FRAME_BODY);
        assert_eq!(vehicle["frame_locked"], true);
    }

    #[test]
    fn dropping_an_unfinished_sink_mid_run_leaves_a_valid_file() {
        /// A runner that fails half-way and returns early with `?`, dropping the sink.
        fn failing_runner(path: &Path) -> Result<(), LogError> {
            let mut sink = McapSink::create(path)?;
            run(&mut sink, 400)?;
            // The runner's next tick goes wrong: time runs backwards.
            let (_, state, reference, command, rotor_speed) = tick(0);
            sink.record(&TickRecord {
                t: 0.1,
                state: &state,
                measured: &state,
                reference: &reference,
                command: &command,
                rotor_speed: &rotor_speed,
            })?;
            sink.finish()
        }
        let file = TempFile::new("dropped");
        let result = failing_runner(&file.0);
        assert!(
            matches!(result, Err(LogError::TimeWentBackwards { .. })),
            "{result:?}"
        );
        let bytes = std::fs::read(&file.0).unwrap();
        check_file(&bytes, 400);
    }

    #[test]
    fn a_panicking_runner_still_leaves_a_valid_file() {
        let file = TempFile::new("panicked");
        let path = file.0.clone();
        let joined = std::thread::spawn(move || {
            let mut sink = McapSink::create(&path).unwrap();
            run(&mut sink, 250).unwrap();
            panic!("the runner panics mid-run");
        })
        .join();
        assert!(joined.is_err(), "the thread panicked");
        check_file(&std::fs::read(&file.0).unwrap(), 250);
    }

    #[test]
    fn finish_twice_is_a_no_op_and_writes_after_finish_fail() {
        let mut sink = McapSink::new(Cursor::new(Vec::new())).unwrap();
        run(&mut sink, 10).unwrap();
        sink.finish().unwrap();
        assert!(sink.is_finished());
        sink.finish().unwrap();
        let (_, state, reference, command, rotor_speed) = tick(11);
        let rec = TickRecord {
            t: 1.0,
            state: &state,
            measured: &state,
            reference: &reference,
            command: &command,
            rotor_speed: &rotor_speed,
        };
        assert!(matches!(sink.record(&rec), Err(LogError::Finished)));
        assert!(matches!(sink.begin(&info(&[])), Err(LogError::Finished)));
        let bytes = sink.into_inner().unwrap().into_inner();
        check_file(&bytes, 10);
    }

    #[test]
    fn misuse_is_reported_and_writes_nothing() {
        let mut sink = McapSink::new(Cursor::new(Vec::new())).unwrap();
        let (_, state, reference, command, rotor_speed) = tick(0);
        let rec = |t| TickRecord {
            t,
            state: &state,
            measured: &state,
            reference: &reference,
            command: &command,
            rotor_speed: &rotor_speed,
        };
        assert!(matches!(sink.record(&rec(0.0)), Err(LogError::NotStarted)));
        sink.begin(&info(&[])).unwrap();
        assert!(matches!(
            sink.begin(&info(&[])),
            Err(LogError::AlreadyStarted)
        ));
        for bad in [f64::NAN, -1e-3, f64::INFINITY, 2e10] {
            assert!(
                matches!(sink.record(&rec(bad)), Err(LogError::BadTime { .. })),
                "t = {bad}"
            );
        }
        sink.record(&rec(0.5)).unwrap();
        sink.record(&rec(0.5)).unwrap(); // equal times are monotonic
        assert!(matches!(
            sink.record(&rec(0.25)),
            Err(LogError::TimeWentBackwards {
                t: 0.25,
                previous: 0.5
            })
        ));
        sink.record(&rec(0.75)).unwrap();
        check_file(&sink.into_inner().unwrap().into_inner(), 3);
    }

    #[test]
    fn non_finite_values_are_written_as_null() {
        let mut sink = McapSink::new(Cursor::new(Vec::new())).unwrap();
        sink.begin(&info(&[])).unwrap();
        let (_, mut state, reference, command, rotor_speed) = tick(3);
        state.position.x = f64::NAN;
        state.velocity.z = f64::INFINITY;
        sink.record(&TickRecord {
            t: 0.0,
            state: &state,
            measured: &state,
            reference: &reference,
            command: &command,
            rotor_speed: &rotor_speed,
        })
        .unwrap();
        let bytes = sink.into_inner().unwrap().into_inner();
        let back = read_back(&bytes);
        let v = &back.messages[TOPIC_TELEMETRY][0].2;
        assert!(v["state"]["position"]["x"].is_null());
        assert!(v["state"]["velocity"]["z"].is_null());
        assert!(v["tracking_error"]["norm"].is_null());
        assert_close(&v["state"]["position"]["y"], state.position.y);
    }

    /// A stream that fails every write once `budget` bytes have been written.
    struct FailAfter {
        inner: Cursor<Vec<u8>>,
        budget: usize,
    }

    impl Write for FailAfter {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            if buf.len() > self.budget {
                return Err(std::io::Error::other("disk full"));
            }
            self.budget -= buf.len();
            self.inner.write(buf)
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    impl Seek for FailAfter {
        fn seek(&mut self, pos: std::io::SeekFrom) -> std::io::Result<u64> {
            self.inner.seek(pos)
        }
    }

    #[test]
    fn an_io_error_is_returned_not_panicked() {
        let mut sink = McapSink::new(FailAfter {
            inner: Cursor::new(Vec::new()),
            budget: 20_000,
        })
        .unwrap();
        // 2000 ticks of telemetry exceed the chunk size, so a chunk is written and fails.
        let result = run(&mut sink, 2000).and_then(|()| sink.finish());
        assert!(
            matches!(result, Err(LogError::Mcap(_) | LogError::Io(_))),
            "{result:?}"
        );
        drop(sink); // must not panic either
    }

    /// A simulation with one event of each kind: `/events` gets one message per event at the
    /// tick it acted (an event at 0.30004 s acts at tick 301), each conforming exactly to its
    /// strict schema; the other topics are unchanged.
    #[test]
    fn events_get_their_own_channel_with_a_strict_schema() {
        use crate::events::{Event, Events};
        let mut config = crate::SimConfig {
            duration: 0.5,
            ..crate::SimConfig::paper(crate::Scenario::Step, quadctl_core::LawKind::InverseOptimal)
        };
        config.options.drag = [0.1; 3];
        config.events = Events::new(&[
            Event::mass_step(0.1, 1.2),
            Event::thrust_factor_step(0.2, 0.9),
            Event::external_force(0.0, [0.0, 0.5, -1.0]),
            Event::wind_step(0.30004, [1.0, 0.0, 0.0]),
        ])
        .unwrap();
        let mut sink = McapSink::new(Cursor::new(Vec::new())).unwrap();
        crate::simulate(&config, &mut sink).unwrap();
        let bytes = sink.into_inner().unwrap().into_inner();
        let back = read_back(&bytes);
        let stats = back.summary.stats.as_ref().expect("statistics");
        assert_eq!((stats.channel_count, stats.schema_count), (5, 4));
        assert_eq!(back.messages[TOPIC_TELEMETRY].len(), 501);
        let events = &back.messages[TOPIC_EVENTS];
        let (name, schema) = &back.schemas[TOPIC_EVENTS];
        assert_eq!(name, EVENT_SCHEMA_NAME);
        foxglove_parsable(schema, name).unwrap();
        for (_, _, value) in events {
            conforms(value, schema, TOPIC_EVENTS).unwrap();
        }
        let kinds: Vec<&str> = events.iter().filter_map(|m| m.2["kind"].as_str()).collect();
        assert_eq!(
            kinds,
            [
                "external_force",
                "mass_step",
                "thrust_factor_step",
                "wind_step"
            ]
        );
        let ticks: Vec<u64> = events.iter().filter_map(|m| m.2["tick"].as_u64()).collect();
        assert_eq!(ticks, [0, 100, 200, 301]);
        let log_times: Vec<u64> = events.iter().map(|m| m.0).collect();
        assert_eq!(log_times, [0, 100_000_000, 200_000_000, 301_000_000]);
        let last = &events[3].2;
        assert_close(&last["scheduled_t"], 0.30004);
        assert_close(&last["mass_scale"], 1.2);
        assert_close(&last["thrust_scale"], 0.9);
        assert_close(&last["inertia_scale"], 1.0);
        assert_close(&last["external_force"]["y"], 0.5);
        assert_close(&last["wind_mean"]["x"], 1.0);
        assert_eq!(events[1].2["description"], "mass x1.2 (inertia unchanged)");
        assert_eq!(last["description"], "mean wind (1, 0, 0) m/s");
    }

    /// A disk that fills mid-run: the error of the failing `record`, and of the `finish` after
    /// it, names the file and keeps the OS message, whatever layer (BufWriter, the MCAP writer's
    /// chunk) it came through.
    #[test]
    fn io_errors_name_the_file_mid_run_and_at_finish() {
        let path = Path::new("/data/run.mcap");
        let mut sink = McapSink::named(
            FailAfter {
                inner: Cursor::new(Vec::new()),
                budget: 20_000,
            },
            path,
        )
        .unwrap();
        sink.begin(&info(&[])).unwrap();
        let failed = (0..2000).find_map(|i| {
            let (t, state, reference, command, rotor_speed) = tick(i);
            sink.record(&TickRecord {
                t,
                state: &state,
                measured: &state,
                reference: &reference,
                command: &command,
                rotor_speed: &rotor_speed,
            })
            .err()
            .map(|e| (i, e))
        });
        let (at, error) = failed.expect("2000 ticks overflow the 20 kB budget");
        assert!(at > 0, "the first tick fits");
        for e in [error, sink.finish().unwrap_err()] {
            let text = e.to_string();
            assert!(text.contains("/data/run.mcap: disk full"), "{text}");
            assert!(
                matches!(e, LogError::Mcap(McapError::Io(_)) | LogError::Io(_)),
                "{e:?}"
            );
        }
        // A sink over a bare stream has no name to add; the OS message is still there.
        let e = in_file(
            None,
            LogError::Mcap(McapError::Io(std::io::Error::other("x"))),
        );
        assert!(e.to_string().ends_with("stream: x"), "{e}");
    }

    #[test]
    fn create_names_the_file_and_the_os_error() {
        let e = McapSink::create("/nonexistent-quadctl-dir/run.mcap")
            .err()
            .expect("no such directory");
        let text = e.to_string();
        assert!(
            text.starts_with("log I/O: /nonexistent-quadctl-dir/run.mcap: "),
            "{text}"
        );
        assert!(text.contains("os error"), "{text}");
    }

    #[test]
    fn schemas_are_foxglove_parsable() {
        for (name, schema) in [
            ("tf", frame_transform_schema()),
            ("scene", scene_update_schema()),
            ("telemetry", telemetry_schema()),
            ("event", event_schema()),
        ] {
            foxglove_parsable(&schema, name).unwrap();
        }
    }

    #[test]
    fn quaternion_matches_the_zyx_rotation_of_the_paper() {
        for (roll, pitch, yaw) in [
            (0.0, 0.0, 0.0),
            (0.3, -0.2, 1.1),
            (-1.2, 0.7, -2.9),
            (0.0, 0.0, 3.0),
        ] {
            let q = quaternion_zyx(&Vector3::new(roll, pitch, yaw));
            let expected = nalgebra::UnitQuaternion::from_euler_angles(roll, pitch, yaw);
            // Same rotation: q and -q; nalgebra keeps the sign of this construction.
            let c = expected.coords; // (i, j, k, w)
            for (a, b) in [(q.x, c.x), (q.y, c.y), (q.z, c.z), (q.w, c.w)] {
                assert!(
                    (a - b).abs() < QUAT_TOL,
                    "({roll}, {pitch}, {yaw}): {a} vs {b}"
                );
            }
            // The body z axis rotated to earth is the thrust direction of (5).
            let n = nalgebra::Quaternion::new(q.w, q.x, q.y, q.z);
            let unit = nalgebra::UnitQuaternion::from_quaternion(n);
            let thrust = unit * Vector3::z();
            let (sr, cr) = roll.sin_cos();
            let (sp, cp) = pitch.sin_cos();
            let (sy, cy) = yaw.sin_cos();
            let paper = Vector3::new(cr * sp * cy + sr * sy, cr * sp * sy - sr * cy, cp * cr);
            assert!(
                (thrust - paper).norm() < QUAT_TOL,
                "({roll}, {pitch}, {yaw})"
            );
        }
    }

    #[test]
    fn null_sink_and_mcap_sink_tee() {
        let mut tee = crate::sink::Tee(NullSink, McapSink::new(Cursor::new(Vec::new())).unwrap());
        run(&mut tee, 20).unwrap();
        tee.finish().unwrap();
        let (_, sink) = tee.into_inner();
        check_file(&sink.into_inner().unwrap().into_inner(), 20);
    }

    #[test]
    fn the_foxglove_layout_plots_fields_that_exist() {
        let layout: Value =
            serde_json::from_str(include_str!("../foxglove/quadctl-layout.json")).unwrap();
        let schema = telemetry_schema();
        let mut plotted = 0;
        for (id, panel) in layout["configById"].as_object().unwrap() {
            for path in panel["paths"].as_array().into_iter().flatten() {
                let value = path["value"].as_str().unwrap();
                let field = value.strip_prefix("/telemetry.").unwrap_or_else(|| {
                    panic!("{id}: {value} is not a /telemetry path");
                });
                let leaf = field
                    .split('.')
                    .fold(&schema, |s, key| &s["properties"][key]);
                assert_eq!(leaf["type"], "number", "{id}: {value}");
                plotted += 1;
            }
            for topic in panel["topics"]
                .as_object()
                .into_iter()
                .flatten()
                .map(|(t, _)| t)
            {
                assert!([TOPIC_REFERENCE_PATH, TOPIC_VEHICLE, TOPIC_TF].contains(&topic.as_str()));
            }
        }
        assert_eq!(plotted, 11);
    }

    /// Writes a longer synthetic run to `$QUADCTL_MCAP_OUT` when it is set (used to check the
    /// file with `tests/mcap/check_mcap.py` and to open it in Foxglove); otherwise does nothing.
    #[test]
    fn write_sample_to_quadctl_mcap_out() {
        let Some(out) = std::env::var_os("QUADCTL_MCAP_OUT") else {
            return;
        };
        let mut sink = McapSink::create(&out).unwrap();
        run(&mut sink, 10_000).unwrap();
        sink.finish().unwrap();
        check_file(&std::fs::read(&out).unwrap(), 10_000);
    }
}
