//! A run's trace as CSV, with every float in its shortest round-trip form, so that another
//! reader (numpy, the Python tests) gets the exact same bits back. The columns are those of
//! [`quadctl_sim::trace::COLUMNS`] that name CSV components, in the table's order.

use quadctl_sim::Trace;
use quadctl_sim::trace::{COLUMNS, ColumnData};
use std::io::{self, Write};

/// The CSV header: one column per scalar of the trace, in the order [`write`] writes them
/// (`t,x,y,z,vx,vy,vz,roll,pitch,yaw,x_ref,y_ref,z_ref,roll_ref,...,flags`).
pub fn header() -> String {
    COLUMNS
        .iter()
        .flat_map(|c| c.csv.iter().copied())
        .collect::<Vec<_>>()
        .join(",")
}

/// Writes `trace` as CSV (header plus one row per sample).
pub fn write<W: Write>(trace: &Trace, out: W) -> io::Result<()> {
    let mut out = io::BufWriter::new(out);
    writeln!(out, "{}", header())?;
    let columns: Vec<ColumnData<'_>> = COLUMNS
        .iter()
        .filter(|c| !c.csv.is_empty())
        .map(|c| (c.data)(trace))
        .collect();
    for k in 0..trace.len() {
        let mut sep = "";
        for column in &columns {
            match *column {
                ColumnData::Float { values, width } => {
                    for v in &values[k * width..(k + 1) * width] {
                        // `{}` of f64 is the shortest string that parses back to the same bits.
                        write!(out, "{sep}{v}")?;
                        sep = ",";
                    }
                }
                ColumnData::Flags(flags) => {
                    write!(out, "{sep}{}", flags[k])?;
                    sep = ",";
                }
            }
        }
        writeln!(out)?;
    }
    out.flush()
}
