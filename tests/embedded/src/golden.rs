//! The golden-vector file `tests/data/golden_vectors.bin`: its layout, how one vector is run
//! through a controller, and the comparisons (with their tolerances) that the three checks
//! share: host f64, host f32 (`tests/golden_vectors.rs`, `python/tests/test_golden_vectors.py`)
//! and target f32 (the firmware in `tests/embedded`).
//!
//! `no_std`, no allocation, no `unsafe`: one file, included with `#[path]` by the firmware, the
//! generator (`crates/quadctl-sim/examples/golden_vectors.rs`) and the host test, so the layout
//! and the tolerances exist once.
//!
//! # Layout (little-endian, no padding)
//!
//! ```text
//! header (HEADER_SIZE = 140 bytes)
//!   magic    [u8; 8] = "QCGOLDEN"
//!   version  u32     = VERSION
//!   count    u32     number of vectors
//!   rec_size u32     = RECORD_SIZE
//!   gains    60 x f32  the host's f32 design: P_z (3x3), P_p (6x6), k_z (1x3), k_p (2x6) (augmented),
//!                      each column-major (nalgebra's storage order)
//! count records (RECORD_SIZE = 240 bytes each)
//!   reset    u32     1: `Controller::reset` before this vector (a new sequence starts), else 0
//!   group    u32     Group: 0 step, 1 circle, 2 saturating, 3 bad input
//!   state    12 x f32  position, velocity, attitude (roll, pitch, yaw), attitude rate
//!   ref      10 x f32  position, velocity, acceleration, yaw
//!   dt       f32
//!   out_f32  11 x f32 + u32: thrust, torque (3), rotor_speed_sq (4), attitude_ref (3), flags
//!   out_f64  11 x f64 + u32: the same from Controller::<f64> on the same (widened) inputs
//! ```
//!
//! Vectors are replayed in order through one controller (the PID integrators and the rotor
//! saturation memory carry over between consecutive vectors), reset where `reset` is 1.

use nalgebra::Vector3;
use quadctl_core::{Command, Controller, Gains, Real, Reference, State};

/// First bytes of the file.
pub const MAGIC: [u8; 8] = *b"QCGOLDEN";
/// Layout version; bump it with any change of the layout above.
pub const VERSION: u32 = 2;
/// f32 values of the design in the header: P_z 4, P_p 16, k_z 2, k_p 8.
pub const GAINS_LEN: usize = 60;
/// Bytes of the header.
pub const HEADER_SIZE: usize = 8 + 3 * 4 + GAINS_LEN * 4;
/// f32 values of one input: state 12, reference 10, dt 1.
pub const INPUT_LEN: usize = 23;
/// Values of one output besides its flags.
pub const OUTPUT_LEN: usize = 11;
/// Bytes of one record.
pub const RECORD_SIZE: usize = 2 * 4 + INPUT_LEN * 4 + (OUTPUT_LEN * 4 + 4) + (OUTPUT_LEN * 8 + 4);

/// Names of the output values, in file order (for reports).
pub const OUTPUT_NAMES: [&str; OUTPUT_LEN] = [
    "thrust",
    "torque.x",
    "torque.y",
    "torque.z",
    "rotor_speed_sq[0]",
    "rotor_speed_sq[1]",
    "rotor_speed_sq[2]",
    "rotor_speed_sq[3]",
    "attitude_ref.roll",
    "attitude_ref.pitch",
    "attitude_ref.yaw",
];

/// Full scale of each output value, the unit its differences are measured in: a difference is
/// `|got - want| / max(|want|, FULL_SCALE)`. Thrust: the hover thrust `m g` ~ 10 N; torque:
/// 0.1 N m (the integral limit, the order of the paper's torques); `Omega^2`: the hover value
/// ~ 7.8e4 rad^2/s^2; angles: 1 rad. Below full scale the difference is absolute in these units,
/// so a torque of 1e-9 N m that comes out 2e-9 N m is a 1e-8 error, not a 100 % one.
pub const FULL_SCALE: [f64; OUTPUT_LEN] = [
    10.0, 0.1, 0.1, 0.1, 7.8e4, 7.8e4, 7.8e4, 7.8e4, 1.0, 1.0, 1.0,
];

