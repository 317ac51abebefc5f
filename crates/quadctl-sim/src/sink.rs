//! Where a simulation run's ticks go: the [`Sink`] trait the runner is written against, the
//! records it receives ([`RunInfo`] once, [`TickRecord`] every tick) and the error type of all
//! sinks ([`LogError`]).
//!
//! The runner owns the loop and injects a sink (CONVENTIONS.md: "Logging is an injected sink").
//! A run calls, in this order:
//!
//! ```text
//! begin(&RunInfo)  ->  record(&TickRecord) x N  ->  finish()
//! ```
//!
//! with [`Sink::event`] for each timed event ([`crate::events`]) just before the `record` of the
//! tick at which it acts.
//!
//! [`NullSink`] discards everything; [`Tee`] feeds two sinks; `&mut S` and `Box<S>` are sinks
//! whenever `S` is, so a runner can borrow a sink or take a `Box<dyn Sink>`. The MCAP file sink is
//! [`crate::mcap_sink::McapSink`].

use crate::events::AppliedEvent;
use nalgebra::{Vector3, Vector4};
use quadctl_core::{Command, Reference, State, Vehicle};

/// What a run is, handed to [`Sink::begin`] once before the first tick.
#[derive(Debug, Clone, Copy)]
pub struct RunInfo<'a> {
    /// Scenario name, e.g. `"step"` or `"ascending_circle"` (free text, may be empty).
    pub scenario: &'a str,
    /// Controller name, e.g. `"inverse_optimal"`, `"lqr"`, `"pd"` (free text, may be empty).
    pub controller: &'a str,
    /// Plant model name, e.g. `"paper"` (free text, may be empty).
    pub model: &'a str,
    /// Integration step of the plant [s], > 0.
    pub dt: f64,
    /// Period of the control loop [s], > 0 (a multiple of `dt` in the runner).
    pub control_period: f64,
    /// The reference path sampled in space, earth frame, z up [m]; drawn once as a line. May be
    /// empty (a setpoint scenario has nothing to draw).
    pub reference_path: &'a [Vector3<f64>],
    /// The plant's state at `t = 0` (the first tick's true state, before any measurement
    /// noise).
    pub initial_state: State<f64>,
    /// The simulated vehicle at `t = 0` (after any parameter mismatch): its airframe is the one
    /// drawn.
    pub vehicle: Vehicle<f64>,
}

/// One tick of a run, handed to [`Sink::record`]. Everything is borrowed: a sink copies what it
/// keeps.
#[derive(Debug, Clone, Copy)]
pub struct TickRecord<'a> {
    /// Simulation time [s], finite, >= 0 and non-decreasing from one tick to the next.
    pub t: f64,
    /// True plant state (position [m], velocity [m/s], attitude [rad], attitude rate [rad/s]).
    pub state: &'a State<f64>,
    /// The state the controller saw (after any measurement noise or delay), same units.
    pub measured: &'a State<f64>,
    /// The reference at `t`.
    pub reference: &'a Reference<f64>,
    /// The command applied during this tick, with its diagnostics.
    pub command: &'a Command<f64>,
    /// Actual rotor speeds `Omega_i` [rad/s], each >= 0 (after any rotor dynamics in the plant).
    pub rotor_speed: &'a Vector4<f64>,
}

