//! `/telemetry` (`quadctl.Telemetry`): one message per control tick, and [`TRACE_PATHS`]: where
//! each column of the trace ([`crate::TRACE_COLUMNS`]) is in the message.
//!
//! The message is built from two lists: the trace's columns, each at the place its line in
//! `trace.rs` gives ([`crate::trace::Column::telemetry`]), and `EXTRAS` below, what the trace
//! does not carry (the measured state, the tracking error, the mixer's command, ...), each a
//! typed part at a dotted path. Both are merged once into a tree (`Layout`) from which come
//! the message's JSON Schema (a real, strict one: every object lists its properties, all
//! required, no other allowed; descriptions from the columns' doc comments and the parts' doc
//! comments, whose JSON Schema schemars derives) and, per tick, the message itself, written
//! straight into the channel's reused buffer. A new trace column is one line in `trace.rs`: it
//! appears here, in the schema and in [`TRACE_PATHS`] with no edit to this file.
//!
//! [`TRACE_PATHS`] is written into every file's metadata ([`super::TRACE_PATHS_KEY`]), so a
//! reader rebuilds the trace from `/telemetry` without a table of its own
//! (`python/tests/_mcap_io.py` does).

use super::TELEMETRY_SCHEMA_NAME;
use super::parts::{Rotors, Rpy, StateMsg, WrenchMsg, Xyz};
use crate::sink::TickRecord;
use crate::trace::{COLUMNS, ColumnData, Sample, Trace};
use foxglove::Encode;
use foxglove::bytes::BufMut;
use quadctl_core::{Command, Flags, Reference, State};
use schemars::generate::SchemaSettings;
use schemars::{JsonSchema, Schema, SchemaGenerator};
use serde::ser::SerializeStruct;
use serde::{Serialize, Serializer};
use serde_json::{Map, Value, json};
use std::borrow::Cow;
use std::io::Write;
use std::sync::LazyLock;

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

/// Every column of [`crate::TRACE_COLUMNS`] in the same order, with its place in `/telemetry`
/// (the [`crate::trace::Column::telemetry`] of each).
pub const TRACE_PATHS: &[TracePath] = &trace_paths();

/// [`TRACE_PATHS`], read off [`COLUMNS`] at compile time.
const fn trace_paths() -> [TracePath; COLUMNS.len()] {
    let mut out = [TracePath {
        column: "",
        paths: &[],
    }; COLUMNS.len()];
    let mut i = 0;
    while i < out.len() {
        out[i] = TracePath {
            column: COLUMNS[i].name,
            paths: COLUMNS[i].telemetry,
        };
        i += 1;
    }
    out
}

/// [`TRACE_PATHS`] as JSON: `{column: [path, ...]}`.
pub(super) fn trace_paths_json() -> Value {
    let columns: Map<String, Value> = TRACE_PATHS
        .iter()
        .map(|c| (c.column.to_owned(), json!(c.paths)))
        .collect();
    Value::Object(columns)
}

/// Description of the whole message (the schema's).
const DESCRIPTION: &str = "One simulation tick of quadctl: plant state, measured state, \
    reference, command and controller diagnostics. Equation numbers refer to 'Inverse Optimal \
    Design for Position Control of a Quadrotor'. A null number is a non-finite value.";

/// The message's top-level members, in the order they appear, with the description of those
/// that group columns and parts (a part's own description replaces its group's).
const GROUPS: &[(&str, &str)] = &[
    ("state", "True plant state"),
    ("measured", "State seen by the controller"),
    ("reference", "Reference at t, (8)-(9)"),
    (
        "tracking_error",
        "True position minus reference position [m]",
    ),
    (
        "command",
        "Command applied during the tick: the law's wrench and the mixer's rotor speeds (52)",
    ),
    (
        "diagnostics",
        "Controller diagnostics (quadctl_core::Diagnostics)",
    ),
];

