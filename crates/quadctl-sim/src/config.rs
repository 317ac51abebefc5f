//! What to simulate: the scenarios of the paper's Section 4.2 or any reference
//! ([`FlightReference`]), the initial state, the plant model, the numerics and the options, in
//! one configuration ([`SimConfig`]) with a [`SimConfig::validate`] that names the offending
//! field and its valid range.

use crate::disturbance::Options;
use crate::error::{SimError, component_names};
use crate::events::Events;
use crate::flight_reference::FlightReference;
use crate::integrator::IntegratorKind;
use crate::kind::named_kind;
use crate::plant::{DEFAULT_ROTOR_TIME_CONSTANT, PlantParams};
use nalgebra::Vector3;
use quadctl_core::pid::AttitudePidConfig;
use quadctl_core::reference::{AscendingCircle, PATH_WAYPOINTS, Path, Setpoint, Trajectory};
use quadctl_core::{Design, LawKind, PdGains, State};
use quadctl_core::{Lemniscate, Waypoint, Waypoints};

/// Longest simulated time a configuration may ask for [s].
pub const MAX_DURATION: f64 = 3600.0;
/// Smallest integration step [s].
pub const MIN_DT: f64 = 1e-6;
/// Largest integration step [s].
pub const MAX_DT: f64 = 0.01;
/// Largest control period [s].
pub const MAX_CONTROL_PERIOD: f64 = 0.1;
/// Largest number of control ticks of one run (bounds the trace's memory, about 350 bytes a
/// tick, to about 700 MB).
pub const MAX_TICKS: usize = 2_000_000;
/// Smallest [`SimConfig::gravity_scale`].
pub const MIN_GRAVITY_SCALE: f64 = 0.5;
/// Largest [`SimConfig::gravity_scale`].
pub const MAX_GRAVITY_SCALE: f64 = 2.0;
/// Relative tolerance of "a multiple of": `control_period / dt` and `duration /
/// control_period` are taken as integers when within this of one (relative to the integer).
pub const MULTIPLE_TOL: f64 = 1e-9;

named_kind! {
    /// The scenarios: the paper's (Section 4.2) and two missions beyond it, by name
    /// (`"step" | "circle" | "figure8" | "mission"`).
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
    pub enum Scenario {
        /// Figures 3-7: from rest at `(0, 0, 0)` to the setpoint `(1, 1, 1)` m, yaw 0
        /// ([`Setpoint::paper_step`]). Default duration 10 s.
        Step = "step",
        /// Figures 8-15: the ascending circle [`AscendingCircle::paper`] from rest at `(0, 1, 0)`
        /// (the circle's point at `t = 0`). Default duration 20 s (about nine laps).
        Circle = "circle",
        /// A figure-8 ([`Lemniscate::figure_eight`]: centre `(0, 0, 1)`, 2 m by 1 m, 8 s a lap),
        /// from rest at its centre. Default duration 16 s (two laps). Not in the paper.
        Figure8 = "figure8",
        /// A waypoint mission joined by minimum-jerk segments ([`Scenario::mission_waypoints`]):
        /// up to 1.5 m, round a square with yaw turns, and back. Default duration 15 s. Not in the
        /// paper.
        Mission = "mission",
    }
}

impl Scenario {
    /// The mission's waypoints `(position [m], yaw [rad], arrival time [s])`: take off to
    /// `(0, 0, 1)` by 3 s, then `(1.5, 0, 1.5)`, `(1.5, 1.5, 1.5)` facing +y, `(0, 1.5, 1)` facing
    /// -x, and back to `(0, 0, 1)` facing +x by 13 s.
    pub fn mission_waypoints() -> Waypoints<f64, PATH_WAYPOINTS> {
        let pi = core::f64::consts::PI;
        let w = |x, y, z, yaw, t| Waypoint::new(Vector3::new(x, y, z), yaw, t);
        Waypoints::new(&[
            w(0.0, 0.0, 0.0, 0.0, 0.0),
            w(0.0, 0.0, 1.0, 0.0, 3.0),
            w(1.5, 0.0, 1.5, 0.0, 5.5),
            w(1.5, 1.5, 1.5, 0.5 * pi, 8.0),
            w(0.0, 1.5, 1.0, pi, 10.5),
            w(0.0, 0.0, 1.0, 0.0, 13.0),
        ])
        .expect("the mission's waypoints are valid")
    }