/// Target f32 against host f32, scaled difference per value (see [`FULL_SCALE`]): 1024 f32
/// epsilons (1.2e-4). The firmware runs the same Rust code as the host; IEEE 754 makes `+ - * /`
/// and `sqrt` bit-identical (rustc never contracts `a * b + c` into a fused multiply-add), so
/// only the transcendental functions can differ: the host's `std` build calls the platform libm
/// (glibc), the target the `libm` crate (a port of musl), each within about 1 ulp. The paper's
/// PID differentiates the error, so a 1-ulp difference of a reference angle (`atanf`, about
/// 6e-8 rad) reaches the torque multiplied by `Kd / dt = 200` N m/rad: 1.2e-5 N m, i.e. 1.2e-4 of
/// the 0.1 N m torque scale, which is this tolerance. Measured (BENCHMARKS.md): the f32 design is
/// bit-identical, 931 of 957 ticks are, the worst of the others is 6.05e-5 (with the derivative
/// on the measured rate it was 8.9e-7, 949 bit-identical, under a tolerance of 64 epsilons).
/// Flags must match exactly.
pub const TARGET_TOL: f64 = 1024.0 * f32::EPSILON as f64;

/// Host f32 against host f64, scaled difference per value (see [`FULL_SCALE`]): 2e-3. The f32
/// design is within 7.4e-7 (relative) of the f64 one; f32's 6e-8 rounding of every tick is
/// amplified through the cascade (the cancellation in `angle_d - angle` times the PID gains, the
/// mixer's inversion) and carried by the PID integrator over up to 300 consecutive ticks. With
/// the derivative on the measured rate this left a worst of 2.1e-5 (and the tolerance was 2e-4).
/// The paper's PID differentiates the error, i.e. the reference attitude: its backward
/// difference multiplies the reference angle's f32 rounding (6e-8 rad) by `Kd / dt = 200` N m/rad,
/// about 1.2e-5 N m per tick, 1.2e-4 of the 0.1 N m torque scale; measured worst 7.7e-4
/// (`torque.y`, on the step's saturated transient). 2e-3 keeps a margin of 2.6 over that and stays
/// five times below the percent level at which a wrong formula shows up.
pub const PRECISION_TOL: f64 = 2e-3;

/// Which kind of input a vector is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Group {
    /// States and references from the closed-loop step run (Figures 3-7).
    Step = 0,
    /// States and references from the closed-loop ascending circle (Figures 8-15).
    Circle = 1,
    /// Synthetic states that drive the limits and guards (rotor saturation, tilt and thrust
    /// limits, the Assumption 2 guards, the integrator clamp, yaw wrap-around).
    Saturating = 2,
    /// NaN, Inf, out-of-bounds inputs and bad `dt`: the flagged safe command.
    Bad = 3,
}

impl Group {
    /// Every group, in code order.
    pub const ALL: [Self; 4] = [Self::Step, Self::Circle, Self::Saturating, Self::Bad];

    /// The group of a code, if it is one.
    pub fn from_code(code: u32) -> Option<Self> {
        Self::ALL.into_iter().find(|g| *g as u32 == code)
    }

    /// Short name for reports.
    pub fn name(self) -> &'static str {
        match self {
            Self::Step => "step",
            Self::Circle => "circle",
            Self::Saturating => "saturating",
            Self::Bad => "bad input",
        }
    }
}

/// One tick's input.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Input {
    /// Reset the controller before this tick.
    pub reset: bool,
    /// What kind of input this is.
    pub group: Group,
    /// The measured state.
    pub state: State<f32>,
    /// The reference.
    pub reference: Reference<f32>,
    /// The tick's `dt` [s] (any value: bad ones are part of the table).
    pub dt: f32,
}

impl Input {
    /// The state and the reference in `T` (exact: every f32 is an f64).
    pub fn widened<T: Real>(&self) -> (State<T>, Reference<T>) {
        state_and_reference(&self.values().map(|x| T::c(x as f64)))
    }

    /// The 23 input values in file order.
    pub fn values(&self) -> [f32; INPUT_LEN] {
        let (s, r) = (&self.state, &self.reference);
        let mut v = [0.0; INPUT_LEN];
        let parts = [
            s.position,
            s.velocity,
            s.attitude,
            s.attitude_rate,
            r.position,
            r.velocity,
            r.acceleration,
        ];
        for (i, p) in parts.iter().enumerate() {
            v[3 * i..3 * i + 3].copy_from_slice(p.as_slice());
        }
        v[21] = r.yaw;
        v[22] = self.dt;
        v
    }

