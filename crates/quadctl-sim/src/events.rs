//! Timed events that change the plant mid-flight: a mass step (payload picked up or dropped), a
//! thrust-factor step (battery sag), a constant external force in the earth frame (payload pull,
//! steady push) and a wind change. The controller is not told: it keeps its design model.
//!
//! # When an event acts
//!
//! The simulator applies an event at the first control tick `t_k = k T_c` at or after its time
//! `t` (a `t` within a relative [`MULTIPLE_TOL`] of a tick counts as that tick), before the tick
//! is measured and recorded, so the plant integrated over `[t_k, t_k+1)` is the changed one.
//! Events of the same tick act in time order, then in list order. The state (position, velocity,
//! attitude, rates, rotor speeds) is continuous across an event.
//!
//! # What an event does
//!
//! ```text
//! mass step(t, f)            m <- f m                      (inertia I <- f I when scale_inertia)
//! thrust-factor step(t, f)   b <- f b                      (drag factor d unchanged)
//! external force(t, F)       F_ext <- F  [N, earth frame]  (replaces the previous force)
//! wind step(t, w)            mean wind <- w  [m/s]         (gusts continue; acts through drag)
//! ```
//!
//! Factors compound (two mass steps `1.2` then `1 / 1.2` give back the start mass); the force
//! and the wind are set, not added. With `scale_inertia` false (the default) the payload is a
//! point mass at the centre of mass, which adds no inertia about it; with it true the added
//! mass is distributed like the airframe's.
//!
//! The rigid body's rotors produce `b Omega^2`, so a thrust-factor step scales the collective
//! thrust and the roll and pitch torques `l b (W_i - W_j)` of (52) by `f` and leaves the yaw
//! torque `d (...)` alone. The paper model has no rotors and applies the commanded wrench; under
//! a thrust-factor step it applies the commanded `u1`, `u2`, `u3` times `f` and `u4` as is, the
//! same scaling.
//!
//! # How the plant changes
//!
//! A run with events drives [`EventedPlant`]: the plant model rebuilt from the changed
//! parameters ([`EventEffects::plant_params`]: mass, inertia, thrust factor `b`) at each event,
//! plus what a parameter cannot say: the external force `F / m` added to the acceleration and
//! the commanded wrench scaled as above (only the paper model reads it; the rigid body's rotors
//! use the scaled `b`). A run without events drives the bare model, so its hot path is the same
//! code as before events existed.
//!
//! # Steady-state effect at hover (no integral action)
//!
//! With the inverse optimal law (21) and its gains `k_z = B_z0^T P_z / gamma_z`,
//! `k_p = B_p0^T P_p / gamma_p`, a constant extra vertical acceleration demand settles where `v1`
//! supplies it, which leaves the position error
//!
//! ```text
//! mass step f:          e_z = -g (f - 1) / k_ez        (-1.70 m per unit of f - 1, paper design)
//! thrust-factor step f: e_z = -g (1/f - 1) / k_ez
//! vertical force F_z:   e_z = F_z / (m k_ez)
//! horizontal force F_x: e_x = F_x / (m k_ex)           (the same for drag: F_x = c_x w_x)
//! ```
//!
//! where `k_ez` and `k_ex` are the gains on the position errors `z - z_d` and `x - x_d`
//! (`k_z[1]` and `k_p[(0, 2)]` in the `[int e, e, de]` layout of `quadctl_core::Gains`):
//! `1 / sqrt(gamma_z) = 5.77 s^-2` and `1 / sqrt(gamma_p) = 31.6 s^-2` for the paper design
//! (`Q = I`). The tests in this crate assert these. With integral action (`quadctl_core::Design`'s
//! `integral`) the errors return to zero instead.

use crate::config::{MULTIPLE_TOL, SimConfig};
use crate::error::{Quantity, SimError, component_names};
use crate::integrator::Dynamics;
use crate::paper_model::PaperState;
use crate::plant::{Plant, PlantInput, PlantParams};
use crate::rigid_body::RigidState;
use nalgebra::{Vector3, Vector4};
use quadctl_core::State;

