//! Writes the golden-vector file `tests/data/golden_vectors.bin`: controller inputs and the
//! host's f32 and f64 outputs, read by the firmware under QEMU (`bash scripts/embedded-run.sh`),
//! `tests/golden_vectors.rs` and `python/tests/test_golden_vectors.py`.
//!
//! ```text
//! cargo run --release -p quadctl-sim --example golden_vectors            # writes the file
//! cargo run --release -p quadctl-sim --example golden_vectors -- OUT.bin # writes elsewhere
//! ```
//!
//! Regenerate after any change of the controller's numbers (the host test says so when they no
//! longer match). The inputs, in four groups replayed in order through one controller:
//!
//! * step / circle: the measured states and references of the paper's closed-loop runs
//!   (paper model, RK4, 1 kHz, `Controller::<f64>::paper()`), rounded to f32: the first 300
//!   ticks (the transient, rotors saturating) and 100 ticks from the middle of each run;
//! * saturating: synthetic states that drive each limit and guard (rotor saturation, tilt and
//!   thrust limits, the two Assumption 2 guards, the integrator clamp, yaw wrap-around) and a
//!   seeded pseudo-random sweep over the whole valid input range;
//! * bad input: NaN, +-Inf and out-of-bounds values in every input vector, and bad `dt`,
//!   interleaved with good ticks (the PID state must survive a bad tick).
//!
//! The file's layout and the comparisons live in `tests/embedded/src/golden.rs`.

// The layout module serves three readers; each uses part of it.
#[allow(dead_code)]
#[path = "../../../tests/embedded/src/golden.rs"]
mod golden;

use golden::{GAINS_LEN, Group, HEADER_SIZE, Input, RECORD_SIZE, Record};
use nalgebra::Vector3;
use quadctl_core::{Controller, Design, Flags, LawKind, Reference, State};
use quadctl_sim::{LogError, RunInfo, Scenario, SimConfig, Sink, TickRecord, simulate};
use std::error::Error;
use std::path::PathBuf;

/// Ticks taken from the start of each closed-loop run.
const START_TICKS: usize = 300;
/// Ticks taken from the middle of each run, and where they start.
const MID_TICKS: usize = 100;
const MID_START: [(Scenario, usize); 2] = [(Scenario::Step, 3000), (Scenario::Circle, 10000)];
/// Pseudo-random states of the saturating group.
const RANDOM_TICKS: usize = 60;

/// Keeps the measured state and the reference of every tick.
#[derive(Default)]
struct Capture(Vec<(State<f64>, Reference<f64>)>);

impl Sink for Capture {
    fn begin(&mut self, _info: &RunInfo<'_>) -> Result<(), LogError> {
        Ok(())
    }
    fn record(&mut self, rec: &TickRecord<'_>) -> Result<(), LogError> {
        self.0.push((*rec.measured, *rec.reference));
        Ok(())
    }
    fn finish(&mut self) -> Result<(), LogError> {
        Ok(())
    }
}

fn f32v(v: &Vector3<f64>) -> Vector3<f32> {
    v.map(|x| x as f32)
}

fn input(reset: bool, group: Group, state: &State<f64>, reference: &Reference<f64>) -> Input {
    Input {
        reset,
        group,
        state: State {
            position: f32v(&state.position),
            velocity: f32v(&state.velocity),
            attitude: f32v(&state.attitude),
            attitude_rate: f32v(&state.attitude_rate),
        },
        reference: Reference {
            position: f32v(&reference.position),
            velocity: f32v(&reference.velocity),
            acceleration: f32v(&reference.acceleration),
            yaw: reference.yaw as f32,
        },
        dt: 1e-3,
    }
}

/// Windows of the paper's closed-loop runs.
fn closed_loop(scenario: Scenario, group: Group) -> Result<Vec<Input>, Box<dyn Error>> {
    let mid = MID_START
        .iter()
        .find(|(s, _)| *s == scenario)
        .map(|(_, k)| *k)
        .ok_or("no middle window for this scenario")?;
    let config = SimConfig {
        duration: (mid + MID_TICKS) as f64 * 1e-3,
        ..SimConfig::paper(scenario, LawKind::InverseOptimal)
    };
    let mut capture = Capture::default();
    simulate(&config, &mut capture)?;
    let ticks = &capture.0;
    let mut out = Vec::new();
    for range in [0..START_TICKS, mid..mid + MID_TICKS] {
        let first = range.start;
        for k in range {
            let (s, r) = ticks.get(k).ok_or("closed-loop run too short")?;
            out.push(input(k == first, group, s, r));
        }
    }
    Ok(out)
}

/// A state from its parts (position, velocity, attitude, attitude rate).
fn state(p: [f32; 3], v: [f32; 3], a: [f32; 3], w: [f32; 3]) -> State<f32> {
    State {
        position: p.into(),
        velocity: v.into(),
        attitude: a.into(),
        attitude_rate: w.into(),
    }
}