/// One tick as the message is written from it: the trace's [`Sample`] and what [`EXTRAS`] read.
#[derive(Debug, Clone, Copy)]
pub(super) struct TelemetryMsg {
    sample: Sample,
    state: State<f64>,
    measured: State<f64>,
    reference: Reference<f64>,
    command: Command<f64>,
}

impl TelemetryMsg {
    /// The message of one tick.
    pub(super) fn new(rec: &TickRecord<'_>) -> Self {
        Self {
            sample: Sample::new(
                rec.t,
                rec.state,
                rec.reference,
                rec.command,
                rec.rotor_speed,
            ),
            state: *rec.state,
            measured: *rec.measured,
            reference: *rec.reference,
            command: *rec.command,
        }
    }
}

/// A part of the message that is not a trace column: a value of a type that serde writes and
/// schemars describes, at a dotted path.
struct Extra {
    /// Dotted path, e.g. `"reference.acceleration"`.
    path: &'static str,
    /// The field's description (its unit and the paper's equation).
    description: &'static str,
    /// The value's JSON Schema.
    schema: fn(&mut SchemaGenerator) -> Schema,
    /// Writes the value of a tick as JSON.
    write: fn(&TelemetryMsg, &mut Vec<u8>) -> serde_json::Result<()>,
}

/// The [`EXTRAS`] table from `doc "path": Type = |m| value of m;` lines.
macro_rules! extras {
    ($( #[doc = $doc:literal] $path:literal: $ty:ty = |$m:ident| $value:expr; )*) => {
        /// Every part of `/telemetry` that is not a trace column, in message order.
        const EXTRAS: &[Extra] = &[$(Extra {
            path: $path,
            description: $doc.trim_ascii(),
            schema: |generator| generator.subschema_for::<$ty>(),
            write: |$m, out| {
                let value: $ty = $value;
                serde_json::to_writer(out, &value)
            },
        }),*];
    };
}

extras! {
    /// State seen by the controller (after any measurement noise or delay)
    "measured": StateMsg = |m| (&m.measured).into();
    /// Reference acceleration [m/s^2]
    "reference.acceleration": Xyz = |m| (&m.reference.acceleration).into();
    /// Reference yaw psi_d [rad]
    "reference.yaw": f64 = |m| m.reference.yaw;
    /// True position minus reference position [m]
    "tracking_error": TrackingErrorMsg = |m| {
        let e = m.state.position - m.reference.position;
        TrackingErrorMsg { x: e.x, y: e.y, z: e.z, norm: e.norm() }
    };
    /// Commanded Omega_i^2 from the mixer (52) [rad^2/s^2]
    "command.rotor_speed_sq": Rotors = |m| (&m.command.rotor_speed_sq).into();
    /// Thrust u1 of the position law (21) [N]
    "diagnostics.thrust": f64 = |m| m.command.diagnostics.position.thrust;
    /// Reference roll phi_d (44) [rad]
    "diagnostics.roll_ref": f64 = |m| m.command.diagnostics.position.roll_ref;
    /// Reference pitch theta_d (43) [rad]
    "diagnostics.pitch_ref": f64 = |m| m.command.diagnostics.position.pitch_ref;
    /// Attitude error, yaw wrapped to (-pi, pi] [rad]
    "diagnostics.attitude_error": Rpy = |m| (&m.command.diagnostics.attitude_error).into();
    /// Wrench the rotors produce after rotor limits
    "diagnostics.achieved": WrenchMsg = |m| (&m.command.diagnostics.achieved).into();
    /// Commanded minus achieved wrench
    "diagnostics.residual": WrenchMsg = |m| (&m.command.diagnostics.residual).into();
    /// The bits of flags by name
    "diagnostics.flag": FlagBits = |m| FlagBits(m.command.diagnostics.flags);
    /// Guards that acted in the position law (bit set)
    "diagnostics.position_flags": u32 = |m| m.command.diagnostics.position.flags.0;
}

/// A leaf of the message: component `component` of trace column `column` ([`COLUMNS`] index),
/// or the part [`EXTRAS`]`[i]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Leaf {
    Column { column: usize, component: usize },
    Extra(usize),
}

