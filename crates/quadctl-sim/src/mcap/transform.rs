//! `/tf`: the `world` -> `body` transform of the true state, a `foxglove.FrameTransform`.

use super::log_time::timestamp;
use super::{FRAME_BODY, FRAME_WORLD};
use foxglove::messages::{FrameTransform, Quaternion, Vector3 as FoxVector3};
use nalgebra::Vector3;
use quadctl_core::State;

/// The `/tf` message, kept by the sink so that a tick rewrites its numbers and allocates
/// nothing (the frame names are set once).
pub(super) struct Transform(pub(super) FrameTransform);

impl Transform {
    /// `world` -> `body` at log time 0, at the origin.
    pub(super) fn new() -> Self {
        Self(FrameTransform {
            timestamp: Some(timestamp(0)),
            parent_frame_id: FRAME_WORLD.to_owned(),
            child_frame_id: FRAME_BODY.to_owned(),
            translation: Some(FoxVector3::default()),
            rotation: Some(quaternion_zyx(&Vector3::zeros())),
        })
    }

    /// The transform of `state` at log time `ns`: translation = position, rotation = attitude.
    pub(super) fn set(&mut self, ns: u64, state: &State<f64>) -> &FrameTransform {
        let p = &state.position;
        self.0.timestamp = Some(timestamp(ns));
        self.0.translation = Some(FoxVector3 {
            x: p.x,
            y: p.y,
            z: p.z,
        });
        self.0.rotation = Some(quaternion_zyx(&state.attitude));
        &self.0
    }
}

/// Unit quaternion of the ZYX Euler angles `(phi, theta, psi)` = (roll, pitch, yaw): the rotation
/// `R = Rz(psi) Ry(theta) Rx(phi)` from body to earth frame of the paper's Section 2, whose third
/// column is the thrust direction of (5).
///
/// ```text
/// q = qz(psi) * qy(theta) * qx(phi)
/// w = cr cp cy + sr sp sy      x = sr cp cy - cr sp sy
/// y = cr sp cy + sr cp sy      z = cr cp sy - sr sp cy      (c. = cos(./2), s. = sin(./2))
/// ```
pub(super) fn quaternion_zyx(attitude: &Vector3<f64>) -> Quaternion {
    let (sr, cr) = (0.5 * attitude.x).sin_cos();
    let (sp, cp) = (0.5 * attitude.y).sin_cos();
    let (sy, cy) = (0.5 * attitude.z).sin_cos();
    Quaternion {
        x: sr * cp * cy - cr * sp * sy,
        y: cr * sp * cy + sr * cp * sy,
        z: cr * cp * sy - sr * sp * cy,
        w: cr * cp * cy + sr * sp * sy,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Quaternion components agree with an independent construction to this [-].
    const QUAT_TOL: f64 = 1e-12;

    #[test]
    fn quaternion_matches_the_zyx_rotation_of_the_paper() {
        for (roll, pitch, yaw) in [
            (0.0, 0.0, 0.0),
            (0.3, -0.2, 1.1),
            (-1.2, 0.7, -2.9),
            (0.0, 0.0, 3.0),
        ] {
            let q = quaternion_zyx(&Vector3::new(roll, pitch, yaw));
            let expected = nalgebra::UnitQuaternion::from_euler_angles(roll, pitch, yaw);
            // Same rotation: q and -q; nalgebra keeps the sign of this construction.
            let c = expected.coords; // (i, j, k, w)
            for (a, b) in [(q.x, c.x), (q.y, c.y), (q.z, c.z), (q.w, c.w)] {
                assert!(
                    (a - b).abs() < QUAT_TOL,
                    "({roll}, {pitch}, {yaw}): {a} vs {b}"
                );
            }
            // The body z axis rotated to earth is the thrust direction of (5).
            let n = nalgebra::Quaternion::new(q.w, q.x, q.y, q.z);
            let unit = nalgebra::UnitQuaternion::from_quaternion(n);
            let thrust = unit * Vector3::z();
            let (sr, cr) = roll.sin_cos();
            let (sp, cp) = pitch.sin_cos();
            let (sy, cy) = yaw.sin_cos();
            let paper = Vector3::new(cr * sp * cy + sr * sy, cr * sp * sy - sr * cy, cp * cr);
            assert!(
                (thrust - paper).norm() < QUAT_TOL,
                "({roll}, {pitch}, {yaw})"
            );
        }
    }
}
