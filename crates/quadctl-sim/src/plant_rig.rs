//! The simulated plant as a run drives it, in one place, so that the closed loop
//! ([`crate::runner`]) and the open-loop plant ([`crate::open_loop`]) are the same code: the
//! plant model rebuilt at each timed event, the integrator with its substeps, the wind process
//! and the measurement noise, each with the run's seeded random stream.
//!
//! One control tick `k`, `t_k = k T_c`, in the order the runner has always used:
//!
//! ```text
//! begin_tick(k):   k > 0: wind gusts advance one period;  events due at k: plant rebuilt,
//!                  mean wind set
//! measure(truth):  + one draw of sensor noise (if any)
//! integrate(x, u): T_c / dt steps of dt under the held input u (command + wind)
//! ```

use crate::config::SimConfig;
use crate::disturbance::{SensorNoise, WindProcess};
use crate::error::SimError;
use crate::events::{self, AppliedEvent, EventEffects, EventedPlant};
use crate::integrator::Integrator;
use crate::paper_model::PaperModel;
use crate::plant::{Plant, PlantInput, PlantParams};
use crate::rigid_body::RigidBody;
use crate::rng::Rng;
use quadctl_core::{Command, State};

/// Stream id of the wind gusts in [`Rng::new`].
const STREAM_WIND: u64 = 1;
/// Stream id of the sensor noise in [`Rng::new`].
const STREAM_NOISE: u64 = 2;

/// A plant model that can be built from the parameters at `t = 0` and the events' effects so
/// far: the bare models ignore the effects they cannot express (no events: never any), the
/// evented wrapper adds them.
pub trait BuildPlant: Plant + Sized {
    /// The plant for the parameters `initial` under `effects`.
    fn build(initial: &PlantParams, effects: &EventEffects) -> Self;
}

impl BuildPlant for PaperModel {
    fn build(initial: &PlantParams, effects: &EventEffects) -> Self {
        Self::new(effects.plant_params(initial))
    }
}

impl BuildPlant for RigidBody {
    fn build(initial: &PlantParams, effects: &EventEffects) -> Self {
        Self::new(effects.plant_params(initial))
    }
}

impl<P> BuildPlant for EventedPlant<P>
where
    P: BuildPlant,
    P::State: events::AddAcceleration,
{
    fn build(initial: &PlantParams, effects: &EventEffects) -> Self {
        Self::new(P::build(initial, effects), effects)
    }
}

/// The plant of one run with everything that changes it over time. `EVENTS` false (the run has
/// no events) compiles the event handling out, so that the plant is never rebuilt.
#[derive(Debug, Clone)]
pub(crate) struct Rig<const EVENTS: bool, P, I> {
    /// The plant model under the events applied so far.
    pub(crate) plant: P,
    /// Its parameters at `t = 0`.
    initial: PlantParams,
    integrator: I,
    schedule: Vec<AppliedEvent>,
    /// Index of the next event to apply.
    next_event: usize,
    /// Its tick (`usize::MAX`: none left).
    event_tick: usize,
    wind: WindProcess,
    noise: SensorNoise,
    /// `noise.is_active()`.
    noisy: bool,
    noise_rng: Rng,
    /// Integration steps per control period.
    pub(crate) substeps: usize,
    /// Integration step [s].
    pub(crate) h: f64,
}

impl<const EVENTS: bool, P, I> Rig<EVENTS, P, I>
where
    P: BuildPlant,
    I: Integrator<P::State>,
{
    /// The plant `config` describes at `t = 0` (`config` validated), with `integrator`.
    pub(crate) fn new(config: &SimConfig, integrator: I) -> Self {
        let initial = crate::runner::plant_params(config);
        let plant = P::build(&initial, &EventEffects::initial(config.options.wind.mean));
        let schedule = events::schedule(config);
        let event_tick = schedule.first().map_or(usize::MAX, |e| e.tick);
        let tc = config.control_period;
        let substeps = config.substeps();
        Self {
            plant,
            initial,
            integrator,
            schedule,
            next_event: 0,
            event_tick,
            wind: WindProcess::new(&config.options.wind, tc, Rng::new(config.seed, STREAM_WIND)),
            noise: config.options.noise,
            noisy: config.options.noise.is_active(),
            noise_rng: Rng::new(config.seed, STREAM_NOISE),
            substeps,
            h: tc / substeps as f64,
        }
    }

    /// The top of control tick `k` (ticks in order, each once): the gusts advance (for
    /// `k > 0`) and the events due at `k` act, each handed to `on_event` after it acted.
    #[inline]
    pub(crate) fn begin_tick<E>(
        &mut self,
        k: usize,
        mut on_event: impl FnMut(&AppliedEvent) -> Result<(), E>,
    ) -> Result<(), E> {
        if k > 0 {
            self.wind.advance();
        }
        if EVENTS && k == self.event_tick {
            while let Some(event) = self.schedule.get(self.next_event).filter(|e| e.tick == k) {
                self.plant = P::build(&self.initial, &event.effects);
                self.wind.set_mean(event.effects.wind_mean);
                on_event(event)?;
                self.next_event += 1;
            }
            self.event_tick = self
                .schedule
                .get(self.next_event)
                .map_or(usize::MAX, |e| e.tick);
        }
        Ok(())
    }

    /// The measured state: `truth` plus one draw of the sensor noise (attitude and rates too
    /// when `attitude_too`), or `truth` itself without noise.
    #[inline]
    pub(crate) fn measure(&mut self, truth: &State<f64>, attitude_too: bool) -> State<f64> {
        let mut measured = *truth;
        if self.noisy {
            self.noise
                .corrupt(&mut measured, &mut self.noise_rng, attitude_too);
        }
        measured
    }

    /// The input held over this tick: `command` under the wind now.
    #[inline]
    pub(crate) fn input(&self, command: &Command<f64>) -> PlantInput {
        PlantInput::from_command(command, self.wind.velocity())
    }

    /// Integrates `x` over one control period from `t` [s] under `input`; a non-finite state
    /// ends it with [`SimError::NonFinite`] (time at the end of the offending step).
    #[inline]
    pub(crate) fn integrate(
        &mut self,
        x: &mut P::State,
        input: &PlantInput,
        t: f64,
    ) -> Result<(), SimError> {
        let h = self.h;
        for s in 0..self.substeps {
            self.integrator
                .step(&self.plant, t + s as f64 * h, x, input, h);
            if let Err(quantity) = self.plant.check_finite(x) {
                return Err(SimError::NonFinite {
                    t: t + (s + 1) as f64 * h,
                    quantity,
                });
            }
        }
        Ok(())
    }
}
