//! The `quadctl` binary end to end: the README's main job, `simulate` outputs, and clear errors
//! for bad arguments.

use std::path::PathBuf;
use std::process::{Command, Output};

fn quadctl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_quadctl"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("quadctl-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

#[test]
fn reproduce_writes_one_mcap_per_run_and_the_metrics_table() {
    let out = scratch("reproduce");
    let run = quadctl(&["reproduce", "--out", out.to_str().unwrap()]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    for name in ["step-ioc", "circle-ioc", "circle-lqr", "circle-pd"] {
        let file = out.join(format!("{name}.mcap"));
        let bytes = std::fs::read(&file).expect("MCAP written");
        // MCAP magic at both ends: the file was finished (summary and footer written).
        assert_eq!(&bytes[..8], b"\x89MCAP0\r\n", "{name}");
        assert_eq!(&bytes[bytes.len() - 8..], b"\x89MCAP0\r\n", "{name}");
    }
    let table = std::fs::read_to_string(out.join("metrics.md")).expect("metrics.md");
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        stdout.starts_with(&table),
        "the printed table is the saved one"
    );
    assert_eq!(
        table.lines().count(),
        2 + 4,
        "header, rule, four runs:\n{table}"
    );
    // The step row: settles near 4 s with u1 -> m g.
    let step: Vec<&str> = table
        .lines()
        .nth(2)
        .unwrap()
        .split('|')
        .map(str::trim)
        .collect();
    assert_eq!(step[1], "step ioc");
    let settling: f64 = step[8].parse().unwrap();
    let final_u1: f64 = step[12].parse().unwrap();
    assert!((3.0..6.0).contains(&settling), "settling {settling}");
    assert!((final_u1 - 9.806).abs() < 0.01, "u1 {final_u1}");
}

