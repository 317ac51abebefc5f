//! A run's initial state, events and vehicle reach its MCAP file: the metadata record holds the
//! initial state, the first `/telemetry` message is that state, `/events` has one message per
//! event, and `/vehicle` (a protobuf `foxglove.SceneUpdate`) draws the simulated airframe (an `x`
//! frame here, not the paper's `+`).

use foxglove::Decode;
use foxglove::messages::SceneUpdate;
use mcap::MessageStream;
use mcap::read::Summary;
use nalgebra::Vector3;
use quadctl_core::{LawKind, State, Vehicle};
use quadctl_sim::McapSink;
use quadctl_sim::mcap::{METADATA_NAME, TOPIC_EVENTS, TOPIC_TELEMETRY, TOPIC_VEHICLE};
use quadctl_sim::{Event, Events, Scenario, SimConfig, simulate};
use serde_json::Value;

#[test]
fn initial_state_events_and_vehicle_are_in_the_file() {
    let vehicle = Vehicle::x500();
    let mut config = SimConfig {
        duration: 2.0,
        ..SimConfig::for_vehicle(Scenario::Step, LawKind::InverseOptimal, &vehicle).unwrap()
    };
    let start = State {
        velocity: Vector3::new(0.25, 0.0, -0.5),
        attitude: Vector3::new(0.125, 0.0, 1.0),
        ..State::at_rest(Vector3::new(0.5, -1.0, 2.0))
    };
    config.initial_state = Some(start);
    config.events = Events::new(&[
        Event::mass_step(0.5, 1.2),
        Event::external_force(1.0, [1.0, 0.0, 0.0]),
    ])
    .unwrap();
    let mut sink = McapSink::new(std::io::Cursor::new(Vec::new())).unwrap();
    let run = simulate(&config, &mut sink).unwrap();
    assert_eq!(run.trace.position[0], [0.5, -1.0, 2.0]);
    assert_eq!(run.trace.velocity[0], [0.25, 0.0, -0.5]);
    let bytes = sink.into_inner().unwrap().into_inner();

    let summary = Summary::read(&bytes).unwrap().unwrap();
    let meta = mcap::read::metadata(&bytes, &summary.metadata_indexes[0]).unwrap();
    assert_eq!(meta.name, METADATA_NAME);
    let initial: Value = serde_json::from_str(&meta.metadata["initial_state"]).unwrap();
    assert_eq!(initial["position"]["x"], 0.5);
    assert_eq!(initial["position"]["z"], 2.0);
    assert_eq!(initial["velocity"]["z"], -0.5);
    assert_eq!(initial["attitude"]["roll"], 0.125);
    assert_eq!(initial["attitude"]["yaw"], 1.0);
    assert_eq!(meta.metadata["mass"], vehicle.mass.to_string());

    let mut telemetry = Vec::new();
    let mut events = Vec::new();
    let mut scene = None;
    for m in MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let json = || serde_json::from_slice::<Value>(&m.data).unwrap();
        match m.channel.topic.as_str() {
            TOPIC_TELEMETRY => telemetry.push(json()),
            TOPIC_EVENTS => events.push(json()),
            TOPIC_VEHICLE => scene = SceneUpdate::decode(&m.data[..]).ok(),
            _ => {}
        }
    }
    assert_eq!(telemetry.len(), run.trace.len());
    assert_eq!(telemetry[0]["state"]["position"], initial["position"]);
    assert_eq!(telemetry[0]["state"]["velocity"], initial["velocity"]);
    assert_eq!(events.len(), 2);
    // The x frame's rotors sit on the diagonals: every rotor disc is off both body axes.
    let entity = &scene.expect("a /vehicle scene that decodes").entities[0];
    let discs = &entity.cylinders;
    assert_eq!(discs.len(), 4);
    for (disc, rotor) in discs.iter().zip(&vehicle.airframe.rotors) {
        let p = disc.pose.and_then(|p| p.position).unwrap_or_default();
        assert_eq!(p.x, rotor.position.x);
        assert_eq!(p.y, rotor.position.y);
        assert!(rotor.position.x.abs() > 0.1 && rotor.position.y.abs() > 0.1);
    }
}
