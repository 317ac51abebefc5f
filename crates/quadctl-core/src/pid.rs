//! The attitude PID of the paper's Section 4.1 (Table 1).
//!
//! The position law hands the attitude loop a reference attitude `(phi_d, theta_d, psi_d)`; this
//! PID turns the attitude error into the body torques `(u2, u3, u4)` of (52):
//!
//! ```text
//! e_phi = phi_d - phi,   e_theta = theta_d - theta,   e_psi = wrap(psi_d - psi)
//! u2 = Kp_phi   e_phi   + Kd_phi   de_phi/dt   + Ki_phi   int e_phi   dt
//! u3 = Kp_theta e_theta + Kd_theta de_theta/dt + Ki_theta int e_theta dt
//! u4 = Kp_psi   e_psi   + Kd_psi   de_psi/dt   + Ki_psi   int e_psi   dt
//! ```
//!
//! Section 2's names are used throughout: `phi` = roll (x), `theta` = pitch (y), `psi` = yaw (z);
//! every `Vector3` here is ordered `(roll, pitch, yaw)`.

use crate::bound::{Bound, Bounds};
use crate::error::DesignError;
use crate::guard::finite_or_zero;
use crate::real::Real;
use crate::vehicle::Vehicle;
use nalgebra::Vector3;

/// Floor on the time step used by the [`DerivativePolicy::OnError`] backward difference of the
/// reference [s].
///
/// The caller guarantees `dt > 0`, but a tiny `dt` would turn an ordinary reference change into a
/// huge (or infinite) reference rate. Below this floor the difference is divided by the floor
/// instead, so the reference rate is bounded by `|Delta ref| / 1e-6 s`. At the paper's 1 ms sample
/// time the floor never acts.
pub const MIN_DIFFERENCE_DT: f64 = 1e-6;

/// Wraps an angle [rad] to `(-pi, pi]`.
///
/// ```text
/// wrap(a) = a - 2 pi ceil((a - pi) / (2 pi))
/// ```
///
/// Finite input gives a result in `(-pi, pi]`; non-finite input gives 0. For `|a|` beyond about
/// `1 / EPS` radians the float spacing exceeds `2 pi` and the result, though in range, carries no
/// information.
#[inline]
pub fn wrap_angle<T: Real>(a: T) -> T {
    let pi = T::pi();
    if !a.is_finite() {
        return T::zero();
    }
    if a > -pi && a <= pi {
        return a;
    }
    let two_pi = T::two_pi();
    let mut w = a - two_pi * ((a - pi) / two_pi).ceil();
    // The quotient's rounding can land one period off at the edges.
    if w > pi {
        w -= two_pi;
    } else if w <= -pi {
        w += two_pi;
    }
    if w > -pi && w <= pi { w } else { T::zero() }
}

/// The largest attitude error [rad] for which a vehicle-derived attitude loop stays linear: its
/// proportional torque `Kp e` fits in the rotors' authority up to this error (0.1 rad, 5.7 deg).
pub const LINEAR_ATTITUDE_RANGE: f64 = 0.1;

/// The lowest attitude bandwidth [rad/s] a vehicle-derived design accepts (10 rad/s): below it
/// the attitude loop is too slow for the position loop above it (whose fastest pole is about
/// 5 rad/s with the default weights), and the design is refused.
pub const MIN_ATTITUDE_BANDWIDTH: f64 = 10.0;

/// The lowest yaw bandwidth [rad/s] a vehicle-derived design accepts (2 rad/s): yaw does not
/// enter the position loop (the law uses the measured yaw), and the drag torque of large
/// propellers is small (the X500's yaw authority supports 7.6 rad/s).
pub const MIN_YAW_BANDWIDTH: f64 = 2.0;

/// Bandwidth and damping of the attitude loop, from which [`AttitudePidConfig::for_vehicle`]
/// scales the gains by inertia. Each `Vector3` ordered `(roll, pitch, yaw)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttitudeSpec<T> {
    /// Natural frequency `wn` [rad/s], each finite and > 0 (an upper bound: the rotors'
    /// authority may lower it). Default `(36, 36, 24)`, Table 1 on the paper's vehicle.
    pub bandwidth: Vector3<T>,
    /// Damping ratio `zeta`, each finite and > 0. Default `(1.2, 1.2, 0.8)`, Table 1 on the
    /// paper's vehicle.
    pub damping: Vector3<T>,
    /// `Ki / Kp` [1/s], finite and >= 0. Default 0.1, Table 1's ratio.
    pub integral_rate: T,
}

impl<T: Real> Default for AttitudeSpec<T> {
    fn default() -> Self {
        Self {
            bandwidth: Vector3::new(T::c(36.0), T::c(36.0), T::c(24.0)),
            damping: Vector3::new(T::c(1.2), T::c(1.2), T::c(0.8)),
            integral_rate: T::c(0.1),
        }
    }
}

