//! Fixtures shared by the integration tests of this folder (`mod common;` in each): a gusty
//! atmosphere, one timed event of each kind, and the bit patterns runs are compared by.

// Each test crate uses its own part of the fixtures.
#![allow(dead_code)]

use quadctl_core::State;
use quadctl_sim::{ColumnData, Event, Events, SimConfig, TRACE_COLUMNS, Trace};

/// Drag `(0.1, 0.1, 0.2)` N s/m and a mean wind of `(1, -0.5, 0)` m/s with gusts of std
/// 0.8 m/s and correlation time 0.5 s.
pub fn gusty(c: &mut SimConfig) {
    c.options.drag = [0.1, 0.1, 0.2];
    c.options.wind.mean = [1.0, -0.5, 0.0];
    c.options.wind.gust_std = 0.8;
    c.options.wind.gust_time_constant = 0.5;
}

/// One event of each kind, at the times `t` [s]: the mass times 1.2, the thrust factor times
/// 0.9, an external force `(0.5, 0, -1)` N, and the mean wind stepping to `wind` [m/s].
pub fn one_of_each(t: [f64; 4], wind: [f64; 3]) -> Events {
    Events::new(&[
        Event::mass_step(t[0], 1.2),
        Event::thrust_factor_step(t[1], 0.9),
        Event::external_force(t[2], [0.5, 0.0, -1.0]),
        Event::wind_step(t[3], wind),
    ])
    .expect("four valid events")
}

/// Every component of a state as bits (so that -0.0 and 0.0 differ).
pub fn state_bits(s: &State<f64>) -> Vec<u64> {
    [s.position, s.velocity, s.attitude, s.attitude_rate]
        .iter()
        .flat_map(|v| v.iter().map(|x| x.to_bits()))
        .collect()
}

/// Every number of every trace column as its bit pattern (so that `-0.0 != 0.0` and any
/// last-bit change counts), column after column.
pub fn trace_bits(tr: &Trace) -> Vec<u64> {
    let mut out = Vec::new();
    for column in TRACE_COLUMNS {
        match (column.data)(tr) {
            ColumnData::Float { values, .. } => out.extend(values.iter().map(|x| x.to_bits())),
            ColumnData::Flags(flags) => out.extend(flags.iter().map(|&f| u64::from(f))),
        }
    }
    out
}