    /// The input from its reset marker, group and 23 values in file order.
    pub fn from_values(reset: bool, group: Group, v: &[f32; INPUT_LEN]) -> Self {
        let (state, reference) = state_and_reference(v);
        Self {
            reset,
            group,
            state,
            reference,
            dt: v[22],
        }
    }
}

/// The state (values 0..12) and the reference (12..22) of an input's values in file order, in
/// any `T`: the one place that reads the layout, for the f32 file and the widened tick.
fn state_and_reference<T: Real>(v: &[T; INPUT_LEN]) -> (State<T>, Reference<T>) {
    let v3 = |i: usize| Vector3::new(v[i], v[i + 1], v[i + 2]);
    (
        State {
            position: v3(0),
            velocity: v3(3),
            attitude: v3(6),
            attitude_rate: v3(9),
        },
        Reference {
            position: v3(12),
            velocity: v3(15),
            acceleration: v3(18),
            yaw: v[21],
        },
    )
}

/// What the file keeps of one tick's command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Output<T> {
    /// Thrust, torque (3), rotor speeds squared (4), reference attitude (3), in file order.
    pub values: [T; OUTPUT_LEN],
    /// `Flags` bits.
    pub flags: u32,
}

impl<T: Real> Output<T> {
    /// The kept part of `command`.
    pub fn of(command: &Command<T>) -> Self {
        let mut values = [T::zero(); OUTPUT_LEN];
        values[0] = command.wrench.thrust;
        values[1..4].copy_from_slice(command.wrench.torque.as_slice());
        values[4..8].copy_from_slice(command.rotor_speed_sq.as_slice());
        values[8..11].copy_from_slice(command.diagnostics.attitude_ref.as_slice());
        Self {
            values,
            flags: command.diagnostics.flags.0,
        }
    }
}

/// Runs one vector: resets `controller` if the vector says so, then ticks it once.
pub fn run<T: Real>(controller: &mut Controller<T>, input: &Input) -> Output<T> {
    if input.reset {
        controller.reset();
    }
    let (state, reference) = input.widened::<T>();
    Output::of(&controller.step(&state, &reference, T::c(input.dt as f64)))
}

/// The design values of the header, in file order.
pub fn gains_values<T: Real>(gains: &Gains<T>) -> [T; GAINS_LEN] {
    let mut v = [T::zero(); GAINS_LEN];
    // The augmented matrices (3x3, 6x6, 1x3, 2x6), column-major.
    v[0..9].copy_from_slice(gains.p_z.as_slice());
    v[9..45].copy_from_slice(gains.p_p.as_slice());
    v[45..48].copy_from_slice(gains.k_z.as_slice());
    v[48..60].copy_from_slice(gains.k_p.as_slice());
    v
}

/// The worst difference over a set of comparisons.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Worst {
    /// Largest scaled difference seen (see [`FULL_SCALE`]).
    pub scaled: f64,
    /// Its absolute difference.
    pub absolute: f64,
    /// Largest difference in units in the last place of f32 (0 when bit-identical; both NaN
    /// count as equal, a NaN against a number as `u32::MAX`).
    pub ulps: u32,
    /// The vector it was seen in.
    pub vector: usize,
    /// The value it was seen in (index into [`OUTPUT_NAMES`]).
    pub value: usize,
}

impl Worst {
    /// Merges another worst case into this one.
    pub fn merge(&mut self, other: &Worst) {
        if other.scaled > self.scaled {
            let ulps = self.ulps.max(other.ulps);
            *self = *other;
            self.ulps = ulps;
        } else {
            self.ulps = self.ulps.max(other.ulps);
        }
    }
}

/// Distance in f32 ulps between `a` and `b` (0 when identical or both NaN; `u32::MAX` when only
/// one is NaN). +0 and -0 are 0 apart.
pub fn ulps_f32(a: f32, b: f32) -> u32 {
    if a.is_nan() || b.is_nan() {
        return if a.is_nan() && b.is_nan() {
            0
        } else {
            u32::MAX
        };
    }
    // Map the sign-magnitude bits onto a monotonic integer line.
    let key = |x: f32| -> i64 {
        let bits = x.to_bits() as i32 as i64;
        if bits < 0 {
            -(bits & 0x7fff_ffff)
        } else {
            bits
        }
    };
    (key(a) - key(b)).unsigned_abs().min(u32::MAX as u64) as u32
}

