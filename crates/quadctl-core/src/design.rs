//! The offline design step: validate the parameters, solve the paper's two Riccati equations
//! (20) once, and return immutable gains for the per-tick laws.

use crate::bound::{Bound, Bounds};
use crate::error::DesignError;
use crate::limits::Limits;

/// Weight on the horizontal velocity errors in the `Q_p` of [`Design::for_vehicle`] (the paper's
/// `Q_p = I` has 1).
pub const DERIVED_VELOCITY_WEIGHT: f64 = 0.01;

/// The smallest tilt limit a vehicle-derived design accepts [rad] (15 deg): with less, the
/// vehicle cannot accelerate sideways at more than about `0.27 g`.
pub const MIN_DERIVED_TILT: f64 = 0.2617993877991494;
use crate::real::Real;
use crate::riccati::solve_care;
use crate::vehicle::Vehicle;
use nalgebra::allocator::Allocator;
use nalgebra::{
    Const, DefaultAllocator, DimDiff, DimSub, Matrix2, Matrix3, Matrix4, RowVector3, SMatrix, U1,
    Vector3,
};

/// 6x6 matrix over the augmented horizontal state `[int e_x, int e_y, e_x, e_y, de_x, de_y]`.
pub type Matrix6<T> = SMatrix<T, 6, 6>;
/// 2x6 gain on the augmented horizontal state.
pub type Matrix2x6<T> = SMatrix<T, 2, 6>;

/// Integral action on the position errors, inside the paper's design (an extension; off in
/// [`Design::paper`], on in [`Design::for_vehicle`]).
///
/// The error states gain the integrals of the position errors,
///
/// ```text
/// chi_z = [int e_z, e_z, de_z]                       (14) augmented, 3 states
/// chi_p = [int e_x, int e_y, e_x, e_y, de_x, de_y]   (36) augmented, 6 states
/// ```
///
/// whose dynamics keep the paper's form `chi' = A chi + B(t) u` with the same time-varying
/// input matrices `B_z(t) = B_z0 T1`, `B_p(t) = B_p0 T2` (`A` is now a chain of three
/// integrators), so (17)-(19) and (39)-(41) apply unchanged with the augmented CAREs (20) and
/// after (41), and the weights `Q = blockdiag(q_int I, Q)`. See [`crate::ioc`] for which
/// statements of Theorems 1 and 2 carry over.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IntegralAction<T> {
    /// Whether the integrals are part of the design.
    pub enabled: bool,
    /// Weight `q_zi` on `(int e_z)^2` in the augmented `Q_z` [1/s^2 relative to `Q_z`'s
    /// `m^-2`], finite and > 0. Default 1.
    pub q_z: T,
    /// Weight `q_pi` on `(int e_x)^2 + (int e_y)^2` in the augmented `Q_p`, finite and > 0.
    /// Default 1.
    pub q_p: T,
    /// Largest vertical acceleration the integral term may command [m/s^2], finite and > 0: it
    /// bounds `|int e_z|` (anti-windup). Default `0.5 g`, enough for a 50 % mass error.
    pub max_accel_z: T,
    /// Largest horizontal acceleration the integral terms may command, per axis [m/s^2],
    /// finite and > 0. Default `0.3 g`.
    pub max_accel_p: T,
}

impl<T: Real> IntegralAction<T> {
    /// No integral action (the paper's law).
    pub fn off() -> Self {
        Self {
            enabled: false,
            ..Self::on(T::c(9.806))
        }
    }

    /// Integral action with the default weights and bounds for gravity `g` [m/s^2].
    pub fn on(gravity: T) -> Self {
        Self {
            enabled: true,
            q_z: T::one(),
            q_p: T::one(),
            max_accel_z: T::c(0.5) * gravity,
            max_accel_p: T::c(0.3) * gravity,
        }
    }

