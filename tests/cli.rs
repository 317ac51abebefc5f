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
    // No run of `reproduce` is the theorems' closed loop (attitude loop, baselines): no
    // cost/V(0) ratio is printed, only why not.
    for row in table.lines().skip(2) {
        let cells: Vec<&str> = row.split('|').map(str::trim).collect();
        let expected = if row.contains("ioc") {
            "n/a: attitude loop"
        } else {
            "n/a: not IOC"
        };
        assert_eq!(&cells[13..15], [expected, expected], "{row}");
    }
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
    assert!(out.contains("| RMSE 3-D [m] |"), "{out}");
}
