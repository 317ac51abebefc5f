//! The runs of a Monte Carlo chunk as bytes, so that a chunk run in another process (a Dask or
//! `concurrent.futures` worker of the Python package) comes back to the caller exactly: every `f64` travels as its
//! bit pattern, so the caller's `McSummary::from_runs` sees the very numbers the worker
//! computed. The format is private to one build of the package (the workers import the same
//! `quadctl`); it starts with a tag and the number of runs, and a short or stray byte is an
//! error, never a panic.

use crate::monte_carlo::{ControlLoss, McOutcome, McRun};
use crate::{Metrics, Quantity};
use quadctl_core::State;

/// The first bytes of an encoded chunk (and its format version).
const TAG: &[u8; 8] = b"qcmc\x00\x00\x00\x01";

/// A value that is written to and read from the byte stream.
trait Wire: Sized {
    fn put(&self, out: &mut Vec<u8>);
    fn take(r: &mut Reader<'_>) -> Option<Self>;
}

/// Reads the stream front to back.
struct Reader<'a>(&'a [u8]);

impl Reader<'_> {
    fn bytes<const N: usize>(&mut self) -> Option<[u8; N]> {
        let (head, rest) = self.0.split_first_chunk::<N>()?;
        self.0 = rest;
        Some(*head)
    }
    fn byte(&mut self) -> Option<u8> {
        self.bytes::<1>().map(|[b]| b)
    }
}

impl Wire for f64 {
    fn put(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.to_bits().to_le_bytes());
    }
    fn take(r: &mut Reader<'_>) -> Option<Self> {
        r.bytes().map(|b| f64::from_bits(u64::from_le_bytes(b)))
    }
}

impl Wire for u64 {
    fn put(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.to_le_bytes());
    }
    fn take(r: &mut Reader<'_>) -> Option<Self> {
        r.bytes().map(u64::from_le_bytes)
    }
}

impl Wire for usize {
    fn put(&self, out: &mut Vec<u8>) {
        (*self as u64).put(out);
    }
    fn take(r: &mut Reader<'_>) -> Option<Self> {
        u64::take(r).and_then(|v| usize::try_from(v).ok())
    }
}

impl Wire for bool {
    fn put(&self, out: &mut Vec<u8>) {
        out.push(u8::from(*self));
    }
    fn take(r: &mut Reader<'_>) -> Option<Self> {
        match r.byte()? {
            0 => Some(false),
            1 => Some(true),
            _ => None,
        }
    }
}

impl<T: Wire> Wire for Option<T> {
    fn put(&self, out: &mut Vec<u8>) {
        self.is_some().put(out);
        if let Some(v) = self {
            v.put(out);
        }
    }
    fn take(r: &mut Reader<'_>) -> Option<Self> {
        match bool::take(r)? {
            false => Some(None),
            true => T::take(r).map(Some),
        }
    }
}

impl<T: Wire + Copy + Default, const N: usize> Wire for [T; N] {
    fn put(&self, out: &mut Vec<u8>) {
        self.iter().for_each(|v| v.put(out));
    }
    fn take(r: &mut Reader<'_>) -> Option<Self> {
        let mut a = [T::default(); N];
        for v in &mut a {
            *v = T::take(r)?;
        }
        Some(a)
    }
}

/// `Wire` of a struct, field by field. The destructuring names every field, so a field added
/// to the Rust type is a compile error here until it is encoded too.
macro_rules! wire_struct {
    ($ty:ty { $($f:ident $(as $via:ty)?),+ $(,)? }) => {
        impl Wire for $ty {
            fn put(&self, out: &mut Vec<u8>) {
                let Self { $($f),+ } = self;
                $(wire_struct!(@put out, $f $(, $via)?);)+
            }
            fn take(r: &mut Reader<'_>) -> Option<Self> {
                Some(Self { $($f: wire_struct!(@take r $(, $via)?)),+ })
            }
        }
    };
    (@put $out:ident, $f:ident) => { $f.put($out) };
    (@put $out:ident, $f:ident, $via:ty) => { <$via>::from(*$f).put($out) };
    (@take $r:ident) => { Wire::take($r)? };
    (@take $r:ident, $via:ty) => { <$via as Wire>::take($r)?.into() };
}