impl<T: Real> AttitudeSpec<T> {
    /// The valid ranges: `bandwidth`, `damping` (per axis), `integral_rate`.
    pub const BOUNDS: (Bounds<3>, Bounds<3>, Bound) = (
        crate::bound_axes!("attitude_spec.bandwidth", > 0, "rad/s"),
        crate::bound_axes!("attitude_spec.damping", > 0),
        crate::bound!("attitude_spec.integral_rate", >= 0, "1/s"),
    );

    /// Checks every field against [`Self::BOUNDS`]; the error names it.
    pub fn validate(&self) -> Result<(), DesignError> {
        let (bandwidth, damping, integral_rate) = &Self::BOUNDS;
        for i in 0..3 {
            bandwidth[i].0.check(self.bandwidth[i].to_f64(), f64::NAN)?;
            damping[i].0.check(self.damping[i].to_f64(), f64::NAN)?;
        }
        integral_rate.check(self.integral_rate.to_f64(), f64::NAN)
    }
}

/// Per-axis PID gains, each `Vector3` ordered `(roll phi, pitch theta, yaw psi)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PidGains<T> {
    /// Proportional gains `Kp` [N m/rad], each finite and >= 0. Table 1: 3.
    pub kp: Vector3<T>,
    /// Integral gains `Ki` [N m/(rad s)], each finite and >= 0. Table 1: 0.3.
    pub ki: Vector3<T>,
    /// Derivative gains `Kd` [N m s/rad], each finite and >= 0. Table 1: 0.2.
    pub kd: Vector3<T>,
}

impl<T: Real> PidGains<T> {
    /// Table 1: `Kp = 3`, `Ki = 0.3`, `Kd = 0.2` on roll, pitch and yaw.
    pub fn paper() -> Self {
        Self {
            kp: Vector3::repeat(T::c(3.0)),
            ki: Vector3::repeat(T::c(0.3)),
            kd: Vector3::repeat(T::c(0.2)),
        }
    }
}

impl<T: Real> Default for PidGains<T> {
    fn default() -> Self {
        Self::paper()
    }
}

/// What the derivative term `Kd de/dt` differentiates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DerivativePolicy {
    /// `de/dt = (ref_k - ref_{k-1}) / dt - angle_rate`: the derivative of the error itself, as
    /// the paper writes it (Section 4.1, `Kd de/dt` with `e = angle_d - angle`), the backward
    /// difference of the reference (yaw difference wrapped to `(-pi, pi]`, `dt` floored at
    /// [`MIN_DIFFERENCE_DT`]) minus the measured rate. The first tick after [`AttitudePid::new`]
    /// or [`AttitudePid::reset`] uses a reference rate of 0. The default of
    /// [`AttitudePidConfig::paper`]: it tracks a moving reference attitude with less lag.
    #[default]
    OnError,
    /// `de/dt = -angle_rate`: the measured Euler-angle rate only, as if the reference were
    /// constant. Better wherever the reference attitude jumps (a new setpoint, a mode switch, a
    /// noisy or quantised outer loop): a step in the reference gives no derivative kick, so no
    /// spike of `Kd * step / dt` in torque (on the paper's step the first difference would ask
    /// for about 100 N m). The default of [`AttitudePidConfig::for_vehicle`].
    OnMeasurement,
}

/// Configuration of the attitude PID. `Copy`; check it with [`AttitudePidConfig::validate`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttitudePidConfig<T> {
    /// Per-axis gains (Table 1 by default).
    pub gains: PidGains<T>,
    /// Anti-windup bound on the integral term `|Ki int e dt|` [N m] per axis `(roll, pitch, yaw)`,
    /// each finite and > 0. Default `(0.1, 0.1, 0.02)`: see [`AttitudePidConfig::paper`].
    pub integral_limit: Vector3<T>,
    /// What the derivative term differentiates. Default [`DerivativePolicy::OnError`] (the
    /// paper's).
    pub derivative: DerivativePolicy,
}

impl<T: Real> AttitudePidConfig<T> {
    /// Table 1 gains, derivative on the error (the paper's `Kd de/dt`), integral limit
    /// `(0.1, 0.1, 0.02)` N m.
    ///
    /// The paper states no integral limit. The default lets the integrator supply about 10 % of
    /// the torque the mixer (52) of [`crate::Vehicle::paper`] can produce about each axis at hover
    /// without changing the thrust (`W_h = m g / (4 b) = 78 323 rad^2/s^2`):
    ///
    /// ```text
    /// roll, pitch: l b (2 W_h - 0) = 0.23 * 3.13e-5 * 156 646 = 1.13 N m  -> 0.1 N m
    /// yaw:         d (2 W_h + 2 W_h) = 7.5e-7 * 313 293      = 0.235 N m -> 0.02 N m
    /// ```
    ///
    /// The integrator is there to trim steady biases (a centre-of-mass offset, a rotor mismatch),
    /// not to own the actuators. On the paper's scenarios it stays well inside these bounds, so
    /// the paper's unbounded PID is reproduced.
    pub fn paper() -> Self {
        Self {
            gains: PidGains::paper(),
            integral_limit: Vector3::new(T::c(0.1), T::c(0.1), T::c(0.02)),
            derivative: DerivativePolicy::OnError,
        }
    }