    /// The reference trajectory.
    pub fn path(self) -> Path<f64> {
        match self {
            Self::Step => Path::Setpoint(Setpoint::paper_step()),
            Self::Circle => Path::Circle(AscendingCircle::paper()),
            Self::Figure8 => Path::Lemniscate(Lemniscate::figure_eight()),
            Self::Mission => Path::Waypoints(Self::mission_waypoints()),
        }
    }

    /// The initial state: at rest, level, at the reference's position at `t = 0` (the origin for
    /// the step and the mission, `(0, 1, 0)` for the circle, `(0, 0, 1)` for the figure-8).
    pub fn start(self) -> State<f64> {
        match self {
            Self::Step => State::at_rest(Vector3::zeros()),
            _ => State::at_rest(self.path().sample(0.0).position),
        }
    }

    /// The default duration [s]: 10 (step, as Figures 4-7), 20 (circle), 16 (figure-8), 15
    /// (mission).
    pub const fn default_duration(self) -> f64 {
        match self {
            Self::Step => 10.0,
            Self::Circle => 20.0,
            Self::Figure8 => 16.0,
            Self::Mission => 15.0,
        }
    }
}

named_kind! {
    /// Which plant model, by name (`"paper" | "rigid"`).
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
    pub enum ModelKind {
        /// The paper's Section 4.1 model ([`crate::PaperModel`]), the default.
        #[default]
        Paper = "paper",
        /// The rigid body with gyroscopic terms and rotor dynamics ([`crate::RigidBody`]).
        Rigid = "rigid",
    }
}

/// Everything one run needs. `Clone` (a user's waypoint list or sampled arrays are shared, so a
/// clone is cheap); check it with [`SimConfig::validate`] (the runner does).
///
/// The run covers `[0, N T_c]` with `N = ceil(duration / T_c)` control ticks (a duration within
/// [`MULTIPLE_TOL`] of a multiple of `T_c` counts as that multiple). The controller ticks at
/// `t_k = k T_c`, `k = 0..=N`; its command is held over `[t_k, t_k+1)` while the plant is
/// integrated with `T_c / dt` steps of `dt`. The command of the last tick, at `t_N`, is recorded
/// but never applied.
#[derive(Debug, Clone, PartialEq)]
pub struct SimConfig {
    /// The scenario: its reference and initial state unless [`SimConfig::reference`] and
    /// [`SimConfig::initial_state`] say otherwise.
    pub scenario: Scenario,
    /// What to fly. Default [`FlightReference::Scenario`] (the scenario's path); see
    /// [`SimConfig::with_reference`], which also sets the duration from the reference.
    pub reference: FlightReference,
    /// The plant's state at `t = 0` (position [m], velocity [m/s], Euler angles [rad], Euler
    /// angle rates [rad/s]; [`State::from_quaternion`] builds one from a quaternion and body
    /// rates), checked by [`check_initial_state`]. Default `None`: the reference's start
    /// ([`FlightReference::start`]: at rest at the reference's position at `t = 0`). The rigid
    /// model's rotors start at hover speed.
    pub initial_state: Option<State<f64>>,
    /// The position law: inverse optimal (the paper's), LQR or PD.
    pub law: LawKind,
    /// The plant model. Default [`ModelKind::Paper`].
    pub model: ModelKind,
    /// The integrator. Default [`IntegratorKind::Rk4`].
    pub integrator: IntegratorKind,
    /// Simulated time [s], finite, in `(0, MAX_DURATION]`, at most `MAX_TICKS` control periods.
    /// Default: [`Scenario::default_duration`].
    pub duration: f64,
    /// Integration step [s], finite, in `[MIN_DT, MAX_DT]`; for the rigid model also
    /// `<= rotor_time_constant / 2`. Default 1e-3 (the paper's sampling time).
    pub dt: f64,
    /// Control period `T_c` [s]: finite, in `[dt, MAX_CONTROL_PERIOD]`, a multiple of `dt`
    /// (within [`MULTIPLE_TOL`]). Default 1e-3 (1 kHz, the paper's sampling time).
    pub control_period: f64,
    /// Ideal-attitude mode (Assumption 3): at each tick the attitude is set to the reference
    /// attitude the law computes and held over the tick (attitude dynamics off). Because the
    /// inverse optimal law computes `u1` from the current attitude (21), the tick is iterated to
    /// a fixed point (see [`crate::runner`]). Attitude and rate noise are not applied in this
    /// mode, and the PID's derivative acts on the measurement (its torque is never applied).
    /// Default false.
    pub ideal_attitude: bool,
    /// Rotor time constant of the rigid model [s], finite, in `[1e-3, 1]`. Default
    /// [`DEFAULT_ROTOR_TIME_CONSTANT`] (5 ms). Ignored by the paper model.
    pub rotor_time_constant: f64,
    /// The plant's gravity over the controller's: the plant falls with `g = gravity_scale *
    /// design.vehicle.gravity`, while the controller keeps its model's `g` in the hover thrust
    /// `g m / (cos(phi) cos(theta))` of (21). Finite, in `[MIN_GRAVITY_SCALE,
    /// MAX_GRAVITY_SCALE]` = `[0.5, 2]`. Default 1 (the plant has the model's `g`, bit for bit).
    /// Another value is a model error the law does not see: without integral action the
    /// altitude settles off the reference (below it for a scale above 1); integral action
    /// removes the offset.
    pub gravity_scale: f64,
    /// Drag, wind, sensor noise, parameter mismatch: all off by default.
    pub options: Options,
    /// The controller's design: vehicle model, weights, limits. Default [`Design::paper`]. The
    /// plant is this vehicle with [`Options::mismatch`] applied.
    pub design: Design<f64>,
    /// The attitude PID. Default [`AttitudePidConfig::paper`] (Table 1).
    pub attitude_pid: AttitudePidConfig<f64>,
    /// Gains of the PD position law, used when `law` is [`LawKind::Pd`]. Default
    /// [`PdGains::paper`].
    pub pd: PdGains<f64>,
    /// Seed of every random draw of the run (wind gusts, sensor noise). Any value; default 0.
    pub seed: u64,
    /// Timed plant changes (mass step, thrust-factor step, external force, wind step), at most
    /// [`crate::events::MAX_EVENTS`]; see [`crate::events`]. Default none.
    pub events: Events,
}

