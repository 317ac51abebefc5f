//! quadctl's controller as firmware on a Cortex-M4F, run on QEMU's `mps2-an386` by
//! `bash scripts/embedded-run.sh`:
//!
//! 1. at boot, the f32 design (`Controller::<f32>::paper()`: both CAREs, P_z and P_p), compared
//!    with the host's f32 design stored in the golden file;
//! 2. a 1 kHz loop: SysTick raises a tick every `CPU_HZ / 1000` core clocks, the thread wakes
//!    from `wfi` and runs one control step on the next golden input, compared with the host's
//!    f32 output (thrust, torque, rotor speeds squared, reference attitude, flags);
//! 3. the 12-state f64 CARE, the largest the core is tested on;
//!
//! and reports instruction counts (QEMU `-icount`, see `counter`) and stack high-water marks
//! (painting, see `stack`) over semihosting, then exits with 0 if every vector matched.
//!
//! On QEMU the SysTick counts the board's 25 MHz clock in virtual time (64 ns per instruction
//! under `-icount shift=6`), so an emulated period is 168,000 counts = 105,000 instructions: the
//! loop's mechanics (wake-up on SysTick, no overrun) are exercised, while the budget at 168 MHz
//! comes from the instruction counts (and `tests/embedded/cycles.py`'s cycle estimate).
//!
//! Plain cortex-m-rt, not RTIC: there is one periodic task and nothing shared with the
//! exception but a counter, so RTIC's scheduling buys nothing here, and it needs a peripheral
//! access crate for its dispatchers, which the AN386 FPGA image does not have.
#![no_std]
#![no_main]

mod care12;
mod counter;
mod stack;

// The layout module serves three readers; each uses part of it.
#[allow(dead_code)]
#[path = "../../golden.rs"]
mod golden;

use core::hint::black_box;
use core::sync::atomic::{AtomicU32, Ordering};
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m_rt::{ExceptionFrame, entry, exception};
use cortex_m_semihosting::{debug, hprintln};
use golden::{Golden, Group, Input, Output, Worst};
use quadctl_core::{Controller, PositionController};

/// The golden table, baked in at build time from the file the host tests read.
static GOLDEN: &[u8] = include_bytes!("../../../../data/golden_vectors.bin");

/// Core clock of the part the loop is budgeted for (an STM32F405/407-class Cortex-M4F).
const CPU_HZ: u32 = 168_000_000;
/// Control rate.
const LOOP_HZ: u32 = 1_000;
/// Bytes of stack painted below the caller for each tick (the tick needs far less).
const TICK_PAINT: usize = 8 * 1024;
/// Mismatches reported in detail.
const MAX_REPORTED: usize = 8;

/// SysTick exceptions taken.
static TICKS: AtomicU32 = AtomicU32::new(0);
/// Lowest stack pointer seen inside the SysTick handler (after the hardware stacked the
/// exception frame, with the FP context when lazy stacking applies).
static ISR_MIN_SP: AtomicU32 = AtomicU32::new(u32::MAX);

#[exception]
fn SysTick() {
    TICKS.fetch_add(1, Ordering::Relaxed);
    ISR_MIN_SP.fetch_min(cortex_m::register::msp::read(), Ordering::Relaxed);
}

#[exception]
unsafe fn HardFault(frame: &ExceptionFrame) -> ! {
    hprintln!("HardFault: {:?}", frame);
    exit(false)
}

#[panic_handler]
fn panic(info: &core::panic::PanicInfo) -> ! {
    hprintln!("panic: {}", info);
    exit(false)
}

fn exit(success: bool) -> ! {
    debug::exit(if success {
        debug::EXIT_SUCCESS
    } else {
        debug::EXIT_FAILURE
    });
    loop {
        cortex_m::asm::wfi();
    }
}

/// Sleeps until SysTick has fired since `seen`; returns the new count. Interrupts are masked
/// around the check so a tick between the check and `wfi` cannot be slept through (`wfi` wakes
/// on a pending exception even while PRIMASK masks it).
fn wait_for_tick(seen: u32) -> u32 {
    loop {
        cortex_m::interrupt::disable();
        let now = TICKS.load(Ordering::Relaxed);
        if now == seen {
            cortex_m::asm::wfi();
        }
        // SAFETY: re-enables what was disabled above; no critical section spans this point.
        unsafe { cortex_m::interrupt::enable() };
        if now != seen {
            return now;
        }
    }
}

/// The design, out of line so that its stack frame is measured on its own.
#[inline(never)]
fn design() -> Option<Controller<f32>> {
    Controller::<f32>::paper().ok()
}