    /// The valid ranges, in field order.
    pub const BOUNDS: Bounds<4> = [
        (crate::bound!("integral.q_z", > 0), None),
        (crate::bound!("integral.q_p", > 0), None),
        (crate::bound!("integral.max_accel_z", > 0, "m/s^2"), None),
        (crate::bound!("integral.max_accel_p", > 0, "m/s^2"), None),
    ];

    /// Checks every field against [`Self::BOUNDS`], enabled or not (a design checks them only
    /// when the integrals are enabled); the error names the field and its range.
    pub fn validate(&self) -> Result<(), DesignError> {
        let values = [self.q_z, self.q_p, self.max_accel_z, self.max_accel_p];
        Bound::check_all(&Self::BOUNDS, values.map(Real::to_f64))
    }
}

/// Everything the inverse optimal position controller is designed from.
///
/// [`Design::paper`] holds the paper's values: Table 1 (`gamma_z = 0.03`, `gamma_p = 0.001`) and
/// Section 4.1's vehicle. The paper gives no `Q_z`, `Q_p`; the default is `Q = I`, with which the
/// (0,0,0) -> (1,1,1) step settles in about 5 s and `u1 -> m g`, as the paper reports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Design<T> {
    /// The vehicle the law is designed for.
    pub vehicle: Vehicle<T>,
    /// Altitude state weight `Q_z` (20), 2x2 over `chi_z = [z - z_d, zdot - zdot_d]`:
    /// finite, symmetric, positive definite. Default `I`.
    pub q_z: Matrix2<T>,
    /// Altitude input weight `gamma_z` (19), (20): finite and > 0. Default 0.03 (Table 1).
    pub gamma_z: T,
    /// Horizontal state weight `Q_p`, 4x4 over `chi_p = [x - x_d, y - y_d, xdot - xdot_d,
    /// ydot - ydot_d]` (36): finite, symmetric, positive definite. Default `I`.
    pub q_p: Matrix4<T>,
    /// Horizontal input weight `gamma_p` (41): finite and > 0. Default 0.001 (Table 1).
    pub gamma_p: T,
    /// Limits and guards enforced each tick.
    pub limits: Limits<T>,
    /// Acceleration feed-forward of the reference (an extension the paper does not have; off in
    /// [`Design::paper`] so that the paper is reproduced, on in [`Design::for_vehicle`]). See
    /// [`crate::ioc`].
    pub acceleration_feedforward: bool,
    /// Integral action (extension; off in [`Design::paper`], on in [`Design::for_vehicle`]).
    pub integral: IntegralAction<T>,
}

impl<T: Real> Design<T> {
    /// The valid ranges of the scalar weights (the matrices have their own check).
    pub const BOUNDS: Bounds<2> = [
        (crate::bound!("gamma_z", > 0), None),
        (crate::bound!("gamma_p", > 0), None),
    ];

    /// The paper's configuration: Table 1 gains, Section 4.1 vehicle, `Q_z = I`, `Q_p = I`.
    pub fn paper() -> Self {
        Self {
            vehicle: Vehicle::paper(),
            q_z: Matrix2::identity(),
            gamma_z: T::c(0.03),
            q_p: Matrix4::identity(),
            gamma_p: T::c(0.001),
            limits: Limits::paper(),
            acceleration_feedforward: false,
            integral: IntegralAction::off(),
        }
    }