/// Calls `$callback! { <the tokens after the callback> fields { ... } }` with the field list
/// of the Python `SimConfig`, in constructor order: the one list the bindings build that class
/// from (constructor, getters, `to_dict`, `replace`, pickling, `repr`). Each line is `doc name:
/// Kind => path.in.SimConfig,`; `Kind` says how the bindings convert the value: `Real` (a
/// float), `Bool`, `U64`, `Name` (a kind's name, e.g. `"rk4"`), `V3s` (a 3-vector or one
/// number), `Obj<T>` (the Python class of the Rust `T`, or a dict of its fields), `Events`,
/// `Reference`, `InitialState`. A new field is its line in [`SimConfig`], here, and its
/// property in `python/quadctl/_core.pyi`.
#[macro_export]
macro_rules! sim_config_fields {
    ($callback:ident $($with:tt)*) => {
        $callback! {
            $($with)*
            fields {
                /// `"step"`, `"circle"`, `"figure8"` or `"mission"`.
                scenario: Name => scenario,
                /// The position law: `"ioc"`, `"lqr"`, `"pd"` or `"lqr_tilt"`.
                law: Name => law,
                /// `"paper"` or `"rigid"`.
                model: Name => model,
                /// `"rk4"` or `"euler"`.
                integrator: Name => integrator,
                /// Simulated time [s], in (0, 3600].
                duration: Real => duration,
                /// Integration step [s], in [1e-6, 0.01].
                dt: Real => dt,
                /// Control period [s], a multiple of dt in [dt, 0.1].
                control_period: Real => control_period,
                /// Ideal-attitude mode (Assumption 3).
                ideal_attitude: Bool => ideal_attitude,
                /// Rotor time constant of the rigid model [s].
                rotor_time_constant: Real => rotor_time_constant,
                /// The plant's gravity over the controller's model gravity, in [0.5, 2].
                gravity_scale: Real => gravity_scale,
                /// Linear drag per earth axis [N s/m] (a 3-vector or one number).
                drag: V3s => options.drag,
                /// Wind (a `Wind` or a dict of its fields).
                wind: Obj<Wind> => options.wind,
                /// Sensor noise (a `SensorNoise` or a dict of its fields).
                noise: Obj<SensorNoise> => options.noise,
                /// Parameter mismatch (a `Mismatch` or a dict of its fields).
                mismatch: Obj<Mismatch> => options.mismatch,
                /// The controller's design.
                design: Obj<Design> => design,
                /// The attitude PID.
                attitude_pid: Obj<AttitudePidConfig> => attitude_pid,
                /// Seed of every random draw of the run.
                seed: U64 => seed,
                /// The timed events, as given (a list of `Event`).
                events: Events => events,
                /// Gains of the PD law (used when `law` is `"pd"`).
                pd: Obj<PdGains> => pd,
                /// What to fly: a `Hover`, `Lemniscate`, `Waypoints` or `SampledTrajectory` (None: the
                /// scenario's own path; a scenario name sets `scenario`).
                reference: Reference => reference,
                /// The state at t = 0 (a `State` or a (12,) array; None: at rest at the reference's
                /// start, or the scenario's start).
                initial_state: InitialState => initial_state,
            }
        }
    };
}