fn setpoint(p: [f32; 3], yaw: f32) -> Reference<f32> {
    Reference {
        yaw,
        ..Reference::setpoint(p.into())
    }
}

/// `n` consecutive ticks of one input (the first resets the controller if `reset`).
fn hold(
    out: &mut Vec<Input>,
    n: usize,
    reset: bool,
    group: Group,
    s: State<f32>,
    r: Reference<f32>,
    dt: f32,
) {
    for i in 0..n {
        out.push(Input {
            reset: reset && i == 0,
            group,
            state: s,
            reference: r,
            dt,
        });
    }
}

/// A seeded 64-bit LCG (Knuth's MMIX constants): platform-independent, enough for a sweep.
struct Lcg(u64);

impl Lcg {
    /// Uniform in `[-a, a]`.
    fn sym(&mut self, a: f32) -> f32 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let u = (self.0 >> 40) as f32 / (1u64 << 24) as f32; // [0, 1)
        a * (2.0 * u - 1.0)
    }
    fn v3(&mut self, a: f32) -> [f32; 3] {
        [self.sym(a), self.sym(a), self.sym(a)]
    }
}

/// States that drive every limit and guard of the cascade.
fn saturating() -> Vec<Input> {
    use Group::Saturating as G;
    let z = [0.0; 3];
    let mut out = Vec::new();
    // Far target: tilt limit, rotor saturation.
    hold(
        &mut out,
        5,
        true,
        G,
        state(z, z, z, z),
        setpoint([30.0, -20.0, 15.0], 0.0),
        1e-3,
    );
    // Hard climb: thrust limit.
    hold(
        &mut out,
        3,
        true,
        G,
        state(z, z, z, z),
        setpoint([0.0, 0.0, 500.0], 0.0),
        1e-3,
    );
    // Hard descent: u1~ below its floor (thrust guard, (34)).
    hold(
        &mut out,
        3,
        true,
        G,
        state(z, [0.0, 0.0, 5.0], z, z),
        setpoint([0.5, 0.0, -50.0], 0.0),
        1e-3,
    );
    // Tilted 87 deg (tilt guard, (13)), then upside down (thrust cut).
    hold(
        &mut out,
        2,
        true,
        G,
        state(z, z, [1.52, 0.1, 0.0], z),
        setpoint([0.2, 0.1, 0.0], 0.0),
        1e-3,
    );
    hold(
        &mut out,
        2,
        false,
        G,
        state(z, z, [3.0, -0.2, 0.5], z),
        setpoint(z, 0.0),
        1e-3,
    );
    // Yaw wrap-around: +3.1 measured against -3.1 wanted is a 0.083 rad error, and a yaw of
    // 10 rad wraps to 10 - 4 pi.
    hold(
        &mut out,
        3,
        true,
        G,
        state([0.1, 0.0, 0.0], z, [0.0, 0.0, 3.1], z),
        setpoint(z, -3.1),
        1e-3,
    );
    hold(
        &mut out,
        2,
        false,
        G,
        state(z, z, [0.0, 0.0, 10.0], z),
        setpoint(z, 0.5),
        1e-3,
    );
    // Fast rotation: torque saturation from the rate terms.
    hold(
        &mut out,
        3,
        true,
        G,
        state(z, z, [0.1, -0.1, 0.0], [20.0, -20.0, 50.0]),
        setpoint(z, 0.0),
        1e-3,
    );
    // A small steady roll error at the setpoint with long ticks: the integrator reaches its
    // clamp (0.3 * 0.05 * 1.0 = 0.015 N m a tick against 0.1 N m) without saturating a rotor.
    hold(
        &mut out,
        10,
        true,
        G,
        state(z, z, [0.05, 0.0, 0.0], z),
        setpoint(z, 0.0),
        1.0,
    );
    // A sweep over the valid range, consecutive ticks of one controller.
    let mut rng = Lcg(0x005e_ed0f_901d);
    for i in 0..RANDOM_TICKS {
        let s = state(rng.v3(20.0), rng.v3(10.0), rng.v3(1.2), rng.v3(5.0));
        let r = Reference {
            position: rng.v3(20.0).into(),
            velocity: rng.v3(5.0).into(),
            acceleration: rng.v3(5.0).into(),
            yaw: rng.sym(3.0),
        };
        hold(&mut out, 1, i == 0, G, s, r, 1e-3);
    }
    out
}