    /// A design derived from `vehicle`, for flying it rather than reproducing the paper:
    ///
    /// - the paper's weights (Table 1's `gamma_z`, `gamma_p`, `Q_z = I`), except a velocity weight
    ///   of [`DERIVED_VELOCITY_WEIGHT`] in `Q_p`: the weights act on accelerations (the design
    ///   is normalised by mass through `T1` (13) and by `u1~` through (41)), so they transfer
    ///   between vehicles unchanged. With the paper's `Q_p = I` the horizontal loop
    ///   `a = -k_p e - k_d de` has `k_p = 31.6`, `k_d = 32.6`, i.e. poles at -1 and -31.6 rad/s,
    ///   on top of Table 1's attitude loop (36 rad/s): that cascade only holds on a vehicle with
    ///   the paper's torque authority. With 0.01 the gains are `k_p = 31.6`, `k_d = 8.56`
    ///   (`wn = 5.6 rad/s`, `zeta = 0.76`), several times below any attitude bandwidth the
    ///   design accepts;
    /// - limits from the vehicle ([`Limits::for_vehicle`]): thrust with headroom below the rotors'
    ///   capacity, the tilt at which that thrust still holds altitude (at most 60 deg), the `u1~`
    ///   floor from its gravity;
    /// - integral action on ([`IntegralAction::on`]) and acceleration feed-forward on.
    ///
    /// The attitude loop comes from [`crate::pid::AttitudePidConfig::for_vehicle`];
    /// [`crate::Controller::for_vehicle`] builds both.
    ///
    /// Errors: [`DesignError::Infeasible`] when the vehicle cannot hover with headroom (hover
    /// thrust `m g` not below [`crate::limits::THRUST_HEADROOM`] of the rotors' capacity) or
    /// cannot tilt [`MIN_DERIVED_TILT`] while holding altitude; the vehicle's own field errors
    /// otherwise.
    pub fn for_vehicle(vehicle: &Vehicle<T>) -> Result<Self, DesignError> {
        vehicle.validate()?;
        let limits = Limits::for_vehicle(vehicle);
        // Written so that a NaN fails the check.
        let hovers = vehicle.hover_thrust() < limits.actuator.max_thrust;
        if !hovers {
            return Err(DesignError::Infeasible {
                quantity: "hover thrust m g [N] (against 0.8 of the rotors' full thrust)",
                value: vehicle.hover_thrust().to_f64(),
                bound: limits.actuator.max_thrust.to_f64(),
                relation: "<",
            });
        }
        let tilts = limits.actuator.max_tilt >= T::c(MIN_DERIVED_TILT);
        if !tilts {
            return Err(DesignError::Infeasible {
                quantity: "tilt that holds altitude at the thrust limit, acos(m g / max_thrust) [rad]",
                value: limits.actuator.max_tilt.to_f64(),
                bound: MIN_DERIVED_TILT,
                relation: ">=",
            });
        }
        // Velocity weight of the horizontal loop: 0.01 instead of 1 (see the doc above).
        let mut q_p = Matrix4::identity();
        q_p[(2, 2)] = T::c(DERIVED_VELOCITY_WEIGHT);
        q_p[(3, 3)] = T::c(DERIVED_VELOCITY_WEIGHT);
        Ok(Self {
            vehicle: *vehicle,
            q_p,
            limits,
            acceleration_feedforward: true,
            integral: IntegralAction::on(vehicle.gravity),
            ..Self::paper()
        })
    }