/// Largest number of events of one run.
pub const MAX_EVENTS: usize = 8;
/// Range of a mass-step factor (new mass / mass before).
pub const MASS_FACTOR_RANGE: [f64; 2] = [0.1, 10.0];
/// Range of a thrust-factor step's factor (new thrust factor / thrust factor before).
pub const THRUST_FACTOR_RANGE: [f64; 2] = [0.1, 2.0];
/// Largest magnitude of each component of an external force [N].
pub const MAX_EXTERNAL_FORCE: f64 = 100.0;
/// Largest magnitude of each component of a wind step's mean wind [m/s] (as
/// [`crate::Wind::mean`]).
pub const MAX_WIND: f64 = 50.0;

/// What an event changes. See the [module documentation](self).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EventKind {
    /// The plant's mass is multiplied by `factor`, finite, in [`MASS_FACTOR_RANGE`]; its
    /// inertia too when `scale_inertia`.
    MassStep {
        /// New mass / mass before.
        factor: f64,
        /// Scale the inertia by the same factor (distributed payload) or not (point payload at
        /// the centre of mass, the default).
        scale_inertia: bool,
    },
    /// The rotors' thrust factor `b` is multiplied by `factor`, finite, in
    /// [`THRUST_FACTOR_RANGE`] (battery sag: `factor < 1`).
    ThrustFactorStep {
        /// New thrust factor / thrust factor before.
        factor: f64,
    },
    /// A constant force `force` [N] in the earth frame (z up) acts on the centre of mass from
    /// now on, replacing any earlier one; each component finite, `|.| <= MAX_EXTERNAL_FORCE`.
    ExternalForce {
        /// `(Fx, Fy, Fz)` [N].
        force: [f64; 3],
    },
    /// The mean wind becomes `mean` [m/s] (earth frame); each component finite, `|.| <=
    /// MAX_WIND`. Acts through the drag, so the run needs some drag.
    WindStep {
        /// New mean wind `(wx, wy, wz)` [m/s].
        mean: [f64; 3],
    },
}

impl EventKind {
    /// The short name: `"mass_step"`, `"thrust_factor_step"`, `"external_force"` or
    /// `"wind_step"`.
    pub const fn name(&self) -> &'static str {
        match self {
            Self::MassStep { .. } => "mass_step",
            Self::ThrustFactorStep { .. } => "thrust_factor_step",
            Self::ExternalForce { .. } => "external_force",
            Self::WindStep { .. } => "wind_step",
        }
    }
}

/// An event kind's own values by field name (besides the time), each `None` where the kind has
/// no such field: how an API that takes them one by one spells them (the Python
/// `Event(kind, t, factor=, force=, mean=, scale_inertia=)`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EventFields {
    /// The factor of a mass or thrust-factor step.
    pub factor: Option<f64>,
    /// The force of an external-force event [N].
    pub force: Option<[f64; 3]>,
    /// The mean wind of a wind step [m/s].
    pub mean: Option<[f64; 3]>,
    /// Whether a mass step scales the inertia (optional, default false).
    pub scale_inertia: Option<bool>,
}

/// Why the fields given by name do not make an event of a kind ([`EventKind::from_fields`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum EventFieldError {
    /// The kind's name is none of [`EventKind::NAMES`].
    #[error(
        "kind: unknown event kind; valid: mass_step, thrust_factor_step, external_force, wind_step"
    )]
    UnknownKind,
    /// A field the kind does not have was given.
    #[error("{field}: not a field of a {kind} event (its fields: {fields})")]
    NotAField {
        /// The field given.
        field: &'static str,
        /// The kind's name.
        kind: &'static str,
        /// The kind's fields, comma-separated.
        fields: &'static str,
    },
    /// A field the kind needs was not given.
    #[error("{field}: required for a {kind} event")]
    Required {
        /// The field missing.
        field: &'static str,
        /// The kind's name.
        kind: &'static str,
    },
}

impl EventKind {
    /// Every kind's name ([`EventKind::name`]), in declaration order.
    pub const NAMES: [&'static str; 4] = [
        "mass_step",
        "thrust_factor_step",
        "external_force",
        "wind_step",
    ];

    /// The kind's own values by field name.
    pub const fn fields(&self) -> EventFields {
        let none = EventFields {
            factor: None,
            force: None,
            mean: None,
            scale_inertia: None,
        };
        match *self {
            Self::MassStep {
                factor,
                scale_inertia,
            } => EventFields {
                factor: Some(factor),
                scale_inertia: Some(scale_inertia),
                ..none
            },
            Self::ThrustFactorStep { factor } => EventFields {
                factor: Some(factor),
                ..none
            },
            Self::ExternalForce { force } => EventFields {
                force: Some(force),
                ..none
            },
            Self::WindStep { mean } => EventFields {
                mean: Some(mean),
                ..none
            },
        }
    }