/// The result of comparing one output with the file's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Comparison {
    /// The worst value of this output (its `vector` field is `vector`).
    pub worst: Worst,
    /// The flags were equal.
    pub flags_equal: bool,
    /// Every scaled difference was within the tolerance and the flags were equal.
    pub pass: bool,
}

/// Compares `got` with `want`, value by value, against `tol` (a scaled difference, see
/// [`FULL_SCALE`]); the flags must be equal. A NaN anywhere fails (the controller never
/// returns one, so the file holds none).
// `!(x <= tol)` is deliberate: it is true for NaN, which must fail.
#[allow(clippy::neg_cmp_op_on_partial_ord)]
pub fn compare<A: Real, B: Real>(
    vector: usize,
    got: &Output<A>,
    want: &Output<B>,
    tol: f64,
) -> Comparison {
    let mut worst = Worst {
        vector,
        ..Worst::default()
    };
    let mut within = true;
    let pairs = got.values.iter().zip(want.values.iter());
    for (value, ((g, w), full_scale)) in pairs.zip(FULL_SCALE.iter()).enumerate() {
        let (g, w) = (g.to_f64(), w.to_f64());
        let absolute = (g - w).abs();
        let scaled = absolute / w.abs().max(*full_scale);
        if !(scaled <= tol) {
            within = false;
        }
        let this = Worst {
            scaled: if scaled.is_nan() {
                f64::INFINITY
            } else {
                scaled
            },
            absolute,
            ulps: ulps_f32(g as f32, w as f32),
            vector,
            value,
        };
        worst.merge(&this);
    }
    let flags_equal = got.flags == want.flags;
    Comparison {
        worst,
        flags_equal,
        pass: within && flags_equal,
    }
}

/// Why a byte string is not a golden-vector file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FormatError {
    /// Shorter than its header, or than the header says.
    Truncated,
    /// The magic bytes are wrong.
    Magic,
    /// A layout version this code does not read (the value found).
    Version(u32),
    /// The record size in the header is not [`RECORD_SIZE`] (the value found).
    RecordSize(u32),
    /// A record's group code is unknown (vector index, code).
    Group(usize, u32),
}

impl core::fmt::Display for FormatError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Truncated => write!(f, "golden file truncated"),
            Self::Magic => write!(f, "not a golden-vector file (magic)"),
            Self::Version(v) => write!(f, "golden file layout version {v}, expected {VERSION}"),
            Self::RecordSize(s) => write!(f, "golden record size {s}, expected {RECORD_SIZE}"),
            Self::Group(i, c) => write!(f, "vector {i}: unknown group code {c}"),
        }
    }
}

/// A little-endian reader over a byte slice; reads past the end give zeros (callers check the
/// length first).
struct Le<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Le<'a> {
    fn take<const N: usize>(&mut self) -> [u8; N] {
        let mut out = [0u8; N];
        if let Some(b) = self.bytes.get(self.pos..self.pos + N) {
            out.copy_from_slice(b);
        }
        self.pos += N;
        out
    }
    fn u32(&mut self) -> u32 {
        u32::from_le_bytes(self.take())
    }
    fn f32(&mut self) -> f32 {
        f32::from_le_bytes(self.take())
    }
    fn f64(&mut self) -> f64 {
        f64::from_le_bytes(self.take())
    }
}

/// A little-endian writer into a byte slice sized by the caller.
struct LeOut<'a> {
    bytes: &'a mut [u8],
    pos: usize,
}

impl LeOut<'_> {
    fn put(&mut self, b: &[u8]) {
        self.bytes[self.pos..self.pos + b.len()].copy_from_slice(b);
        self.pos += b.len();
    }
}

/// One record: the input and the host's outputs in f32 and f64.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Record {
    /// The tick's input.
    pub input: Input,
    /// `Controller::<f32>` on the host.
    pub out_f32: Output<f32>,
    /// `Controller::<f64>` on the host (same inputs, widened).
    pub out_f64: Output<f64>,
}

