//! The golden-vector file `tests/data/golden_vectors.bin` against the host controller: the f32
//! and f64 outputs it stores must be exactly what `Controller::paper()` computes today (so the
//! firmware under QEMU is compared with the current controller), and f32 must stay within the
//! documented precision of f64.
//!
//! When the controller's numbers change on purpose, regenerate the file with
//! `cargo run --release -p quadctl-sim --example golden_vectors` (and commit it).

// The layout module serves three readers (firmware, generator, this test); each uses part of it.
#[allow(dead_code)]
#[path = "embedded/src/golden.rs"]
mod golden;

use golden::{Golden, Group, OUTPUT_NAMES, Output};
use quadctl_core::{Controller, Design};

const REGENERATE: &str = "the controller's output no longer matches tests/data/golden_vectors.bin; \
     if the change is intended, regenerate with: \
     cargo run --release -p quadctl-sim --example golden_vectors";

fn bytes() -> Vec<u8> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/golden_vectors.bin");
    std::fs::read(path).unwrap_or_else(|e| panic!("{path}: {e}; generate it with: cargo run --release -p quadctl-sim --example golden_vectors"))
}

fn describe<A: quadctl_core::Real, B: quadctl_core::Real>(
    i: usize,
    got: &Output<A>,
    want: &Output<B>,
) -> String {
    let mut parts = Vec::new();
    let pairs = got.values.iter().zip(want.values.iter());
    for ((g, w), name) in pairs.zip(OUTPUT_NAMES.iter()) {
        let (g, w) = (g.to_f64(), w.to_f64());
        if g.to_bits() != w.to_bits() {
            parts.push(format!("{name} {g:e} (file {w:e})"));
        }
    }
    if got.flags != want.flags {
        parts.push(format!("flags {:#x} (file {:#x})", got.flags, want.flags));
    }
    format!("vector {i}: {}", parts.join(", "))
}

#[test]
fn the_file_holds_todays_host_outputs_exactly() {
    let bytes = bytes();
    let golden = Golden::parse(&bytes).unwrap_or_else(|e| panic!("{e}; {REGENERATE}"));
    assert!(golden.len() > 900, "only {} vectors", golden.len());

    let gains = Design::<f32>::paper().build().expect("paper design");
    assert_eq!(
        golden::gains_values(&gains),
        golden.gains,
        "f32 design: {REGENERATE}"
    );

    let mut c32 = Controller::<f32>::paper().expect("paper design");
    let mut c64 = Controller::<f64>::paper().expect("paper design");
    let mut mismatches = Vec::new();
    for i in 0..golden.len() {
        let r = golden.record(i);
        let o32 = golden::run(&mut c32, &r.input);
        let o64 = golden::run(&mut c64, &r.input);
        // Exact: the same code, compiler and libm on the same inputs give the same bits, so any
        // difference means the controller changed.
        if o32 != r.out_f32 {
            mismatches.push(format!("f32 {}", describe(i, &o32, &r.out_f32)));
        }
        if o64 != r.out_f64 {
            mismatches.push(format!("f64 {}", describe(i, &o64, &r.out_f64)));
        }
    }
    assert!(
        mismatches.is_empty(),
        "{} of {} outputs differ, first: {:#?}\n{REGENERATE}",
        mismatches.len(),
        2 * golden.len(),
        &mismatches[..mismatches.len().min(5)]
    );
}

#[test]
fn f32_is_within_the_documented_precision_of_f64() {
    let bytes = bytes();
    let golden = Golden::parse(&bytes).expect("golden file");
    let mut worst = golden::Worst::default();
    for i in 0..golden.len() {
        let r = golden.record(i);
        let c = golden::compare(i, &r.out_f32, &r.out_f64, golden::PRECISION_TOL);
        assert!(
            c.pass,
            "vector {i} ({}): f32 {:?} flags {:#x} vs f64 {:?} flags {:#x}: worst {} off by {:e} of full scale (tolerance {:e})",
            r.input.group.name(),
            r.out_f32.values,
            r.out_f32.flags,
            r.out_f64.values,
            r.out_f64.flags,
            OUTPUT_NAMES[c.worst.value],
            c.worst.scaled,
            golden::PRECISION_TOL
        );
        worst.merge(&c.worst);
    }
    // The tolerance must not be vacuous: f32 really differs from f64 on these inputs.
    assert!(
        worst.scaled > 1e-8,
        "f32 and f64 agree to {:e}",
        worst.scaled
    );
}

#[test]
fn the_table_covers_every_group_and_every_flag() {
    let bytes = bytes();
    let golden = Golden::parse(&bytes).expect("golden file");
    let records: Vec<_> = (0..golden.len()).map(|i| golden.record(i)).collect();
    assert!(
        records[0].input.reset,
        "the first vector must start a sequence"
    );
    for g in Group::ALL {
        let n = records.iter().filter(|r| r.input.group == g).count();
        assert!(n > 0, "no vector in group {}", g.name());
    }
    for bit in 0..10 {
        let flag = 1u32 << bit;
        assert!(
            records.iter().any(|r| r.out_f32.flags & flag != 0),
            "no vector raises flag bit {bit}"
        );
    }
    // Bad inputs give the flagged safe command, clean closed-loop ticks never do.
    for r in &records {
        let safe = r.out_f32.flags & quadctl_core::Flags::SAFE_COMMAND.0 != 0;
        let finite = r.input.values().iter().all(|x| x.is_finite());
        if !finite {
            assert!(safe, "{:?}", r.input);
        }
        if matches!(r.input.group, Group::Step | Group::Circle) {
            assert!(!safe, "{:?}", r.input);
        }
        assert!(r.out_f32.values.iter().all(|x| x.is_finite()));
    }
}

#[test]
fn a_damaged_file_is_rejected() {
    let bytes = bytes();
    assert_eq!(
        Golden::parse(&bytes[..bytes.len() - 1]).err(),
        Some(golden::FormatError::Truncated)
    );
    let mut bad = bytes.clone();
    bad[0] = b'X';
    assert_eq!(Golden::parse(&bad).err(), Some(golden::FormatError::Magic));
    let mut bad = bytes.clone();
    bad[8] = 99;
    assert_eq!(
        Golden::parse(&bad).err(),
        Some(golden::FormatError::Version(99))
    );
    let mut bad = bytes;
    bad[golden::HEADER_SIZE + 4] = 7; // group code of vector 0
    assert_eq!(
        Golden::parse(&bad).err(),
        Some(golden::FormatError::Group(0, 7))
    );
}

#[test]
fn ulps_count_float_steps() {
    assert_eq!(golden::ulps_f32(1.0, 1.0), 0);
    assert_eq!(
        golden::ulps_f32(1.0, f32::from_bits(1.0f32.to_bits() + 3)),
        3
    );
    assert_eq!(golden::ulps_f32(0.0, -0.0), 0);
    assert_eq!(golden::ulps_f32(f32::from_bits(1), -f32::from_bits(1)), 2);
    assert_eq!(golden::ulps_f32(f32::NAN, 1.0), u32::MAX);
}