    /// The kind named `kind` (one of [`EventKind::NAMES`]) from its fields: a field of another
    /// kind is [`EventFieldError::NotAField`] (fields checked in the order of [`EventFields`]),
    /// a missing one [`EventFieldError::Required`]. The values are not checked here
    /// ([`Event::validate`] does).
    pub fn from_fields(kind: &str, f: EventFields) -> Result<Self, EventFieldError> {
        let (kind, own) = match kind {
            "mass_step" => ("mass_step", "factor, scale_inertia"),
            "thrust_factor_step" => ("thrust_factor_step", "factor"),
            "external_force" => ("external_force", "force"),
            "wind_step" => ("wind_step", "mean"),
            _ => return Err(EventFieldError::UnknownKind),
        };
        let given = [
            ("factor", f.factor.is_some()),
            ("force", f.force.is_some()),
            ("mean", f.mean.is_some()),
            ("scale_inertia", f.scale_inertia.is_some()),
        ];
        let foreign = |(name, given): &(&str, bool)| *given && !own.split(", ").any(|o| o == *name);
        if let Some((field, _)) = given.into_iter().find(foreign) {
            let fields = own;
            return Err(EventFieldError::NotAField {
                field,
                kind,
                fields,
            });
        }
        let required = |field| EventFieldError::Required { field, kind };
        Ok(match kind {
            "mass_step" => Self::MassStep {
                factor: f.factor.ok_or(required("factor"))?,
                scale_inertia: f.scale_inertia.unwrap_or(false),
            },
            "thrust_factor_step" => Self::ThrustFactorStep {
                factor: f.factor.ok_or(required("factor"))?,
            },
            "external_force" => Self::ExternalForce {
                force: f.force.ok_or(required("force"))?,
            },
            _ => Self::WindStep {
                mean: f.mean.ok_or(required("mean"))?,
            },
        })
    }
}

/// One timed event: what happens ([`EventKind`]) and when.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Event {
    /// Time [s], finite, in `[0, duration]`; applied at the first control tick at or after it.
    pub t: f64,
    /// What happens.
    pub kind: EventKind,
}

impl Event {
    /// At `t` [s] the mass is multiplied by `factor` (inertia unchanged: a point payload).
    pub const fn mass_step(t: f64, factor: f64) -> Self {
        Self {
            t,
            kind: EventKind::MassStep {
                factor,
                scale_inertia: false,
            },
        }
    }

    /// At `t` [s] the thrust factor `b` is multiplied by `factor`.
    pub const fn thrust_factor_step(t: f64, factor: f64) -> Self {
        Self {
            t,
            kind: EventKind::ThrustFactorStep { factor },
        }
    }

    /// From `t` [s] on, the earth-frame force `force` [N] acts.
    pub const fn external_force(t: f64, force: [f64; 3]) -> Self {
        Self {
            t,
            kind: EventKind::ExternalForce { force },
        }
    }

    /// At `t` [s] the mean wind becomes `mean` [m/s].
    pub const fn wind_step(t: f64, mean: [f64; 3]) -> Self {
        Self {
            t,
            kind: EventKind::WindStep { mean },
        }
    }

    /// Checks the event's own values (finite time >= 0, the kind's range); errors name
    /// `event.t`, `event.factor`, `event.force[i]` or `event.mean[i]`. [`Events::validate`]
    /// also checks the time against the duration, with the event's index in the names.
    pub fn validate(&self) -> Result<(), SimError> {
        self.check(&SINGLE, f64::MAX)
    }

    /// The check [`Events::validate`] makes of its event `index` (`< MAX_EVENTS`; errors name
    /// `events[index].t`, ...): the values, the time in `[0, duration]` [s], and some `drag`
    /// [N s/m] for a wind step.
    pub fn validate_at(
        &self,
        index: usize,
        duration: f64,
        drag: &[f64; 3],
    ) -> Result<(), SimError> {
        self.check(INDEXED.get(index).unwrap_or(&SINGLE), duration)?;
        if matches!(self.kind, EventKind::WindStep { .. }) && *drag == [0.0; 3] {
            return Err(SimError::InvalidConfig {
                field: "options.drag",
                value: 0.0,
                valid: "> 0 on some axis when an event is a wind step (wind acts only through drag)",
            });
        }
        Ok(())
    }