/// Bad inputs, each between good ticks near hover.
fn bad() -> Vec<Input> {
    use Group::Bad as B;
    let good_s = state(
        [0.9, 1.1, 0.95],
        [0.1, -0.05, 0.02],
        [0.02, -0.03, 0.01],
        [0.1, 0.0, -0.1],
    );
    let good_r = setpoint([1.0, 1.0, 1.0], 0.0);
    let mut out = Vec::new();
    hold(&mut out, 2, true, B, good_s, good_r, 1e-3);
    let values = [f32::NAN, f32::INFINITY, f32::NEG_INFINITY];
    // Each of the 22 state and reference values in turn gets a NaN, +Inf or -Inf, and an
    // out-of-bounds finite value (just past its bound of Limits::paper(), and f32::MAX).
    let bounds = [1e4f32, 1e3, 1e3, 1e4, 1e4, 1e3, 1e3, 1e3];
    for slot in 0..golden::INPUT_LEN - 1 {
        let bound = bounds[(slot / 3).min(7)];
        let bad_values = [values[slot % 3], 1.5 * bound, -f32::MAX];
        for (j, &x) in bad_values.iter().enumerate() {
            // Thin the out-of-bounds cases to alternate slots to keep the table small.
            if j > 0 && (slot + j) % 2 == 1 {
                continue;
            }
            let mut v = Input {
                reset: false,
                group: B,
                state: good_s,
                reference: good_r,
                dt: 1e-3,
            }
            .values();
            v[slot] = x;
            out.push(Input::from_values(false, B, &v));
        }
        if slot % 4 == 3 {
            hold(&mut out, 1, false, B, good_s, good_r, 1e-3);
        }
    }
    // dt: zero, negative zero, negative, NaN, +-Inf, above max_dt, and the valid extremes
    // (max_dt itself, the smallest subnormal).
    let dts = [
        0.0,
        -0.0,
        -1e-3,
        f32::NAN,
        f32::INFINITY,
        f32::NEG_INFINITY,
        1.5,
        f32::MAX,
        1.0,
        f32::from_bits(1),
    ];
    for dt in dts {
        hold(&mut out, 1, false, B, good_s, good_r, dt);
    }
    // Everything wrong at once.
    let mut nan = good_s;
    nan.attitude.y = f32::NAN;
    nan.velocity.x = 2e3;
    hold(&mut out, 1, false, B, nan, good_r, -1.0);
    hold(&mut out, 2, false, B, good_s, good_r, 1e-3);
    out
}

fn main() -> Result<(), Box<dyn Error>> {
    let path = std::env::args().nth(1).map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/golden_vectors.bin"),
        PathBuf::from,
    );
    let mut inputs = closed_loop(Scenario::Step, Group::Step)?;
    inputs.extend(closed_loop(Scenario::Circle, Group::Circle)?);
    inputs.extend(saturating());
    inputs.extend(bad());

    let mut c32 = Controller::<f32>::paper()?;
    let mut c64 = Controller::<f64>::paper()?;
    let records: Vec<Record> = inputs
        .iter()
        .map(|input| Record {
            input: *input,
            out_f32: golden::run(&mut c32, input),
            out_f64: golden::run(&mut c64, input),
        })
        .collect();

    // Every flag must be exercised, in f32 and in f64, or the table misses a path.
    for bit in 0..10 {
        let flag = 1u32 << bit;
        for (name, seen) in [
            ("f32", records.iter().any(|r| r.out_f32.flags & flag != 0)),
            ("f64", records.iter().any(|r| r.out_f64.flags & flag != 0)),
        ] {
            if !seen {
                return Err(format!(
                    "no golden vector raises flag bit {bit} ({:?}) in {name}: add an input that does",
                    Flags(flag)
                )
                .into());
            }
        }
    }

    let gains = Design::<f32>::paper().build()?;
    let gains: [f32; GAINS_LEN] = golden::gains_values(&gains);
    let mut bytes = vec![0u8; HEADER_SIZE + records.len() * RECORD_SIZE];
    let (head, body) = bytes.split_at_mut(HEADER_SIZE);
    golden::encode_header(records.len() as u32, &gains, head.try_into()?);
    for (record, chunk) in records.iter().zip(body.chunks_exact_mut(RECORD_SIZE)) {
        record.encode(chunk.try_into()?);
    }
    std::fs::write(&path, &bytes)?;
    let path = std::fs::canonicalize(&path)?;

    let mut worst = golden::Worst::default();
    let mut flag_differences = 0;
    for (i, r) in records.iter().enumerate() {
        let c = golden::compare(i, &r.out_f32, &r.out_f64, golden::PRECISION_TOL);
        worst.merge(&c.worst);
        flag_differences += usize::from(!c.flags_equal);
    }
    let count = |g: Group| records.iter().filter(|r| r.input.group == g).count();
    println!(
        "wrote {} vectors ({} step, {} circle, {} saturating, {} bad input), {} bytes, to {}",
        records.len(),
        count(Group::Step),
        count(Group::Circle),
        count(Group::Saturating),
        count(Group::Bad),
        bytes.len(),
        path.display()
    );
    println!(
        "host f32 vs f64: worst scaled difference {:.3e} ({} = {:.3e} abs, vector {}), {} flag differences",
        worst.scaled,
        golden::OUTPUT_NAMES[worst.value],
        worst.absolute,
        worst.vector,
        flag_differences
    );
    Ok(())
}
