//! What a run flies: the scenario's own path, or any reference a user gives (hover at a point,
//! a lemniscate with its parameters, a waypoint list of any length, sampled arrays).
//!
//! [`FlightReference`] is the choice, held by [`crate::SimConfig::reference`]; the runner turns
//! it into an [`ActiveReference`] once per run (the sampled arrays are validated there, not per
//! tick) and samples that at every control tick.

use crate::config::{MAX_DURATION, Scenario};
use crate::error::SimError;
use crate::sampled_trajectory::SampledTrajectory;
use crate::waypoint_list::WaypointList;
use nalgebra::Vector3;
use quadctl_core::reference::{Path, Setpoint, Trajectory};
use quadctl_core::{Lemniscate, Reference, Sampled, State};

/// Time a run goes on after a waypoint list's or a sampled trajectory's last time, by default
/// [s]: the mission scenario's 13 s of waypoints + 2 s = its 15 s.
pub const SETTLE_TIME: f64 = 2.0;
/// Default duration of a hover [s] (as the step scenario's).
pub const HOVER_DURATION: f64 = 10.0;
/// Laps of a lemniscate flown by default (the figure-8 scenario: 2 laps of 8 s = 16 s).
pub const LEMNISCATE_LAPS: f64 = 2.0;

/// The reference of a run. Default [`FlightReference::Scenario`]: the path of
/// [`crate::SimConfig::scenario`].
#[derive(Debug, Clone, PartialEq, Default)]
pub enum FlightReference {
    /// The scenario's own path ([`Scenario::path`]).
    #[default]
    Scenario,
    /// Hold a position and a yaw ([`Setpoint::hover`] validates it).
    Hover(Setpoint<f64>),
    /// A figure-8 with the given parameters ([`Lemniscate::validate`] checks them).
    Lemniscate(Lemniscate<f64>),
    /// Waypoints of any number joined by minimum-jerk segments ([`WaypointList::new`]).
    Waypoints(WaypointList),
    /// Sampled arrays, interpolated ([`SampledTrajectory::new`]).
    Sampled(SampledTrajectory),
}

impl FlightReference {
    /// A hover at `position` [m] with `yaw` [rad]; errors name `"setpoint.position[i] (x|y|z)"`
    /// or `"setpoint.yaw"` (finite).
    pub fn hover(position: [f64; 3], yaw: f64) -> Result<Self, SimError> {
        Setpoint::hover(Vector3::from(position), yaw)
            .map(Self::Hover)
            .map_err(SimError::Reference)
    }

    /// Gerono's lemniscate about `center` [m], half-length `size` [m] along x (half-width
    /// `size / 2`), one lap in `period` [s], at constant `yaw` [rad]; errors name
    /// `"lemniscate.center[i]"`, `"lemniscate.half_length"`, `"lemniscate.period"` (> 0) or
    /// `"lemniscate.yaw"`.
    pub fn lemniscate(
        center: [f64; 3],
        size: f64,
        period: f64,
        yaw: f64,
    ) -> Result<Self, SimError> {
        let l = Lemniscate::gerono(Vector3::from(center), size, period, yaw);
        l.validate().map_err(SimError::Reference)?;
        Ok(Self::Lemniscate(l))
    }

    /// The short name used in logs: the scenario's name for [`FlightReference::Scenario`], else
    /// `"hover"`, `"lemniscate"`, `"waypoints"` or `"sampled"`.
    pub fn name(&self, scenario: Scenario) -> &'static str {
        match self {
            Self::Scenario => scenario.name(),
            Self::Hover(_) => "hover",
            Self::Lemniscate(_) => "lemniscate",
            Self::Waypoints(_) => "waypoints",
            Self::Sampled(_) => "sampled",
        }
    }

    /// The default duration of a run [s]: the scenario's ([`Scenario::default_duration`]);
    /// [`HOVER_DURATION`] for a hover; [`LEMNISCATE_LAPS`] periods of a lemniscate; the last
    /// waypoint's or sample's time plus [`SETTLE_TIME`]. At most [`MAX_DURATION`].
    pub fn default_duration(&self, scenario: Scenario) -> f64 {
        let d = match self {
            Self::Scenario => scenario.default_duration(),
            Self::Hover(_) => HOVER_DURATION,
            Self::Lemniscate(l) => LEMNISCATE_LAPS * l.period,
            Self::Waypoints(w) => w.end_time().max(0.0) + SETTLE_TIME,
            Self::Sampled(s) => s.end_time().max(0.0) + SETTLE_TIME,
        };
        d.min(MAX_DURATION)
    }

    /// Checks the parameters a public field could have spoiled (a hover's, a lemniscate's); the
    /// lists were checked when built.
    pub fn validate(&self) -> Result<(), SimError> {
        match self {
            Self::Hover(s) => s.validate().map_err(SimError::Reference),
            Self::Lemniscate(l) => l.validate().map_err(SimError::Reference),
            Self::Scenario | Self::Waypoints(_) | Self::Sampled(_) => Ok(()),
        }
    }

    /// The trajectory to sample during a run (validates the sampled arrays once).
    pub fn active(&self, scenario: Scenario) -> Result<ActiveReference<'_>, SimError> {
        Ok(match self {
            Self::Scenario => ActiveReference::Path(scenario.path()),
            Self::Hover(s) => ActiveReference::Path(Path::Setpoint(*s)),
            Self::Lemniscate(l) => ActiveReference::Path(Path::Lemniscate(*l)),
            Self::Waypoints(w) => ActiveReference::Waypoints(w),
            Self::Sampled(s) => ActiveReference::Sampled(s.sampled()?),
        })
    }

    /// The default initial state: the scenario's ([`Scenario::start`]) for
    /// [`FlightReference::Scenario`], else at rest and level at the reference's position at
    /// `t = 0`, facing its yaw there.
    pub fn start(&self, scenario: Scenario) -> Result<State<f64>, SimError> {
        if *self == Self::Scenario {
            return Ok(scenario.start());
        }
        let r = self.active(scenario)?.sample(0.0);
        let mut s = State::at_rest(r.position);
        s.attitude.z = r.yaw;
        Ok(s)
    }
}