/// Why a sink failed. Every variant is a distinct cause; there is no catch-all.
#[derive(Debug, thiserror::Error)]
pub enum LogError {
    /// Writing or flushing the underlying file or stream failed.
    #[error("log I/O: {0}")]
    Io(#[from] std::io::Error),
    /// The MCAP writer failed (it wraps I/O errors that happen inside a compressed chunk; the
    /// message then ends with the I/O error's own, e.g. the file and the OS error).
    #[error("MCAP: {}", mcap_message(.0))]
    Mcap(#[from] mcap::McapError),
    /// A message or schema could not be serialized to JSON.
    #[error("JSON serialization: {0}")]
    Json(#[from] serde_json::Error),
    /// [`Sink::record`] was called before [`Sink::begin`].
    #[error("record() called before begin()")]
    NotStarted,
    /// [`Sink::begin`] was called a second time.
    #[error("begin() called twice")]
    AlreadyStarted,
    /// [`Sink::begin`] or [`Sink::record`] was called after [`Sink::finish`].
    #[error("begin() or record() called after finish()")]
    Finished,
    /// A tick time that cannot be a log time: not finite, negative, or beyond `u64` nanoseconds
    /// (about 584 years).
    #[error("tick time t = {t} s is not a finite time in [0, 1.8e10] s")]
    BadTime {
        /// The offending time [s].
        t: f64,
    },
    /// A tick time earlier than the previous tick's: log times must be monotonic.
    #[error("tick time went backwards: t = {t} s after {previous} s")]
    TimeWentBackwards {
        /// The offending time [s].
        t: f64,
        /// The previous tick's time [s].
        previous: f64,
    },
}

/// The MCAP error's message, followed by the wrapped I/O error's, which `McapError`'s own
/// message leaves out ("I/O error from writing, or reading a compression stream").
fn mcap_message(e: &mcap::McapError) -> String {
    match e {
        mcap::McapError::Io(io) => format!("{e}: {io}"),
        other => other.to_string(),
    }
}

/// Receives a run: [`begin`](Sink::begin) once, [`record`](Sink::record) every tick,
/// [`finish`](Sink::finish) once at the end.
///
/// `record` runs once per tick: an implementation should not allocate there in steady state
/// (reuse buffers) and should return an error rather than panic.
pub trait Sink {
    /// Starts a run. Called once, before the first [`Sink::record`].
    fn begin(&mut self, info: &RunInfo<'_>) -> Result<(), LogError>;
    /// Records one tick.
    fn record(&mut self, rec: &TickRecord<'_>) -> Result<(), LogError>;
    /// Records a timed event, called just before the [`Sink::record`] of the tick `event.t` at
    /// which it acts. The default ignores it.
    fn event(&mut self, event: &AppliedEvent) -> Result<(), LogError> {
        let _ = event;
        Ok(())
    }
    /// Ends the run and flushes everything. What a second call does is up to the sink; every
    /// sink in this crate makes it a no-op that returns `Ok(())`.
    fn finish(&mut self) -> Result<(), LogError>;
}

/// A sink that discards everything and never fails.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct NullSink;

impl Sink for NullSink {
    #[inline]
    fn begin(&mut self, _info: &RunInfo<'_>) -> Result<(), LogError> {
        Ok(())
    }
    #[inline]
    fn record(&mut self, _rec: &TickRecord<'_>) -> Result<(), LogError> {
        Ok(())
    }
    #[inline]
    fn finish(&mut self) -> Result<(), LogError> {
        Ok(())
    }
}

/// `Sink` for a pointer to a sink (`&mut S`, `Box<S>`): every call goes to the pointee.
macro_rules! forward_sink {
    ($($ptr:ty),+) => {$(
        impl<S: Sink + ?Sized> Sink for $ptr {
            #[inline]
            fn begin(&mut self, info: &RunInfo<'_>) -> Result<(), LogError> {
                (**self).begin(info)
            }
            #[inline]
            fn record(&mut self, rec: &TickRecord<'_>) -> Result<(), LogError> {
                (**self).record(rec)
            }
            #[inline]
            fn event(&mut self, event: &AppliedEvent) -> Result<(), LogError> {
                (**self).event(event)
            }
            #[inline]
            fn finish(&mut self) -> Result<(), LogError> {
                (**self).finish()
            }
        }
    )+};
}
forward_sink!(&mut S, Box<S>);

/// Feeds every call to two sinks, first `.0` then `.1` (e.g. an in-memory trace and an MCAP file).
///
/// Both sinks are always called, even when the first fails, so that one failing sink does not
/// starve the other (in particular `finish` always reaches both). The first error is returned;
/// if only the second sink fails, its error is returned.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Tee<A, B>(pub A, pub B);

impl<A, B> Tee<A, B> {
    /// The two sinks back.
    pub fn into_inner(self) -> (A, B) {
        (self.0, self.1)
    }
}

/// The first error of two results.
#[inline]
fn first_error(a: Result<(), LogError>, b: Result<(), LogError>) -> Result<(), LogError> {
    a.and(b)
}

impl<A: Sink, B: Sink> Sink for Tee<A, B> {
    fn begin(&mut self, info: &RunInfo<'_>) -> Result<(), LogError> {
        let a = self.0.begin(info);
        let b = self.1.begin(info);
        first_error(a, b)
    }
    fn record(&mut self, rec: &TickRecord<'_>) -> Result<(), LogError> {
        let a = self.0.record(rec);
        let b = self.1.record(rec);
        first_error(a, b)
    }
    fn event(&mut self, event: &AppliedEvent) -> Result<(), LogError> {
        let a = self.0.event(event);
        let b = self.1.event(event);
        first_error(a, b)
    }
    fn finish(&mut self) -> Result<(), LogError> {
        let a = self.0.finish();
        let b = self.1.finish();
        first_error(a, b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use quadctl_core::{Diagnostics, Flags, PositionOutput, Wrench};

    /// Counts calls; fails `record` on the tick whose index is `fail_at`.
    #[derive(Debug, Default)]
    struct Counting {
        begun: usize,
        records: usize,
        events: usize,
        finished: usize,
        fail_at: Option<usize>,
    }

    impl Sink for Counting {
        fn begin(&mut self, _info: &RunInfo<'_>) -> Result<(), LogError> {
            self.begun += 1;
            Ok(())
        }
        fn record(&mut self, _rec: &TickRecord<'_>) -> Result<(), LogError> {
            let index = self.records;
            self.records += 1;
            if self.fail_at == Some(index) {
                return Err(LogError::NotStarted);
            }
            Ok(())
        }
        fn event(&mut self, _event: &AppliedEvent) -> Result<(), LogError> {
            self.events += 1;
            Ok(())
        }
        fn finish(&mut self) -> Result<(), LogError> {
            self.finished += 1;
            Ok(())
        }
    }

    fn command() -> Command<f64> {
        let wrench = Wrench {
            thrust: 9.806,
            torque: Vector3::zeros(),
        };
        Command {
            wrench,
            rotor_speed_sq: Vector4::repeat(78_322.0),
            diagnostics: Diagnostics {
                position: PositionOutput {
                    thrust: 9.806,
                    roll_ref: 0.0,
                    pitch_ref: 0.0,
                    chi_z: nalgebra::Vector2::zeros(),
                    chi_p: Vector4::zeros(),
                    integral: Vector3::zeros(),
                    lyapunov_z: 0.0,
                    lyapunov_p: 0.0,
                    v1: 0.0,
                    u_p: nalgebra::Vector2::zeros(),
                    gamma_alt: 0.03,
                    gamma_pos: 0.1,
                    flags: Flags::NONE,
                },
                attitude_ref: Vector3::zeros(),
                attitude_error: Vector3::zeros(),
                achieved: wrench,
                residual: Wrench::zero(),
                flags: Flags::NONE,
            },
        }
    }

    /// Drives `sink` through `ticks` ticks and finish, returning the first error.
    fn drive(sink: &mut dyn Sink, ticks: usize) -> Result<(), LogError> {
        let state = State::at_rest(Vector3::zeros());
        let reference = Reference::setpoint(Vector3::new(1.0, 1.0, 1.0));
        let command = command();
        let rotor_speed = Vector4::repeat(279.86);
        let info = RunInfo {
            scenario: "unit",
            controller: "none",
            model: "none",
            dt: 1e-3,
            control_period: 1e-3,
            reference_path: &[],
            initial_state: state,
            vehicle: quadctl_core::Vehicle::paper(),
        };
        sink.begin(&info)?;
        let mut result = Ok(());
        for i in 0..ticks {
            let rec = TickRecord {
                t: i as f64 * 1e-3,
                state: &state,
                measured: &state,
                reference: &reference,
                command: &command,
                rotor_speed: &rotor_speed,
            };
            if let Err(e) = sink.record(&rec) {
                result = Err(e);
            }
        }
        sink.finish()?;
        result
    }

    #[test]
    fn null_sink_accepts_everything() {
        assert!(drive(&mut NullSink, 10).is_ok());
        let mut boxed: Box<dyn Sink> = Box::new(NullSink);
        assert!(drive(&mut boxed, 3).is_ok());
    }

    #[test]
    fn mut_ref_forwards_to_the_sink() {
        let mut counting = Counting::default();
        {
            let mut by_ref = &mut counting;
            drive(&mut by_ref, 7).unwrap();
        }
        assert_eq!(
            (counting.begun, counting.records, counting.finished),
            (1, 7, 1)
        );
    }

    #[test]
    fn tee_calls_both_even_when_the_first_fails() {
        let first = Counting {
            fail_at: Some(2),
            ..Counting::default()
        };
        let mut tee = Tee(first, Counting::default());
        let result = drive(&mut tee, 5);
        assert!(matches!(result, Err(LogError::NotStarted)));
        let (a, b) = tee.into_inner();
        assert_eq!((a.begun, a.records, a.finished), (1, 5, 1));
        assert_eq!((b.begun, b.records, b.finished), (1, 5, 1));
    }

    #[test]
    fn events_reach_both_sides_of_a_tee_through_references_and_boxes() {
        use crate::events::{Event, EventEffects};
        let applied = AppliedEvent {
            tick: 3,
            t: 3e-3,
            event: Event::mass_step(3e-3, 1.2),
            effects: EventEffects::initial([0.0; 3]),
        };
        let mut tee = Tee(Counting::default(), Box::new(Counting::default()));
        {
            // Through the `&mut S` impl (and `Box<S>` for the second sink).
            let mut by_ref = &mut tee;
            Sink::event(&mut by_ref, &applied).unwrap();
            Sink::event(&mut by_ref, &applied).unwrap();
        }
        let (a, b) = tee.into_inner();
        assert_eq!((a.events, b.events), (2, 2));
        // The default implementation accepts and ignores events.
        assert!(NullSink.event(&applied).is_ok());
    }

    #[test]
    fn tee_reports_the_second_sinks_error() {
        let second = Counting {
            fail_at: Some(0),
            ..Counting::default()
        };
        let mut tee = Tee(NullSink, second);
        assert!(matches!(drive(&mut tee, 2), Err(LogError::NotStarted)));
    }

    #[test]
    fn errors_display_their_cause() {
        let e = LogError::from(std::io::Error::other("disk full"));
        assert_eq!(e.to_string(), "log I/O: disk full");
        let e = LogError::from(mcap::McapError::Io(std::io::Error::other("disk full")));
        assert_eq!(
            e.to_string(),
            "MCAP: I/O error from writing, or reading a compression stream: disk full"
        );
        let e = LogError::TimeWentBackwards {
            t: 0.5,
            previous: 1.0,
        };
        assert_eq!(
            e.to_string(),
            "tick time went backwards: t = 0.5 s after 1 s"
        );
    }
}
