//! A run's record as a struct of arrays, one sample per control tick, so that Python turns each
//! field into a numpy array without per-element work (`Vec<[f64; 3]>` is one contiguous
//! `n x 3` block of `f64`).

use nalgebra::Vector4;
use quadctl_core::{Command, Reference, State};

/// One sample per control tick `t_k = k T_c`, `k = 0..=N`. Every field has the same length.
///
/// States are the true plant state at `t_k`; the command and diagnostics are those the
/// controller computed at `t_k` from the measured state (they are held over `[t_k, t_k+1)`; the
/// last one is never applied).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trace {
    /// Time `t_k` [s].
    pub t: Vec<f64>,
    /// True position `(X, Y, Z)` [m].
    pub position: Vec<[f64; 3]>,
    /// True velocity [m/s].
    pub velocity: Vec<[f64; 3]>,
    /// True Euler angles `(phi, theta, psi)` [rad].
    pub attitude: Vec<[f64; 3]>,
    /// True Euler angle rates [rad/s].
    pub attitude_rate: Vec<[f64; 3]>,
    /// Reference position `(x_d, y_d, z_d)` [m].
    pub position_ref: Vec<[f64; 3]>,
    /// Reference velocity [m/s].
    pub velocity_ref: Vec<[f64; 3]>,
    /// Reference attitude `(phi_d, theta_d, psi_d)` [rad] (after the tilt limit).
    pub attitude_ref: Vec<[f64; 3]>,
    /// Commanded thrust `u1` [N].
    pub thrust: Vec<f64>,
    /// Commanded torques `(u2, u3, u4)` [N m].
    pub torque: Vec<[f64; 3]>,
    /// Rotor speeds `Omega_i` [rad/s]: the plant's (rigid model) or the mixer's for the
    /// command (paper model, which has no rotors).
    pub rotor_speed: Vec<[f64; 4]>,
    /// `chi_z = [z - z_d, zdot - zdot_d]` (14), from the measured state.
    pub chi_z: Vec<[f64; 2]>,
    /// `chi_p = [x - x_d, y - y_d, xdot - xdot_d, ydot - ydot_d]` (36), from the measured state.
    pub chi_p: Vec<[f64; 4]>,
    /// `(int e_x, int e_y, int e_z)` [m s] the law used (integral action; zero without).
    pub integral: Vec<[f64; 3]>,
    /// `V_z = chi_z^T P_z chi_z` (Theorem 1), over the augmented `chi_z` with integral action.
    pub lyapunov_z: Vec<f64>,
    /// `V_p = chi_p^T P_p chi_p` (Theorem 2).
    pub lyapunov_p: Vec<f64>,
    /// Pseudo altitude input `v1` [N] (17).
    pub v1: Vec<f64>,
    /// `gamma_alt = T1^2 gamma_z` (19).
    pub gamma_alt: Vec<f64>,
    /// Position input `u_p = [u11, u22]` (39).
    pub u_p: Vec<[f64; 2]>,
    /// `gamma_p u1~^2`, the scalar of `Gamma_p` (41).
    pub gamma_pos: Vec<f64>,
    /// Every guard and limit that acted ([`quadctl_core::Flags`] bits).
    pub flags: Vec<u32>,
}

impl Trace {
    /// An empty trace with room for `samples` samples in every field.
    pub fn with_capacity(samples: usize) -> Self {
        Self {
            t: Vec::with_capacity(samples),
            position: Vec::with_capacity(samples),
            velocity: Vec::with_capacity(samples),
            attitude: Vec::with_capacity(samples),
            attitude_rate: Vec::with_capacity(samples),
            position_ref: Vec::with_capacity(samples),
            velocity_ref: Vec::with_capacity(samples),
            attitude_ref: Vec::with_capacity(samples),
            thrust: Vec::with_capacity(samples),
            torque: Vec::with_capacity(samples),
            rotor_speed: Vec::with_capacity(samples),
            chi_z: Vec::with_capacity(samples),
            chi_p: Vec::with_capacity(samples),
            integral: Vec::with_capacity(samples),
            lyapunov_z: Vec::with_capacity(samples),
            lyapunov_p: Vec::with_capacity(samples),
            v1: Vec::with_capacity(samples),
            gamma_alt: Vec::with_capacity(samples),
            u_p: Vec::with_capacity(samples),
            gamma_pos: Vec::with_capacity(samples),
            flags: Vec::with_capacity(samples),
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True if there is no sample.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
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
        let d = &command.diagnostics;
        let p = &d.position;
        self.t.push(t);
        self.position.push(state.position.into());
        self.velocity.push(state.velocity.into());
        self.attitude.push(state.attitude.into());
        self.attitude_rate.push(state.attitude_rate.into());
        self.position_ref.push(reference.position.into());
        self.velocity_ref.push(reference.velocity.into());
        self.attitude_ref.push(d.attitude_ref.into());
        self.thrust.push(command.wrench.thrust);
        self.torque.push(command.wrench.torque.into());
        self.rotor_speed.push((*rotor_speed).into());
        self.chi_z.push(p.chi_z.into());
        self.chi_p.push(p.chi_p.into());
        self.integral.push(p.integral.into());
        self.lyapunov_z.push(p.lyapunov_z);
        self.lyapunov_p.push(p.lyapunov_p);
        self.v1.push(p.v1);
        self.gamma_alt.push(p.gamma_alt);
        self.u_p.push(p.u_p.into());
        self.gamma_pos.push(p.gamma_pos);
        self.flags.push(d.flags.0);
    }

    /// Tracking error `position - position_ref` [m] of sample `k`, or `None` past the end.
    pub fn error(&self, k: usize) -> Option<[f64; 3]> {
        let p = self.position.get(k)?;
        let r = self.position_ref.get(k)?;
        Some([p[0] - r[0], p[1] - r[1], p[2] - r[2]])
    }
}