    /// Validates every parameter, then solves the altitude CARE (20) for `P_z` and the position
    /// CARE (after (41)) for `P_p`.
    ///
    /// ```text
    /// A_z^T P_z + P_z A_z - (1/gamma_z) P_z B_z0 B_z0^T P_z + Q_z = 0,  A_z = [0 1; 0 0], B_z0 = [0; 1]
    /// A_p^T P_p + P_p A_p - (1/gamma_p) P_p B_p0 B_p0^T P_p + Q_p = 0,  A_p = [0 I; 0 0], B_p0 = [0; I]
    /// ```
    #[allow(non_snake_case)]
    pub fn build(&self) -> Result<Gains<T>, DesignError> {
        self.vehicle.validate()?;
        self.limits.validate()?;
        Bound::check_all(
            &Self::BOUNDS,
            [self.gamma_z, self.gamma_p].map(Real::to_f64),
        )?;
        check_weight("q_z", &self.q_z)?;
        check_weight("q_p", &self.q_p)?;

        let (p_z, p_p, q_z, q_p) = if self.integral.enabled {
            self.integral.validate()?;
            let (p_z, q_z) = self.altitude_care_with_integral()?;
            let (p_p, q_p) = self.position_care_with_integral()?;
            (p_z, p_p, q_z, q_p)
        } else {
            let (p_z, p_p) = self.paper_cares()?;
            // Embedded with a zero integral row and column: the per-tick law and V are then
            // exactly the paper's (the integral state stays 0).
            let mut pz3 = Matrix3::zeros();
            pz3.fixed_view_mut::<2, 2>(1, 1).copy_from(&p_z);
            let mut pp6 = Matrix6::zeros();
            pp6.fixed_view_mut::<4, 4>(2, 2).copy_from(&p_p);
            let mut qz3 = Matrix3::zeros();
            qz3.fixed_view_mut::<2, 2>(1, 1).copy_from(&self.q_z);
            let mut qp6 = Matrix6::zeros();
            qp6.fixed_view_mut::<4, 4>(2, 2).copy_from(&self.q_p);
            (pz3, pp6, qz3, qp6)
        };

        // Per-tick constants: k_z = B_z0^T P_z / gamma_z and k_p = B_p0^T P_p / gamma_p, so the
        // tick needs no division by the weights (see crate::ioc). B_z0, B_p0 select the last
        // (velocity-error) block.
        let k_z: RowVector3<T> = p_z.row(2) / self.gamma_z;
        let k_p: Matrix2x6<T> = p_p.fixed_view::<2, 6>(4, 0) / self.gamma_p;
        // |int e| bounds from the largest acceleration the integral terms may command.
        let integral_limit = if self.integral.enabled {
            let kpi = k_p[(0, 0)]
                .abs()
                .max(k_p[(0, 1)].abs())
                .max(k_p[(1, 0)].abs())
                .max(k_p[(1, 1)].abs());
            Vector3::new(
                self.integral.max_accel_p / kpi,
                self.integral.max_accel_p / kpi,
                self.integral.max_accel_z / k_z[0].abs(),
            )
        } else {
            Vector3::zeros()
        };
        Ok(Gains {
            gamma_z: self.gamma_z,
            gamma_p: self.gamma_p,
            q_z,
            q_p,
            p_z,
            p_p,
            k_z,
            k_p,
            integral: self.integral.enabled,
            integral_limit,
        })
    }

    /// The paper's two CAREs: (20) for `P_z` (2x2) and the one after (41) for `P_p` (4x4).
    fn paper_cares(&self) -> Result<(Matrix2<T>, Matrix4<T>), DesignError> {
        let p_z = integrator_chain_care::<T, 2, 1>(&self.q_z, self.gamma_z, "P_z (20)")?;
        let p_p = integrator_chain_care::<T, 4, 2>(&self.q_p, self.gamma_p, "P_p (after 41)")?;
        Ok((p_z, p_p))
    }

    /// The altitude CARE (20) augmented with `int e_z`: a chain of three integrators.
    ///
    /// ```text
    /// A = [0 1 0; 0 0 1; 0 0 0],  B_z0 = [0; 0; 1],  Q = blockdiag(q_zi, Q_z),  R = gamma_z
    /// ```
    #[allow(non_snake_case)]
    fn altitude_care_with_integral(&self) -> Result<(Matrix3<T>, Matrix3<T>), DesignError> {
        let mut Q = Matrix3::zeros();
        Q[(0, 0)] = self.integral.q_z;
        Q.fixed_view_mut::<2, 2>(1, 1).copy_from(&self.q_z);
        let P = integrator_chain_care::<T, 3, 1>(&Q, self.gamma_z, "P_z (20) with integral")?;
        Ok((P, Q))
    }

    /// The position CARE (after (41)) augmented with `int e_x`, `int e_y`.
    ///
    /// ```text
    /// A = [0 I 0; 0 0 I; 0 0 0],  B_p0 = [0; 0; I],  Q = blockdiag(q_pi I, Q_p),  R = gamma_p I
    /// ```
    #[allow(non_snake_case)]
    fn position_care_with_integral(&self) -> Result<(Matrix6<T>, Matrix6<T>), DesignError> {
        let mut Q = Matrix6::zeros();
        Q[(0, 0)] = self.integral.q_p;
        Q[(1, 1)] = self.integral.q_p;
        Q.fixed_view_mut::<4, 4>(2, 2).copy_from(&self.q_p);
        let P = integrator_chain_care::<T, 6, 2>(&Q, self.gamma_p, "P_p (after 41) with integral")?;
        Ok((P, Q))
    }
}

