//! A run's record as a struct of arrays, one sample per control tick, so that Python turns each
//! field into a numpy array without per-element work (`Vec<[f64; 3]>` is one contiguous
//! `n x 3` block of `f64`).
//!
//! The columns are defined once, in the [`crate::trace_fields!`] list below: each line gives the field,
//! its element type, unit, CSV component names (none: not in the CSV), its place in the MCAP
//! log's `/telemetry` message and how a tick fills it. From that list come the [`Trace`] struct,
//! [`Sample`] (one tick), [`Trace::with_capacity`], [`Trace::push`] and the public table
//! [`COLUMNS`] (name, unit, description, telemetry paths, accessors) that the CSV writer and the
//! MCAP sink iterate; the Python bindings expand the same list into `SimResult`'s getters. A new
//! column is one line here (and its property in `python/quadctl/_core.pyi`).

use nalgebra::Vector4;
use quadctl_core::{Command, Reference, State};

/// One column of a [`Trace`]: what [`COLUMNS`] lists.
#[derive(Debug, Clone, Copy)]
pub struct Column {
    /// The field's name, e.g. `"position"`.
    pub name: &'static str,
    /// Unit of every component, e.g. `"m"` (`""` if none).
    pub unit: &'static str,
    /// What the column holds (the field's doc comment).
    pub description: &'static str,
    /// Names of its components in the CSV trace, e.g. `["x", "y", "z"]`; empty if the CSV
    /// leaves the column out.
    pub csv: &'static [&'static str],
    /// Where each component is in a `/telemetry` message of the MCAP log: the dotted path of
    /// each, in order, e.g. `["state.position.x", "state.position.y", "state.position.z"]`; one
    /// path for a scalar column.
    pub telemetry: &'static [&'static str],
    /// The column's data in `trace`.
    pub data: fn(&Trace) -> ColumnData<'_>,
    /// The column's value in one [`Sample`] (`len` 1 in the same layout as [`Column::data`]).
    pub sample: fn(&Sample) -> ColumnData<'_>,
}

/// A column's samples, borrowed: floats (`width` per sample, row-major) or flag bits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ColumnData<'a> {
    /// `len * width` floats; sample `k` is `values[k * width..(k + 1) * width]`.
    Float {
        /// The values, sample after sample.
        values: &'a [f64],
        /// Components per sample (1 for a scalar).
        width: usize,
    },
    /// [`quadctl_core::Flags`] bits, one per sample.
    Flags(&'a [u32]),
}

/// The element types a column can have.
trait AsColumn {
    fn column(v: &[Self]) -> ColumnData<'_>
    where
        Self: Sized;
}

impl AsColumn for f64 {
    fn column(v: &[f64]) -> ColumnData<'_> {
        ColumnData::Float {
            values: v,
            width: 1,
        }
    }
}

impl<const N: usize> AsColumn for [f64; N] {
    fn column(v: &[[f64; N]]) -> ColumnData<'_> {
        ColumnData::Float {
            values: v.as_flattened(),
            width: N,
        }
    }
}

impl AsColumn for u32 {
    fn column(v: &[u32]) -> ColumnData<'_> {
        ColumnData::Flags(v)
    }
}

/// `&["<at>"]` for a scalar column, `&["<at>.<part>", ...]` for a vector one.
macro_rules! telemetry_paths {
    ($at:literal) => {
        &[$at]
    };
    ($at:literal, $($part:ident),+) => {
        &[$(concat!($at, ".", stringify!($part))),+]
    };
}

