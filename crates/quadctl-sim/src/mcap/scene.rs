//! `/reference_path` and `/vehicle`: `foxglove.SceneUpdate`s written once at `begin` (so
//! allocation is fine here), each one entity at time 0 that never expires.

use super::log_time::timestamp;
use super::{FRAME_BODY, FRAME_WORLD};
use crate::sink::RunInfo;
use foxglove::messages::{
    ArrowPrimitive, Color, CubePrimitive, CylinderPrimitive, Duration, KeyValuePair, LinePrimitive,
    Point3, Pose, Quaternion, SceneEntity, SceneUpdate, Vector3, line_primitive,
};
use quadctl_core::Airframe;

/// Line thickness of the reference path [screen pixels].
const PATH_THICKNESS_PX: f64 = 2.0;
/// Rotor disc diameter / the longest arm (visual only).
const DISC_PER_SPAN: f64 = 0.6;
/// Cross-section of an arm (width, height) [m].
const ARM_SECTION: (f64, f64) = (0.02, 0.015);
/// Size of the centre body (x, y, z) [m].
const BODY_SIZE: [f64; 3] = [0.08, 0.08, 0.04];
/// Height of the rotor discs above the arms [m] and their thickness [m].
const DISC_HEIGHT: f64 = 0.02;
const DISC_THICKNESS: f64 = 0.005;

fn vector3([x, y, z]: [f64; 3]) -> Vector3 {
    Vector3 { x, y, z }
}

/// `foxglove.Pose` at `position`, turned by `yaw` about z [rad].
fn pose(position: [f64; 3], yaw: f64) -> Option<Pose> {
    let (s, c) = (0.5 * yaw).sin_cos();
    Some(Pose {
        position: Some(vector3(position)),
        orientation: Some(Quaternion {
            x: 0.0,
            y: 0.0,
            z: s,
            w: c,
        }),
    })
}

fn color(r: f64, g: f64, b: f64, a: f64) -> Option<Color> {
    Some(Color { r, g, b, a })
}

/// A scene update of one entity in `frame_id`, stamped 0, that never expires (lifetime 0).
fn one_entity(frame_id: &str, id: &str, frame_locked: bool, fill: SceneEntity) -> SceneUpdate {
    let entity = SceneEntity {
        timestamp: Some(timestamp(0)),
        frame_id: frame_id.to_owned(),
        id: id.to_owned(),
        lifetime: Some(Duration::default()),
        frame_locked,
        ..fill
    };
    SceneUpdate {
        deletions: Vec::new(),
        entities: vec![entity],
    }
}

/// `/reference_path`: the path as one `LINE_STRIP` in `world`, with the run's scenario,
/// controller and model as the entity's metadata.
pub(super) fn reference_path_scene(info: &RunInfo<'_>) -> SceneUpdate {
    let line = LinePrimitive {
        r#type: line_primitive::Type::LineStrip as i32,
        pose: pose([0.0; 3], 0.0),
        thickness: PATH_THICKNESS_PX,
        scale_invariant: true,
        points: info
            .reference_path
            .iter()
            .map(|p| Point3 {
                x: p.x,
                y: p.y,
                z: p.z,
            })
            .collect(),
        color: color(0.2, 0.8, 0.3, 1.0),
        colors: Vec::new(),
        indices: Vec::new(),
    };
    let metadata = [
        ("scenario", info.scenario),
        ("controller", info.controller),
        ("model", info.model),
    ]
    .map(|(key, value)| KeyValuePair {
        key: key.to_owned(),
        value: value.to_owned(),
    });
    let fill = SceneEntity {
        lines: vec![line],
        metadata: metadata.into(),
        ..SceneEntity::default()
    };
    one_entity(FRAME_WORLD, "reference_path", false, fill)
}

/// `/vehicle`: the simulated airframe (one arm from the centre to each rotor, `+` or `x` or
/// any layout) with rotor discs and a heading arrow along body +x, locked to the `body` frame
/// so that it moves with `/tf`.
pub(super) fn vehicle_scene(airframe: &Airframe<f64>) -> SceneUpdate {
    let span = airframe.span();
    let rotors = || airframe.rotors.iter().map(|r| (r.position.x, r.position.y));
    // Each arm is a thin box along its own x, turned by the rotor's bearing about z.
    let mut cubes: Vec<CubePrimitive> = rotors()
        .map(|(x, y)| CubePrimitive {
            pose: pose([0.5 * x, 0.5 * y, 0.0], y.atan2(x)),
            size: Some(vector3([x.hypot(y), ARM_SECTION.0, ARM_SECTION.1])),
            color: color(0.25, 0.25, 0.3, 1.0),
        })
        .collect();
    cubes.push(CubePrimitive {
        pose: pose([0.0; 3], 0.0),
        size: Some(vector3(BODY_SIZE)),
        color: color(0.1, 0.1, 0.1, 1.0),
    });
    let disc = DISC_PER_SPAN * span;
    let cylinders = rotors()
        .map(|(x, y)| CylinderPrimitive {
            pose: pose([x, y, DISC_HEIGHT], 0.0),
            size: Some(vector3([disc, disc, DISC_THICKNESS])),
            bottom_scale: 1.0,
            top_scale: 1.0,
            color: color(0.3, 0.6, 1.0, 0.5),
        })
        .collect();
    let arrows = vec![ArrowPrimitive {
        pose: pose([0.0; 3], 0.0),
        shaft_length: span,
        shaft_diameter: 0.015,
        head_length: 0.06,
        head_diameter: 0.04,
        color: color(1.0, 0.3, 0.2, 1.0),
    }];
    let fill = SceneEntity {
        cubes,
        cylinders,
        arrows,
        ..SceneEntity::default()
    };
    one_entity(FRAME_BODY, "vehicle", true, fill)
}