    fn check(&self, names: &Names, duration: f64) -> Result<(), SimError> {
        SimError::check(names.t, self.t, 0.0, duration, names.t_valid)?;
        match self.kind {
            EventKind::MassStep { factor, .. } => SimError::check(
                names.factor,
                factor,
                MASS_FACTOR_RANGE[0],
                MASS_FACTOR_RANGE[1],
                "finite, in [0.1, 10] (new mass / mass before)",
            ),
            EventKind::ThrustFactorStep { factor } => SimError::check(
                names.factor,
                factor,
                THRUST_FACTOR_RANGE[0],
                THRUST_FACTOR_RANGE[1],
                "finite, in [0.1, 2] (new thrust factor / thrust factor before)",
            ),
            EventKind::ExternalForce { force } => {
                for (name, &f) in names.force.iter().zip(&force) {
                    let m = MAX_EXTERNAL_FORCE;
                    SimError::check(name, f, -m, m, "finite, in [-100, 100] [N]")?;
                }
                Ok(())
            }
            EventKind::WindStep { mean } => {
                for (name, &w) in names.mean.iter().zip(&mean) {
                    SimError::check(name, w, -MAX_WIND, MAX_WIND, "finite, in [-50, 50] [m/s]")?;
                }
                Ok(())
            }
        }
    }
}

/// Field names of one event in error messages.
struct Names {
    t: &'static str,
    t_valid: &'static str,
    factor: &'static str,
    force: [&'static str; 3],
    mean: [&'static str; 3],
}

/// Names of a lone event ([`Event::validate`]).
const SINGLE: Names = Names {
    t: "event.t",
    t_valid: "finite and >= 0 [s]",
    factor: "event.factor",
    force: component_names!("event.force"),
    mean: component_names!("event.mean"),
};

/// `Names` of `events[i]` for each literal index `i`.
macro_rules! indexed_names {
    ($($i:literal),*) => {
        [$(Names {
            t: concat!("events[", $i, "].t"),
            t_valid: "finite, in [0, duration] [s]",
            factor: concat!("events[", $i, "].factor"),
            force: [
                concat!("events[", $i, "].force[0]"),
                concat!("events[", $i, "].force[1]"),
                concat!("events[", $i, "].force[2]"),
            ],
            mean: [
                concat!("events[", $i, "].mean[0]"),
                concat!("events[", $i, "].mean[1]"),
                concat!("events[", $i, "].mean[2]"),
            ],
        }),*]
    };
}

/// Names of `events[0]` .. `events[7]` ([`Events::validate`]).
const INDEXED: [Names; MAX_EVENTS] = indexed_names!(0, 1, 2, 3, 4, 5, 6, 7);

/// Placeholder of the unused slots (never read: [`Events`] exposes only its first `len`).
const UNUSED: Event = Event::thrust_factor_step(0.0, 1.0);

/// Up to [`MAX_EVENTS`] events, in a fixed-capacity list so that [`SimConfig`] stays `Copy`.
/// Default: none.
#[derive(Debug, Clone, Copy)]
pub struct Events {
    items: [Event; MAX_EVENTS],
    len: usize,
}

impl Events {
    /// No events.
    pub const NONE: Self = Self {
        items: [UNUSED; MAX_EVENTS],
        len: 0,
    };

    /// The list `events`; an error naming `events` if there are more than [`MAX_EVENTS`]. The
    /// values are checked by [`Events::validate`] (the simulator calls it).
    pub fn new(events: &[Event]) -> Result<Self, SimError> {
        let mut out = Self::NONE;
        for e in events {
            out.push(*e)?;
        }
        Ok(out)
    }

    /// Appends `event`; an error naming `events` when the list is full.
    pub fn push(&mut self, event: Event) -> Result<(), SimError> {
        let slot = self
            .items
            .get_mut(self.len)
            .ok_or(SimError::InvalidConfig {
                field: "events",
                value: (MAX_EVENTS + 1) as f64,
                valid: "at most 8 events",
            })?;
        *slot = event;
        self.len += 1;
        Ok(())
    }

    /// The events, in the order given.
    pub fn as_slice(&self) -> &[Event] {
        &self.items[..self.len]
    }

    /// Number of events.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True if there is no event.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Checks every event (errors name `events[i].t`, `events[i].factor`, ...): times in
    /// `[0, duration]`, the kinds' ranges, and some drag when there is a wind step.
    pub fn validate(&self, duration: f64, drag: &[f64; 3]) -> Result<(), SimError> {
        for (i, e) in self.as_slice().iter().enumerate() {
            e.validate_at(i, duration, drag)?;
        }
        Ok(())
    }
}

impl Default for Events {
    fn default() -> Self {
        Self::NONE
    }
}

impl PartialEq for Events {
    fn eq(&self, other: &Self) -> bool {
        self.as_slice() == other.as_slice()
    }
}

/// The plant changes of the events applied so far, relative to the plant at `t = 0` (the
/// design's vehicle with [`crate::Mismatch`] applied).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EventEffects {
    /// Mass / mass at `t = 0`: the product of the mass-step factors.
    pub mass_scale: f64,
    /// Inertia / inertia at `t = 0`: the product of the factors of the mass steps that scale
    /// the inertia.
    pub inertia_scale: f64,
    /// Thrust factor / thrust factor at `t = 0`: the product of the thrust-factor steps.
    pub thrust_scale: f64,
    /// External force in the earth frame [N] (zero until an external-force event).
    pub external_force: [f64; 3],
    /// Mean wind [m/s] (the configuration's `options.wind.mean` until a wind step).
    pub wind_mean: [f64; 3],
}

impl EventEffects {
    /// No change yet, under the mean wind `wind_mean` [m/s].
    pub fn initial(wind_mean: [f64; 3]) -> Self {
        Self {
            mass_scale: 1.0,
            inertia_scale: 1.0,
            thrust_scale: 1.0,
            external_force: [0.0; 3],
            wind_mean,
        }
    }