/// One control step, out of line for the same reason.
#[inline(never)]
fn tick(controller: &mut Controller<f32>, input: &Input) -> Output<f32> {
    golden::run(controller, input)
}

/// Instruction counts of one group of vectors.
#[derive(Clone, Copy)]
struct Stats {
    n: u32,
    min: u32,
    max: u32,
    sum: u64,
}

impl Stats {
    const EMPTY: Self = Self {
        n: 0,
        min: u32::MAX,
        max: 0,
        sum: 0,
    };
    fn add(&mut self, x: u32) {
        self.n += 1;
        self.min = self.min.min(x);
        self.max = self.max.max(x);
        self.sum += x as u64;
    }
    fn mean(&self) -> u64 {
        self.sum / (self.n.max(1) as u64)
    }
}

#[entry]
fn main() -> ! {
    hprintln!("quadctl firmware: Cortex-M4F (mps2-an386), thumbv7em-none-eabihf");
    let golden = match Golden::parse(GOLDEN) {
        Ok(g) => g,
        Err(e) => {
            hprintln!("error: {}", e);
            exit(false)
        }
    };

    let (before, after) = counter::dwt_counts();
    hprintln!(
        "DWT CYCCNT: {} -> {} across {} NOPs ({})",
        before,
        after,
        counter::CALIBRATION_NOPS,
        if after == before {
            "not modelled by this machine: instructions are counted with -icount instead"
        } else {
            "counting"
        }
    );
    let clock = counter::Counter::start();
    hprintln!(
        "instruction counter: {} NOPs = {} timer counts, empty measurement {} count(s)",
        counter::CALIBRATION_NOPS,
        clock.counts_per_block(),
        clock.overhead()
    );

    // 1. The design.
    let ((controller, design_instructions), design_stack) =
        stack::measure(usize::MAX, || clock.measure(design));
    let Some(mut controller) = controller else {
        hprintln!("error: the f32 design failed on the target");
        exit(false)
    };
    let PositionController::InverseOptimal(law) = controller.law() else {
        hprintln!("error: the paper's controller is not the inverse optimal law");
        exit(false)
    };
    let target_gains = golden::gains_values(law.gains());
    let mut gains_ulps = 0;
    for (t, h) in target_gains.iter().zip(golden.gains.iter()) {
        gains_ulps = gains_ulps.max(golden::ulps_f32(*t, *h));
    }
    hprintln!(
        "design (f32, both CAREs): {} instructions, stack {}",
        design_instructions,
        StackText(design_stack)
    );
    hprintln!(
        "design vs host f32 design (P_z, P_p, k_z, k_p): {} ulp at most; Controller<f32> is {} bytes",
        gains_ulps,
        core::mem::size_of::<Controller<f32>>()
    );

    // 2. The 1 kHz loop.
    let mut peripherals = match cortex_m::Peripherals::take() {
        Some(p) => p,
        None => exit(false),
    };
    let reload = CPU_HZ / LOOP_HZ - 1;
    let syst = &mut peripherals.SYST;
    syst.set_clock_source(SystClkSource::Core);
    syst.set_reload(reload);
    syst.clear_current();
    syst.enable_interrupt();

    let mut per_group = [Stats::EMPTY; 4];
    let mut worst = Worst::default();
    let mut matched = 0usize;
    let mut flags_equal = 0usize;
    let mut identical = 0usize;
    let mut different = [0usize; MAX_REPORTED * 2];
    let mut reported = [(
        0usize,
        Output {
            values: [0.0f32; golden::OUTPUT_LEN],
            flags: 0,
        },
    ); MAX_REPORTED];
    let mut mismatches = 0usize;
    let mut tick_stack: Option<stack::Usage> = None;
    let mut tick_stack_overflow = false;
    let mut overruns = 0u32;
    {
        syst.enable_counter();
        let mut seen = TICKS.load(Ordering::Relaxed);
        for i in 0..golden.len() {
            let now = wait_for_tick(seen);
            overruns += now.wrapping_sub(seen) - 1;
            seen = now;
            let record = golden.record(i);
            let input = black_box(record.input);
            let ((out, instructions), usage) = stack::measure(TICK_PAINT, || {
                clock.measure(|| tick(&mut controller, &input))
            });
            match usage {
                Some(u) if tick_stack.is_none_or(|t| u.below_caller > t.below_caller) => {
                    tick_stack = Some(u)
                }
                Some(_) => {}
                None => tick_stack_overflow = true,
            }
            per_group[input.group as usize].add(instructions);
            let c = golden::compare(i, &out, &record.out_f32, golden::TARGET_TOL);
            worst.merge(&c.worst);
            flags_equal += usize::from(c.flags_equal);
            let same_bits = c.flags_equal
                && out
                    .values
                    .iter()
                    .zip(record.out_f32.values.iter())
                    .all(|(a, b)| a.to_bits() == b.to_bits());
            if !same_bits && i - identical < different.len() {
                different[i - identical] = i;
            }
            identical += usize::from(same_bits);
            if c.pass {
                matched += 1;
            } else {
                if mismatches < MAX_REPORTED {
                    reported[mismatches] = (i, out);
                }
                mismatches += 1;
            }
        }
        syst.disable_counter();
    }

    hprintln!(
        "loop: SysTick every {} core clocks ({} Hz at {} MHz), {} ticks, {} overrun(s)",
        reload + 1,
        LOOP_HZ,
        CPU_HZ / 1_000_000,
        golden.len(),
        overruns
    );
    let mut all = Stats::EMPTY;
    for g in Group::ALL {
        let s = per_group[g as usize];
        if s.n > 0 {
            hprintln!(
                "tick instructions, {:>10} ({:>3} vectors): min {:>5}, mean {:>5}, max {:>5}",
                g.name(),
                s.n,
                s.min,
                s.mean(),
                s.max
            );
            all.n += s.n;
            all.sum += s.sum;
            all.min = all.min.min(s.min);
            all.max = all.max.max(s.max);
        }
    }
    hprintln!(
        "tick instructions, all: min {}, mean {}, max {}",
        all.min,
        all.mean(),
        all.max
    );
    hprintln!(
        "tick stack: {}{}",
        StackText(tick_stack),
        if tick_stack_overflow {
            " (some tick reached the painted limit)"
        } else {
            ""
        }
    );
    hprintln!(
        "SysTick handler: stack pointer at most {} B below the top of the stack (exception frame included)",
        stack::top().saturating_sub(ISR_MIN_SP.load(Ordering::Relaxed) as usize)
    );

    // 3. The 12-state f64 CARE.
    let ((p12, care_instructions), care_stack) =
        stack::measure(usize::MAX, || clock.measure(care12::solve));
    match p12 {
        Some(p) => hprintln!(
            "CARE 12x12 f64 (12 states, 4 inputs): {} instructions, stack {}, z/yaw blocks vs closed form {:.1e}",
            care_instructions,
            StackText(care_stack),
            care12::closed_form_error(&p)
        ),
        None => hprintln!("CARE 12x12 f64: the solver returned an error"),
    }
    let care_ok = p12.is_some_and(|p| care12::closed_form_error(&p) < 1e-9);
    hprintln!("stack available: {} bytes", stack::size());

    for (i, out) in reported.iter().take(mismatches.min(MAX_REPORTED)) {
        let r = golden.record(*i);
        hprintln!(
            "mismatch: vector {} ({}): target {:?} flags {:#x}, host {:?} flags {:#x}",
            i,
            r.input.group.name(),
            out.values,
            out.flags,
            r.out_f32.values,
            r.out_f32.flags
        );
    }
    hprintln!(
        "worst difference: {:.3e} of full scale ({} = {:.3e} absolute, {} ulp, vector {}); tolerance {:.3e}; flags equal in {}/{}",
        worst.scaled,
        golden::OUTPUT_NAMES[worst.value],
        worst.absolute,
        worst.ulps,
        worst.vector,
        golden::TARGET_TOL,
        flags_equal,
        golden.len()
    );
    let n_different = golden.len() - identical;
    hprintln!(
        "bit-identical to the host's f32 output: {}/{} vectors; the others: {:?}{}",
        identical,
        golden.len(),
        &different[..n_different.min(different.len())],
        if n_different > different.len() {
            " ..."
        } else {
            ""
        }
    );
    hprintln!("{}/{} golden vectors match", matched, golden.len());
    let ok = matched == golden.len()
        && !golden.is_empty()
        && overruns == 0
        && care_ok
        && design_stack.is_some()
        && tick_stack.is_some()
        && !tick_stack_overflow;
    exit(ok)
}

/// Formats a stack measurement.
struct StackText(Option<stack::Usage>);

impl core::fmt::Display for StackText {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self.0 {
            Some(u) => write!(
                f,
                "{} B below the caller, {} B from the top of the stack",
                u.below_caller, u.from_top
            ),
            None => write!(f, "overflowed the painted area"),
        }
    }
}