impl SimConfig {
    /// The paper's setting for `scenario` and `law`: paper model, RK4, `dt = T_c = 1 ms`, the
    /// scenario's default duration, no options, `Design::paper()`, Table 1 PID, seed 0, no
    /// events.
    pub fn paper(scenario: Scenario, law: LawKind) -> Self {
        Self {
            scenario,
            reference: FlightReference::Scenario,
            initial_state: None,
            law,
            model: ModelKind::Paper,
            integrator: IntegratorKind::Rk4,
            duration: scenario.default_duration(),
            dt: 1e-3,
            control_period: 1e-3,
            ideal_attitude: false,
            rotor_time_constant: DEFAULT_ROTOR_TIME_CONSTANT,
            gravity_scale: 1.0,
            options: Options::default(),
            design: Design::paper(),
            attitude_pid: AttitudePidConfig::paper(),
            pd: PdGains::paper(),
            seed: 0,
            events: Events::NONE,
        }
    }

    /// This configuration in the closed loop of Theorems 1 and 2, which assume unconstrained
    /// inputs: ideal attitude (Assumption 3), and the thrust limit (100 N) and the rotor speed
    /// limit (1000 rad/s) raised so that neither acts. (Under ideal attitude the paper's step
    /// tilts the vehicle by 70.8 deg at `t = 0` and asks for 47.6 N, above the paper's thrust
    /// limit of 39.3 N and the mixer's `4 b Omega_max^2`.) Everything else is kept.
    pub fn unconstrained(self) -> Self {
        let mut c = Self {
            ideal_attitude: true,
            ..self
        };
        c.design.limits.actuator.max_thrust = 100.0;
        c.design.vehicle.airframe.max_rotor_speed = 1000.0;
        c
    }

    /// The setting for flying `vehicle` on `scenario` with `law`: [`Design::for_vehicle`]
    /// (integral action, feed-forward and limits from the vehicle), the attitude PID of
    /// [`AttitudePidConfig::for_vehicle`], and the rigid-body model (rotor limits, lag and
    /// geometry): the paper model applies any wrench exactly and would hide what the vehicle
    /// cannot do. Otherwise as [`SimConfig::paper`].
    pub fn for_vehicle(
        scenario: Scenario,
        law: LawKind,
        vehicle: &quadctl_core::Vehicle<f64>,
    ) -> Result<Self, SimError> {
        let design = Design::for_vehicle(vehicle)?;
        let attitude_pid = AttitudePidConfig::for_vehicle(
            vehicle,
            design.limits.actuator.max_thrust,
            &quadctl_core::pid::AttitudeSpec::default(),
        )?;
        Ok(Self {
            model: ModelKind::Rigid,
            design,
            attitude_pid,
            ..Self::paper(scenario, law)
        })
    }

    /// This configuration flying `reference`, for the reference's default duration
    /// ([`FlightReference::default_duration`]: a waypoint list's or sampled trajectory's end
    /// plus 2 s, two laps of a lemniscate, 10 s of hover). Everything else is kept.
    ///
    /// ```
    /// use quadctl_core::LawKind;
    /// use quadctl_sim::{FlightReference, NullSink, Scenario, SimConfig, simulate};
    /// let hover = FlightReference::hover([0.0, 0.0, 1.0], 0.0)?;
    /// let config = SimConfig::paper(Scenario::Step, LawKind::InverseOptimal).with_reference(hover);
    /// assert_eq!(config.duration, 10.0);
    /// let run = simulate(&config, &mut NullSink)?;
    /// assert!(run.metrics.max_error < 1e-9); // it starts where it hovers
    /// # Ok::<(), quadctl_sim::SimError>(())
    /// ```
    pub fn with_reference(self, reference: FlightReference) -> Self {
        Self {
            duration: reference.default_duration(self.scenario),
            reference,
            ..self
        }
    }

