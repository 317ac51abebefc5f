//! The sink end to end: files read back with the mcap crate, every message checked against its
//! schema (JSON) or decoded (protobuf), and every way a run can stop early.

use super::file_error::in_file;
use super::telemetry::TelemetryMsg;
use super::transform::quaternion_zyx;
use super::*;
use crate::sink::{LogError, NullSink, RunInfo, Sink, TickRecord};
use crate::trace::{COLUMNS, ColumnData};
use foxglove::messages::{FrameTransform, SceneUpdate};
use foxglove::{Decode, Encode};
use mcap::{McapError, MessageStream, Summary};
use nalgebra::{Vector3, Vector4};
use quadctl_core::{Command, Diagnostics, Flags, PositionOutput, Reference, State, Wrench};
use serde_json::Value;
use std::collections::{BTreeMap, HashMap};
use std::io::{Cursor, Seek, Write};
use std::path::{Path, PathBuf};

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

/// The JSON Schema of `T` as the sink writes it.
fn schema_of<T: Encode>() -> Value {
    let data = T::get_schema().map(|s| s.data.into_owned());
    serde_json::from_slice(&data.expect("a schema")).expect("JSON")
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
struct Tick {
    t: f64,
    state: State<f64>,
    reference: Reference<f64>,
    command: Command<f64>,
    rotor_speed: Vector4<f64>,
}

impl Tick {
    fn new(i: usize) -> Self {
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
        if i.is_multiple_of(100) {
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
                    integral: Vector3::new(1e-3, 0.0, -2e-3) * t,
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
        let rotor_speed = command.rotor_speed_sq.map(f64::sqrt);
        Self {
            t,
            state,
            reference,
            command,
            rotor_speed,
        }
    }

    /// The record of this tick, stamped `t` instead of its own time.
    fn at(&self, t: f64) -> TickRecord<'_> {
        TickRecord {
            t,
            state: &self.state,
            measured: &self.state,
            reference: &self.reference,
            command: &self.command,
            rotor_speed: &self.rotor_speed,
        }
    }

    fn record(&self) -> TickRecord<'_> {
        self.at(self.t)
    }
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
    (0..ticks).try_for_each(|i| sink.record(&Tick::new(i).record()))
}

/// Checks that `value` matches `schema` exactly: every property the schema lists is
/// present, no other is, and leaf types agree.
fn conforms(value: &Value, schema: &Value, at: &str) -> Result<(), String> {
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
/// field has one of its supported types, and there is no `$ref` anywhere. quadctl's schemas
/// are also strict: every property required, no other allowed.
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
    let required = schema["required"].as_array().map_or(0, Vec::len);
    if required != props.len() || schema["additionalProperties"] != false {
        return Err(format!("{at}: not strict"));
    }
    for (key, field) in props {
        let here = format!("{at}.{key}");
        match field["type"].as_str() {
            Some("boolean" | "string" | "number" | "integer") => {}
            Some("object") => foxglove_parsable(field, &here)?,
            other => return Err(format!("{here}: type {other:?}")),
        }
    }
    Ok(())
}

/// What a file holds, read back with the mcap crate.
struct Readback {
    summary: Summary,
    /// Topic -> messages (log time, publish time, data).
    messages: HashMap<String, Vec<(u64, u64, Vec<u8>)>>,
    /// Topic -> (schema name, schema encoding, message encoding, schema data).
    schemas: HashMap<String, (String, String, String, Vec<u8>)>,
    metadata: BTreeMap<String, String>,
}

impl Readback {
    /// The messages of a JSON topic, parsed, with their log times.
    fn json(&self, topic: &str) -> Vec<(u64, Value)> {
        let msgs = self.messages.get(topic).map_or(&[][..], |m| &m[..]);
        msgs.iter()
            .map(|(t, _, data)| (*t, serde_json::from_slice(data).expect("JSON")))
            .collect()
    }

    /// The messages of a protobuf topic, decoded as `T`.
    fn decoded<T: Decode>(&self, topic: &str) -> Vec<T> {
        let msgs = self.messages.get(topic).map_or(&[][..], |m| &m[..]);
        msgs.iter()
            .map(|(_, _, data)| T::decode(&data[..]).expect("decodes"))
            .collect()
    }
}

