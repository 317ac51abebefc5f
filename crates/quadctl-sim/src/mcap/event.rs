//! `/events` (`quadctl.Event`): one message per timed event ([`crate::events`]) as the simulator
//! applied it, with the plant after it. Events are rare, so a `String` per message is fine.

use super::parts::Xyz;
use crate::events::{AppliedEvent, EventKind};
use schemars::JsonSchema;
use serde::Serialize;

/// `quadctl.Event`: a timed plant change (quadctl_sim::events::AppliedEvent) and the plant after
/// it.
#[derive(Debug, Clone, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(title = "quadctl.Event")]
pub(super) struct EventMsg {
    /// Time of the control tick at which it acted [s]
    t: f64,
    /// Index k of that control tick
    tick: u64,
    /// Configured time of the event [s]
    scheduled_t: f64,
    /// mass_step, thrust_factor_step, external_force or wind_step
    kind: &'static str,
    /// The event in words, with its values
    description: String,
    /// Plant mass / mass at t = 0 after it
    mass_scale: f64,
    /// Plant inertia / inertia at t = 0 after it
    inertia_scale: f64,
    /// Rotor thrust factor / thrust factor at t = 0 after it
    thrust_scale: f64,
    /// External force, earth frame, after it [N]
    external_force: Xyz,
    /// Mean wind, earth frame, after it [m/s]
    wind_mean: Xyz,
}

impl EventMsg {
    /// The message of `e`.
    pub(super) fn new(e: &AppliedEvent) -> Self {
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
            external_force: fx.external_force.into(),
            wind_mean: fx.wind_mean.into(),
        }
    }
}