    /// The plant parameters the configuration describes: the design's vehicle with the
    /// mismatch and [`SimConfig::gravity_scale`] applied, the drag, the rotor time constant,
    /// and the attitude frozen in ideal-attitude mode.
    pub fn plant_params(&self) -> PlantParams {
        let mut vehicle = self.options.mismatch.apply(&self.design.vehicle);
        vehicle.gravity *= self.gravity_scale;
        PlantParams {
            vehicle,
            drag: Vector3::from(self.options.drag),
            rotor_time_constant: self.rotor_time_constant,
            freeze_attitude: self.ideal_attitude,
        }
    }

    /// The initial state of the run: [`SimConfig::initial_state`] if given, else the
    /// reference's start.
    pub fn start(&self) -> Result<State<f64>, SimError> {
        match self.initial_state {
            Some(s) => Ok(s),
            None => self.reference.start(self.scenario),
        }
    }

    /// Number of control periods `N` of the run (the trace has `N + 1` samples). Meaningful
    /// after [`SimConfig::validate`].
    pub fn ticks(&self) -> usize {
        nearest_multiple(self.duration, self.control_period)
            .unwrap_or_else(|| (self.duration / self.control_period).ceil() as usize)
    }

    /// Integration steps per control period, `T_c / dt`. Meaningful after
    /// [`SimConfig::validate`].
    pub fn substeps(&self) -> usize {
        nearest_multiple(self.control_period, self.dt)
            .unwrap_or(1)
            .max(1)
    }

    /// Checks every field; the error names the field and its valid range. Also designs the
    /// controller once, so that a design error surfaces here.
    pub fn validate(&self) -> Result<(), SimError> {
        SimError::check_positive(
            "duration",
            self.duration,
            MAX_DURATION,
            "finite, in (0, 3600] [s]",
        )?;
        SimError::check("dt", self.dt, MIN_DT, MAX_DT, "finite, in [1e-6, 0.01] [s]")?;
        SimError::check(
            "control_period",
            self.control_period,
            self.dt,
            MAX_CONTROL_PERIOD,
            "finite, in [dt, 0.1] [s]",
        )?;
        if nearest_multiple(self.control_period, self.dt).is_none() {
            return Err(SimError::InvalidConfig {
                field: "control_period",
                value: self.control_period,
                valid: "a multiple of dt (within a relative 1e-9)",
            });
        }
        let ticks = (self.duration / self.control_period).ceil();
        if ticks > MAX_TICKS as f64 {
            return Err(SimError::InvalidConfig {
                field: "duration",
                value: self.duration,
                valid: "at most 2e6 control periods (duration / control_period <= 2e6)",
            });
        }
        SimError::check(
            "rotor_time_constant",
            self.rotor_time_constant,
            1e-3,
            1.0,
            "finite, in [1e-3, 1] [s]",
        )?;
        SimError::check(
            "gravity_scale",
            self.gravity_scale,
            MIN_GRAVITY_SCALE,
            MAX_GRAVITY_SCALE,
            "finite, in [0.5, 2] (plant gravity / the design's)",
        )?;
        if self.model == ModelKind::Rigid && self.dt > 0.5 * self.rotor_time_constant {
            return Err(SimError::InvalidConfig {
                field: "dt",
                value: self.dt,
                valid: "<= rotor_time_constant / 2 with the rigid model (explicit integration of the rotor lag)",
            });
        }
        self.reference.validate()?;
        if let Some(s) = &self.initial_state {
            check_initial_state(s)?;
        }
        self.options.validate()?;
        self.events.validate(self.duration, &self.options.drag)?;
        self.attitude_pid.validate()?;
        self.pd.validate()?;
        self.design.build()?;
        self.options
            .mismatch
            .apply(&self.design.vehicle)
            .validate()?;
        Ok(())
    }
}

