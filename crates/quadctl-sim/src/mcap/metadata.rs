//! The metadata record [`METADATA_NAME`] written at `begin`: what the run is, the vehicle it
//! flew, and where each trace column is in `/telemetry`.
//!
//! | key | value |
//! |---|---|
//! | `scenario`, `controller`, `model` | the [`RunInfo`] names |
//! | `dt`, `control_period` | plant step and control period [s] |
//! | `reference_path_points` | points of `/reference_path` |
//! | `quadctl_version` | the workspace version that wrote the file |
//! | `initial_state` | the state at `t = 0` as JSON, the `/telemetry` `measured` layout (position, velocity, attitude, attitude_rate) |
//! | `mass`, `arm_span` | the simulated vehicle's mass [kg] and longest arm [m] |
//! | [`TRACE_PATHS_KEY`] | [`super::TRACE_PATHS`] as JSON `{column: [path, ...]}` |

use super::QUADCTL_VERSION;
use super::parts::StateMsg;
use super::telemetry::trace_paths_json;
use crate::sink::{LogError, RunInfo};
use mcap::records::Metadata;
use std::collections::BTreeMap;

/// Name of the metadata record that holds the [`RunInfo`].
pub const METADATA_NAME: &str = "quadctl.run";
/// Key of the record's entry that maps each trace column to its `/telemetry` paths.
pub const TRACE_PATHS_KEY: &str = "trace_paths";

/// The record of `info`.
pub(super) fn run_metadata(info: &RunInfo<'_>) -> Result<Metadata, LogError> {
    let entries = [
        ("scenario", info.scenario.to_owned()),
        ("controller", info.controller.to_owned()),
        ("model", info.model.to_owned()),
        ("dt", info.dt.to_string()),
        ("control_period", info.control_period.to_string()),
        (
            "reference_path_points",
            info.reference_path.len().to_string(),
        ),
        ("quadctl_version", QUADCTL_VERSION.to_owned()),
        (
            "initial_state",
            serde_json::to_string(&StateMsg::from(&info.initial_state))?,
        ),
        ("mass", info.vehicle.mass.to_string()),
        ("arm_span", info.vehicle.airframe.span().to_string()),
        (TRACE_PATHS_KEY, trace_paths_json().to_string()),
    ];
    let metadata: BTreeMap<String, String> = entries
        .into_iter()
        .map(|(k, v)| (k.to_owned(), v))
        .collect();
    Ok(Metadata {
        name: METADATA_NAME.to_owned(),
        metadata,
    })
}