#[test]
fn simulate_writes_a_csv_trace_with_exact_floats() {
    let out = scratch("trace");
    let csv = out.join("trace.csv");
    let run = quadctl(&[
        "simulate",
        "--scenario",
        "circle",
        "--controller",
        "pd",
        "--duration",
        "0.5",
        "--trace",
        csv.to_str().unwrap(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some(quadctl::trace_csv::HEADER));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 501);
    assert_eq!(
        rows[0][..4],
        [0.0, 0.0, 1.0, 0.0],
        "t, x, y, z at the circle's start (0, 1, 0)"
    );
    assert!((rows[500][0] - 0.5).abs() < 1e-12);
}

/// `--mass-step 10:1.2` at hover: 30 s later the altitude has sagged by g (1.2 - 1) sqrt(gamma_z)
/// = 0.3397 m (crates/quadctl-sim/tests/events.rs has the derivation and the tolerances).
#[test]
fn simulate_applies_timed_events() {
    let out = scratch("events");
    let csv = out.join("trace.csv");
    let mcap = out.join("events.mcap");
    let run = quadctl(&[
        "simulate",
        "--duration",
        "40",
        "--mass-step",
        "10:1.2",
        "--drag",
        "0.3",
        "--wind-step",
        "40:1,0,0",
        "--trace",
        csv.to_str().unwrap(),
        "--mcap",
        mcap.to_str().unwrap(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let last: Vec<f64> = text
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    let sag = 9.806 * 0.2 * 0.03f64.sqrt();
    assert!((last[0] - 40.0).abs() < 1e-9, "t {}", last[0]);
    assert!((last[3] - (1.0 - sag)).abs() < 1e-6, "z {}", last[3]);
    let bytes = std::fs::read(&mcap).unwrap();
    let events = bytes
        .windows(b"/events".len())
        .filter(|w| w == b"/events")
        .count();
    assert!(events >= 1, "an /events channel in the MCAP file");
}

#[test]
fn bad_arguments_give_clear_errors() {
    let run = quadctl(&["simulate", "--dt=-1"]);
    assert!(!run.status.success());
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains("dt") && err.contains("[1e-6, 0.01]"), "{err}");

    let run = quadctl(&["simulate", "--scenario", "square"]);
    assert!(!run.status.success());
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(
        err.contains("square") && err.contains("step") && err.contains("circle"),
        "{err}"
    );

    let run = quadctl(&["simulate", "--mass-scale=-2"]);
    assert!(!run.status.success());
    assert!(String::from_utf8_lossy(&run.stderr).contains("mass"));

    let run = quadctl(&["simulate", "--mcap", "/nonexistent-dir/run.mcap"]);
    assert!(!run.status.success());
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains("MCAP file /nonexistent-dir/run.mcap"), "{err}");

    let run = quadctl(&["montecarlo", "--runs", "4", "--threads", "0"]);
    assert!(!run.status.success());
    assert!(String::from_utf8_lossy(&run.stderr).contains("--threads"));

    for (args, wanted) in [
        (
            &["--mass-step", "5:1.1", "--mass-step", "11:1.2"][..],
            &[
                "--mass-step (events[1])",
                "events[1].t = 11",
                "[0, duration]",
            ][..],
        ),
        (
            &["--thrust-factor-step", "2:0.05"],
            &["--thrust-factor-step", "events[0].factor", "[0.1, 2]"],
        ),
        (
            &["--wind-step", "2:1,0,0"],
            &["--wind-step", "options.drag"],
        ),
        (&["--external-force", "1,2"], &["--external-force", "x,y,z"]),
        (&["--mass-step", "5:1.2:mass"], &["inertia"]),
        (&["--lost-control-distance", "1"], &["unexpected argument"]),
    ] {
        let run = quadctl(&[&["simulate"], args].concat());
        assert!(!run.status.success(), "{args:?}");
        let err = String::from_utf8_lossy(&run.stderr);
        for w in wanted {
            assert!(err.contains(w), "{args:?}: {w:?} not in {err}");
        }
    }
    let nine: Vec<&str> = ["--mass-step", "1:1"].repeat(9);
    let run = quadctl(&[&["simulate"], &nine[..]].concat());
    assert!(String::from_utf8_lossy(&run.stderr).contains("at most 8 events"));
    let run = quadctl(&["montecarlo", "--lost-control-distance", "0"]);
    assert!(String::from_utf8_lossy(&run.stderr).contains("lost_control_distance"));
}

/// A battery that collapses to 20 % of its thrust factor at t = 1 s: the vehicle cannot hover
/// (0.2 x 39.3 N < m g) and every run loses control; none diverges (see the monte_carlo unit test).
#[test]
fn montecarlo_reports_lost_control_apart_from_divergence() {
    let run = quadctl(&[
        "montecarlo",
        "--runs",
        "6",
        "--duration",
        "6",
        "--thrust-factor-step",
        "1:0.2",
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let out = String::from_utf8_lossy(&run.stdout);
    assert!(
        out.contains(
            "lost control (error > 5 m or tilt > 90 deg): 6 (100.0 %)  diverged (NaN): 0 (0.0 %)"
        ),
        "{out}"
    );
    assert!(
        out.contains("within 0.1 m: 0 (0.0 %)  within 0.3 m: 0 (0.0 %)"),
        "{out}"
    );
}

#[test]
fn montecarlo_prints_its_summary() {
    let run = quadctl(&[
        "montecarlo",
        "--runs",
        "8",
        "--duration",
        "1",
        "--threads",
        "2",
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let out = String::from_utf8_lossy(&run.stdout);
    assert!(out.contains("runs: 8"), "{out}");
    assert!(
        out.contains("lost control (error > 5 m or tilt > 90 deg): 0"),
        "{out}"
    );
    assert!(
        out.contains("largest error over the last 1 s: within 0.1 m: "),
        "{out}"
    );
    assert!(out.contains("| RMSE 3-D [m] |"), "{out}");
}