    /// Gains scaled by `vehicle`'s inertia from a bandwidth and damping `spec`, for a thrust up
    /// to `max_thrust` [N] (the design's thrust limit):
    ///
    /// ```text
    /// I s^2 + Kd s + Kp = 0 with Kp = I wn^2, Kd = 2 zeta wn I;   Ki = spec.integral_rate Kp
    /// wn = min(spec.bandwidth, sqrt(tau_max / (I LINEAR_ATTITUDE_RANGE)))     (roll, pitch)
    /// ```
    ///
    /// where `tau_max` is the roll/pitch torque the rotors can still add, at hover and at
    /// `max_thrust`, whichever is less: the
    /// loop is kept linear (unsaturated) for attitude errors up to [`LINEAR_ATTITUDE_RANGE`],
    /// so a vehicle with less authority gets a lower bandwidth, never a loop that only ever
    /// saturates. Yaw is scaled the same way against the yaw authority at hover. The integral
    /// term is bounded by 10 % of the torque authority at hover, as [`AttitudePidConfig::paper`]
    /// bounds the paper's. Derivative on measurement (no kick on reference jumps).
    ///
    /// For the paper's vehicle, [`AttitudeSpec::default`] gives roll and pitch `Kp = 2.98`,
    /// `Kd = 0.199`, `Ki = 0.298`, within 0.7 % of Table 1's 3, 0.2 and 0.3; yaw is capped by the
    /// yaw authority at hover (0.235 N m) to 21.5 rad/s: `Kp = 2.35`, `Kd = 0.175` (Table 1: 3,
    /// 0.2, which saturates yaw for errors above 0.08 rad).
    ///
    /// Errors: [`DesignError::Infeasible`] when the rotors cannot support even
    /// `MIN_ATTITUDE_BANDWIDTH`, naming the quantity and the bound.
    pub fn for_vehicle(
        vehicle: &Vehicle<T>,
        max_thrust: T,
        spec: &AttitudeSpec<T>,
    ) -> Result<Self, DesignError> {
        vehicle.validate()?;
        spec.validate()?;
        let frame = &vehicle.airframe;
        let inertia = &vehicle.inertia;
        let (roll_top, pitch_top) = frame.tilt_torque_authority(max_thrust);
        let (roll_hover, pitch_hover) = frame.tilt_torque_authority(vehicle.hover_thrust());
        let (roll_max, pitch_max) = (roll_top.min(roll_hover), pitch_top.min(pitch_hover));
        let yaw_max = frame.yaw_torque_authority(vehicle.hover_thrust());
        let range = T::c(LINEAR_ATTITUDE_RANGE);
        let mut kp = Vector3::zeros();
        let mut kd = Vector3::zeros();
        let authority = [roll_max, pitch_max, yaw_max];
        const NAMES: [&str; 3] = [
            "attitude bandwidth (roll): sqrt(tau_max / (Ixx * 0.1 rad)) [rad/s]",
            "attitude bandwidth (pitch): sqrt(tau_max / (Iyy * 0.1 rad)) [rad/s]",
            "attitude bandwidth (yaw): sqrt(tau_max / (Izz * 0.1 rad)) [rad/s]",
        ];
        for axis in 0..3 {
            let reachable = (authority[axis] / (inertia[axis] * range)).sqrt();
            let floor = if axis == 2 {
                MIN_YAW_BANDWIDTH
            } else {
                MIN_ATTITUDE_BANDWIDTH
            };
            let fits = reachable >= T::c(floor); // NaN fails
            if !fits {
                return Err(DesignError::Infeasible {
                    quantity: NAMES[axis],
                    value: reachable.to_f64(),
                    bound: floor,
                    relation: ">=",
                });
            }
            let wn = spec.bandwidth[axis].min(reachable);
            kp[axis] = inertia[axis] * wn * wn;
            kd[axis] = T::c(2.0) * spec.damping[axis] * wn * inertia[axis];
        }
        let ki = kp * spec.integral_rate;
        let tenth = T::c(0.1);
        Ok(Self {
            gains: PidGains { kp, ki, kd },
            integral_limit: Vector3::new(roll_hover * tenth, pitch_hover * tenth, yaw_max * tenth),
            derivative: DerivativePolicy::OnMeasurement,
        })
    }

    /// Checks every field: gains finite and >= 0, integral limits finite and > 0. The error names
    /// the field, e.g. `"attitude_pid.gains.kp[2] (yaw)"`.
    pub fn validate(&self) -> Result<(), DesignError> {
        let g = &self.gains;
        let (kp, ki, kd, limit) = &Self::BOUNDS;
        for (table, values) in [
            (kp, g.kp),
            (ki, g.ki),
            (kd, g.kd),
            (limit, self.integral_limit),
        ] {
            Bound::check_all(table, values.map(Real::to_f64).into())?;
        }
        Ok(())
    }

