//! Stack high-water marks by painting: fill the free stack below the current stack pointer with
//! a pattern, run the code, and find the deepest word that no longer holds the pattern.
//!
//! The stack grows down from `_stack_start` (the top of RAM, cortex-m-rt's `link.x`) towards
//! `__sheap` (the end of `.bss`/`.uninit`). A word that the code wrote with the pattern's own
//! value would be missed; the pattern is an unlikely float and address (0xA5A5_A5A5 is a
//! negative NaN in f32 and an odd address), and the first dirty word counts however deep the
//! clean words above it are, so a miss can only under-count by the words written with exactly
//! the pattern at the very bottom of the peak.

use core::ptr::{read_volatile, write_volatile};

const PATTERN: u32 = 0xA5A5_A5A5;
/// Words left unpainted just below the stack pointer, so that the painting loop cannot reach
/// its own frame (it runs in registers, but the margin costs nothing).
const MARGIN: usize = 64;

unsafe extern "C" {
    static __sheap: u32;
    static _stack_start: u32;
}

/// Lowest address the stack may use.
fn bottom() -> usize {
    // Only the linker symbol's address is taken (safe for an extern static).
    &raw const __sheap as usize
}

/// Initial stack pointer (top of the stack).
pub fn top() -> usize {
    &raw const _stack_start as usize
}

/// Bytes between `__sheap` and the top of the stack: the most any measurement can paint.
pub fn size() -> usize {
    top() - bottom()
}

/// What a measurement found.
#[derive(Clone, Copy)]
pub struct Usage {
    /// Bytes used below the stack pointer at the call of `f` (its frames and what it calls,
    /// plus any interrupt frames taken meanwhile).
    pub below_caller: usize,
    /// Bytes from the top of the stack to the deepest word used: everything above included
    /// (`main`'s frame, the controller it holds).
    pub from_top: usize,
}

/// Paints `depth` bytes of free stack (all of it if `depth` is larger), runs `f`, and returns
/// its result and its stack use; `None` if `f` reached the last painted word (it may have gone
/// deeper than `depth`).
#[inline(never)]
pub fn measure<R>(depth: usize, f: impl FnOnce() -> R) -> (R, Option<Usage>) {
    let sp = cortex_m::register::msp::read() as usize;
    let start = bottom().max(sp.saturating_sub(depth));
    let end = sp - MARGIN * 4;
    let mut a = start;
    while a < end {
        // SAFETY: [__sheap, sp - margin) is RAM that no live frame occupies: it lies below the
        // stack pointer, and the only other user of the stack (an exception) pops its frame
        // before returning here.
        unsafe { write_volatile(a as *mut u32, PATTERN) };
        a += 4;
    }
    let r = f();
    let mut low = start;
    // SAFETY: reads of the same RAM.
    while low < end && unsafe { read_volatile(low as *const u32) } == PATTERN {
        low += 4;
    }
    let usage = Usage {
        below_caller: sp.saturating_sub(low),
        from_top: top() - low,
    };
    (r, (low > start).then_some(usage))
}
