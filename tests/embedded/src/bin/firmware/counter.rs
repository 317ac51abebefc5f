//! Instruction counting on QEMU's mps2-an386, and the probe of the DWT cycle counter.
//!
//! QEMU models no DWT cycle counter on M-profile cores ([`dwt_counts`] checks: CYCCNT reads
//! back unchanged). What it has is `-icount shift=S`: each executed instruction advances the
//! virtual clock by exactly `2^S` ns, and every timer of the board runs on that clock. The CMSDK
//! APB timer 0 at `0x4000_0000` counts down at the board's 25 MHz peripheral clock, so under
//! `-icount shift=6` it moves 64 ns / 40 ns = 1.6 counts per instruction. [`Counter::calibrate`]
//! measures that ratio on a block of exactly [`CALIBRATION_NOPS`] NOPs instead of assuming it,
//! and [`Counter::instructions`] converts with it. A timer read is an I/O access, which QEMU's
//! icount mode places at the end of a translation block with the instruction count exact.

use core::ptr::{read_volatile, write_volatile};

/// CMSDK APB timer 0 of the MPS2 board (AN386 memory map).
const TIMER0: usize = 0x4000_0000;
const CTRL: usize = TIMER0;
const VALUE: usize = TIMER0 + 0x04;
const RELOAD: usize = TIMER0 + 0x08;

/// NOPs in the calibration block.
pub const CALIBRATION_NOPS: u32 = 10_000;

/// The free-running timer and its counts-per-instruction ratio.
pub struct Counter {
    /// Timer counts of the calibration block minus the empty measurement.
    counts_per_block: u32,
    /// Timer counts of an empty measurement (two back-to-back reads).
    overhead: u32,
}

/// Current value of the down-counting timer.
#[inline(always)]
fn now() -> u32 {
    // SAFETY: TIMER0 VALUE is an MMIO register of the AN386 board; reading it has no side effect.
    unsafe { read_volatile(VALUE as *const u32) }
}

impl Counter {
    /// Starts timer 0 free-running from `u32::MAX` and calibrates it.
    pub fn start() -> Self {
        // SAFETY: the timer's registers on the AN386 map; nothing else uses timer 0.
        unsafe {
            write_volatile(CTRL as *mut u32, 0);
            write_volatile(RELOAD as *mut u32, u32::MAX);
            write_volatile(VALUE as *mut u32, u32::MAX);
            write_volatile(CTRL as *mut u32, 1); // enable, no interrupt, internal clock
        }
        let mut c = Self {
            counts_per_block: 1,
            overhead: 0,
        };
        c.calibrate();
        c
    }

    /// Measures the empty interval and the NOP block (see the module documentation).
    fn calibrate(&mut self) {
        let t0 = now();
        let t1 = now();
        self.overhead = t0.wrapping_sub(t1);
        let t0 = now();
        // SAFETY: NOPs only.
        unsafe { core::arch::asm!(".rept 10000", "nop", ".endr", options(nomem, nostack)) };
        let t1 = now();
        self.counts_per_block = t0.wrapping_sub(t1).saturating_sub(self.overhead).max(1);
    }

    /// Timer counts of the NOP block (for the report: 16,000 under `-icount shift=6`).
    pub fn counts_per_block(&self) -> u32 {
        self.counts_per_block
    }

    /// Timer counts of an empty measurement.
    pub fn overhead(&self) -> u32 {
        self.overhead
    }

    /// Runs `f` and returns its result and the instructions it executed (the timer reads and
    /// the call's own few instructions subtracted as far as the empty measurement covers them).
    #[inline(always)]
    pub fn measure<R>(&self, f: impl FnOnce() -> R) -> (R, u32) {
        let t0 = now();
        let r = f();
        let t1 = now();
        (r, self.instructions(t0.wrapping_sub(t1)))
    }

    /// Instructions in `counts` timer counts, rounded to the nearest.
    pub fn instructions(&self, counts: u32) -> u32 {
        let c = counts.saturating_sub(self.overhead) as u64;
        let n = CALIBRATION_NOPS as u64;
        ((c * n + self.counts_per_block as u64 / 2) / self.counts_per_block as u64) as u32
    }
}

/// DWT cycle counter: enables it and returns CYCCNT before and after the NOP block. On silicon
/// the two differ by about [`CALIBRATION_NOPS`]; on QEMU they are equal (no DWT model).
pub fn dwt_counts() -> (u32, u32) {
    const DEMCR: usize = 0xE000_EDFC;
    const DWT_CTRL: usize = 0xE000_1000;
    const DWT_CYCCNT: usize = 0xE000_1004;
    // SAFETY: architectural debug registers of every ARMv7-M core with a DWT; QEMU reads them as
    // zero and ignores writes.
    unsafe {
        write_volatile(
            DEMCR as *mut u32,
            read_volatile(DEMCR as *const u32) | 1 << 24,
        ); // TRCENA
        write_volatile(DWT_CYCCNT as *mut u32, 0);
        write_volatile(
            DWT_CTRL as *mut u32,
            read_volatile(DWT_CTRL as *const u32) | 1,
        ); // CYCCNTENA
        let before = read_volatile(DWT_CYCCNT as *const u32);
        core::arch::asm!(".rept 10000", "nop", ".endr", options(nomem, nostack));
        let after = read_volatile(DWT_CYCCNT as *const u32);
        (before, after)
    }
}