    /// The valid ranges: the gains `kp`, `ki`, `kd` and `integral_limit`, per axis.
    pub const BOUNDS: (Bounds<3>, Bounds<3>, Bounds<3>, Bounds<3>) = (
        crate::bound_axes!("attitude_pid.gains.kp", >= 0, "N m/rad"),
        crate::bound_axes!("attitude_pid.gains.ki", >= 0, "N m/(rad s)"),
        crate::bound_axes!("attitude_pid.gains.kd", >= 0, "N m s/rad"),
        crate::bound_axes!("attitude_pid.integral_limit", > 0, "N m"),
    );
}

impl<T: Real> Default for AttitudePidConfig<T> {
    fn default() -> Self {
        Self::paper()
    }
}

/// One PID tick's output, with its parts for telemetry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PidOutput<T> {
    /// Body torques `(u2, u3, u4)` [N m], always finite.
    pub torque: Vector3<T>,
    /// Attitude error `(e_phi, e_theta, e_psi) = ref - angle` [rad], yaw wrapped to `(-pi, pi]`.
    pub error: Vector3<T>,
    /// True if the anti-windup clamp `|Ki int e| <= integral_limit` acted on some axis this tick
    /// (the integrator is pinned at its bound and the error still pushes outward).
    pub integrator_clamped: bool,
}

/// The attitude PID of Section 4.1 with its state: the integral term and the previous reference.
///
/// The integrator stores the integral *term* `Ki int e dt` [N m], so the bound
/// `integral_limit` applies to it directly and a zero `Ki` cannot make the bound ill-defined.
/// It integrates with the rectangle rule including the current sample:
///
/// ```text
/// I_k = clamp(I_{k-1} + Ki e_k dt, -integral_limit, integral_limit)   (not when frozen)
/// u_k = Kp e_k + Kd (de/dt)_k + I_k
/// ```
///
/// ```
/// use nalgebra::Vector3;
/// use quadctl_core::pid::{AttitudePid, AttitudePidConfig};
/// let mut pid = AttitudePid::<f64>::try_new(AttitudePidConfig::paper()).unwrap();
/// let roll_ref = Vector3::new(0.1, 0.0, 0.0);
/// let out = pid.update(&roll_ref, &Vector3::zeros(), &Vector3::zeros(), 1e-3, false);
/// // Kp e + Ki e dt = 3 * 0.1 + 0.3 * 0.1 * 1e-3
/// assert!((out.torque.x - 0.30003).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, Copy)]
pub struct AttitudePid<T> {
    config: AttitudePidConfig<T>,
    /// Integral term `Ki int e dt` [N m] per axis, within `+-integral_limit`.
    integral: Vector3<T>,
    /// Reference attitude of the previous tick [rad] (for [`DerivativePolicy::OnError`]).
    previous_reference: Vector3<T>,
    /// False until the first tick after construction or reset.
    has_previous: bool,
}

impl<T: Real> AttitudePid<T> {
    /// A PID at rest (zero integral, no reference memory). `config` should pass
    /// [`AttitudePidConfig::validate`] (see [`AttitudePid::try_new`]); with an invalid config the
    /// output stays finite but the bounds are meaningless.
    pub fn new(config: AttitudePidConfig<T>) -> Self {
        Self {
            config,
            integral: Vector3::zeros(),
            previous_reference: Vector3::zeros(),
            has_previous: false,
        }
    }

    /// Validates `config`, then [`AttitudePid::new`].
    pub fn try_new(config: AttitudePidConfig<T>) -> Result<Self, DesignError> {
        config.validate()?;
        Ok(Self::new(config))
    }

    /// The configuration.
    pub fn config(&self) -> &AttitudePidConfig<T> {
        &self.config
    }

    /// The integral term `Ki int e dt` [N m] per axis `(roll, pitch, yaw)`.
    pub fn integral(&self) -> Vector3<T> {
        self.integral
    }

    /// Clears the integrator and the reference memory.
    pub fn reset(&mut self) {
        self.integral = Vector3::zeros();
        self.previous_reference = Vector3::zeros();
        self.has_previous = false;
    }