impl Record {
    /// Writes the record into `out` (exactly [`RECORD_SIZE`] bytes).
    pub fn encode(&self, out: &mut [u8; RECORD_SIZE]) {
        let mut w = LeOut { bytes: out, pos: 0 };
        w.put(&u32::from(self.input.reset).to_le_bytes());
        w.put(&(self.input.group as u32).to_le_bytes());
        for x in self.input.values() {
            w.put(&x.to_le_bytes());
        }
        for x in self.out_f32.values {
            w.put(&x.to_le_bytes());
        }
        w.put(&self.out_f32.flags.to_le_bytes());
        for x in self.out_f64.values {
            w.put(&x.to_le_bytes());
        }
        w.put(&self.out_f64.flags.to_le_bytes());
    }
}

/// Writes the header for `count` records and the host's f32 design `gains`.
pub fn encode_header(count: u32, gains: &[f32; GAINS_LEN], out: &mut [u8; HEADER_SIZE]) {
    let mut w = LeOut { bytes: out, pos: 0 };
    w.put(&MAGIC);
    w.put(&VERSION.to_le_bytes());
    w.put(&count.to_le_bytes());
    w.put(&(RECORD_SIZE as u32).to_le_bytes());
    for x in gains {
        w.put(&x.to_le_bytes());
    }
}

/// A parsed golden-vector file (borrowing its bytes).
#[derive(Debug, Clone, Copy)]
pub struct Golden<'a> {
    bytes: &'a [u8],
    count: usize,
    /// The host's f32 design values (see [`gains_values`]).
    pub gains: [f32; GAINS_LEN],
}

impl<'a> Golden<'a> {
    /// Checks the header and every record's group code.
    pub fn parse(bytes: &'a [u8]) -> Result<Self, FormatError> {
        if bytes.len() < HEADER_SIZE {
            return Err(FormatError::Truncated);
        }
        if bytes[..8] != MAGIC {
            return Err(FormatError::Magic);
        }
        let mut r = Le { bytes, pos: 8 };
        let version = r.u32();
        if version != VERSION {
            return Err(FormatError::Version(version));
        }
        let count = r.u32() as usize;
        let size = r.u32();
        if size as usize != RECORD_SIZE {
            return Err(FormatError::RecordSize(size));
        }
        let mut gains = [0.0; GAINS_LEN];
        for g in gains.iter_mut() {
            *g = r.f32();
        }
        if bytes.len() != HEADER_SIZE + count * RECORD_SIZE {
            return Err(FormatError::Truncated);
        }
        for i in 0..count {
            let code = u32::from_le_bytes(Self::field(bytes, i, 4));
            if Group::from_code(code).is_none() {
                return Err(FormatError::Group(i, code));
            }
        }
        Ok(Self {
            bytes,
            count,
            gains,
        })
    }

    fn field(bytes: &[u8], i: usize, offset: usize) -> [u8; 4] {
        let at = HEADER_SIZE + i * RECORD_SIZE + offset;
        let mut out = [0u8; 4];
        out.copy_from_slice(&bytes[at..at + 4]);
        out
    }

    /// Number of vectors.
    pub fn len(&self) -> usize {
        self.count
    }

    /// True if the file has no vector.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// Vector `i` (`i < len()`; a larger `i` reads as zeros).
    pub fn record(&self, i: usize) -> Record {
        let start = HEADER_SIZE + i * RECORD_SIZE;
        let mut r = Le {
            bytes: self.bytes.get(start..start + RECORD_SIZE).unwrap_or(&[]),
            pos: 0,
        };
        let reset = r.u32() == 1;
        let group = Group::from_code(r.u32()).unwrap_or(Group::Bad);
        let mut v = [0.0f32; INPUT_LEN];
        for x in v.iter_mut() {
            *x = r.f32();
        }
        let input = Input::from_values(reset, group, &v);
        let mut out_f32 = Output {
            values: [0.0f32; OUTPUT_LEN],
            flags: 0,
        };
        for x in out_f32.values.iter_mut() {
            *x = r.f32();
        }
        out_f32.flags = r.u32();
        let mut out_f64 = Output {
            values: [0.0f64; OUTPUT_LEN],
            flags: 0,
        };
        for x in out_f64.values.iter_mut() {
            *x = r.f64();
        }
        out_f64.flags = r.u32();
        Record {
            input,
            out_f32,
            out_f64,
        }
    }
}