/// Largest magnitude of each initial position component [m].
pub const MAX_INITIAL_POSITION: f64 = 1e4;
/// Largest magnitude of each initial velocity component [m/s].
pub const MAX_INITIAL_VELOCITY: f64 = 100.0;
/// Largest magnitude of the initial yaw [rad].
pub const MAX_INITIAL_YAW: f64 = 100.0;
/// Largest magnitude of each initial Euler angle rate [rad/s].
pub const MAX_INITIAL_RATE: f64 = 100.0;
/// Largest magnitude of the initial roll and pitch [rad]: just short of `pi / 2`, where `T1` of
/// (11) and the Euler rate matrix (3) are singular (Assumption 2).
pub const MAX_INITIAL_TILT: f64 = 1.5;

/// Checks an initial state; the error names the field (`"initial_state.position[0]"`, ...,
/// `"initial_state.attitude[1]"`, `"initial_state.attitude_rate[2]"`) and its range: position
/// within `MAX_INITIAL_POSITION`, velocity within `MAX_INITIAL_VELOCITY`, roll and pitch within
/// `MAX_INITIAL_TILT`, yaw within `MAX_INITIAL_YAW`, rates within `MAX_INITIAL_RATE`, all finite
/// (a zero quaternion gives NaN angles, reported here).
pub fn check_initial_state(s: &State<f64>) -> Result<(), SimError> {
    const P: [&str; 3] = component_names!("initial_state.position");
    const V: [&str; 3] = component_names!("initial_state.velocity");
    const A: [&str; 3] = component_names!("initial_state.attitude");
    const R: [&str; 3] = component_names!("initial_state.attitude_rate");
    let within = |names: &[&'static str; 3], v: &Vector3<f64>, max: [f64; 3], valid| {
        for ((name, x), m) in names.iter().zip(v.iter()).zip(max) {
            SimError::check(name, *x, -m, m, valid)?;
        }
        Ok::<(), SimError>(())
    };
    within(
        &P,
        &s.position,
        [MAX_INITIAL_POSITION; 3],
        "finite, in [-1e4, 1e4] [m]",
    )?;
    within(
        &V,
        &s.velocity,
        [MAX_INITIAL_VELOCITY; 3],
        "finite, in [-100, 100] [m/s]",
    )?;
    within(
        &A,
        &s.attitude,
        [MAX_INITIAL_TILT, MAX_INITIAL_TILT, MAX_INITIAL_YAW],
        "finite; roll and pitch in [-1.5, 1.5], yaw in [-100, 100] [rad]",
    )?;
    within(
        &R,
        &s.attitude_rate,
        [MAX_INITIAL_RATE; 3],
        "finite, in [-100, 100] [rad/s]",
    )
}