/// The CARE of `M` parallel chains of `N / M` integrators, the form of every design equation:
/// (20) (`N = 2, M = 1`), the one after (41) (`4, 2`) and both augmented with the integrals
/// (`3, 1` and `6, 2`).
///
/// ```text
/// A = [0 I 0 ..; 0 0 I ..; ..; 0 .. 0],  B = [0; ..; 0; I],  R = gamma I      (blocks M x M)
/// A^T P + P A - (1/gamma) P B B^T P + Q = 0
/// ```
#[allow(non_snake_case)]
fn integrator_chain_care<T: Real, const N: usize, const M: usize>(
    Q: &SMatrix<T, N, N>,
    gamma: T,
    equation: &'static str,
) -> Result<SMatrix<T, N, N>, DesignError> {
    let mut A = SMatrix::<T, N, N>::zeros();
    for i in 0..N - M {
        A[(i, i + M)] = T::one();
    }
    let mut B = SMatrix::<T, N, M>::zeros();
    for j in 0..M {
        B[(N - M + j, j)] = T::one();
    }
    let R = SMatrix::<T, M, M>::identity() * gamma;
    solve_care(&A, &B, Q, &R).map_err(|error| DesignError::Riccati { equation, error })
}

impl<T: Real> Default for Design<T> {
    fn default() -> Self {
        Self::paper()
    }
}

/// A weight must be finite, symmetric and positive definite.
fn check_weight<T: Real, const N: usize>(
    name: &'static str,
    w: &SMatrix<T, N, N>,
) -> Result<(), DesignError> {
    let err = DesignError::InvalidWeight {
        name,
        valid: "finite, symmetric and positive definite",
    };
    if w.iter().any(|x| !x.is_finite()) {
        return Err(err);
    }
    let tol = T::c(1e3) * T::EPS * w.amax().max(T::one());
    if (w - w.transpose()).amax() > tol {
        return Err(err);
    }
    if w.clone_owned().cholesky().is_none() {
        return Err(err);
    }
    Ok(())
}

/// The designed gains: immutable, `Copy`, ready for the per-tick laws. Only what the Riccati
/// solve gives (with the weights it was solved for, which `alpha_z`/`alpha_p` need); the vehicle,
/// the limits and the feed-forward switch stay in the [`Design`], which every law keeps beside
/// its gains.
///
/// The matrices are over the augmented error states of [`IntegralAction`]:
/// `chi_z = [int e_z, e_z, de_z]`, `chi_p = [int e_x, int e_y, e_x, e_y, de_x, de_y]`. Without
/// integral action their integral rows and columns are zero and the rest is exactly the paper's
/// `P_z` (20) and `P_p`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains<T> {
    /// The (augmented) altitude state weight of (20), 3x3.
    pub q_z: Matrix3<T>,
    /// `gamma_z` of (19).
    pub gamma_z: T,
    /// The (augmented) horizontal state weight, 6x6.
    pub q_p: Matrix6<T>,
    /// `gamma_p` of (41).
    pub gamma_p: T,
    /// Stabilizing solution `P_z` of (20) (augmented), 3x3.
    pub p_z: Matrix3<T>,
    /// Stabilizing solution `P_p` of the position CARE (augmented), 6x6.
    pub p_p: Matrix6<T>,
    /// `k_z = B_z0^T P_z / gamma_z`, so that `v1 = -(k_z chi_z) / T1` ((17)-(19)).
    pub k_z: RowVector3<T>,
    /// `k_p = B_p0^T P_p / gamma_p`, so that the commanded horizontal acceleration is
    /// `-k_p chi_p` and `u_p = T2^-1 (-k_p chi_p)` ((39)-(41)).
    pub k_p: Matrix2x6<T>,
    /// Whether the design has integral action.
    pub integral: bool,
    /// Bounds on `|int e_x|, |int e_y|, |int e_z|` [m s] (anti-windup); zero without integral
    /// action.
    pub integral_limit: Vector3<T>,
}

