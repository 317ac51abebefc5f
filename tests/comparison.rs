//! How much of the inverse optimal law's lead on the ascending circle (Figures 11-15) is its
//! tilt compensation: the LQR baseline with the same weights and its thrust divided by
//! `cos(phi) cos(theta)` (`LawKind::LqrTilt`, not in the paper) against the paper's three laws.

use quadctl_core::LawKind;
use quadctl_sim::{ModelKind, NullSink, Scenario, SimConfig, simulate};

#[test]
fn the_inverse_optimal_lead_over_lqr_is_the_tilt_compensation() {
    for model in [ModelKind::Paper, ModelKind::Rigid] {
        let run = |law| {
            let c = SimConfig {
                model,
                ..SimConfig::paper(Scenario::Circle, law)
            };
            simulate(&c, &mut NullSink).unwrap().metrics
        };
        let (ioc, lqr, tilt) = (
            run(LawKind::InverseOptimal),
            run(LawKind::Lqr),
            run(LawKind::LqrTilt),
        );
        eprintln!(
            "{}: RMSE 3-D / z: ioc {:.4} / {:.4}, lqr {:.4} / {:.4}, lqr_tilt {:.4} / {:.4}",
            model.name(),
            ioc.rmse_3d,
            ioc.rmse[2],
            lqr.rmse_3d,
            lqr.rmse[2],
            tilt.rmse_3d,
            tilt.rmse[2]
        );
        // The paper's claim holds against its LQR, by a wide margin, almost all in altitude.
        assert!(ioc.rmse_3d < 0.5 * lqr.rmse_3d);
        assert!(lqr.rmse[2] > 50.0 * ioc.rmse[2]);
        match model {
            // On the paper's model the compensation is the whole difference: the compensated LQR
            // loses its altitude error and is as good as the inverse optimal law (within 25 %).
            ModelKind::Paper => {
                assert!(
                    tilt.rmse[2] < 2.0 * ioc.rmse[2],
                    "{} vs {}",
                    tilt.rmse[2],
                    ioc.rmse[2]
                );
                assert!((tilt.rmse_3d / ioc.rmse_3d - 1.0).abs() < 0.25);
            }
            // On the rigid body (rotor lag and limits) the compensated LQR, which commands the
            // 80 deg tilt limit from rest, overshoots past 90 deg at the start, its thrust is cut
            // and it falls before recovering; the inverse optimal law stays upright.
            ModelKind::Rigid => {
                assert!(
                    tilt.max_tilt > core::f64::consts::FRAC_PI_2,
                    "{}",
                    tilt.max_tilt
                );
                assert!(ioc.max_tilt < core::f64::consts::FRAC_PI_2);
                assert!(ioc.rmse_3d < 0.5 * tilt.rmse_3d);
            }
        }
    }
}
