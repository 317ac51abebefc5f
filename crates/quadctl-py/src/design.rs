//! The design objects: `Limits`, `IntegralAction`, `Design` (-> `Gains`), `PdGains` and the
//! attitude PID's `PidGains`, `AttitudeSpec`, `AttitudePidConfig`. Each is frozen (like the
//! `Copy` Rust structs) and validated when made; the error names the field and its range.

use crate::convert::{Bool, Mat, Name, Obj, Real, V, V3s, real};
use crate::errors::design;
use crate::vehicle::Vehicle;
use pyo3::prelude::*;
use quadctl_core::pid::PidGains as CorePidGains;
use quadctl_core::pid::{AttitudePidConfig as CoreAttitude, AttitudeSpec as CoreSpec};
use quadctl_core::{
    Design as CoreDesign, DesignError, Gains as CoreGains, IntegralAction as CoreIntegral,
    Limits as CoreLimits, PdGains as CorePd,
};

/// `v` as a `Vehicle` argument.
fn vehicle_arg(v: &Bound<'_, PyAny>) -> PyResult<quadctl_core::Vehicle<f64>> {
    <Obj<Vehicle> as crate::convert::Conv<_>>::load(v, "vehicle")
}

frozen_class! {
    /// Limits and guards the cascade enforces each tick, flat: each field maps onto the Rust
    /// `Limits.actuator`, `.guards` or `.input` (errors name that path). `None` means the default.
    Limits(CoreLimits<f64>) = CoreLimits::paper(); prefix "limits.";
    check |l: &CoreLimits<f64>| l.validate().map_err(design);
    fields {
        /// Largest reference roll/pitch [rad], in (0, pi/2) (actuator).
        max_tilt: Real => actuator.max_tilt,
        /// Smallest cos(phi) cos(theta) the laws divide by, in (0, 1) (guard).
        min_tilt_cosine: Real => guards.min_tilt_cosine,
        /// Smallest thrust u1 [N], >= 0 (actuator).
        min_thrust: Real => actuator.min_thrust,
        /// Largest thrust u1 [N], > min_thrust (actuator).
        max_thrust: Real => actuator.max_thrust,
        /// Floor on the vertical specific force u1~ (30) [m/s^2], > 0 (guard).
        min_vertical_accel: Real => guards.min_vertical_accel,
        /// Largest dt a tick accepts [s], > 0 (input bound).
        max_dt: Real => input.max_dt,
        /// Largest |position| component [m], > 0 (input bound).
        max_position: Real => input.max_position,
        /// Largest |velocity| component [m/s], > 0 (input bound).
        max_velocity: Real => input.max_velocity,
        /// Largest |angle| [rad], > 0 (input bound).
        max_angle: Real => input.max_angle,
        /// Largest |angle rate| [rad/s], > 0 (input bound).
        max_rate: Real => input.max_rate,
        /// Largest |reference acceleration| component [m/s^2], > 0 (input bound;
        /// last, so that positional arguments keep their places).
        max_acceleration: Real => input.max_acceleration,
    }
    presets {
        /// The defaults (they do not bind on the paper's scenarios).
        paper,
    }
    extra {
        /// Limits derived from `vehicle`: `max_thrust = 0.8 * 4 b Omega_max^2` (headroom for the
        /// attitude loop), `min_thrust = 4 b Omega_min^2`, `max_tilt = min(acos(m g /
        /// max_thrust), 60 deg)`, `min_vertical_accel = 0.1 g`, the rest as `Limits.paper()`.
        /// Raises `InvalidParameterError` (`limits.actuator.max_tilt`) for a vehicle that cannot
        /// hover with that thrust (`Design.for_vehicle` reports it as `InfeasibleError`).
        #[staticmethod]
        fn for_vehicle(vehicle: &Bound<'_, PyAny>) -> PyResult<Self> {
            let inner = CoreLimits::for_vehicle(&vehicle_arg(vehicle)?);
            inner.validate().map_err(design)?;
            Ok(Self { inner })
        }
    }
}

frozen_class! {
    /// Integral action on the position errors (an extension of the paper; off in
    /// `Design.paper()`, on in `Design.for_vehicle`): the error states gain `int e_z` and
    /// `(int e_x, int e_y)`, and the augmented CAREs give the gains. `None` means the value of
    /// `IntegralAction.off()`.
    IntegralAction(CoreIntegral<f64>) = CoreIntegral::off(); prefix "integral.";
    check |a: &CoreIntegral<f64>| a.validate().map_err(design);
    fields {
        /// Whether the integrals are part of the design.
        enabled: Bool => enabled,
        /// Weight on `(int e_z)^2` in the augmented `Q_z`, > 0.
        q_z: Real => q_z,
        /// Weight on `(int e_x)^2 + (int e_y)^2` in the augmented `Q_p`, > 0.
        q_p: Real => q_p,
        /// Largest vertical acceleration the integral term may command [m/s^2], > 0
        /// (anti-windup).
        max_accel_z: Real => max_accel_z,
        /// Largest horizontal acceleration per axis the integral terms may command [m/s^2], > 0.
        max_accel_p: Real => max_accel_p,
    }
    presets {
        /// No integral action (the paper's law); the other fields as `on(9.806)`.
        off,
    }
    extra {
        /// Integral action with weights 1 and bounds `0.5 g` (vertical), `0.3 g` (horizontal)
        /// for gravity `g` [m/s^2], > 0.
        #[staticmethod]
        fn on(gravity: &Bound<'_, PyAny>) -> PyResult<Self> {
            let g = real(gravity, "gravity")?;
            DesignError::positive("gravity", g, "finite and > 0 [m/s^2]").map_err(design)?;
            Ok(Self { inner: CoreIntegral::on(g) })
        }
    }
}