    /// Adds the effect of `kind`.
    pub fn apply(&mut self, kind: &EventKind) {
        match *kind {
            EventKind::MassStep {
                factor,
                scale_inertia,
            } => {
                self.mass_scale *= factor;
                if scale_inertia {
                    self.inertia_scale *= factor;
                }
            }
            EventKind::ThrustFactorStep { factor } => self.thrust_scale *= factor,
            EventKind::ExternalForce { force } => self.external_force = force,
            EventKind::WindStep { mean } => self.wind_mean = mean,
        }
    }

    /// The plant parameters `initial` (those at `t = 0`) with these changes: mass, inertia and
    /// thrust factor `b` scaled. (The force and the wrench scale are [`EventedPlant`]'s, the
    /// wind is an input.)
    pub fn plant_params(&self, initial: &PlantParams) -> PlantParams {
        let mut p = *initial;
        p.vehicle.mass *= self.mass_scale;
        p.vehicle.inertia *= self.inertia_scale;
        p.vehicle.airframe.thrust_factor *= self.thrust_scale;
        p
    }
}

/// A state whose derivative has a velocity rate to which an extra acceleration can be added.
pub trait AddAcceleration {
    /// Adds `a` [m/s^2] (earth frame) to the velocity rate of this derivative.
    fn add_acceleration(&mut self, a: &Vector3<f64>);
}

impl AddAcceleration for PaperState {
    #[inline]
    fn add_acceleration(&mut self, a: &Vector3<f64>) {
        self.velocity += a;
    }
}

impl AddAcceleration for RigidState {
    #[inline]
    fn add_acceleration(&mut self, a: &Vector3<f64>) {
        self.velocity += a;
    }
}

/// A plant model `P` under the events applied so far (see the [module documentation](self)):
///
/// ```text
/// x' = f_P(x, u~) + (0, F / m, 0, ...)      u~ = u with (u1, u2, u3) scaled by s
/// ```
///
/// `F` the external force [N], `m` the current mass, `s` the thrust-factor scale. The model
/// itself is built from [`EventEffects::plant_params`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EventedPlant<P> {
    model: P,
    /// `F / m` [m/s^2].
    force_accel: Vector3<f64>,
    /// `s`.
    wrench_scale: f64,
}

impl<P: Plant> EventedPlant<P> {
    /// `model` (already built from `effects.plant_params(..)`) under `effects`.
    pub fn new(model: P, effects: &EventEffects) -> Self {
        let mass = model.params().vehicle.mass;
        Self {
            force_accel: Vector3::from(effects.external_force) / mass,
            wrench_scale: effects.thrust_scale,
            model,
        }
    }

    /// The plant model inside.
    pub fn model(&self) -> &P {
        &self.model
    }
}

