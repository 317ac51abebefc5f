//! A sampled trajectory the simulator owns (a planner's output, a recorded flight, numpy
//! arrays from Python): the arrays on the heap, shared, interpolated by the core's
//! [`Sampled`] (quintic Hermite) without a second implementation.

use crate::error::SimError;
use quadctl_core::{Sampled, TrajectoryError};
use std::sync::Arc;

/// Validated samples `t`, position, velocity, acceleration, yaw, cheap to clone (shared). Built
/// only by [`SampledTrajectory::new`].
#[derive(Debug, Clone, PartialEq)]
pub struct SampledTrajectory {
    inner: Arc<Arrays>,
}

#[derive(Debug, PartialEq)]
struct Arrays {
    t: Vec<f64>,
    position: Vec<[f64; 3]>,
    velocity: Vec<[f64; 3]>,
    acceleration: Vec<[f64; 3]>,
    yaw: Vec<f64>,
}

impl SampledTrajectory {
    /// Validates and copies the samples: times `t` [s], positions [m], velocities [m/s],
    /// accelerations [m/s^2] (each `[x, y, z]`) and yaws [rad], all as long as `t`.
    ///
    /// Errors ([`SimError::Trajectory`]), each naming the argument (and the entry's index):
    /// - `"sampled.t"` is empty;
    /// - `"sampled.position"`, `"sampled.velocity"`, `"sampled.acceleration"` or `"sampled.yaw"`
    ///   is not as long as `sampled.t` ([`TrajectoryError::LengthMismatch`]);
    /// - `"sampled.t"` at index `k` is NaN, infinite or not strictly greater than at `k - 1`;
    /// - `"sampled.position (x|y|z)"` (and velocity, acceleration) or `"sampled.yaw"` is NaN or
    ///   infinite.
    ///
    /// ```
    /// use quadctl_sim::SampledTrajectory;
    /// let rest = [[0.0; 3]; 2];
    /// let s = SampledTrajectory::new(&[0.0, 1.0], &[[0.0; 3], [1.0, 0.0, 1.0]], &rest, &rest, &[0.0; 2])?;
    /// assert_eq!(s.end_time(), 1.0);
    /// let err = SampledTrajectory::new(&[0.0, 0.0], &[[0.0; 3]; 2], &rest, &rest, &[0.0; 2]).unwrap_err();
    /// assert!(err.to_string().contains("sampled.t at index 1"), "{err}");
    /// # Ok::<(), quadctl_sim::SimError>(())
    /// ```
    pub fn new(
        t: &[f64],
        position: &[[f64; 3]],
        velocity: &[[f64; 3]],
        acceleration: &[[f64; 3]],
        yaw: &[f64],
    ) -> Result<Self, SimError> {
        Sampled::new(t, position, velocity, acceleration, yaw)?;
        Ok(Self {
            inner: Arc::new(Arrays {
                t: t.to_vec(),
                position: position.to_vec(),
                velocity: velocity.to_vec(),
                acceleration: acceleration.to_vec(),
                yaw: yaw.to_vec(),
            }),
        })
    }

    /// The core's interpolant over the arrays (validated again, `O(n)`: call it once per run,
    /// not per tick).
    pub fn sampled(&self) -> Result<Sampled<'_, f64>, TrajectoryError> {
        let a = &*self.inner;
        Sampled::new(&a.t, &a.position, &a.velocity, &a.acceleration, &a.yaw)
    }

    /// Number of samples (at least 1).
    pub fn len(&self) -> usize {
        self.inner.t.len()
    }

    /// Always false: a validated trajectory has at least one sample.
    pub fn is_empty(&self) -> bool {
        self.inner.t.is_empty()
    }

    /// The sample times [s].
    pub fn times(&self) -> &[f64] {
        &self.inner.t
    }

    /// The sample positions [m].
    pub fn position(&self) -> &[[f64; 3]] {
        &self.inner.position
    }

    /// The sample velocities [m/s].
    pub fn velocity(&self) -> &[[f64; 3]] {
        &self.inner.velocity
    }

    /// The sample accelerations [m/s^2].
    pub fn acceleration(&self) -> &[[f64; 3]] {
        &self.inner.acceleration
    }

    /// The sample yaws [rad].
    pub fn yaw(&self) -> &[f64] {
        &self.inner.yaw
    }

    /// The time of the last sample [s].
    pub fn end_time(&self) -> f64 {
        self.inner.t.last().copied().unwrap_or(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use quadctl_core::reference::Trajectory;

    fn field(r: Result<SampledTrajectory, SimError>) -> (&'static str, Option<usize>) {
        match r.unwrap_err() {
            SimError::Trajectory(TrajectoryError::InvalidEntry { name, index, .. }) => {
                (name, Some(index))
            }
            SimError::Trajectory(TrajectoryError::LengthMismatch { name, .. })
            | SimError::Trajectory(TrajectoryError::TooShort { name, .. }) => (name, None),
            other => panic!("{other}"),
        }
    }

    #[test]
    fn every_bad_input_is_named() {
        let t = [0.0, 1.0, 2.0];
        let p = [[0.0; 3]; 3];
        let y = [0.0; 3];
        assert!(SampledTrajectory::new(&t, &p, &p, &p, &y).is_ok());
        assert_eq!(
            field(SampledTrajectory::new(&[], &[], &[], &[], &[])),
            ("sampled.t", None)
        );
        assert_eq!(
            field(SampledTrajectory::new(&t, &p[..2], &p, &p, &y)),
            ("sampled.position", None)
        );
        assert_eq!(
            field(SampledTrajectory::new(&t, &p, &p, &p, &y[..1])),
            ("sampled.yaw", None)
        );
        assert_eq!(
            field(SampledTrajectory::new(&[0.0, 2.0, 1.0], &p, &p, &p, &y)),
            ("sampled.t", Some(2))
        );
        assert_eq!(
            field(SampledTrajectory::new(
                &[0.0, f64::NAN, 2.0],
                &p,
                &p,
                &p,
                &y
            )),
            ("sampled.t", Some(1))
        );
        let mut bad = p;
        bad[1][2] = f64::INFINITY;
        assert_eq!(
            field(SampledTrajectory::new(&t, &p, &p, &bad, &y)),
            ("sampled.acceleration (z)", Some(1))
        );
        assert_eq!(
            field(SampledTrajectory::new(
                &t,
                &p,
                &p,
                &p,
                &[0.0, 0.0, f64::NAN]
            )),
            ("sampled.yaw", Some(2))
        );
    }

    #[test]
    fn samples_as_the_core_does() {
        let t = [0.0, 1.0, 3.0];
        let p = [[0.0, 0.0, 1.0], [1.0, 0.5, 1.0], [2.0, 0.0, 1.5]];
        let v = [[0.0; 3], [1.0, 0.0, 0.2], [0.0; 3]];
        let a = [[0.0; 3], [0.0, -0.5, 0.0], [0.0; 3]];
        let y = [0.0, 0.3, 0.1];
        let owned = SampledTrajectory::new(&t, &p, &v, &a, &y).unwrap();
        let core = Sampled::new(&t, &p, &v, &a, &y).unwrap();
        let s = owned.sampled().unwrap();
        for i in -5..40 {
            let ti = 0.1 * i as f64;
            assert_eq!(s.sample(ti), core.sample(ti));
        }
        assert_eq!((owned.len(), owned.end_time()), (3, 3.0));
        assert_eq!(owned.clone(), owned);
    }
}
