//! Which preset layout an airframe is: the `"plus"` and `"x"` frames by name, and the preset
//! and arm length that reproduce a given airframe exactly, so that a vehicle made from a preset
//! (by the Python package or the CLI) reports the form it was made in.

use quadctl_core::{Airframe, Vehicle};

/// The arm length of the paper's vehicle [m] (rotor 1 of its `+` frame at `(0, l)`), the
/// default of a preset layout.
pub fn default_arm() -> f64 {
    Vehicle::<f64>::paper().airframe.rotors[0].position.y
}
/// The preset layouts by name.
pub const FRAMES: [&str; 2] = ["plus", "x"];

/// The preset of `name` (`"plus"` or `"x"`) with arm `arm` and the coefficients of `like`.
pub fn preset(name: &str, arm: f64, like: &Airframe<f64>) -> Airframe<f64> {
    let make = if name == "x" {
        Airframe::<f64>::x
    } else {
        Airframe::<f64>::plus
    };
    let (b, d, lo, hi) = (
        like.thrust_factor,
        like.drag_factor,
        like.min_rotor_speed,
        like.max_rotor_speed,
    );
    make(arm, b, d, lo, hi)
}

/// The preset and arm length that reproduce `frame` exactly, if any. The arm is recovered from
/// rotor 1: `(0, l)` for `+`, `(a, a)` with `a = l / sqrt 2` for `x`. For `x` the product
/// rounds, so several arms within a few ulps of `a sqrt 2` give the same layout; the one with
/// the shortest decimal form is taken, which is the one a person typed
/// (`Vehicle(frame="x", arm_length=0.17).arm_length == 0.17`).
pub fn detect(frame: &Airframe<f64>) -> Option<(&'static str, f64)> {
    let p = frame.rotors[0].position;
    if p.y > 0.0 && preset("plus", p.y, frame) == *frame {
        return Some(("plus", p.y));
    }
    let centre = p.x / core::f64::consts::FRAC_1_SQRT_2;
    let (up, down) = (centre.next_up(), centre.next_down());
    [centre, up, down, up.next_up(), down.next_down()]
        .into_iter()
        .filter(|&arm| centre > 0.0 && arm > 0.0 && preset("x", arm, frame) == *frame)
        .min_by_key(|arm| format!("{arm:?}").len())
        .map(|arm| ("x", arm))
}

#[cfg(test)]
mod tests {
    use super::*;
    use quadctl_core::Vehicle;

    #[test]
    fn presets_are_detected_with_the_typed_arm_and_a_custom_layout_is_none() {
        let like = Vehicle::<f64>::paper().airframe;
        // The paper's l = 0.23 m.
        assert_eq!(default_arm(), 0.23);
        assert_eq!(detect(&like), Some(("plus", 0.23)));
        for (name, arm) in [("plus", 0.3), ("x", 0.17), ("x", 0.23)] {
            assert_eq!(detect(&preset(name, arm, &like)), Some((name, arm)));
        }
        let mut custom = like;
        custom.rotors[0].position.x += 0.01;
        assert_eq!(detect(&custom), None);
    }
}
