//! The tick never allocates: 100,000 cascade ticks under a counting global allocator.

use nalgebra::Vector3;
use quadctl_core::{Controller, Design, LawKind, Reference, State, pid::AttitudePidConfig};

#[test]
fn one_hundred_thousand_ticks_allocate_nothing() {
    for kind in LawKind::ALL {
        let mut ctl =
            Controller::<f64>::with_law(kind, &Design::paper(), AttitudePidConfig::paper())
                .unwrap();
        let mut ctl32 =
            Controller::<f32>::with_law(kind, &Design::paper(), AttitudePidConfig::paper())
                .unwrap();
        let reference = Reference::setpoint(Vector3::new(1.0, 1.0, 1.0));
        let reference32 = Reference::setpoint(Vector3::new(1.0f32, 1.0, 1.0));
        let mut sum = 0.0;
        let info = allocation_counter::measure(|| {
            for i in 0..100_000u32 {
                let x = f64::from(i % 1000) * 1e-3;
                let mut state = State::at_rest(Vector3::new(x, -x, 0.5 * x));
                state.attitude = Vector3::new(0.1 * x, -0.2 * x, 0.3);
                let cmd = ctl.step(&state, &reference, 1e-3);
                sum += cmd.wrench.thrust;
                let mut s32 = State::at_rest(Vector3::new(x as f32, 0.0, 0.0));
                s32.velocity.x = f32::NAN * (i % 7 == 0) as u8 as f32; // also the guard path
                sum += f64::from(ctl32.step(&s32, &reference32, 1e-3).wrench.thrust);
            }
        });
        assert!(sum.is_finite());
        assert_eq!(
            info.count_total, 0,
            "{kind:?}: {} allocations",
            info.count_total
        );
    }
}

/// The counter itself works: one boxed value is one allocation.
#[test]
fn the_counter_sees_an_allocation() {
    let info = allocation_counter::measure(|| {
        std::hint::black_box(Box::new(7u64));
    });
    assert_eq!(info.count_total, 1);
}