/// `Some(n)` if `x / step` is within [`MULTIPLE_TOL`] (relative) of the integer `n >= 1`.
pub(crate) fn nearest_multiple(x: f64, step: f64) -> Option<usize> {
    let r = x / step;
    let n = r.round();
    if n >= 1.0 && (r - n).abs() <= MULTIPLE_TOL * n {
        Some(n as usize)
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_config_is_valid() {
        for s in Scenario::ALL {
            for law in LawKind::ALL {
                let c = SimConfig::paper(s, law);
                assert!(c.validate().is_ok(), "{s:?} {law:?}: {:?}", c.validate());
            }
        }
        let c = SimConfig::paper(Scenario::Step, LawKind::InverseOptimal);
        assert_eq!(c.ticks(), 10_000);
        assert_eq!(c.substeps(), 1);
    }

    #[test]
    fn names_round_trip() {
        for s in Scenario::ALL {
            assert_eq!(Scenario::from_name(s.name()), Some(s));
        }
        for m in [ModelKind::Paper, ModelKind::Rigid] {
            assert_eq!(ModelKind::from_name(m.name()), Some(m));
        }
        assert_eq!(Scenario::from_name("compare"), None);
        assert_eq!(ModelKind::from_name("Paper"), None);
    }

    fn field_of(c: &SimConfig) -> &'static str {
        match c.validate() {
            Err(SimError::InvalidConfig { field, .. }) => field,
            other => panic!("expected InvalidConfig, got {other:?}"),
        }
    }

    /// A plant heavier-pulled than the model: range checked with the field named; the paper's
    /// step settles below the setpoint by the offset the altitude law needs to make up the
    /// unseen `(scale - 1) m g`, which integral action removes; a scale of 1 is the default.
    #[test]
    fn gravity_scale_is_checked_and_acts_on_the_plant_only() {
        let base = SimConfig::paper(Scenario::Step, LawKind::InverseOptimal);
        for bad in [0.49, 2.01, f64::NAN, f64::INFINITY] {
            let c = SimConfig {
                gravity_scale: bad,
                ..base.clone()
            };
            match c.validate() {
                Err(e @ SimError::InvalidConfig { field, .. }) => {
                    assert_eq!(field, "gravity_scale");
                    assert!(e.to_string().contains("[0.5, 2]"), "{e}");
                }
                other => panic!("{bad}: expected InvalidConfig, got {other:?}"),
            }
        }
        let g = base.design.vehicle.gravity;
        let heavy = SimConfig {
            gravity_scale: 1.05,
            ..base.clone()
        };
        assert_eq!(heavy.plant_params().vehicle.gravity, 1.05 * g);
        assert_eq!(
            heavy.plant_params().vehicle.mass,
            base.plant_params().vehicle.mass
        );
        let final_z = |c: &SimConfig| {
            let r = crate::simulate(c, &mut crate::NullSink).unwrap();
            r.trace.position.last().unwrap()[2] - r.trace.position_ref.last().unwrap()[2]
        };
        assert!(final_z(&base).abs() < 1e-3);
        let offset = final_z(&heavy);
        assert!(offset < -0.01, "{offset}");
        let mut integral = heavy.clone();
        integral.design.integral = quadctl_core::IntegralAction::on(g);
        let with_integral = final_z(&SimConfig {
            duration: 30.0,
            ..integral
        });
        assert!(
            with_integral.abs() < 0.1 * offset.abs(),
            "{with_integral} vs {offset}"
        );
    }

    #[test]
    fn validate_names_the_field() {
        let base = SimConfig::paper(Scenario::Step, LawKind::InverseOptimal);
        assert_eq!(
            field_of(&SimConfig {
                dt: 0.0,
                ..base.clone()
            }),
            "dt"
        );
        assert_eq!(
            field_of(&SimConfig {
                dt: f64::NAN,
                ..base.clone()
            }),
            "dt"
        );
        assert_eq!(
            field_of(&SimConfig {
                duration: 0.0,
                ..base.clone()
            }),
            "duration"
        );
        assert_eq!(
            field_of(&SimConfig {
                duration: 4000.0,
                ..base.clone()
            }),
            "duration"
        );
        assert_eq!(
            field_of(&SimConfig {
                control_period: 5e-4,
                ..base.clone()
            }),
            "control_period"
        );
        assert_eq!(
            field_of(&SimConfig {
                dt: 3e-4,
                ..base.clone()
            }),
            "control_period"
        );
        assert_eq!(
            field_of(&SimConfig {
                dt: 1e-6,
                control_period: 1e-6,
                ..base.clone()
            }),
            "duration"
        );
        let rigid = SimConfig {
            model: ModelKind::Rigid,
            dt: 0.01,
            control_period: 0.01,
            rotor_time_constant: 0.01,
            ..base.clone()
        };
        assert_eq!(field_of(&rigid), "dt");
        let events = Events::new(&[crate::events::Event::mass_step(10.5, 1.2)]).unwrap();
        assert_eq!(
            field_of(&SimConfig {
                events,
                ..base.clone()
            }),
            "events[0].t"
        );
        let design = Design {
            gamma_z: -1.0,
            ..Design::paper()
        };
        assert!(matches!(
            SimConfig {
                design,
                ..base.clone()
            }
            .validate(),
            Err(SimError::Design(_))
        ));
    }

    #[test]
    fn multiples_within_tolerance() {
        let c = SimConfig {
            dt: 2.5e-4,
            control_period: 1e-3,
            duration: 0.3,
            ..SimConfig::paper(Scenario::Step, LawKind::InverseOptimal)
        };
        assert!(c.validate().is_ok());
        assert_eq!(c.substeps(), 4);
        assert_eq!(c.ticks(), 300);
        // Not a multiple: rounds up.
        let c = SimConfig {
            duration: 0.3004,
            ..c
        };
        assert_eq!(c.ticks(), 301);
    }
}
