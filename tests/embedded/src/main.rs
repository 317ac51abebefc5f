//! Bare-metal proof that quadctl-core designs and runs in f32 on a Cortex-M4F without an
//! allocator: the design (both Riccati solves) runs once at boot, then a 1 kHz-style loop ticks
//! the cascade on a state read through `black_box` so nothing is folded away.
#![no_std]
#![no_main]

use core::hint::black_box;
use cortex_m_rt::entry;
use nalgebra::Vector3;
use panic_halt as _;
use quadctl_core::{Controller, Reference, State};

#[entry]
fn main() -> ! {
    // On a design error (impossible for the paper's values) park the CPU instead of panicking.
    let Ok(mut controller) = Controller::<f32>::paper() else {
        loop {
            cortex_m::asm::wfi();
        }
    };
    let reference = Reference::setpoint(Vector3::new(1.0f32, 1.0, 1.0));
    let mut state = State::at_rest(Vector3::zeros());
    loop {
        state.position = black_box(state.position);
        let command = controller.step(&state, &reference, 1e-3);
        black_box(command.rotor_speed_sq);
        black_box(command.diagnostics.flags);
    }
}
