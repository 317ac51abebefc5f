//! The allocator against a brute-force search, for every vehicle preset: feasible wrenches are
//! delivered exactly; for infeasible ones roll and pitch are kept before thrust and thrust
//! before yaw, with thrust never raised above the command (see `quadctl_core::mixer`).
//!
//! The brute force knows nothing of the closed form: it searches the rotor-speed box directly.
//! For a candidate tilt scale `k`, thrust share `h` and yaw share `c`, the rotor speeds squared
//! are `W = E^-1 (4 b h, k u2, k u3, 4 d c)` (general inverse of the allocation matrix); it is
//! feasible when every `W_i` is in `[Wmin, Wmax]`.

use nalgebra::{Vector3, Vector4};
use quadctl_core::mixer::Mixer;
use quadctl_core::{Vehicle, Wrench};

#[path = "../src/test_rng.rs"]
mod test_rng;
use test_rng::Lcg;

struct Brute {
    inverse: nalgebra::Matrix4<f64>,
    b: f64,
    d: f64,
    wmin: f64,
    wmax: f64,
}

impl Brute {
    fn new(v: &Vehicle<f64>) -> Self {
        let f = &v.airframe;
        Self {
            inverse: f.allocation().try_inverse().unwrap(),
            b: f.thrust_factor,
            d: f.drag_factor,
            wmin: f.min_rotor_speed * f.min_rotor_speed,
            wmax: f.max_rotor_speed * f.max_rotor_speed,
        }
    }
    fn feasible(&self, thrust: f64, roll: f64, pitch: f64, yaw: f64) -> bool {
        let w = self.inverse * Vector4::new(thrust, roll, pitch, yaw);
        let slack = 1e-9 * self.wmax;
        w.iter()
            .all(|&x| x >= self.wmin - slack && x <= self.wmax + slack)
    }
    /// Is there a yaw torque making (thrust, roll, pitch) feasible? Scans the yaw range.
    fn some_yaw(&self, thrust: f64, roll: f64, pitch: f64) -> bool {
        let span = 4.0 * self.d * self.wmax;
        (0..=4000)
            .any(|i| self.feasible(thrust, roll, pitch, -span + 2.0 * span * i as f64 / 4000.0))
    }
    /// Is there a thrust <= `cap` and a yaw making (roll, pitch) feasible?
    fn some_thrust(&self, cap: f64, roll: f64, pitch: f64) -> bool {
        let top = 4.0 * self.b * self.wmax;
        (0..=400).any(|i| {
            let t = top * i as f64 / 400.0;
            t <= cap + 1e-12 && self.some_yaw(t, roll, pitch)
        })
    }
}

#[test]
fn allocation_matches_a_brute_force_search_for_every_preset() {
    let mut rng = Lcg(3);
    for name in Vehicle::<f64>::PRESETS {
        let v = Vehicle::<f64>::preset(name).unwrap();
        let mixer = Mixer::new(&v);
        let brute = Brute::new(&v);
        let top = v.airframe.max_thrust();
        // Torque scales: the roll/pitch and yaw authority at hover.
        let (tau_rp, _) = v.airframe.tilt_torque_authority(v.hover_thrust());
        let tau_y = v.airframe.yaw_torque_authority(v.hover_thrust());
        let (mut feasible, mut infeasible) = (0, 0);
        for i in 0..300 {
            // Half near hover with small torques (mostly feasible), half anywhere (mostly not).
            let (t0, t1, s) = if i % 2 == 0 {
                (v.hover_thrust() * 0.8, v.hover_thrust() * 0.4, 0.6)
            } else {
                (-0.05 * top, 1.2 * top, 4.0)
            };
            let cmd = Wrench {
                thrust: t0 + t1 * rng.next(),
                torque: Vector3::new(
                    tau_rp * s * (rng.next() - 0.5),
                    tau_rp * s * (rng.next() - 0.5),
                    tau_y * s * (rng.next() - 0.5),
                ),
            };
            let out = mixer.mix(&cmd);
            let a = out.achieved;
            let tol = 1e-9;
            let close = |x: f64, y: f64, scale: f64| (x - y).abs() <= tol * scale;
            let (u1, u2, u3, u4) = (cmd.thrust, cmd.torque.x, cmd.torque.y, cmd.torque.z);
            if brute.feasible(u1, u2, u3, u4) {
                feasible += 1;
                assert!(!out.saturated, "{name}: feasible {cmd:?} flagged");
                assert!(
                    close(a.thrust, u1, top)
                        && close(a.torque.x, u2, tau_rp)
                        && close(a.torque.y, u3, tau_rp)
                        && close(a.torque.z, u4, tau_y),
                    "{name}: {cmd:?} -> {a:?}"
                );
                continue;
            }
            infeasible += 1;
            assert!(out.saturated, "{name}: infeasible {cmd:?} not flagged");
            // Roll/pitch: same direction, scale k; and no larger k is feasible with a thrust at
            // most max(command, Wmin thrust).
            let k = if u2.abs() > u3.abs() {
                a.torque.x / u2
            } else {
                a.torque.y / u3
            };
            assert!((-1e-9..=1.0 + 1e-9).contains(&k), "{name}: k = {k}");
            assert!(
                close(a.torque.x, k * u2, tau_rp) && close(a.torque.y, k * u3, tau_rp),
                "{name}: direction {cmd:?} -> {a:?}"
            );
            let cap = u1.max(v.airframe.min_thrust());
            if k < 1.0 - 1e-6 {
                let more = (k + 0.01).min(1.0);
                assert!(
                    !brute.some_thrust(cap, more * u2, more * u3),
                    "{name}: k = {k} not maximal for {cmd:?}"
                );
            }
            // Thrust: never above the command (unless below the rotors' minimum), and as close to
            // it as the kept tilt torque allows.
            assert!(
                a.thrust <= cap + tol * top,
                "{name}: thrust raised {cmd:?} -> {a:?}"
            );
            let gap = cap.min(top) - a.thrust;
            if gap > 0.01 * top {
                let closer = a.thrust + 0.5 * gap;
                assert!(
                    !brute.some_yaw(closer, a.torque.x, a.torque.y),
                    "{name}: thrust {} not closest for {cmd:?}",
                    a.thrust
                );
            }
            // Yaw: the feasible value closest to the command given the kept roll, pitch, thrust.
            let dy = u4 - a.torque.z;
            if dy.abs() > 0.01 * tau_y {
                let closer = a.torque.z + 0.5 * dy;
                assert!(
                    !brute.feasible(a.thrust, a.torque.x, a.torque.y, closer),
                    "{name}: yaw {} not closest for {cmd:?}",
                    a.torque.z
                );
            }
        }
        eprintln!("{name}: {feasible} feasible, {infeasible} infeasible wrenches checked");
        assert!(
            feasible > 20 && infeasible > 20,
            "{name}: {feasible} / {infeasible}"
        );
    }
}