frozen_class! {
    /// Everything the inverse optimal controller is designed from (Table 1 defaults, `Q = I`).
    /// Construction validates every field and solves both Riccati equations (20).
    Design(CoreDesign<f64>) = CoreDesign::paper(); prefix "";
    check |d: &CoreDesign<f64>| d.build().map(|_| ()).map_err(design);
    fields {
        /// The vehicle.
        vehicle: Obj<Vehicle> => vehicle,
        /// Altitude state weight `Q_z` (2x2) over `[e_z, de_z]`, symmetric positive definite.
        q_z: Mat => q_z,
        /// Altitude input weight `gamma_z`, > 0 (Table 1: 0.03).
        gamma_z: Real => gamma_z,
        /// Horizontal state weight `Q_p` (4x4) over `[e_x, e_y, de_x, de_y]`, symmetric
        /// positive definite.
        q_p: Mat => q_p,
        /// Horizontal input weight `gamma_p`, > 0 (Table 1: 0.001).
        gamma_p: Real => gamma_p,
        /// The per-tick limits.
        limits: Obj<Limits> => limits,
        /// Reference acceleration feed-forward (extension, off by default).
        acceleration_feedforward: Bool => acceleration_feedforward,
        /// Integral action (extension, off by default).
        integral: Obj<IntegralAction> => integral,
    }
    presets {
        /// The paper's design: Table 1 gains, Section 4.1 vehicle, `Q_z = I`, `Q_p = I`.
        paper,
    }
    extra {
        /// A design for flying `vehicle`: the paper's weights, limits from the vehicle
        /// (`Limits.for_vehicle`), integral action and acceleration feed-forward on. Raises
        /// `InfeasibleError` when the vehicle cannot hover with headroom or tilt enough.
        #[staticmethod]
        fn for_vehicle(vehicle: &Bound<'_, PyAny>) -> PyResult<Self> {
            let inner = CoreDesign::for_vehicle(&vehicle_arg(vehicle)?).map_err(design)?;
            inner.build().map_err(design)?;
            Ok(Self { inner })
        }
        /// Solves the Riccati equations and returns the gains.
        fn build(&self) -> PyResult<Gains> {
            self.inner.build().map(|inner| Gains { inner }).map_err(design)
        }
    }
}

readonly_class! {
    /// The designed gains (immutable): the Riccati solutions and the per-tick constants, over
    /// the augmented error states `chi_z = [int e_z, e_z, de_z]` and
    /// `chi_p = [int e_x, int e_y, e_x, e_y, de_x, de_y]`. Without integral action the integral
    /// rows and columns are zero and the rest is exactly the paper's.
    Gains(CoreGains<f64>);
    fields {
        /// Stabilizing solution `P_z` (3x3) of the altitude CARE (20), augmented.
        p_z: Mat => p_z,
        /// Stabilizing solution `P_p` (6x6) of the position CARE, augmented.
        p_p: Mat => p_p,
        /// The augmented altitude state weight (3x3): `blockdiag(integral.q_z, Q_z)`, or
        /// `blockdiag(0, Q_z)` without integral action.
        q_z: Mat => q_z,
        /// The augmented horizontal state weight (6x6): `blockdiag(integral.q_p I, Q_p)`, or
        /// `blockdiag(0, Q_p)` without integral action.
        q_p: Mat => q_p,
        /// `k_z = B_z0^T P_z / gamma_z` (1x3).
        k_z: Mat => k_z,
        /// `k_p = B_p0^T P_p / gamma_p` (2x6).
        k_p: Mat => k_p,
        /// Whether the design has integral action.
        integral: Bool => integral,
        /// Bounds on `(|int e_x|, |int e_y|, |int e_z|)` [m s] (anti-windup), (3,); zero without
        /// integral action.
        integral_limit: V<3> => integral_limit,
    }
    computed {
        /// Guaranteed decay rate of `V_z` [1/s]: `lambda_min(Q_z) / lambda_max(P_z)` over the
        /// active states (`[e_z, de_z]` without integral action, all three with it).
        alpha_z: f64,
        /// Guaranteed decay rate of `V_p` [1/s]: `lambda_min(Q_p) / lambda_max(P_p)` over the
        /// active states.
        alpha_p: f64,
    }
    extra {}
}

