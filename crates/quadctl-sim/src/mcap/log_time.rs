//! Tick time [s] -> MCAP log time [ns] and the `foxglove.Time` stamped inside a message.

use crate::sink::LogError;
use foxglove::messages::Timestamp;

/// Largest tick time accepted [s]: `u64::MAX` ns is about 1.8447e10 s.
const MAX_TIME_S: f64 = 1.8e10;
/// Nanoseconds per second.
const NS_PER_S: u64 = 1_000_000_000;

/// Log time [ns] of a tick time `t` [s], rounded to the nearest nanosecond.
pub(super) fn time_ns(t: f64) -> Result<u64, LogError> {
    // NaN is in no range, so it fails too.
    if !(0.0..=MAX_TIME_S).contains(&t) {
        return Err(LogError::BadTime { t });
    }
    // In range by the check above: 1.8e19 < u64::MAX.
    Ok((t * 1e9).round() as u64)
}

/// `foxglove.Time` of a log time [ns]. Its seconds are a `u32`: past `u32::MAX` s (136 years of
/// simulated time) the stamp saturates at [`Timestamp::MAX`], while the record's own log time
/// stays exact.
pub(super) fn timestamp(ns: u64) -> Timestamp {
    let sec = u32::try_from(ns / NS_PER_S);
    // The remainder is < 1e9, so it fits in u32 and needs no carry.
    let nsec = (ns % NS_PER_S) as u32;
    sec.ok()
        .and_then(|sec| Timestamp::new_checked(sec, nsec))
        .unwrap_or(Timestamp::MAX)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_times_round_and_bad_times_fail() {
        assert_eq!(time_ns(0.75).ok(), Some(750_000_000));
        assert_eq!(time_ns(1e-10).ok(), Some(0));
        for bad in [f64::NAN, -1e-3, f64::INFINITY, 2e10] {
            assert!(
                matches!(time_ns(bad), Err(LogError::BadTime { .. })),
                "{bad}"
            );
        }
    }

    #[test]
    fn stamps_split_seconds_and_saturate() {
        let s = timestamp(3_250_000_001);
        assert_eq!((s.sec(), s.nsec()), (3, 250_000_001));
        assert_eq!(timestamp(u64::MAX), Timestamp::MAX);
        let last = u64::from(u32::MAX) * NS_PER_S + 999_999_999;
        assert_eq!(timestamp(last).total_nanos(), last);
    }
}