/// A run's reference, ready to sample each tick: a core [`Path`] (the scenarios, a hover, a
/// lemniscate), a waypoint list, or the core's interpolant over the sampled arrays.
///
/// The `Path` variant is large (it can hold an 8-waypoint list inline); one value lives on the
/// stack per run and is sampled every tick, where a box would add an indirection.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy)]
pub enum ActiveReference<'a> {
    /// A core path, sampled as the core does.
    Path(Path<f64>),
    /// A waypoint list of any length.
    Waypoints(&'a WaypointList),
    /// Sampled arrays.
    Sampled(Sampled<'a, f64>),
}

impl ActiveReference<'_> {
    /// True if the reference never moves (a setpoint or a hover: nothing to draw but a point).
    pub fn is_setpoint(&self) -> bool {
        matches!(self, Self::Path(Path::Setpoint(_)))
    }
}

impl Trajectory<f64> for ActiveReference<'_> {
    #[inline]
    fn sample(&self, t: f64) -> Reference<f64> {
        match self {
            Self::Path(p) => p.sample(t),
            Self::Waypoints(w) => w.sample(t),
            Self::Sampled(s) => s.sample(t),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use quadctl_core::Waypoint;

    #[test]
    fn durations_follow_the_reference() {
        let s = Scenario::Step;
        assert_eq!(FlightReference::Scenario.default_duration(s), 10.0);
        assert_eq!(
            FlightReference::Scenario.default_duration(Scenario::Mission),
            15.0
        );
        let fig8 = FlightReference::lemniscate([0.0, 0.0, 1.0], 1.0, 8.0, 0.0).unwrap();
        // The figure-8 scenario's default, from its parameters.
        assert_eq!(
            fig8.default_duration(s),
            Scenario::Figure8.default_duration()
        );
        let w = |x: f64, t: f64| Waypoint::new(Vector3::new(x, 0.0, 1.0), 0.0, t);
        let list = WaypointList::new(&[w(0.0, 0.0), w(1.0, 4.5)]).unwrap();
        assert_eq!(FlightReference::Waypoints(list).default_duration(s), 6.5);
        let long = SampledTrajectory::new(
            &[0.0, 5000.0],
            &[[0.0; 3]; 2],
            &[[0.0; 3]; 2],
            &[[0.0; 3]; 2],
            &[0.0; 2],
        )
        .unwrap();
        assert_eq!(
            FlightReference::Sampled(long).default_duration(s),
            MAX_DURATION
        );
        assert_eq!(
            FlightReference::hover([0.0, 0.0, 2.0], 0.0)
                .unwrap()
                .default_duration(s),
            HOVER_DURATION
        );
    }

    #[test]
    fn constructors_name_bad_parameters() {
        let e = FlightReference::lemniscate([0.0; 3], 1.0, 0.0, 0.0).unwrap_err();
        assert!(e.to_string().contains("lemniscate.period"), "{e}");
        let e = FlightReference::hover([0.0, f64::NAN, 1.0], 0.0).unwrap_err();
        assert!(e.to_string().contains("setpoint.position"), "{e}");
        let mut bad = FlightReference::hover([0.0, 0.0, 1.0], 0.0).unwrap();
        if let FlightReference::Hover(s) = &mut bad {
            s.yaw = f64::INFINITY;
        }
        assert!(bad.validate().is_err());
    }

    #[test]
    fn starts_at_the_reference_facing_its_yaw() {
        let h = FlightReference::hover([1.0, 2.0, 3.0], 0.5).unwrap();
        let s = h.start(Scenario::Step).unwrap();
        assert_eq!(s.position, Vector3::new(1.0, 2.0, 3.0));
        assert_eq!(s.attitude, Vector3::new(0.0, 0.0, 0.5));
        assert_eq!(
            FlightReference::Scenario.start(Scenario::Circle).unwrap(),
            Scenario::Circle.start()
        );
    }
}