/// The message's tree: an object of named members, or a leaf; each with its description.
#[derive(Debug, Clone, PartialEq)]
enum Node {
    Object {
        description: Option<String>,
        members: Vec<(&'static str, Node)>,
    },
    Leaf {
        description: String,
        leaf: Leaf,
    },
}

/// The merged tree of the columns and [`EXTRAS`], built once.
#[derive(Debug)]
pub(super) struct Layout(Node);

/// The one [`Layout`] (a column at the place of another, or inside a leaf, panics here: a bug
/// of the two lists, which every test that writes a log catches).
static LAYOUT: LazyLock<Layout> = LazyLock::new(Layout::build);

impl Node {
    fn object(description: Option<String>) -> Self {
        Self::Object {
            description,
            members: Vec::new(),
        }
    }

    /// The member `name` of this object, made (an empty object) if missing.
    fn member(&mut self, name: &'static str, at: &str) -> &mut Node {
        let Self::Object { members, .. } = self else {
            panic!("/telemetry: {at} is inside a leaf");
        };
        let i = match members.iter().position(|(n, _)| *n == name) {
            Some(i) => i,
            None => {
                members.push((name, Self::object(None)));
                members.len() - 1
            }
        };
        &mut members[i].1
    }

    /// Puts `leaf` at the dotted `path`; the object that holds it gets `parent` as its
    /// description if it has none yet.
    fn insert(
        &mut self,
        path: &'static str,
        leaf: Leaf,
        description: String,
        parent: Option<&str>,
    ) {
        let (dir, name) = path
            .rsplit_once('.')
            .map_or((None, path), |(d, n)| (Some(d), n));
        let mut node = self;
        for key in dir.into_iter().flat_map(|d| d.split('.')) {
            node = node.member(key, path);
        }
        if let (
            Self::Object {
                description: d @ None,
                ..
            },
            Some(p),
        ) = (&mut *node, parent)
        {
            *d = Some(p.to_owned());
        }
        let slot = node.member(name, path);
        // A leaf may take the place of a group still empty (its description is the leaf's).
        let empty = matches!(slot, Self::Object { members, .. } if members.is_empty());
        assert!(empty, "/telemetry: two values at {path}");
        *slot = Self::Leaf { description, leaf };
    }
}

impl Layout {
    fn build() -> Self {
        let mut root = Node::object(Some(DESCRIPTION.to_owned()));
        for (name, description) in GROUPS {
            *root.member(name, name) = Node::object(Some((*description).to_owned()));
        }
        for (column, c) in COLUMNS.iter().enumerate() {
            let scalar = c.telemetry.len() == 1;
            for (component, path) in c.telemetry.iter().enumerate() {
                let leaf = Leaf::Column { column, component };
                let name = path.rsplit('.').next().unwrap_or(path);
                let description = match scalar {
                    true => c.description.to_owned(),
                    false => format!("{name} of: {}", c.description),
                };
                let parent = (!scalar).then_some(c.description);
                root.insert(path, leaf, description, parent);
            }
        }
        for (i, e) in EXTRAS.iter().enumerate() {
            root.insert(e.path, Leaf::Extra(i), e.description.to_owned(), None);
        }
        Self(root)
    }