impl<T: Real> Gains<T> {
    /// The paper's gains (`Design::paper().build()`).
    pub fn paper() -> Result<Self, DesignError> {
        Design::paper().build()
    }

    /// Guaranteed decay rate of `V_z` (Theorem 1): `alpha_z = lambda_min(Q_z) / lambda_max(P_z)`,
    /// so that `V_z(t) <= V_z(0) exp(-alpha_z t)` under perfect attitude tracking.
    ///
    /// Over the active states: `[e_z, de_z]` for the paper's design, all three with integral
    /// action.
    pub fn alpha_z(&self) -> T {
        decay_rate::<T, 3, 2>(&self.q_z, &self.p_z, self.integral)
    }

    /// Guaranteed decay rate of `V_p` (Theorem 2): `alpha_p = lambda_min(Q_p) / lambda_max(P_p)`.
    ///
    /// Over the active states: `[e_x, e_y, de_x, de_y]` for the paper's design, all six with
    /// integral action.
    pub fn alpha_p(&self) -> T {
        decay_rate::<T, 6, 4>(&self.q_p, &self.p_p, self.integral)
    }
}

/// `lambda_min(Q) / lambda_max(P)` over the active states of an `N`-state loop (Theorems 1, 2):
/// all `N` with integral action (`integral`), else the last `A` (the integral states lead).
fn decay_rate<T: Real, const N: usize, const A: usize>(
    q: &SMatrix<T, N, N>,
    p: &SMatrix<T, N, N>,
    integral: bool,
) -> T
where
    Const<N>: DimSub<U1>,
    Const<A>: DimSub<U1>,
    DefaultAllocator: Allocator<Const<N>, DimDiff<Const<N>, U1>>
        + Allocator<DimDiff<Const<N>, U1>>
        + Allocator<Const<A>, DimDiff<Const<A>, U1>>
        + Allocator<DimDiff<Const<A>, U1>>,
{
    if integral {
        q.symmetric_eigenvalues().min() / p.symmetric_eigenvalues().max()
    } else {
        let first = N - A;
        let q = q.fixed_view::<A, A>(first, first).into_owned();
        let p = p.fixed_view::<A, A>(first, first).into_owned();
        q.symmetric_eigenvalues().min() / p.symmetric_eigenvalues().max()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::riccati::double_integrator_care;

    /// Agreement with the closed form, relative (the solver's own accuracy target is 1e-12).
    const CLOSED_FORM_TOL: f64 = 1e-12;

    #[test]
    fn paper_gains_match_the_double_integrator_closed_form() {
        let g = Gains::<f64>::paper().unwrap();
        let pz = double_integrator_care(1.0, 1.0, 0.03);
        // Without integral action the integral row and column are exactly zero.
        assert_eq!(g.p_z.row(0).amax(), 0.0);
        assert_eq!(g.p_p.rows(0, 2).amax(), 0.0);
        assert_eq!((g.k_z[0], g.k_p.columns(0, 2).amax()), (0.0, 0.0));
        let (k_z, p_p) = (
            g.k_z.fixed_columns::<2>(1).into_owned(),
            g.p_p.fixed_view::<4, 4>(2, 2),
        );
        let p_z = g.p_z.fixed_view::<2, 2>(1, 1);
        assert!((p_z - pz).norm() <= CLOSED_FORM_TOL * pz.norm());
        // Q_p = I decouples x and y: P_p is the 2x2 closed form on [e_x, ev_x] and [e_y, ev_y].
        let pp = double_integrator_care(1.0, 1.0, 0.001);
        for axis in 0..2 {
            let idx = [axis, axis + 2];
            for (i, &a) in idx.iter().enumerate() {
                for (j, &b) in idx.iter().enumerate() {
                    assert!((p_p[(a, b)] - pp[(i, j)]).abs() <= CLOSED_FORM_TOL * pp.norm());
                }
            }
        }
        assert!(p_p[(0, 1)].abs() < 1e-15 && p_p[(0, 3)].abs() < 1e-15);
        // Hand values: P12 = sqrt(gamma), P22 = sqrt(gamma (1 + 2 sqrt(gamma))), P11 = P12 P22 / gamma.
        let s = 0.03f64.sqrt();
        let p22 = (0.03 * (1.0 + 2.0 * s)).sqrt();
        assert!((p_z[(0, 1)] - s).abs() < 1e-14);
        assert!((p_z[(1, 1)] - p22).abs() < 1e-14);
        assert!((k_z[0] - s / 0.03).abs() < 1e-12 && (k_z[1] - p22 / 0.03).abs() < 1e-12);
    }

    #[test]
    fn f32_design_agrees_with_f64() {
        let g32 = Gains::<f32>::paper().unwrap();
        let g64 = Gains::<f64>::paper().unwrap();
        for (a, b) in g32.p_p.iter().zip(g64.p_p.iter()) {
            assert!(((*a as f64) - b).abs() <= 1e-5 * g64.p_p.amax());
        }
    }

    #[test]
    fn decay_rates_are_positive_and_consistent() {
        let g = Gains::<f64>::paper().unwrap();
        let pz_max = g.p_z.fixed_view::<2, 2>(1, 1).symmetric_eigenvalues().max();
        assert!((g.alpha_z() - 1.0 / pz_max).abs() < 1e-12);
        assert!(g.alpha_z() > 0.0 && g.alpha_p() > 0.0);
    }

    #[test]
    fn invalid_parameters_name_the_field() {
        let mut d = Design::<f64>::paper();
        d.vehicle.mass = -1.0;
        match d.build() {
            Err(DesignError::InvalidParameter { name, value, .. }) => {
                assert_eq!(name, "vehicle.mass");
                assert_eq!(value, -1.0);
            }
            other => panic!("expected InvalidParameter, got {other:?}"),
        }
        let mut d = Design::<f64>::paper();
        d.gamma_z = 0.0;
        assert!(matches!(
            d.build(),
            Err(DesignError::InvalidParameter {
                name: "gamma_z",
                ..
            })
        ));
        let mut d = Design::<f64>::paper();
        d.gamma_p = f64::NAN;
        assert!(matches!(
            d.build(),
            Err(DesignError::InvalidParameter {
                name: "gamma_p",
                ..
            })
        ));
        let mut d = Design::<f64>::paper();
        d.q_z[(0, 0)] = f64::INFINITY;
        assert!(matches!(
            d.build(),
            Err(DesignError::InvalidWeight { name: "q_z", .. })
        ));
        let mut d = Design::<f64>::paper();
        d.q_p[(1, 1)] = -1.0;
        assert!(matches!(
            d.build(),
            Err(DesignError::InvalidWeight { name: "q_p", .. })
        ));
        let mut d = Design::<f64>::paper();
        d.q_p[(0, 1)] = 0.5; // not symmetric
        assert!(matches!(
            d.build(),
            Err(DesignError::InvalidWeight { name: "q_p", .. })
        ));
        let mut d = Design::<f64>::paper();
        d.limits.actuator.max_tilt = 2.0;
        assert!(matches!(
            d.build(),
            Err(DesignError::InvalidParameter {
                name: "limits.actuator.max_tilt",
                ..
            })
        ));
    }

    #[test]
    fn error_messages_give_the_valid_range() {
        let mut d = Design::<f64>::paper();
        d.vehicle.mass = 0.0;
        let mut buf = [0u8; 128];
        let msg = crate::test_util::fmt(&mut buf, &d.build().unwrap_err());
        assert_eq!(msg, "vehicle.mass = 0: must be finite and > 0 [kg]");
    }
}