fn read_back(bytes: &[u8]) -> Readback {
    let summary = Summary::read(bytes)
        .expect("summary parses")
        .expect("file has a summary");
    let mut messages: HashMap<String, Vec<(u64, u64, Vec<u8>)>> = HashMap::new();
    let mut schemas = HashMap::new();
    for message in MessageStream::new(bytes).expect("stream opens") {
        let message = message.expect("message reads");
        let channel = &message.channel;
        let schema = channel.schema.as_ref().expect("every channel has a schema");
        let entry = (
            schema.name.clone(),
            schema.encoding.clone(),
            channel.message_encoding.clone(),
            schema.data.to_vec(),
        );
        schemas.insert(channel.topic.clone(), entry);
        messages.entry(channel.topic.clone()).or_default().push((
            message.log_time,
            message.publish_time,
            message.data.to_vec(),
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

/// Each channel's encodings, and every message of a JSON channel conforms to its schema, every
/// message of a protobuf channel decodes as the Foxglove type it names.
fn check_messages(back: &Readback, topic: &str) {
    let (name, schema_encoding, message_encoding, data) = &back.schemas[topic];
    match (schema_encoding.as_str(), message_encoding.as_str()) {
        ("jsonschema", "json") => {
            let schema: Value = serde_json::from_slice(data).expect("schema is JSON");
            foxglove_parsable(&schema, name).unwrap();
            for (_, value) in back.json(topic) {
                conforms(&value, &schema, topic).unwrap();
            }
        }
        ("protobuf", "protobuf") => {
            let expected = match name.as_str() {
                "foxglove.FrameTransform" => FrameTransform::get_schema(),
                "foxglove.SceneUpdate" => SceneUpdate::get_schema(),
                other => panic!("{topic}: protobuf schema {other}"),
            };
            assert_eq!(expected.map(|s| s.data.into_owned()).as_ref(), Some(data));
            if name == "foxglove.FrameTransform" {
                back.decoded::<FrameTransform>(topic);
            } else {
                back.decoded::<SceneUpdate>(topic);
            }
        }
        other => panic!("{topic}: encodings {other:?}"),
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
            check_messages(&back, topic);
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
        .map(|(topic, (name, ..))| (topic.as_str(), name.as_str()))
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
    let vehicle = quadctl_core::Vehicle::<f64>::paper();
    assert_eq!(meta["mass"], vehicle.mass.to_string());
    assert_eq!(meta["arm_span"], vehicle.airframe.span().to_string());

    // Telemetry: time, log time and the values of one tick.
    let telemetry = back.json(TOPIC_TELEMETRY);
    for (i, (log_time, value)) in telemetry.iter().enumerate() {
        let t = i as f64 * DT;
        assert_eq!(*log_time, (t * 1e9).round() as u64);
        assert_close(&value["t"], t);
    }
    let tick = Tick::new(750);
    let (state, reference, command) = (tick.state, tick.reference, tick.command);
    let v = &telemetry[750].1;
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
    assert_close(&v["diagnostics"]["integral"]["z"], -2e-3 * 0.75);
    assert_eq!(v["diagnostics"]["flag"]["rotor_saturated"], false);
    let saturated = &telemetry[700].1["diagnostics"];
    assert_eq!(
        saturated["flags"].as_u64(),
        Some(u64::from(Flags::ROTOR_SATURATED.0))
    );
    assert_eq!(saturated["flag"]["rotor_saturated"], true);
    assert_eq!(saturated["flag"]["safe_command"], false);

    // /tf at the same tick: world -> body, position and attitude of the true state.
    let tf = &back.decoded::<FrameTransform>(TOPIC_TF)[750];
    assert_eq!(tf.parent_frame_id, FRAME_WORLD);
    assert_eq!(tf.child_frame_id, FRAME_BODY);
    let translation = tf.translation.unwrap_or_default();
    assert_eq!(translation.x, state.position.x);
    let stamp = tf.timestamp.unwrap_or_default();
    assert_eq!((stamp.sec(), stamp.nsec()), (0, 750_000_000));
    let q = quaternion_zyx(&state.attitude);
    assert_eq!(tf.rotation.unwrap_or_default().w, q.w);

    // The reference path: one LINE_STRIP with every point.
    let scene = &back.decoded::<SceneUpdate>(TOPIC_REFERENCE_PATH)[0];
    let line = &scene.entities[0].lines[0];
    assert_eq!(line.r#type, 0);
    assert_eq!(line.points.len(), 101);
    assert_eq!(line.points[100].z, reference_path()[100].z);
    let vehicle = &back.decoded::<SceneUpdate>(TOPIC_VEHICLE)[0].entities[0];
    assert_eq!(vehicle.frame_id, FRAME_BODY);
    assert!(vehicle.frame_locked);
}

#[test]
fn dropping_an_unfinished_sink_mid_run_leaves_a_valid_file() {
    /// A runner that fails half-way and returns early with `?`, dropping the sink.
    fn failing_runner(path: &Path) -> Result<(), LogError> {
        let mut sink = McapSink::create(path)?;
        run(&mut sink, 400)?;
        // The runner's next tick goes wrong: time runs backwards.
        sink.record(&Tick::new(0).at(0.1))?;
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
    let tick = Tick::new(11);
    assert!(matches!(
        sink.record(&tick.at(1.0)),
        Err(LogError::Finished)
    ));
    assert!(matches!(sink.begin(&info(&[])), Err(LogError::Finished)));
    let bytes = sink.into_inner().unwrap().into_inner();
    check_file(&bytes, 10);
}

#[test]
fn misuse_is_reported_and_writes_nothing() {
    let mut sink = McapSink::new(Cursor::new(Vec::new())).unwrap();
    let tick = Tick::new(0);
    assert!(matches!(
        sink.record(&tick.at(0.0)),
        Err(LogError::NotStarted)
    ));
    sink.begin(&info(&[])).unwrap();
    assert!(matches!(
        sink.begin(&info(&[])),
        Err(LogError::AlreadyStarted)
    ));
    for bad in [f64::NAN, -1e-3, f64::INFINITY, 2e10] {
        assert!(
            matches!(sink.record(&tick.at(bad)), Err(LogError::BadTime { .. })),
            "t = {bad}"
        );
    }
    sink.record(&tick.at(0.5)).unwrap();
    sink.record(&tick.at(0.5)).unwrap(); // equal times are monotonic
    assert!(matches!(
        sink.record(&tick.at(0.25)),
        Err(LogError::TimeWentBackwards {
            t: 0.25,
            previous: 0.5
        })
    ));
    sink.record(&tick.at(0.75)).unwrap();
    check_file(&sink.into_inner().unwrap().into_inner(), 3);
}

#[test]
fn non_finite_values_are_written_as_null() {
    let mut sink = McapSink::new(Cursor::new(Vec::new())).unwrap();
    sink.begin(&info(&[])).unwrap();
    let mut tick = Tick::new(3);
    tick.state.position.x = f64::NAN;
    tick.state.velocity.z = f64::INFINITY;
    sink.record(&tick.at(0.0)).unwrap();
    let bytes = sink.into_inner().unwrap().into_inner();
    let back = read_back(&bytes);
    let v = &back.json(TOPIC_TELEMETRY)[0].1;
    assert!(v["state"]["position"]["x"].is_null());
    assert!(v["state"]["velocity"]["z"].is_null());
    assert!(v["tracking_error"]["norm"].is_null());
    assert_close(&v["state"]["position"]["y"], tick.state.position.y);
    // Protobuf carries the NaN itself.
    let tf = &back.decoded::<FrameTransform>(TOPIC_TF)[0];
    assert!(tf.translation.unwrap_or_default().x.is_nan());
}

/// A stream that fails every write once `budget` bytes have been written.
struct FailAfter {
    inner: Cursor<Vec<u8>>,
    budget: usize,
}

impl FailAfter {
    /// 20 kB: the header and channels fit, the first chunk of 2000 ticks does not.
    fn small() -> Self {
        Self {
            inner: Cursor::new(Vec::new()),
            budget: 20_000,
        }
    }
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
    let mut sink = McapSink::new(FailAfter::small()).unwrap();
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
    assert_eq!(back.schemas[TOPIC_EVENTS].0, EVENT_SCHEMA_NAME);
    check_messages(&back, TOPIC_EVENTS);
    let events: Vec<Value> = back.json(TOPIC_EVENTS).into_iter().map(|m| m.1).collect();
    let kinds: Vec<&str> = events.iter().filter_map(|m| m["kind"].as_str()).collect();
    assert_eq!(
        kinds,
        [
            "external_force",
            "mass_step",
            "thrust_factor_step",
            "wind_step"
        ]
    );
    let ticks: Vec<u64> = events.iter().filter_map(|m| m["tick"].as_u64()).collect();
    assert_eq!(ticks, [0, 100, 200, 301]);
    let log_times: Vec<u64> = back.json(TOPIC_EVENTS).iter().map(|m| m.0).collect();
    assert_eq!(log_times, [0, 100_000_000, 200_000_000, 301_000_000]);
    let last = &events[3];
    assert_close(&last["scheduled_t"], 0.30004);
    assert_close(&last["mass_scale"], 1.2);
    assert_close(&last["thrust_scale"], 0.9);
    assert_close(&last["inertia_scale"], 1.0);
    assert_close(&last["external_force"]["y"], 0.5);
    assert_close(&last["wind_mean"]["x"], 1.0);
    assert_eq!(events[1]["description"], "mass x1.2 (inertia unchanged)");
    assert_eq!(last["description"], "mean wind (1, 0, 0) m/s");
}

/// Every trace column is in `/telemetry` where [`TRACE_PATHS`] says, in the same order, with
/// the same values tick by tick, and the file's metadata carries that table.
#[test]
fn every_trace_column_is_in_the_telemetry_where_the_table_says() {
    let config = crate::SimConfig {
        duration: 0.2,
        ..crate::SimConfig::paper(
            crate::Scenario::Circle,
            quadctl_core::LawKind::InverseOptimal,
        )
    };
    let mut sink = McapSink::new(Cursor::new(Vec::new())).unwrap();
    let result = crate::simulate(&config, &mut sink).unwrap();
    let back = read_back(&sink.into_inner().unwrap().into_inner());
    let table: Value = serde_json::from_str(&back.metadata[TRACE_PATHS_KEY]).unwrap();
    let telemetry = back.json(TOPIC_TELEMETRY);
    assert_eq!(telemetry.len(), result.trace.len());
    let names: Vec<&str> = TRACE_PATHS.iter().map(|c| c.column).collect();
    let columns: Vec<&str> = COLUMNS.iter().map(|c| c.name).collect();
    assert_eq!(
        names, columns,
        "a trace column needs its field in TelemetryMsg and its line in TRACE_PATHS"
    );
    for (column, at) in COLUMNS.iter().zip(TRACE_PATHS) {
        assert_eq!(
            table[at.column],
            serde_json::json!(at.paths),
            "{}",
            at.column
        );
        let leaf = |k: usize, path: &str| {
            let value = &telemetry[k].1;
            path.split('.').fold(value, |v, key| &v[key]).clone()
        };
        match (column.data)(&result.trace) {
            ColumnData::Float { values, width } => {
                assert_eq!(at.paths.len(), width, "{}", at.column);
                for (i, expected) in values.iter().enumerate() {
                    assert_close(&leaf(i / width, at.paths[i % width]), *expected);
                }
            }
            ColumnData::Flags(bits) => {
                assert_eq!(at.paths.len(), 1, "{}", at.column);
                for (k, bits) in bits.iter().enumerate() {
                    assert_eq!(leaf(k, at.paths[0]).as_u64(), Some(u64::from(*bits)));
                }
            }
        }
    }
}

/// A disk that fills mid-run: the error of the failing `record`, and of the `finish` after
/// it, names the file and keeps the OS message, whatever layer (BufWriter, the MCAP writer's
/// chunk) it came through.
#[test]
fn io_errors_name_the_file_mid_run_and_at_finish() {
    let path = Path::new("/data/run.mcap");
    let mut sink = McapSink::named(FailAfter::small(), path).unwrap();
    sink.begin(&info(&[])).unwrap();
    let failed = (0..2000).find_map(|i| sink.record(&Tick::new(i).record()).err().map(|e| (i, e)));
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
fn the_json_schemas_are_foxglove_parsable_and_strict() {
    let telemetry = schema_of::<TelemetryMsg>();
    foxglove_parsable(&telemetry, "telemetry").unwrap();
    assert_eq!(telemetry["title"], TELEMETRY_SCHEMA_NAME);
    let flags = &telemetry["properties"]["diagnostics"]["properties"]["flag"];
    assert_eq!(
        flags["properties"].as_object().map(|p| p.len()),
        Some(Flags::NAMED.len())
    );
    let units = &telemetry["properties"]["state"]["properties"]["velocity"]["description"];
    assert_eq!(units, "True velocity [m/s].");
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
        serde_json::from_str(include_str!("../../foxglove/quadctl-layout.json")).unwrap();
    let schema = schema_of::<TelemetryMsg>();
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
