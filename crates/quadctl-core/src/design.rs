//! The offline design step: validate the parameters, solve the paper's two Riccati equations
//! (20) once, and return immutable gains for the per-tick laws.

use crate::error::DesignError;
use crate::limits::Limits;
use crate::real::Real;
use crate::riccati::solve_care;
use crate::vehicle::Vehicle;
use nalgebra::{Matrix2, Matrix2x4, Matrix4, RowVector2, SMatrix, Vector2};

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
    /// Acceleration feed-forward of the reference (an extension the paper does not have; off by
    /// default so that the paper is reproduced). See [`crate::ioc`].
    pub acceleration_feedforward: bool,
}

impl<T: Real> Design<T> {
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
        }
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
        DesignError::positive("gamma_z", self.gamma_z.to_f64(), "finite and > 0")?;
        DesignError::positive("gamma_p", self.gamma_p.to_f64(), "finite and > 0")?;
        check_weight("q_z", &self.q_z)?;
        check_weight("q_p", &self.q_p)?;

        #[rustfmt::skip]
        let A_z = Matrix2::new(
            T::zero(), T::one(),
            T::zero(), T::zero(),
        );
        let B_z0 = Vector2::new(T::zero(), T::one());
        let R_z = SMatrix::<T, 1, 1>::new(self.gamma_z);
        let p_z =
            solve_care(&A_z, &B_z0, &self.q_z, &R_z).map_err(|error| DesignError::Riccati {
                equation: "P_z (20)",
                error,
            })?;

        let mut A_p = Matrix4::zeros();
        A_p[(0, 2)] = T::one();
        A_p[(1, 3)] = T::one();
        let mut B_p0 = SMatrix::<T, 4, 2>::zeros();
        B_p0[(2, 0)] = T::one();
        B_p0[(3, 1)] = T::one();
        let R_p = Matrix2::identity() * self.gamma_p;
        let p_p =
            solve_care(&A_p, &B_p0, &self.q_p, &R_p).map_err(|error| DesignError::Riccati {
                equation: "P_p (after 41)",
                error,
            })?;

        // Per-tick constants: k_z = B_z0^T P_z / gamma_z and k_p = B_p0^T P_p / gamma_p, so the
        // tick needs no division by the weights (see crate::ioc).
        let k_z = (B_z0.transpose() * p_z) / self.gamma_z;
        let k_p = (B_p0.transpose() * p_p) / self.gamma_p;
        Ok(Gains {
            vehicle: self.vehicle,
            limits: self.limits,
            q_z: self.q_z,
            gamma_z: self.gamma_z,
            q_p: self.q_p,
            gamma_p: self.gamma_p,
            p_z,
            p_p,
            k_z,
            k_p,
            acceleration_feedforward: self.acceleration_feedforward,
        })
    }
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

/// The designed gains: immutable, `Copy`, ready for the per-tick laws.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains<T> {
    /// The vehicle the gains were designed for.
    pub vehicle: Vehicle<T>,
    /// The limits the laws enforce.
    pub limits: Limits<T>,
    /// `Q_z` of (20).
    pub q_z: Matrix2<T>,
    /// `gamma_z` of (19).
    pub gamma_z: T,
    /// `Q_p` of the position CARE.
    pub q_p: Matrix4<T>,
    /// `gamma_p` of (41).
    pub gamma_p: T,
    /// Stabilizing solution `P_z` of (20).
    pub p_z: Matrix2<T>,
    /// Stabilizing solution `P_p` of the position CARE.
    pub p_p: Matrix4<T>,
    /// `k_z = B_z0^T P_z / gamma_z`, so that `v1 = -(k_z chi_z) / T1` ((17)-(19)).
    pub k_z: RowVector2<T>,
    /// `k_p = B_p0^T P_p / gamma_p`, so that the commanded horizontal acceleration is
    /// `-k_p chi_p` and `u_p = T2^-1 (-k_p chi_p)` ((39)-(41)).
    pub k_p: Matrix2x4<T>,
    /// Whether the reference acceleration is fed forward (extension; default off).
    pub acceleration_feedforward: bool,
}

impl<T: Real> Gains<T> {
    /// The paper's gains (`Design::paper().build()`).
    pub fn paper() -> Result<Self, DesignError> {
        Design::paper().build()
    }

    /// Guaranteed decay rate of `V_z` (Theorem 1): `alpha_z = lambda_min(Q_z) / lambda_max(P_z)`,
    /// so that `V_z(t) <= V_z(0) exp(-alpha_z t)` under perfect attitude tracking.
    pub fn alpha_z(&self) -> T {
        let q = self.q_z.symmetric_eigenvalues();
        let p = self.p_z.symmetric_eigenvalues();
        q.min() / p.max()
    }

    /// Guaranteed decay rate of `V_p` (Theorem 2): `alpha_p = lambda_min(Q_p) / lambda_max(P_p)`.
    pub fn alpha_p(&self) -> T {
        let q = self.q_p.symmetric_eigenvalues();
        let p = self.p_p.symmetric_eigenvalues();
        q.min() / p.max()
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
        assert!((g.p_z - pz).norm() <= CLOSED_FORM_TOL * pz.norm());
        // Q_p = I decouples x and y: P_p is the 2x2 closed form on [e_x, ev_x] and [e_y, ev_y].
        let pp = double_integrator_care(1.0, 1.0, 0.001);
        for axis in 0..2 {
            let idx = [axis, axis + 2];
            for (i, &a) in idx.iter().enumerate() {
                for (j, &b) in idx.iter().enumerate() {
                    assert!((g.p_p[(a, b)] - pp[(i, j)]).abs() <= CLOSED_FORM_TOL * pp.norm());
                }
            }
        }
        assert!(g.p_p[(0, 1)].abs() < 1e-15 && g.p_p[(0, 3)].abs() < 1e-15);
        // Hand values: P12 = sqrt(gamma), P22 = sqrt(gamma (1 + 2 sqrt(gamma))), P11 = P12 P22 / gamma.
        let s = 0.03f64.sqrt();
        let p22 = (0.03 * (1.0 + 2.0 * s)).sqrt();
        assert!((g.p_z[(0, 1)] - s).abs() < 1e-14);
        assert!((g.p_z[(1, 1)] - p22).abs() < 1e-14);
        assert!((g.k_z[0] - s / 0.03).abs() < 1e-12 && (g.k_z[1] - p22 / 0.03).abs() < 1e-12);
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
        let pz_max = g.p_z.symmetric_eigenvalues().max();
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
        d.limits.max_tilt = 2.0;
        assert!(matches!(
            d.build(),
            Err(DesignError::InvalidParameter {
                name: "limits.max_tilt",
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