impl<P> Dynamics for EventedPlant<P>
where
    P: Plant,
    P::State: AddAcceleration,
{
    type State = P::State;
    type Input = PlantInput;

    #[inline]
    fn derivative(&self, t: f64, x: &Self::State, u: &PlantInput) -> Self::State {
        let s = self.wrench_scale;
        let mut scaled = *u;
        scaled.wrench.thrust *= s;
        scaled.wrench.torque.x *= s;
        scaled.wrench.torque.y *= s;
        let mut rate = self.model.derivative(t, x, &scaled);
        rate.add_acceleration(&self.force_accel);
        rate
    }
}

impl<P> Plant for EventedPlant<P>
where
    P: Plant,
    P::State: AddAcceleration,
{
    const NAME: &'static str = P::NAME;

    fn params(&self) -> &PlantParams {
        self.model.params()
    }
    fn initial_state(&self, start: &State<f64>) -> Self::State {
        self.model.initial_state(start)
    }
    #[inline]
    fn observe(&self, x: &Self::State) -> State<f64> {
        self.model.observe(x)
    }
    #[inline]
    fn rotor_speed(&self, x: &Self::State, u: &PlantInput) -> Vector4<f64> {
        self.model.rotor_speed(x, u)
    }
    fn impose_attitude(&self, x: &mut Self::State, attitude: &Vector3<f64>) {
        self.model.impose_attitude(x, attitude);
    }
    #[inline]
    fn check_finite(&self, x: &Self::State) -> Result<(), Quantity> {
        self.model.check_finite(x)
    }
}

/// An event as the simulator applied it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AppliedEvent {
    /// Control tick `k` at which it was applied.
    pub tick: usize,
    /// Time of that tick `t_k = k T_c` [s] (at or after `event.t`).
    pub t: f64,
    /// The event as configured.
    pub event: Event,
    /// The plant changes of every event applied up to and including this one.
    pub effects: EventEffects,
}

/// The first control tick at or after `t` [s] for the control period `control_period` [s]: a
/// `t / T_c` within a relative [`MULTIPLE_TOL`] of an integer counts as that integer.
pub fn event_tick(t: f64, control_period: f64) -> usize {
    let r = t / control_period;
    let n = r.round();
    if (r - n).abs() <= MULTIPLE_TOL * n.max(1.0) {
        n as usize
    } else {
        r.ceil() as usize
    }
}

