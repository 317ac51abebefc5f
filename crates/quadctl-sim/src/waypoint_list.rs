//! A user's waypoint list of any length, on the heap, flown with the core's minimum-jerk
//! segments ([`quadctl_core::Waypoints`]) without a second implementation of them.
//!
//! The core's list has a fixed capacity ([`PATH_WAYPOINTS`] = 8 in a [`Path`]). A longer list is
//! cut into chunks of at most 8 waypoints that share their end points:
//!
//! ```text
//! waypoints  0 1 2 3 4 5 6 7 8 9 ...
//! chunk 0    0 1 2 3 4 5 6 7
//! chunk 1                  7 8 9 ...    (starts at the unwrapped yaw chunk 0 reached at 7)
//! ```
//!
//! Every segment `k -> k + 1` lies in exactly one chunk and is sampled by the core with the same
//! operands as in one long list: a chunk starts from the yaw that the previous chunk *reached*
//! (its unwrapped yaw), so the shortest-way unwrapping `psi~_{k+1} = psi~_k + wrap(psi_{k+1} -
//! psi~_k)` continues across chunks unchanged. A list of at most 8 waypoints is one chunk, the
//! very `Waypoints` a scenario would use.
//!
//! [`Path`]: quadctl_core::reference::Path

use crate::error::SimError;
use quadctl_core::reference::{PATH_WAYPOINTS, Trajectory};
use quadctl_core::{Reference, TrajectoryError, Waypoint, Waypoints};
use std::sync::Arc;

/// Waypoints per chunk after the first shared one.
const STRIDE: usize = PATH_WAYPOINTS - 1;

/// A validated list of waypoints (any number >= 1), cheap to clone (shared). Built only by
/// [`WaypointList::new`].
#[derive(Debug, Clone, PartialEq)]
pub struct WaypointList {
    inner: Arc<Inner>,
}

#[derive(Debug, PartialEq)]
struct Inner {
    /// The waypoints as given.
    points: Vec<Waypoint<f64>>,
    /// The chunks (see the [module](self) docs), in time order.
    chunks: Vec<Waypoints<f64, PATH_WAYPOINTS>>,
    /// Arrival time of each chunk's last waypoint [s].
    ends: Vec<f64>,
}

impl WaypointList {
    /// Validates `points` (position [m], yaw [rad], arrival time [s] of each) and builds the
    /// chunks.
    ///
    /// Errors ([`SimError::Trajectory`]), each naming the argument and, for an entry, its index
    /// in `points`:
    /// - `"waypoints"` is empty ([`TrajectoryError::TooShort`]);
    /// - `"waypoints.position (x|y|z)"` or `"waypoints.yaw"` is not finite;
    /// - `"waypoints.time"` at index `k` is not finite or not strictly greater than the time at
    ///   `k - 1` (or so close to it that the segment's acceleration overflows).
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use quadctl_core::Waypoint;
    /// use quadctl_sim::WaypointList;
    /// let w = |x: f64, t: f64| Waypoint::new(Vector3::new(x, 0.0, 1.0), 0.0, t);
    /// let list = WaypointList::new(&(0..20).map(|i| w(i as f64, 2.0 * i as f64)).collect::<Vec<_>>())?;
    /// assert_eq!((list.len(), list.end_time()), (20, 38.0));
    /// assert!(WaypointList::new(&[]).is_err());
    /// # Ok::<(), quadctl_sim::SimError>(())
    /// ```
    pub fn new(points: &[Waypoint<f64>]) -> Result<Self, SimError> {
        if points.is_empty() {
            return Err(TrajectoryError::TooShort {
                name: "waypoints",
                len: 0,
                min: 1,
            }
            .into());
        }
        let mut chunks = Vec::new();
        let mut ends = Vec::new();
        let mut start = 0;
        // The yaw the previous chunk reached at its last waypoint (unwrapped).
        let mut reached_yaw: Option<f64> = None;
        loop {
            let end = (start + PATH_WAYPOINTS).min(points.len());
            let mut chunk: Vec<Waypoint<f64>> = points[start..end].to_vec();
            if let (Some(yaw), Some(first)) = (reached_yaw, chunk.first_mut()) {
                first.yaw = yaw;
            }
            let built = Waypoints::new(&chunk).map_err(|e| shift(e, start))?;
            reached_yaw = built.unwrapped_yaws().last().copied();
            ends.push(points[end - 1].time);
            chunks.push(built);
            if end == points.len() {
                break;
            }
            start += STRIDE;
        }
        Ok(Self {
            inner: Arc::new(Inner {
                points: points.to_vec(),
                chunks,
                ends,
            }),
        })
    }

    /// The waypoints as given.
    pub fn points(&self) -> &[Waypoint<f64>] {
        &self.inner.points
    }

    /// Number of waypoints (at least 1).
    pub fn len(&self) -> usize {
        self.inner.points.len()
    }

    /// Always false: a validated list has at least one waypoint.
    pub fn is_empty(&self) -> bool {
        self.inner.points.is_empty()
    }