    /// One tick: torques `(u2, u3, u4)` [N m] from the reference attitude `attitude_ref` and the
    /// measured `attitude` [rad] and Euler-angle rates `attitude_rate` [rad/s], all ordered
    /// `(roll, pitch, yaw)`.
    ///
    /// `dt` [s]: the caller guarantees it finite and > 0; a tiny `dt` is safe (see
    /// [`MIN_DIFFERENCE_DT`]); a non-positive or non-finite `dt` skips the integration and the
    /// reference difference. `freeze_integral`: set it when the previous command saturated the
    /// rotors; the integrator then holds its value (conditional-integration anti-windup).
    ///
    /// Never panics; the torque is always finite (a component that would overflow is returned as
    /// 0, which finite inputs of physical magnitude never reach).
    pub fn update(
        &mut self,
        attitude_ref: &Vector3<T>,
        attitude: &Vector3<T>,
        attitude_rate: &Vector3<T>,
        dt: T,
        freeze_integral: bool,
    ) -> PidOutput<T> {
        let zero = T::zero();
        let dt_ok = dt.is_finite() && dt > zero;
        let r = attitude_ref;
        let error = Vector3::new(
            finite_or_zero(r.x - attitude.x),
            finite_or_zero(r.y - attitude.y),
            wrap_angle(r.z - attitude.z),
        );
        let rate = attitude_rate.map(finite_or_zero);

        // de/dt by the configured policy.
        let error_rate = match self.config.derivative {
            DerivativePolicy::OnMeasurement => -rate,
            DerivativePolicy::OnError => {
                let reference_rate = if self.has_previous && dt_ok {
                    let h = if dt > T::c(MIN_DIFFERENCE_DT) {
                        dt
                    } else {
                        T::c(MIN_DIFFERENCE_DT)
                    };
                    let p = &self.previous_reference;
                    Vector3::new(
                        finite_or_zero((r.x - p.x) / h),
                        finite_or_zero((r.y - p.y) / h),
                        finite_or_zero(wrap_angle(r.z - p.z) / h),
                    )
                } else {
                    Vector3::zeros()
                };
                reference_rate - rate
            }
        };
        if r.iter().all(|x| x.is_finite()) {
            self.previous_reference = *r;
            self.has_previous = true;
        }

        // Integral term with anti-windup.
        let g = &self.config.gains;
        let mut integrator_clamped = false;
        if dt_ok && !freeze_integral {
            let limit = &self.config.integral_limit;
            let increment = g.ki.component_mul(&error) * dt;
            let (x, cx) = integrate(self.integral.x, increment.x, limit.x);
            let (y, cy) = integrate(self.integral.y, increment.y, limit.y);
            let (z, cz) = integrate(self.integral.z, increment.z, limit.z);
            self.integral = Vector3::new(x, y, z);
            integrator_clamped = cx || cy || cz;
        }

        let torque = (g.kp.component_mul(&error) + g.kd.component_mul(&error_rate) + self.integral)
            .map(finite_or_zero);
        PidOutput {
            torque,
            error,
            integrator_clamped,
        }
    }
}