/// Defines [`Sample`], [`Trace`], its `with_capacity` and `push`, and [`COLUMNS`] from the list
/// of [`crate::trace_fields!`].
macro_rules! trace_columns {
    (
        columns {
            |$t:ident, $s:ident, $r:ident, $c:ident, $w:ident|
            $(
                #[doc = $doc:literal]
                $field:ident: $ty:ty, $unit:literal, [$($csv:literal),*]
                @ $at:literal $({ $($part:ident),+ })?
                <- $push:expr;
            )*
        }
    ) => {
        /// One tick of a [`Trace`]: every column's value at `t_k`, as [`Trace::push`] appends it
        /// (and the MCAP sink writes it into `/telemetry`).
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct Sample {
            $( #[doc = $doc] pub $field: $ty, )*
        }

        impl Sample {
            /// The values of tick `t` (same arguments as [`Trace::push`]).
            #[inline]
            pub fn new(
                t: f64,
                state: &State<f64>,
                reference: &Reference<f64>,
                command: &Command<f64>,
                rotor_speed: &Vector4<f64>,
            ) -> Self {
                let ($t, $s, $r, $c, $w) = (t, state, reference, command, rotor_speed);
                Self { $( $field: $push, )* }
            }
        }

        /// One sample per control tick `t_k = k T_c`, `k = 0..=N`. Every field has the same
        /// length.
        ///
        /// States are the true plant state at `t_k` (the first sample is the initial state);
        /// the command and diagnostics are those the controller computed at `t_k` from the
        /// measured state (they are held over `[t_k, t_k+1)`; the last one is never applied).
        #[derive(Debug, Clone, Default, PartialEq)]
        pub struct Trace {
            $( #[doc = $doc] pub $field: Vec<$ty>, )*
        }

        impl Trace {
            /// An empty trace with room for `samples` samples in every field.
            pub fn with_capacity(samples: usize) -> Self {
                Self { $( $field: Vec::with_capacity(samples), )* }
            }

            /// Appends one tick (no allocation while within the capacity).
            #[inline]
            pub fn push(
                &mut self,
                t: f64,
                state: &State<f64>,
                reference: &Reference<f64>,
                command: &Command<f64>,
                rotor_speed: &Vector4<f64>,
            ) {
                self.push_sample(&Sample::new(t, state, reference, command, rotor_speed));
            }

            /// Appends one tick's values.
            #[inline]
            pub fn push_sample(&mut self, sample: &Sample) {
                $( self.$field.push(sample.$field); )*
            }
        }

        /// Every column of [`Trace`], in field order.
        pub const COLUMNS: &[Column] = &[
            $( Column {
                name: stringify!($field),
                unit: $unit,
                description: $doc.trim_ascii(),
                csv: &[$($csv),*],
                telemetry: telemetry_paths!($at $(, $($part),+)?),
                data: |tr: &Trace| <$ty as AsColumn>::column(&tr.$field),
                sample: |s: &Sample| <$ty as AsColumn>::column(core::slice::from_ref(&s.$field)),
            }, )*
        ];
    };
}

/// Calls `$callback! { <the tokens after the callback> columns { |t, s, r, c, w| ... } }` with
/// the one list of the trace's columns, in field order: the list that defines [`Trace`],
/// [`Sample`] and [`COLUMNS`] here, and from which the Python bindings make `SimResult`'s
/// getters (with these doc comments as docstrings).
///
/// Each line is `doc field: type, unit, [CSV component names] @ "telemetry.path" {components}
/// <- value`: the type is `f64`, `[f64; N]` or `u32` (flag bits); the CSV names are empty if the
/// CSV leaves the column out; the `/telemetry` place is a dotted path, with one member per
/// component for a vector (`@ "state.position" {x, y, z}` puts `x` at `state.position.x`); the
/// value is an expression of the tick's time `t`, true state `s`, reference `r`, command `c`
/// and rotor speeds `w`. A new column is one line here (and its property in `_core.pyi`).
#[macro_export]
macro_rules! trace_fields {
    ($callback:ident $($with:tt)*) => {
        $callback! {
            $($with)*
            columns {
                |t, s, r, c, w|
                /// Time `t_k` [s].
                t: f64, "s", ["t"] @ "t" <- t;
                /// True position `(X, Y, Z)` [m].
                position: [f64; 3], "m", ["x", "y", "z"] @ "state.position" {x, y, z}
                    <- s.position.into();
                /// True velocity [m/s].
                velocity: [f64; 3], "m/s", ["vx", "vy", "vz"] @ "state.velocity" {x, y, z}
                    <- s.velocity.into();
                /// True Euler angles `(phi, theta, psi)` [rad].
                attitude: [f64; 3], "rad", ["roll", "pitch", "yaw"]
                    @ "state.attitude" {roll, pitch, yaw} <- s.attitude.into();
                /// True Euler angle rates [rad/s].
                attitude_rate: [f64; 3], "rad/s", []
                    @ "state.attitude_rate" {roll, pitch, yaw} <- s.attitude_rate.into();
                /// True tilt [rad]: the angle between the body z axis and the earth z axis, `acos(R_33)` with `R_33 = cos(phi) cos(theta)` of the rotation (2), what a tilt limit bounds (its largest value is `Metrics::max_tilt`).
                tilt: f64, "rad", [] @ "state.tilt"
                    <- (s.attitude.x.cos() * s.attitude.y.cos()).clamp(-1.0, 1.0).acos();
                /// Reference position `(x_d, y_d, z_d)` [m].
                position_ref: [f64; 3], "m", ["x_ref", "y_ref", "z_ref"]
                    @ "reference.position" {x, y, z} <- r.position.into();
                /// Reference velocity [m/s].
                velocity_ref: [f64; 3], "m/s", [] @ "reference.velocity" {x, y, z}
                    <- r.velocity.into();
                /// Reference attitude `(phi_d, theta_d, psi_d)` [rad] (after the tilt limit).
                attitude_ref: [f64; 3], "rad", ["roll_ref", "pitch_ref", "yaw_ref"]
                    @ "diagnostics.attitude_ref" {roll, pitch, yaw}
                    <- c.diagnostics.attitude_ref.into();
                /// Commanded thrust `u1` [N].
                thrust: f64, "N", ["u1"] @ "command.u1" <- c.wrench.thrust;
                /// Commanded torques `(u2, u3, u4)` [N m].
                torque: [f64; 3], "N m", ["u2", "u3", "u4"] @ "command" {u2, u3, u4}
                    <- c.wrench.torque.into();
                /// Rotor speeds `Omega_i` [rad/s]: the plant's (rigid model) or the mixer's for the command (paper model, which has no rotors).
                rotor_speed: [f64; 4], "rad/s", ["omega1", "omega2", "omega3", "omega4"]
                    @ "command.rotor_speed" {r1, r2, r3, r4} <- (*w).into();
                /// `chi_z = [z - z_d, zdot - zdot_d]` (14), from the measured state.
                chi_z: [f64; 2], "", [] @ "diagnostics.chi_z" {z, vz}
                    <- c.diagnostics.position.chi_z.into();
                /// `chi_p = [x - x_d, y - y_d, xdot - xdot_d, ydot - ydot_d]` (36), from the measured state.
                chi_p: [f64; 4], "", [] @ "diagnostics.chi_p" {x, y, vx, vy}
                    <- c.diagnostics.position.chi_p.into();
                /// `(int e_x, int e_y, int e_z)` [m s] the law used (integral action; zero without).
                integral: [f64; 3], "m s", [] @ "diagnostics.integral" {x, y, z}
                    <- c.diagnostics.position.integral.into();
                /// `V_z = chi_z^T P_z chi_z` (Theorem 1), over the augmented `chi_z` with integral action.
                lyapunov_z: f64, "", ["lyapunov_z"] @ "diagnostics.V_z"
                    <- c.diagnostics.position.lyapunov_z;
                /// `V_p = chi_p^T P_p chi_p` (Theorem 2).
                lyapunov_p: f64, "", ["lyapunov_p"] @ "diagnostics.V_p"
                    <- c.diagnostics.position.lyapunov_p;
                /// Pseudo altitude input `v1` [N] (17).
                v1: f64, "N", [] @ "diagnostics.v1" <- c.diagnostics.position.v1;
                /// `gamma_alt = T1^2 gamma_z` (19).
                gamma_alt: f64, "", [] @ "diagnostics.gamma_alt"
                    <- c.diagnostics.position.gamma_alt;
                /// Position input `u_p = [u11, u22]` (39).
                u_p: [f64; 2], "", [] @ "diagnostics.u_p" {u11, u22}
                    <- c.diagnostics.position.u_p.into();
                /// `gamma_p u1~^2`, the scalar of `Gamma_p` (41).
                gamma_pos: f64, "", [] @ "diagnostics.gamma_pos"
                    <- c.diagnostics.position.gamma_pos;
                /// Every guard and limit that acted ([`quadctl_core::Flags`] bits).
                flags: u32, "", ["flags"] @ "diagnostics.flags" <- c.diagnostics.flags.0;
            }
        }
    };
}

trace_fields!(trace_columns);

impl Trace {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True if there is no sample.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Tracking error `position - position_ref` [m] of sample `k`, or `None` past the end.
    pub fn error(&self, k: usize) -> Option<[f64; 3]> {
        let p = self.position.get(k)?;
        let r = self.position_ref.get(k)?;
        Some([p[0] - r[0], p[1] - r[1], p[2] - r[2]])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_covers_every_field_with_its_data() {
        let mut tr = Trace::with_capacity(2);
        let state = State::at_rest(nalgebra::Vector3::new(1.0, 2.0, 3.0));
        let reference = Reference::setpoint(nalgebra::Vector3::new(0.0, 0.0, 1.0));
        let mut controller = quadctl_core::Controller::paper().unwrap();
        let command = controller.step(&state, &reference, 1e-3);
        tr.push(0.5, &state, &reference, &command, &Vector4::repeat(300.0));
        assert_eq!(COLUMNS.len(), 22);
        let names: Vec<&str> = COLUMNS.iter().map(|c| c.name).collect();
        assert_eq!(names[..3], ["t", "position", "velocity"]);
        for c in COLUMNS {
            match (c.data)(&tr) {
                ColumnData::Float { values, width } => {
                    assert_eq!(values.len(), width, "{}", c.name);
                    assert!(c.csv.is_empty() || c.csv.len() == width, "{}", c.name);
                }
                ColumnData::Flags(f) => assert_eq!(f, tr.flags.as_slice()),
            }
            assert!(!c.description.is_empty() && !c.description.starts_with(' '));
            // One tick's value is the trace's only row, with one telemetry path per component.
            let sample = Sample::new(0.5, &state, &reference, &command, &Vector4::repeat(300.0));
            assert_eq!((c.sample)(&sample), (c.data)(&tr), "{}", c.name);
            let width = match (c.sample)(&sample) {
                ColumnData::Float { width, .. } => width,
                ColumnData::Flags(_) => 1,
            };
            assert_eq!(c.telemetry.len(), width, "{}", c.name);
        }
        let position = COLUMNS.iter().find(|c| c.name == "position").unwrap();
        assert_eq!(
            (position.data)(&tr),
            ColumnData::Float {
                values: &[1.0, 2.0, 3.0],
                width: 3
            }
        );
        assert_eq!(position.unit, "m");
    }

    /// The tilt column is the angle between body z and earth z, and its largest value is the
    /// metric `max_tilt` (which the metrics read off this column).
    #[test]
    fn tilt_is_the_angle_to_the_vertical_and_its_max_is_the_metric() {
        let mut tr = Trace::with_capacity(3);
        let reference = Reference::setpoint(nalgebra::Vector3::zeros());
        let mut controller = quadctl_core::Controller::paper().unwrap();
        for (roll, pitch) in [(0.0, 0.0), (0.3, 0.0), (0.2, -0.4)] {
            let mut state = State::at_rest(nalgebra::Vector3::zeros());
            state.attitude = nalgebra::Vector3::new(roll, pitch, 1.0);
            let command = controller.step(&state, &reference, 1e-3);
            tr.push(0.0, &state, &reference, &command, &Vector4::zeros());
        }
        assert_eq!(tr.tilt[0], 0.0);
        // A roll alone tilts body z by the roll angle (yaw turns it about e_z: no tilt).
        assert!((tr.tilt[1] - 0.3).abs() < 1e-15);
        // Body z in the earth frame is the third column of R (2) (taken at zero yaw, which
        // keeps its angle to e_z).
        let (roll, pitch) = (0.2f64, -0.4f64);
        let body_z = nalgebra::Vector3::new(
            pitch.sin() * roll.cos(),
            -roll.sin(),
            pitch.cos() * roll.cos(),
        );
        let angle = body_z.angle(&nalgebra::Vector3::z());
        assert!(
            (tr.tilt[2] - angle).abs() < 1e-12,
            "{} vs {angle}",
            tr.tilt[2]
        );
        let metrics = crate::Metrics::from_trace(
            &tr,
            &nalgebra::Matrix2::identity(),
            &nalgebra::Matrix4::identity(),
        );
        let max = tr.tilt.iter().copied().fold(0.0f64, f64::max);
        assert_eq!(max.to_bits(), metrics.max_tilt.to_bits());
    }
}