    /// Arrival time at the last waypoint [s].
    pub fn end_time(&self) -> f64 {
        self.inner.ends.last().copied().unwrap_or(0.0)
    }
}

/// The index of an entry error of the chunk that starts at `start`, in the whole list.
fn shift(e: TrajectoryError, start: usize) -> SimError {
    match e {
        TrajectoryError::InvalidEntry {
            name,
            index,
            value,
            valid,
        } => TrajectoryError::InvalidEntry {
            name,
            index: index + start,
            value,
            valid,
        },
        other => other,
    }
    .into()
}

impl Trajectory<f64> for WaypointList {
    /// The chunk whose time span holds `t` (the first before it, the last after it), sampled by
    /// the core. `O(log n)`.
    #[inline]
    fn sample(&self, t: f64) -> Reference<f64> {
        let inner = &*self.inner;
        let c = inner
            .ends
            .partition_point(|&end| end < t)
            .min(inner.chunks.len() - 1);
        inner.chunks[c].sample(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    fn zigzag(n: usize) -> Vec<Waypoint<f64>> {
        (0..n)
            .map(|i| {
                let f = i as f64;
                // Yaw steps of 2.5 rad: the shortest way is the other way round every time.
                Waypoint::new(
                    Vector3::new(f, (f * 0.7).sin(), 1.0 + 0.1 * f),
                    2.5 * f,
                    1.5 * f,
                )
            })
            .collect()
    }

    /// A list of at most 8 is the core's list, bit for bit, everywhere.
    #[test]
    fn short_lists_are_the_core_list() {
        let pts = zigzag(8);
        let ours = WaypointList::new(&pts).unwrap();
        let core = Waypoints::<f64, PATH_WAYPOINTS>::new(&pts).unwrap();
        for i in -10..=120 {
            let t = 0.1 * i as f64;
            assert_eq!(ours.sample(t), core.sample(t), "t = {t}");
        }
    }

    /// In a long list each segment is the segment the core computes from the same two
    /// waypoints and the same unwrapped yaws: compare with an 8-point core list built on any
    /// window of the long one, started at the window's unwrapped yaw.
    #[test]
    fn long_lists_continue_the_segments_and_the_yaw() {
        let pts = zigzag(30);
        let ours = WaypointList::new(&pts).unwrap();
        assert_eq!(ours.inner.chunks.len(), 5); // 0-7, 7-14, 14-21, 21-28, 28-29
        // Unwrapped yaws along the whole list, computed independently.
        let mut unwrapped = vec![pts[0].yaw];
        for p in &pts[1..] {
            let prev = *unwrapped.last().unwrap();
            unwrapped.push(prev + quadctl_core::pid::wrap_angle(p.yaw - prev));
        }
        for start in [3, 10, 20, 22] {
            let mut window = pts[start..start + 8].to_vec();
            window[0].yaw = unwrapped[start];
            let core = Waypoints::<f64, PATH_WAYPOINTS>::new(&window).unwrap();
            // Strictly inside each segment (at the waypoints either neighbour may answer).
            for k in start..start + 7 {
                for frac in [0.1, 0.37, 0.5, 0.93] {
                    let t = pts[k].time + frac * (pts[k + 1].time - pts[k].time);
                    assert_eq!(ours.sample(t), core.sample(t), "t = {t}");
                }
            }
        }
        // At every waypoint: its position, at rest, at the unwrapped yaw.
        for (k, p) in pts.iter().enumerate() {
            let r = ours.sample(p.time);
            assert_eq!(r.position, p.position, "k = {k}");
            assert_eq!(r.velocity, Vector3::zeros());
            assert_eq!(r.yaw, unwrapped[k], "k = {k}");
        }
        assert_eq!(ours.sample(-5.0).position, pts[0].position);
        assert_eq!(ours.sample(1e3).position, pts[29].position);
        assert_eq!(ours.end_time(), pts[29].time);
    }

    #[test]
    fn errors_name_the_argument_and_the_index_in_the_whole_list() {
        let err = WaypointList::new(&[]).unwrap_err();
        assert_eq!(
            err.to_string(),
            "reference: waypoints has 0 entries: must have at least 1"
        );
        for bad in [9usize, 7, 15, 0] {
            let mut pts = zigzag(20);
            pts[bad].position.y = f64::NAN;
            match WaypointList::new(&pts).unwrap_err() {
                SimError::Trajectory(TrajectoryError::InvalidEntry { name, index, .. }) => {
                    assert_eq!((name, index), ("waypoints.position (y)", bad));
                }
                other => panic!("{other}"),
            }
        }
        // Time going backwards at index 12 (in the second chunk).
        let mut pts = zigzag(20);
        pts[12].time = pts[11].time;
        match WaypointList::new(&pts).unwrap_err() {
            SimError::Trajectory(TrajectoryError::InvalidEntry { name, index, .. }) => {
                assert_eq!((name, index), ("waypoints.time", 12));
            }
            other => panic!("{other}"),
        }
    }
}