/// One integration step `state + increment`, clamped to `[-limit, limit]`; reports whether the
/// clamp acted. A NaN increment leaves the state unchanged; an infinite one pins it at the bound.
#[inline]
fn integrate<T: Real>(state: T, increment: T, limit: T) -> (T, bool) {
    let next = state + increment;
    if next > limit {
        (limit, true)
    } else if next < -limit {
        (-limit, true)
    } else if next >= -limit {
        (next, false)
    } else {
        // NaN.
        (state, false)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Relative tolerance of hand-computed values: a handful of roundings in `T`.
    fn tol<T: Real>() -> f64 {
        16.0 * T::EPS.to_f64()
    }

    fn v<T: Real>(x: f64, y: f64, z: f64) -> Vector3<T> {
        Vector3::new(T::c(x), T::c(y), T::c(z))
    }

    fn assert_close<T: Real>(got: &Vector3<T>, want: [f64; 3], what: &str) {
        for (g, w) in got.iter().zip(want) {
            let g = g.to_f64();
            let scale = w.abs().max(1.0);
            assert!(
                (g - w).abs() <= tol::<T>() * scale,
                "{what}: got {got:?}, want {want:?}"
            );
        }
    }

    /// One unfrozen tick of `pid` of `dt` seconds.
    fn tick<T: Real>(
        pid: &mut AttitudePid<T>,
        reference: Vector3<T>,
        angle: Vector3<T>,
        rate: Vector3<T>,
        dt: f64,
    ) -> PidOutput<T> {
        pid.update(&reference, &angle, &rate, T::c(dt), false)
    }

    /// The probe the P and combined tests share: attitude error `(0.1, -0.2, 0.05)` rad at the
    /// rate `(0.5, 0, -1)` rad/s, one tick of 0.01 s.
    fn probe<T: Real>(pid: &mut AttitudePid<T>) -> PidOutput<T> {
        tick(
            pid,
            v(0.1, -0.2, 0.05),
            Vector3::zeros(),
            v(0.5, 0.0, -1.0),
            0.01,
        )
    }

    fn only(kp: f64, ki: f64, kd: f64) -> AttitudePidConfig<f64> {
        AttitudePidConfig {
            gains: PidGains {
                kp: Vector3::repeat(kp),
                ki: Vector3::repeat(ki),
                kd: Vector3::repeat(kd),
            },
            integral_limit: Vector3::repeat(10.0),
            derivative: DerivativePolicy::OnMeasurement,
        }
    }

    fn cast<T: Real>(c: AttitudePidConfig<f64>) -> AttitudePidConfig<T> {
        AttitudePidConfig {
            gains: PidGains {
                kp: c.gains.kp.map(T::c),
                ki: c.gains.ki.map(T::c),
                kd: c.gains.kd.map(T::c),
            },
            integral_limit: c.integral_limit.map(T::c),
            derivative: c.derivative,
        }
    }

    fn zero_error_gives_zero_torque<T: Real>() {
        let mut pid = AttitudePid::<T>::new(AttitudePidConfig::paper());
        let att = v::<T>(0.3, -0.2, 1.0);
        for _ in 0..10 {
            let out = tick(&mut pid, att, att, Vector3::zeros(), 1e-3);
            assert_eq!(out.torque, Vector3::zeros());
            assert_eq!(out.error, Vector3::zeros());
            assert!(!out.integrator_clamped);
        }
    }

    fn p_term<T: Real>() {
        let mut pid = AttitudePid::<T>::new(cast(only(3.0, 0.0, 0.0)));
        let out = probe(&mut pid);
        assert_close(&out.torque, [0.3, -0.6, 0.15], "P = Kp e");
        assert_close(&out.error, [0.1, -0.2, 0.05], "error");
    }

    fn i_term<T: Real>() {
        let mut pid = AttitudePid::<T>::new(cast(only(0.0, 0.3, 0.0)));
        let (r, a) = (v::<T>(0.1, -0.2, 0.05), Vector3::zeros());
        // Three ticks of dt = 0.01 s: I = Ki * 3 * e * dt.
        let mut out = tick(&mut pid, r, a, Vector3::zeros(), 0.01);
        assert_close(&out.torque, [0.3e-3, -0.6e-3, 0.15e-3], "I after one tick");
        for _ in 0..2 {
            out = tick(&mut pid, r, a, Vector3::zeros(), 0.01);
        }
        assert_close(
            &out.torque,
            [0.9e-3, -1.8e-3, 0.45e-3],
            "I after three ticks",
        );
        assert_close(
            &pid.integral(),
            [0.9e-3, -1.8e-3, 0.45e-3],
            "stored integral term",
        );
    }

    /// `-Kd rate` for `Kd = 0.2` and the rate `(0.5, 0, -1)` rad/s of the D-term tests [N m].
    const D_OF_RATE: [f64; 3] = [-0.1, 0.0, 0.2];

    fn d_term_on_measurement<T: Real>() {
        let mut pid = AttitudePid::<T>::new(cast(only(0.0, 0.0, 0.2)));
        let rate = v::<T>(0.5, 0.0, -1.0);
        let first = tick(&mut pid, Vector3::zeros(), Vector3::zeros(), rate, 0.01);
        assert_close(&first.torque, D_OF_RATE, "D = -Kd rate");
        // A reference step gives no kick.
        let step = tick(&mut pid, v(1.0, 1.0, 1.0), Vector3::zeros(), rate, 0.01);
        assert_close(&step.torque, D_OF_RATE, "no kick on a reference step");
    }

    fn d_term_on_error<T: Real>() {
        let mut cfg = cast::<T>(only(0.0, 0.0, 0.2));
        cfg.derivative = DerivativePolicy::OnError;
        let mut pid = AttitudePid::new(cfg);
        let rate = v::<T>(0.5, 0.0, -1.0);
        // First tick: reference rate 0.
        let first = tick(&mut pid, v(0.3, 0.0, 3.1), Vector3::zeros(), rate, 0.01);
        assert_close(&first.torque, D_OF_RATE, "first tick: reference rate 0");
        // Roll ref +0.01 rad in 0.01 s -> 1 rad/s; yaw ref 3.1 -> -3.1 is +(2 pi - 6.2) rad.
        let dyaw = core::f64::consts::TAU - 6.2;
        let second = tick(&mut pid, v(0.31, 0.0, -3.1), Vector3::zeros(), rate, 0.01);
        let want = [0.2 * (1.0 - 0.5), 0.0, 0.2 * (dyaw / 0.01 + 1.0)];
        for (g, w) in second.torque.iter().zip(want) {
            // The reference difference of two O(1) angles loses ~EPS / dt relative accuracy.
            let tol_diff = 4.0 * T::EPS.to_f64() * 3.2 / 0.01 * 0.2;
            assert!(
                (g.to_f64() - w).abs() <= tol_diff,
                "D on error: {second:?} vs {want:?}"
            );
        }
        // Reset forgets the previous reference.
        pid.reset();
        let after = tick(&mut pid, v(5.0, 0.0, 0.0), Vector3::zeros(), rate, 0.01);
        assert_close(&after.torque, D_OF_RATE, "after reset: reference rate 0");
    }

    fn paper_gains_combined<T: Real>() {
        let mut pid = AttitudePid::<T>::new(AttitudePidConfig::paper());
        let out = probe(&mut pid);
        // 3 e + 0.2 (-rate) + 0.3 e 0.01
        assert_close(&out.torque, [0.2003, -0.6006, 0.35015], "Table 1 PID");
    }

    fn yaw_wrap<T: Real>() {
        let mut pid = AttitudePid::<T>::new(AttitudePidConfig::paper());
        let small = core::f64::consts::TAU - 6.2; // 0.0832 rad
        // Reference 3.1, angle -3.1: the short way from -3.1 to 3.1 is through -pi, i.e. negative.
        let out = tick(
            &mut pid,
            v(0.0, 0.0, 3.1),
            v(0.0, 0.0, -3.1),
            Vector3::zeros(),
            1e-3,
        );
        let e = out.error.z.to_f64();
        let wrap_tol = 8.0 * T::EPS.to_f64() * 6.3;
        assert!(
            (e + small).abs() <= wrap_tol,
            "ref 3.1, angle -3.1: e = {e}"
        );
        // Mirror: reference -3.1, angle 3.1 gives the small positive error.
        pid.reset();
        let out = tick(
            &mut pid,
            v(0.0, 0.0, -3.1),
            v(0.0, 0.0, 3.1),
            Vector3::zeros(),
            1e-3,
        );
        let e = out.error.z.to_f64();
        assert!(
            (e - small).abs() <= wrap_tol,
            "ref -3.1, angle 3.1: e = {e}"
        );
        assert!(out.torque.z > T::zero());
    }

    fn wrap_range<T: Real>() {
        let pi = core::f64::consts::PI;
        for k in -2000..=2000 {
            let a = k as f64 * 0.0123;
            let w = wrap_angle(T::c(a)).to_f64();
            let pi_t = T::pi().to_f64();
            assert!(w > -pi_t && w <= pi_t, "wrap({a}) = {w}");
            // Same angle modulo 2 pi.
            let n = ((a - w) / core::f64::consts::TAU).round();
            let off = a - w - n * core::f64::consts::TAU;
            assert!(
                off.abs() <= 64.0 * T::EPS.to_f64() * a.abs().max(1.0),
                "wrap({a}) = {w}"
            );
        }
        assert_eq!(wrap_angle(T::pi()), T::pi());
        assert_eq!(wrap_angle(-T::pi()), T::pi());
        assert_eq!(wrap_angle(T::c(f64::NAN)), T::zero());
        let w = wrap_angle(T::c(3.0 * pi)).to_f64();
        assert!(
            (w.abs() - pi).abs() <= 8.0 * T::EPS.to_f64() * 10.0,
            "wrap(3 pi) = {w}"
        );
    }

    fn integral_clamp<T: Real>() {
        let mut cfg = cast::<T>(only(0.0, 0.3, 0.0));
        cfg.integral_limit = v(0.01, 0.01, 0.01);
        let mut pid = AttitudePid::new(cfg);
        // Ki e dt = 0.3 * 1 * 0.1 = 0.03 > 0.01 on roll; pitch 0.3 * -1 * 0.1 = -0.03.
        let r = v::<T>(1.0, -1.0, 0.0);
        for _ in 0..3 {
            let out = tick(&mut pid, r, Vector3::zeros(), Vector3::zeros(), 0.1);
            assert!(out.integrator_clamped);
            assert_close(&out.torque, [0.01, -0.01, 0.0], "clamped integral");
        }
        // The error turns: integration away from the bound is not clamped.
        let out = tick(
            &mut pid,
            v(-0.1, 0.1, 0.0),
            Vector3::zeros(),
            Vector3::zeros(),
            0.1,
        );
        assert!(!out.integrator_clamped);
        assert_close(
            &out.torque,
            [0.007, -0.007, 0.0],
            "integral leaves the bound",
        );
    }

    fn freeze_stops_integral<T: Real>() {
        let mut pid = AttitudePid::<T>::new(AttitudePidConfig::paper());
        let r = v::<T>(0.1, 0.1, 0.1);
        tick(&mut pid, r, Vector3::zeros(), Vector3::zeros(), 0.01);
        let held = pid.integral();
        assert!(held.x > T::zero());
        for _ in 0..100 {
            let out = pid.update(&r, &Vector3::zeros(), &Vector3::zeros(), T::c(0.01), true);
            assert!(!out.integrator_clamped);
            assert_eq!(pid.integral(), held);
            assert_eq!(out.torque, r * T::c(3.0) + held);
        }
        // Unfrozen, it integrates again.
        tick(&mut pid, r, Vector3::zeros(), Vector3::zeros(), 0.01);
        assert!(pid.integral().x > held.x);
    }

    fn tiny_dt_is_finite<T: Real>() {
        let mut cfg = AttitudePidConfig::<T>::paper();
        cfg.derivative = DerivativePolicy::OnError;
        for dt in [1e-30, 1e-45, 5e-324, 0.0, -1.0, f64::NAN, f64::INFINITY] {
            let mut pid = AttitudePid::new(cfg);
            tick(
                &mut pid,
                Vector3::zeros(),
                Vector3::zeros(),
                Vector3::zeros(),
                dt,
            );
            let out = tick(
                &mut pid,
                v(1.0, -1.0, 3.0),
                v(0.0, 0.0, -3.0),
                v(1.0, 1.0, 1.0),
                dt,
            );
            assert!(
                out.torque.iter().all(|x| x.is_finite()),
                "dt = {dt}: {out:?}"
            );
            assert!(
                out.error.iter().all(|x| x.is_finite()),
                "dt = {dt}: {out:?}"
            );
            // The reference rate is bounded by |Delta ref| / MIN_DIFFERENCE_DT.
            let bound = 0.2 * (1.0 / MIN_DIFFERENCE_DT + 1.0) + 3.0 * 1.0 + 0.02;
            assert!(
                out.torque.x.to_f64().abs() <= bound * (1.0 + tol::<T>()),
                "dt = {dt}: {out:?}"
            );
        }
    }

    fn validate_rejects<T: Real>() {
        assert_eq!(AttitudePidConfig::<T>::paper().validate(), Ok(()));
        let mut bad = AttitudePidConfig::<T>::paper();
        bad.gains.kd.z = T::c(-0.1);
        match bad.validate() {
            Err(DesignError::InvalidParameter { name, .. }) => {
                assert_eq!(name, "attitude_pid.gains.kd[2] (yaw)")
            }
            other => panic!("{other:?}"),
        }
        let mut bad = AttitudePidConfig::<T>::paper();
        bad.gains.ki.x = T::c(f64::NAN);
        assert!(matches!(
            bad.validate(),
            Err(DesignError::InvalidParameter {
                name: "attitude_pid.gains.ki[0] (roll)",
                ..
            })
        ));
        let mut bad = AttitudePidConfig::<T>::paper();
        bad.integral_limit.y = T::zero();
        assert!(matches!(
            bad.validate(),
            Err(DesignError::InvalidParameter {
                name: "attitude_pid.integral_limit[1] (pitch)",
                ..
            })
        ));
        assert!(AttitudePid::try_new(bad).is_err());
        let mut zero_gains = AttitudePidConfig::<T>::paper();
        zero_gains.gains.ki = Vector3::zeros();
        assert_eq!(zero_gains.validate(), Ok(()));
    }

    /// The vehicle-derived gains of the paper's vehicle against Table 1, and their limits.
    #[test]
    fn vehicle_derived_gains_of_the_papers_vehicle_are_table_1() {
        let v = Vehicle::<f64>::paper();
        let max_thrust = crate::Limits::for_vehicle(&v).actuator.max_thrust;
        let c = AttitudePidConfig::for_vehicle(&v, max_thrust, &AttitudeSpec::default()).unwrap();
        let g = &c.gains;
        for axis in 0..2 {
            assert!((g.kp[axis] - 3.0).abs() < 0.007 * 3.0, "{g:?}");
            assert!((g.kd[axis] - 0.2).abs() < 0.007 * 0.2, "{g:?}");
            assert!((g.ki[axis] - 0.3).abs() < 0.007 * 0.3, "{g:?}");
        }
        // Yaw: wn = sqrt(0.235 N m / (Izz 0.1 rad)) = 21.5 rad/s < 24.
        let tau = v.airframe.yaw_torque_authority(v.hover_thrust());
        let wn = (tau / (v.inertia.z * LINEAR_ATTITUDE_RANGE)).sqrt();
        assert!(
            (tau - 0.235).abs() < 1e-3 && (wn - 21.5).abs() < 0.05,
            "{tau} {wn}"
        );
        assert!((g.kp.z - v.inertia.z * wn * wn).abs() < 1e-12);
        assert!((g.kd.z - 2.0 * 0.8 * wn * v.inertia.z).abs() < 1e-12);
        assert_eq!(c.derivative, DerivativePolicy::OnMeasurement);
        // A vehicle with too little torque is refused, naming the quantity.
        let mut weak = v;
        weak.airframe = crate::Airframe::plus(0.002, 3.13e-5, 7.5e-7, 0.0, 560.0);
        assert!(matches!(
            AttitudePidConfig::for_vehicle(&weak, max_thrust, &AttitudeSpec::default()),
            Err(DesignError::Infeasible { quantity, .. }) if quantity.contains("roll")
        ));
    }

    crate::test_util::both!(
        zero_error_gives_zero_torque,
        p_term,
        i_term,
        d_term_on_measurement,
        d_term_on_error,
        paper_gains_combined,
        yaw_wrap,
        wrap_range,
        integral_clamp,
        freeze_stops_integral,
        tiny_dt_is_finite,
        validate_rejects,
    );
}