frozen_class! {
    /// Gains of the PD position baseline (defaults: kp_xy = 16, kd_xy = 8, kp_z = 6.25,
    /// kd_z = 5).
    PdGains(CorePd<f64>) = CorePd::paper(); prefix "pd.";
    check |p: &CorePd<f64>| p.validate().map_err(design);
    fields {
        /// Horizontal proportional gain [1/s^2], > 0.
        kp_xy: Real => kp_xy,
        /// Horizontal derivative gain [1/s], > 0.
        kd_xy: Real => kd_xy,
        /// Vertical proportional gain [1/s^2], > 0.
        kp_z: Real => kp_z,
        /// Vertical derivative gain [1/s], > 0.
        kd_z: Real => kd_z,
    }
    presets {
        /// The documented defaults.
        paper,
    }
    extra {}
}

frozen_class! {
    /// Attitude PID gains per axis `(roll, pitch, yaw)` (Table 1: Kp = 3, Ki = 0.3, Kd = 0.2).
    /// Each argument is a 3-vector or one number for all axes.
    PidGains(CorePidGains<f64>) = CorePidGains::paper(); prefix "attitude_pid.gains.";
    check |g: &CorePidGains<f64>| {
        CoreAttitude { gains: *g, ..CoreAttitude::paper() }.validate().map_err(design)
    };
    fields {
        /// Proportional gains [N m/rad], each >= 0.
        kp: V3s => kp,
        /// Integral gains [N m/(rad s)], each >= 0.
        ki: V3s => ki,
        /// Derivative gains [N m s/rad], each >= 0.
        kd: V3s => kd,
    }
    presets {
        /// Table 1.
        paper,
    }
    extra {}
}

frozen_class! {
    /// Bandwidth and damping of the attitude loop, from which `AttitudePidConfig.for_vehicle`
    /// scales the gains by inertia. `bandwidth` [rad/s] and `damping` are 3-vectors `(roll,
    /// pitch, yaw)` or one number for all axes; `integral_rate` = `Ki / Kp` [1/s]. Defaults
    /// (36, 36, 24) rad/s, (1.2, 1.2, 0.8), 0.1: Table 1 on the paper's vehicle.
    AttitudeSpec(CoreSpec<f64>) = CoreSpec::default(); prefix "attitude_spec.";
    check |s: &CoreSpec<f64>| s.validate().map_err(design);
    fields {
        /// Natural frequency per axis [rad/s], each > 0 (an upper bound: the rotors' authority
        /// may lower it).
        bandwidth: V3s => bandwidth,
        /// Damping ratio per axis, each > 0.
        damping: V3s => damping,
        /// `Ki / Kp` [1/s], >= 0.
        integral_rate: Real => integral_rate,
    }
    extra {}
}

frozen_class! {
    /// The attitude PID of Section 4.1: gains, anti-windup bound on `|Ki int e|` [N m] per axis
    /// (default (0.1, 0.1, 0.02)), and what the derivative differentiates: `"on_error"`
    /// (default, the paper's `Kd de/dt`) or `"on_measurement"` (`-Kd` times the measured rate:
    /// no kick when the reference jumps).
    AttitudePidConfig(CoreAttitude<f64>) = CoreAttitude::paper(); prefix "attitude_pid.";
    check |a: &CoreAttitude<f64>| a.validate().map_err(design);
    fields {
        /// The per-axis gains.
        gains: Obj<PidGains> => gains,
        /// Anti-windup bound on `|Ki int e|` [N m] per axis, each > 0.
        integral_limit: V3s => integral_limit,
        /// `"on_error"` or `"on_measurement"`.
        derivative: Name => derivative,
    }
    presets {
        /// Table 1 gains, derivative on the error, integral limit (0.1, 0.1, 0.02) N m.
        paper,
    }
    extra {
        /// Gains scaled by `vehicle`'s inertia from `spec` (default `AttitudeSpec()`), for
        /// thrust up to `max_thrust` [N] (default `Limits.for_vehicle(vehicle).max_thrust`);
        /// derivative on measurement. Raises `InfeasibleError` when the rotors cannot give the
        /// loop 10 rad/s.
        #[staticmethod]
        #[pyo3(signature = (vehicle, max_thrust=None, spec=None))]
        fn for_vehicle(
            vehicle: &Bound<'_, PyAny>,
            max_thrust: Option<&Bound<'_, PyAny>>,
            spec: Option<&Bound<'_, PyAny>>,
        ) -> PyResult<Self> {
            use crate::convert::Conv;
            let v = vehicle_arg(vehicle)?;
            let max_thrust = match max_thrust {
                Some(t) => real(t, "max_thrust")?,
                None => CoreLimits::for_vehicle(&v).actuator.max_thrust,
            };
            DesignError::positive("max_thrust", max_thrust, "finite and > 0 [N]").map_err(design)?;
            let spec = match spec {
                Some(s) => Obj::<AttitudeSpec>::load(s, "spec")?,
                None => CoreSpec::default(),
            };
            let inner = CoreAttitude::for_vehicle(&v, max_thrust, &spec).map_err(design)?;
            Ok(Self { inner })
        }
    }
}
