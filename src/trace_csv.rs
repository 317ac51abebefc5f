//! A run's trace as CSV, with every float in its shortest round-trip form, so that another
//! reader (numpy, the Python tests) gets the exact same bits back.

use quadctl_sim::Trace;
use std::io::{self, Write};

/// The CSV header: one column per scalar of the trace, in the order [`write`] writes them.
pub const HEADER: &str = "t,x,y,z,vx,vy,vz,roll,pitch,yaw,roll_ref,pitch_ref,yaw_ref,x_ref,y_ref,z_ref,\
u1,u2,u3,u4,omega1,omega2,omega3,omega4,lyapunov_z,lyapunov_p,flags";

/// Writes `trace` as CSV (header plus one row per sample).
pub fn write<W: Write>(trace: &Trace, out: W) -> io::Result<()> {
    let mut out = io::BufWriter::new(out);
    writeln!(out, "{HEADER}")?;
    for k in 0..trace.len() {
        let mut row = |values: &[f64]| -> io::Result<()> {
            for v in values {
                // `{}` of f64 is the shortest string that parses back to the same bits.
                write!(out, "{v},")?;
            }
            Ok(())
        };
        row(&[trace.t[k]])?;
        row(&trace.position[k])?;
        row(&trace.velocity[k])?;
        row(&trace.attitude[k])?;
        row(&trace.attitude_ref[k])?;
        row(&trace.position_ref[k])?;
        row(&[trace.thrust[k]])?;
        row(&trace.torque[k])?;
        row(&trace.rotor_speed[k])?;
        row(&[trace.lyapunov_z[k], trace.lyapunov_p[k]])?;
        writeln!(out, "{}", trace.flags[k])?;
    }
    out.flush()
}