/// When and how `config`'s events act, in application order (see the
/// [module documentation](self)). `config` must have passed [`SimConfig::validate`].
pub fn schedule(config: &SimConfig) -> Vec<AppliedEvent> {
    let mut events = config.events.as_slice().to_vec();
    // Stable: events of equal time keep their list order.
    events.sort_by(|a, b| a.t.total_cmp(&b.t));
    let last = config.ticks();
    let mut effects = EventEffects::initial(config.options.wind.mean);
    events
        .into_iter()
        .map(|event| {
            effects.apply(&event.kind);
            let tick = event_tick(event.t, config.control_period).min(last);
            AppliedEvent {
                tick,
                t: tick as f64 * config.control_period,
                event,
                effects,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Scenario;
    use quadctl_core::LawKind;

    #[test]
    fn kinds_round_trip_through_their_fields() {
        let kinds = [
            EventKind::MassStep {
                factor: 1.2,
                scale_inertia: true,
            },
            EventKind::ThrustFactorStep { factor: 0.9 },
            EventKind::ExternalForce {
                force: [1.0, 2.0, 3.0],
            },
            EventKind::WindStep {
                mean: [0.5, 0.0, 0.0],
            },
        ];
        for (k, name) in kinds.iter().zip(EventKind::NAMES) {
            assert_eq!(k.name(), name);
            assert_eq!(EventKind::from_fields(name, k.fields()), Ok(*k));
        }
        let factor = EventFields {
            factor: Some(1.1),
            ..EventFields::default()
        };
        let e = EventKind::from_fields("mass_step", factor);
        assert_eq!(
            e,
            Ok(EventKind::MassStep {
                factor: 1.1,
                scale_inertia: false
            })
        );
        assert_eq!(
            EventKind::from_fields("gust", factor),
            Err(EventFieldError::UnknownKind)
        );
        let force = EventFields {
            force: Some([1.0; 3]),
            ..EventFields::default()
        };
        let e = EventKind::from_fields("thrust_factor_step", force).unwrap_err();
        assert_eq!(
            e.to_string(),
            "force: not a field of a thrust_factor_step event (its fields: factor)"
        );
        let e = EventKind::from_fields("wind_step", EventFields::default()).unwrap_err();
        assert_eq!(e.to_string(), "mean: required for a wind_step event");
    }

    fn field(r: Result<(), SimError>) -> &'static str {
        match r {
            Err(SimError::InvalidConfig { field, .. }) => field,
            other => panic!("expected InvalidConfig, got {other:?}"),
        }
    }

    #[test]
    fn validation_names_the_event_and_its_field() {
        let drag = [0.1; 3];
        let ok = Events::new(&[
            Event::mass_step(1.0, 1.2),
            Event::thrust_factor_step(2.0, 0.8),
            Event::external_force(0.0, [0.0, 0.0, -2.0]),
            Event::wind_step(10.0, [2.0, 0.0, 0.0]),
        ])
        .unwrap();
        assert!(ok.validate(10.0, &drag).is_ok());
        let one = |e: Event| Events::new(&[Event::mass_step(0.5, 1.0), e]).unwrap();
        assert_eq!(
            field(one(Event::mass_step(11.0, 1.2)).validate(10.0, &drag)),
            "events[1].t"
        );
        assert_eq!(
            field(one(Event::mass_step(-1.0, 1.2)).validate(10.0, &drag)),
            "events[1].t"
        );
        assert_eq!(
            field(one(Event::mass_step(f64::NAN, 1.2)).validate(10.0, &drag)),
            "events[1].t"
        );
        assert_eq!(
            field(one(Event::mass_step(1.0, 20.0)).validate(10.0, &drag)),
            "events[1].factor"
        );
        assert_eq!(
            field(one(Event::thrust_factor_step(1.0, 0.0)).validate(10.0, &drag)),
            "events[1].factor"
        );
        assert_eq!(
            field(one(Event::external_force(1.0, [0.0, f64::INFINITY, 0.0])).validate(10.0, &drag)),
            "events[1].force[1]"
        );
        assert_eq!(
            field(one(Event::wind_step(1.0, [0.0, 0.0, 60.0])).validate(10.0, &drag)),
            "events[1].mean[2]"
        );
        assert_eq!(
            field(one(Event::wind_step(1.0, [1.0, 0.0, 0.0])).validate(10.0, &[0.0; 3])),
            "options.drag"
        );
        assert_eq!(
            field(Event::mass_step(1.0, 0.05).validate()),
            "event.factor"
        );
        assert_eq!(field(Event::mass_step(-0.1, 1.0).validate()), "event.t");
        // Every index has its own names.
        let mut full = Events::NONE;
        for i in 0..MAX_EVENTS {
            full.push(Event::mass_step(i as f64, 1.0)).unwrap();
        }
        let mut bad = full;
        bad.items[7].t = 100.0;
        assert_eq!(field(bad.validate(10.0, &drag)), "events[7].t");
        let err = full.push(Event::mass_step(0.0, 1.0)).unwrap_err();
        assert!(
            matches!(
                err,
                SimError::InvalidConfig {
                    field: "events",
                    ..
                }
            ),
            "{err}"
        );
        assert!(err.to_string().contains("at most 8 events"), "{err}");
    }

    #[test]
    fn equality_ignores_unused_slots() {
        let mut a = Events::new(&[Event::mass_step(1.0, 2.0)]).unwrap();
        let b = a;
        a.items[3] = Event::mass_step(9.0, 9.0);
        assert_eq!(a, b);
        assert_ne!(a, Events::NONE);
        assert_eq!(Events::default(), Events::NONE);
        assert_eq!(a.len(), 1);
        assert!(!a.is_empty() && Events::NONE.is_empty());
    }

    #[test]
    fn ticks_round_up_except_within_tolerance() {
        assert_eq!(event_tick(0.0, 1e-3), 0);
        assert_eq!(event_tick(5.0, 1e-3), 5000);
        // 0.3 / 0.1 = 2.9999999999999996 in floating point: still tick 3.
        assert_eq!(event_tick(0.3, 0.1), 3);
        assert_eq!(event_tick(0.30001, 0.1), 4);
        assert_eq!(event_tick(0.0005, 1e-3), 1);
    }

    #[test]
    fn schedule_sorts_compounds_and_clamps() {
        let mut c = SimConfig::paper(Scenario::Step, LawKind::InverseOptimal);
        c.duration = 2.0;
        c.options.wind.mean = [1.0, 0.0, 0.0];
        c.events = Events::new(&[
            Event::mass_step(1.5, 2.0),
            Event {
                t: 0.5,
                kind: EventKind::MassStep {
                    factor: 1.5,
                    scale_inertia: true,
                },
            },
            Event::wind_step(1.5, [0.0, 3.0, 0.0]),
            Event::thrust_factor_step(2.0, 0.5),
        ])
        .unwrap();
        let s = schedule(&c);
        let ticks: Vec<usize> = s.iter().map(|a| a.tick).collect();
        assert_eq!(ticks, [500, 1500, 1500, 2000]);
        // Sorted by time, equal times in list order.
        assert_eq!(s[1].event, Event::mass_step(1.5, 2.0));
        assert_eq!(s[2].event.kind.name(), "wind_step");
        assert_eq!(s[0].effects.wind_mean, [1.0, 0.0, 0.0]);
        let last = s[3].effects;
        assert_eq!(
            (last.mass_scale, last.inertia_scale, last.thrust_scale),
            (3.0, 1.5, 0.5)
        );
        assert_eq!(last.wind_mean, [0.0, 3.0, 0.0]);
        assert_eq!(s[3].t, 2.0);
        let p = last.plant_params(&PlantParams::paper());
        let v = PlantParams::paper().vehicle;
        assert_eq!(p.vehicle.mass, 3.0 * v.mass);
        assert_eq!(p.vehicle.inertia, v.inertia * 1.5);
        assert_eq!(
            p.vehicle.airframe.thrust_factor,
            0.5 * v.airframe.thrust_factor
        );
        assert_eq!(p.vehicle.airframe.drag_factor, v.airframe.drag_factor);
    }

    #[test]
    fn external_force_replaces() {
        let mut e = EventEffects::initial([0.0; 3]);
        e.apply(&EventKind::ExternalForce {
            force: [1.0, 0.0, 0.0],
        });
        e.apply(&EventKind::ExternalForce {
            force: [0.0, 0.0, -2.0],
        });
        assert_eq!(e.external_force, [0.0, 0.0, -2.0]);
        assert_eq!(e.plant_params(&PlantParams::paper()), PlantParams::paper());
    }

    /// The wrapper adds `F / m` to the velocity rate and scales `u1`, `u2`, `u3` (not `u4`) of
    /// what the paper model applies; with no effects it is the bare model, bit for bit.
    #[test]
    fn evented_plant_adds_the_force_and_scales_the_wrench() {
        use crate::paper_model::PaperModel;
        use quadctl_core::Wrench;
        let u = PlantInput {
            wrench: Wrench {
                thrust: 10.0,
                torque: Vector3::new(1e-3, 2e-3, 3e-3),
            },
            rotor_speed_cmd: Vector4::zeros(),
            wind: Vector3::zeros(),
        };
        let x = PaperState {
            attitude: Vector3::new(0.1, -0.2, 0.3),
            ..Default::default()
        };
        let mut fx = EventEffects::initial([0.0; 3]);
        let initial = PlantParams::paper();
        let bare = PaperModel::new(initial);
        let plain = EventedPlant::new(bare, &fx);
        assert_eq!(plain.derivative(0.0, &x, &u), bare.derivative(0.0, &x, &u));
        fx.apply(&EventKind::MassStep {
            factor: 2.0,
            scale_inertia: false,
        });
        fx.apply(&EventKind::ThrustFactorStep { factor: 0.8 });
        fx.apply(&EventKind::ExternalForce {
            force: [1.0, -2.0, 4.0],
        });
        let model = PaperModel::new(fx.plant_params(&initial));
        let evented = EventedPlant::new(model, &fx);
        let d = evented.derivative(0.0, &x, &u);
        let scaled = PlantInput {
            wrench: Wrench {
                thrust: 8.0,
                torque: Vector3::new(0.8e-3, 1.6e-3, 3e-3),
            },
            ..u
        };
        let want = model.derivative(0.0, &x, &scaled);
        assert_eq!(d.attitude_rate, want.attitude_rate);
        let extra = d.velocity - want.velocity;
        assert!(
            (extra - Vector3::new(0.5, -1.0, 2.0)).norm() < 1e-15,
            "{extra}"
        );
        assert_eq!(evented.params().vehicle.mass, 2.0);
        assert_eq!(Plant::observe(&evented, &x), model.observe(&x));
    }
}