macro_rules! wire_metrics {
    ($($f:ident),+) => {
        wire_struct!(Metrics { $($f),+ });
    };
}
crate::metric_fields!(wire_metrics);

wire_struct!(State<f64> {
    position as [f64; 3],
    velocity as [f64; 3],
    attitude as [f64; 3],
    attitude_rate as [f64; 3],
});

wire_struct!(McRun {
    index,
    seed,
    mass_scale,
    inertia_scale,
    thrust_factor_scale,
    rotor_time_constant,
    wind_mean,
    gust_std,
    noise_std,
    initial_state,
    outcome,
    final_window_error,
    converged,
});

/// The variants of the small enums by code (the code is the index).
const LOSSES: [ControlLoss; 2] = [ControlLoss::PositionError, ControlLoss::Tilt];
const QUANTITIES: [Quantity; 5] = [
    Quantity::Position,
    Quantity::Velocity,
    Quantity::Attitude,
    Quantity::AngularRate,
    Quantity::RotorSpeed,
];

fn code<T: PartialEq>(all: &[T], v: &T) -> u8 {
    all.iter().position(|x| x == v).unwrap_or(u8::MAX as usize) as u8
}

impl Wire for McOutcome {
    fn put(&self, out: &mut Vec<u8>) {
        match self {
            Self::Finished(m) => {
                out.push(0);
                m.put(out);
            }
            Self::LostControl { metrics, t, cause } => {
                out.push(1);
                metrics.put(out);
                t.put(out);
                out.push(code(&LOSSES, cause));
            }
            Self::Diverged { t, quantity } => {
                out.push(2);
                t.put(out);
                out.push(code(&QUANTITIES, quantity));
            }
        }
    }
    fn take(r: &mut Reader<'_>) -> Option<Self> {
        Some(match r.byte()? {
            0 => Self::Finished(Metrics::take(r)?),
            1 => Self::LostControl {
                metrics: Metrics::take(r)?,
                t: f64::take(r)?,
                cause: *LOSSES.get(usize::from(r.byte()?))?,
            },
            2 => Self::Diverged {
                t: f64::take(r)?,
                quantity: *QUANTITIES.get(usize::from(r.byte()?))?,
            },
            _ => return None,
        })
    }
}

/// The runs as bytes.
pub fn encode(runs: &[McRun]) -> Vec<u8> {
    let mut out = Vec::with_capacity(16 + runs.len() * 512);
    out.extend_from_slice(TAG);
    runs.len().put(&mut out);
    runs.iter().for_each(|r| r.put(&mut out));
    out
}

/// The runs back from [`encode`]'s bytes; `None` if they are not exactly such bytes.
pub fn decode(bytes: &[u8]) -> Option<Vec<McRun>> {
    let mut r = Reader(bytes.strip_prefix(TAG)?);
    let n = usize::take(&mut r)?;
    // Every run takes well over 64 bytes: a count past that is not ours.
    if n > bytes.len() / 64 {
        return None;
    }
    let runs = (0..n)
        .map(|_| McRun::take(&mut r))
        .collect::<Option<Vec<_>>>()?;
    r.0.is_empty().then_some(runs)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{McConfig, Scenario, SimConfig};
    use quadctl_core::LawKind;

    #[test]
    fn runs_come_back_bit_for_bit_and_bad_bytes_are_none() {
        let mut base = SimConfig::paper(Scenario::Step, LawKind::InverseOptimal);
        base.duration = 0.5;
        let mut mc = McConfig::new(base);
        mc.runs = 3;
        mc.converged_window = 0.25;
        let runs = crate::run_range(&mc, 0..3).expect("runs");
        let bytes = encode(&runs);
        let back = decode(&bytes).expect("decodes");
        assert_eq!(encode(&back), bytes);
        assert_eq!(back.len(), 3);
        assert!(decode(&bytes[..bytes.len() - 1]).is_none());
        assert!(decode(&[bytes.as_slice(), &[0]].concat()).is_none());
        assert!(decode(b"qcmc").is_none());
    }
}