    /// The message's JSON Schema (draft 07, every subschema inlined: Foxglove resolves no
    /// `$ref`).
    fn schema(&self) -> Value {
        let settings = SchemaSettings::draft07().with(|s| s.inline_subschemas = true);
        let mut generator = settings.into_generator();
        let mut schema = node_schema(&self.0, &mut generator);
        if let Value::Object(o) = &mut schema {
            o.insert(
                "$schema".into(),
                json!("http://json-schema.org/draft-07/schema#"),
            );
            o.insert("title".into(), json!(TELEMETRY_SCHEMA_NAME));
        }
        schema
    }
}

/// The JSON Schema of `node`: a strict object, a number (or an unsigned integer for flag
/// bits), or an extra's own schema with its description.
fn node_schema(node: &Node, generator: &mut SchemaGenerator) -> Value {
    let mut schema = match node {
        Node::Object { members, .. } => {
            let properties: Map<String, Value> = members
                .iter()
                .map(|(name, m)| ((*name).to_owned(), node_schema(m, generator)))
                .collect();
            let required: Vec<&str> = members.iter().map(|(name, _)| *name).collect();
            json!({
                "type": "object",
                "properties": properties,
                "required": required,
                "additionalProperties": false,
            })
        }
        Node::Leaf { leaf, .. } => match *leaf {
            Leaf::Column { column, .. } => match (COLUMNS[column].data)(&Trace::default()) {
                ColumnData::Float { .. } => json!({"type": "number", "format": "double"}),
                ColumnData::Flags(_) => {
                    json!({"type": "integer", "format": "uint32", "minimum": 0})
                }
            },
            Leaf::Extra(i) => (EXTRAS[i].schema)(generator).to_value(),
        },
    };
    let description = match node {
        Node::Object { description, .. } => description.as_deref(),
        Node::Leaf { description, .. } => Some(description.as_str()),
    };
    if let (Value::Object(o), Some(d)) = (&mut schema, description) {
        o.insert("description".into(), json!(d));
    }
    schema
}

thread_local! {
    /// The JSON of the message being encoded (kept between messages, so no allocation per tick).
    static SCRATCH: std::cell::RefCell<Vec<u8>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// Writes `node` of `msg` as JSON to `out`.
fn write_node(node: &Node, msg: &TelemetryMsg, out: &mut Vec<u8>) -> serde_json::Result<()> {
    let io = serde_json::Error::io;
    match node {
        Node::Object { members, .. } => {
            out.write_all(b"{").map_err(io)?;
            for (i, (name, member)) in members.iter().enumerate() {
                if i > 0 {
                    out.write_all(b",").map_err(io)?;
                }
                serde_json::to_writer(&mut *out, name)?;
                out.write_all(b":").map_err(io)?;
                write_node(member, msg, out)?;
            }
            out.write_all(b"}").map_err(io)
        }
        Node::Leaf { leaf, .. } => match *leaf {
            Leaf::Column { column, component } => match (COLUMNS[column].sample)(&msg.sample) {
                ColumnData::Float { values, .. } => serde_json::to_writer(out, &values[component]),
                ColumnData::Flags(bits) => serde_json::to_writer(out, &bits[0]),
            },
            Leaf::Extra(i) => (EXTRAS[i].write)(msg, out),
        },
    }
}

/// `quadctl.Telemetry` as a JSON channel: the schema of [`LAYOUT`], each message written by
/// walking it.
impl Encode for TelemetryMsg {
    type Error = serde_json::Error;

    fn get_schema() -> Option<foxglove::Schema> {
        let data = serde_json::to_vec(&LAYOUT.schema()).expect("a JSON value serializes");
        Some(foxglove::Schema::new(
            TELEMETRY_SCHEMA_NAME,
            "jsonschema",
            Cow::Owned(data),
        ))
    }

    fn get_message_encoding() -> String {
        "json".to_owned()
    }

    /// Writes into a reused per-thread buffer (every write a plain `Vec` append) and hands the
    /// bytes on in one copy.
    fn encode(&self, buf: &mut impl BufMut) -> Result<(), Self::Error> {
        SCRATCH.with_borrow_mut(|json| {
            json.clear();
            write_node(&LAYOUT.0, self, json)?;
            buf.put_slice(json);
            Ok(())
        })
    }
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
