//! The `quadctl` binary end to end: the README's main job, `simulate` outputs, clear errors for
//! bad arguments and bad output paths (before the run), and Ctrl-C / SIGKILL during a run.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Output, Stdio};
use std::time::{Duration, Instant};

fn quadctl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_quadctl"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// Asserts that `out` exited successfully, showing its stderr if not.
fn assert_ok(out: &Output) {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("quadctl-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// The CSV trace of a 0.5 s `simulate` run with `args` added.
fn trace_of(name: &str, args: &[&str]) -> String {
    let csv = scratch(name).join("trace.csv");
    let base = [
        "simulate",
        "--duration",
        "0.5",
        "--trace",
        csv.to_str().unwrap(),
    ];
    assert_ok(&quadctl(&[&base[..], args].concat()));
    std::fs::read_to_string(&csv).unwrap()
}

#[test]
fn reproduce_writes_one_mcap_per_run_and_the_metrics_table() {
    let out = scratch("reproduce");
    let run = quadctl(&["reproduce", "--out", out.to_str().unwrap()]);
    assert_ok(&run);
    for name in [
        "step-ioc",
        "circle-ioc",
        "circle-lqr",
        "circle-pd",
        "circle-lqr_tilt",
    ] {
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
    // The paper's four runs and the tilt-compensated LQR.
    assert_eq!(
        table.lines().count(),
        2 + 5,
        "header, rule, five runs:\n{table}"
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
    let text = trace_of("trace", &["--scenario", "circle", "--controller", "pd"]);
    let mut lines = text.lines();
    let header = quadctl::trace_csv::header();
    assert_eq!(lines.next(), Some(header.as_str()));
    assert_eq!(
        header,
        "t,x,y,z,vx,vy,vz,roll,pitch,yaw,x_ref,y_ref,z_ref,roll_ref,pitch_ref,yaw_ref,\
         u1,u2,u3,u4,omega1,omega2,omega3,omega4,lyapunov_z,lyapunov_p,flags"
    );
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
    assert_ok(&run);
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
    assert!(
        err.contains("--mcap: log I/O: /nonexistent-dir/run.mcap: ") && err.contains("os error"),
        "{err}"
    );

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

/// Each measurement noise has its own flag in its own unit and reaches its own field of
/// `options.noise` with the value given: beyond its range it is rejected under that field's name
/// with that value, and within it changes the flight. No flag sets another signal's noise (a
/// position noise of 2 m would otherwise have made a velocity noise beyond its 10 m/s).
#[test]
fn each_sensor_noise_has_its_own_flag() {
    let quiet = trace_of("noise-none", &[]);
    for (flag, field, fine, too_big) in [
        (
            "--position-noise-std",
            "options.noise.position_std",
            "0.01",
            "11",
        ),
        (
            "--velocity-noise-std",
            "options.noise.velocity_std",
            "0.1",
            "11",
        ),
        (
            "--attitude-noise-std",
            "options.noise.attitude_std",
            "0.01",
            "0.6",
        ),
        ("--rate-noise-std", "options.noise.rate_std", "0.1", "11"),
    ] {
        let run = quadctl(&["simulate", flag, too_big]);
        assert!(!run.status.success(), "{flag} {too_big}");
        let err = String::from_utf8_lossy(&run.stderr);
        assert!(
            err.contains(&format!("{field} = {too_big}: must be")),
            "{err}"
        );
        let noisy = trace_of(&flag[2..], &[flag, fine]);
        assert_ne!(noisy, quiet, "{flag} {fine} changes the flight");
        assert_eq!(
            noisy,
            trace_of(&flag[2..], &[flag, fine]),
            "same seed, same run"
        );
    }
    trace_of(
        "noise-wide",
        &["--position-noise-std", "2", "--attitude-noise-std", "0.5"],
    );
    let help = String::from_utf8_lossy(&quadctl(&["simulate", "--help"]).stdout).into_owned();
    for (flag, unit) in [
        ("--position-noise-std", "[m]"),
        ("--velocity-noise-std", "[m/s]"),
        ("--attitude-noise-std", "[rad]"),
        ("--rate-noise-std", "[rad/s]"),
    ] {
        let line = help.lines().position(|l| l.contains(flag)).expect(flag);
        assert!(
            help.lines().nth(line + 1).unwrap().contains(unit),
            "{flag}: {help}"
        );
    }
    assert!(
        !help.contains("--noise "),
        "the removed flag is not offered"
    );
}

/// The removed `--noise S` fails before any run, saying what it meant (S for position and
/// attitude, 10 S for velocity and rates) and which flags say that now.
#[test]
fn the_removed_noise_flag_names_its_replacement() {
    for command in ["simulate", "montecarlo"] {
        let run = quadctl(&[command, "--noise", "0.005"]);
        assert!(!run.status.success(), "{command}");
        let err = String::from_utf8_lossy(&run.stderr);
        assert!(err.contains("--noise was removed"), "{err}");
        assert!(
            err.contains(
                "--noise 0.005 was --position-noise-std 0.005 --velocity-noise-std 0.05 \
                 --attitude-noise-std 0.005 --rate-noise-std 0.05"
            ),
            "{err}"
        );
        assert!(run.stdout.is_empty(), "no run");
    }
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
    assert_ok(&run);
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
    assert_ok(&run);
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

/// A limit on how long a child may take before the test gives up on it (and kills it): only a
/// guard against a hanging test, far above any expected time, never a measurement.
const HANG_GUARD: Duration = Duration::from_secs(120);

/// Waits for `child` to exit by itself within [`HANG_GUARD`].
fn wait(child: &mut Child) -> ExitStatus {
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().expect("wait") {
            return status;
        }
        if start.elapsed() > HANG_GUARD {
            let _ = child.kill();
            panic!("quadctl did not exit within {HANG_GUARD:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// `quadctl simulate --duration 600 --mcap FILE`, about 600,000 ticks (several seconds).
fn spawn_long_run(mcap: &Path) -> Child {
    Command::new(env!("CARGO_BIN_EXE_quadctl"))
        .args(["simulate", "--duration", "600", "--mcap"])
        .arg(mcap)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs")
}

/// Waits until `file` holds at least `bytes` (the run is under way), within [`HANG_GUARD`].
fn wait_for_size(file: &Path, bytes: u64, child: &mut Child) {
    let start = Instant::now();
    while std::fs::metadata(file).map_or(0, |m| m.len()) < bytes {
        assert!(
            child.try_wait().unwrap().is_none(),
            "quadctl exited before writing {bytes} bytes"
        );
        assert!(
            start.elapsed() < HANG_GUARD,
            "no output after {HANG_GUARD:?}"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// Sends `signal` (`"INT"`, `"KILL"`) with `kill(1)`.
#[cfg(unix)]
fn send(signal: &str, child: &Child) {
    let ok = Command::new("kill")
        .arg(format!("-{signal}"))
        .arg(child.id().to_string())
        .status()
        .expect("kill(1) runs")
        .success();
    assert!(ok, "kill -{signal} failed");
}

fn stderr_of(child: &mut Child) -> String {
    let mut err = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err).unwrap();
    err
}

/// A long run logging to `run.mcap` in a fresh scratch folder `name`, sent `signal` once it is
/// under way (past the header and the first chunks): the folder, the file, the exit status and
/// the stderr.
#[cfg(unix)]
fn signalled_long_run(name: &str, signal: &str) -> (PathBuf, PathBuf, ExitStatus, String) {
    let dir = scratch(name);
    let file = dir.join("run.mcap");
    let mut child = spawn_long_run(&file);
    wait_for_size(&file, 1 << 20, &mut child);
    send(signal, &child);
    let status = wait(&mut child);
    let err = stderr_of(&mut child);
    (dir, file, status, err)
}

/// A Python interpreter with the official `mcap` package: `$QUADCTL_PYTHON`, the repository's
/// `.venv` (made by `scripts/test-python.sh`), or `python3`; `None` if none has it.
fn python_with_mcap() -> Option<PathBuf> {
    let venv = Path::new(env!("CARGO_MANIFEST_DIR")).join(".venv/bin/python");
    std::env::var_os("QUADCTL_PYTHON")
        .map(PathBuf::from)
        .into_iter()
        .chain([venv, PathBuf::from("python3")])
        .find(|py| {
            Command::new(py)
                .args(["-c", "import mcap"])
                .stderr(Stdio::null())
                .status()
                .is_ok_and(|s| s.success())
        })
}

/// Messages a stream reader gets from `bytes` before the first error, and whether it hit one.
fn stream_read(bytes: &[u8]) -> (usize, bool) {
    let mut count = 0;
    for message in mcap::MessageStream::new(bytes).expect("MCAP magic") {
        match message {
            Ok(_) => count += 1,
            Err(_) => return (count, true),
        }
    }
    (count, false)
}

#[cfg(target_os = "linux")]
#[test]
fn a_full_disk_names_the_file_and_the_os_error() {
    let run = quadctl(&["simulate", "--duration", "1", "--mcap", "/dev/full"]);
    assert!(!run.status.success());
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(
        err.contains("/dev/full: No space left on device (os error 28)"),
        "{err}"
    );
    assert!(run.stdout.is_empty(), "no metrics for a failed run");
}

/// A bad `--trace` or `--mcap` path fails before the 600 s run starts: nothing is printed, the
/// other output is not left behind (the MCAP file is never made, the CSV is removed), and the
/// error names the flag, the path and the OS error.
#[test]
fn a_missing_output_directory_fails_before_the_run() {
    let dir = scratch("missing-dir");
    let ok_mcap = dir.join("ok.mcap");
    let ok_csv = dir.join("ok.csv");
    let missing = dir.join("no-such-dir");
    for (args, flag, bad, left) in [
        (
            ["--mcap", ok_mcap.to_str().unwrap(), "--trace"],
            "--trace",
            missing.join("x.csv"),
            &ok_mcap,
        ),
        (
            ["--trace", ok_csv.to_str().unwrap(), "--mcap"],
            "--mcap",
            missing.join("x.mcap"),
            &ok_csv,
        ),
    ] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_quadctl"))
            .args(["simulate", "--duration", "600"])
            .args(args)
            .arg(&bad)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let status = wait(&mut child);
        let err = stderr_of(&mut child);
        assert_eq!(status.code(), Some(1), "{err}");
        assert!(
            err.contains(flag) && err.contains(bad.to_str().unwrap()),
            "{err}"
        );
        assert!(err.contains("No such file or directory"), "{err}");
        let mut out = String::new();
        std::io::Read::read_to_string(child.stdout.as_mut().unwrap(), &mut out).unwrap();
        assert!(out.is_empty(), "{out}");
        assert!(!left.exists(), "{} left behind", left.display());
    }
}

/// Ctrl-C during a 600 s run: the run stops at the next tick, the MCAP file is finished
/// (summary, indexes, footer), so the indexed readers open it, and the exit code is 130.
#[cfg(unix)]
#[test]
fn sigint_finishes_the_mcap_file_and_exits_130() {
    let (_, file, status, err) = signalled_long_run("sigint", "INT");
    assert_eq!(status.code(), Some(130), "{err}");
    assert!(err.contains("interrupted by Ctrl-C at t = "), "{err}");
    assert!(err.contains("was finished and is readable"), "{err}");

    let bytes = std::fs::read(&file).unwrap();
    assert_eq!(&bytes[bytes.len() - 8..], b"\x89MCAP0\r\n", "footer magic");
    // The indexed reading: summary section (statistics, chunk indexes) found through the footer.
    let summary = mcap::Summary::read(&bytes)
        .expect("the summary parses")
        .expect("the file has a summary");
    let stats = summary.stats.expect("statistics record");
    assert!(!summary.chunk_indexes.is_empty());
    let (streamed, broken) = stream_read(&bytes);
    assert!(!broken, "a finished file streams to its end");
    assert_eq!(stats.message_count, streamed as u64);
    // Cut short: 600 s would be 2 x 600,001 tick messages.
    assert!(stats.message_count > 2 && stats.message_count < 2 * 600_001 + 2);
    let per_topic: Vec<u64> = stats.channel_message_counts.values().copied().collect();
    eprintln!(
        "SIGINT: {} messages {per_topic:?}, stderr: {}",
        stats.message_count,
        err.trim()
    );

    match python_with_mcap() {
        Some(py) => {
            let script = "import sys\n\
                from mcap.reader import make_reader\n\
                with open(sys.argv[1], 'rb') as f:\n\
                \x20   r = make_reader(f)\n\
                \x20   s = r.get_summary()\n\
                \x20   n = sum(1 for _ in r.iter_messages())\n\
                print(s.statistics.message_count, n)\n";
            let out = Command::new(&py)
                .args(["-c", script])
                .arg(&file)
                .output()
                .unwrap();
            assert_ok(&out);
            let text = String::from_utf8_lossy(&out.stdout);
            let counts: Vec<u64> = text
                .split_whitespace()
                .map(|v| v.parse().unwrap())
                .collect();
            assert_eq!(
                counts,
                [stats.message_count; 2],
                "Python mcap reader ({})",
                py.display()
            );
        }
        None => eprintln!("no Python with `mcap`: checked with the Rust mcap crate only"),
    }
}

/// SIGKILL cannot be caught: the file has no summary or footer, so the indexed reader fails, but
/// a stream reader gets every message of the chunks written before the kill, and the recovery
/// script of `crates/quadctl-sim/foxglove/` turns it into a finished file.
#[cfg(unix)]
#[test]
fn a_killed_run_stays_readable_with_a_stream_reader() {
    let (dir, file, status, _) = signalled_long_run("sigkill", "KILL");
    assert_eq!(status.code(), None, "killed by a signal");

    let bytes = std::fs::read(&file).unwrap();
    assert!(
        !matches!(mcap::Summary::read(&bytes), Ok(Some(_))),
        "no summary after SIGKILL"
    );
    let (streamed, _) = stream_read(&bytes);
    assert!(streamed > 1000, "{streamed} messages before the cut");

    match python_with_mcap() {
        Some(py) => {
            let recovered = dir.join("recovered.mcap");
            let script = Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("crates/quadctl-sim/foxglove/recover_mcap.py");
            let out = Command::new(&py)
                .arg(&script)
                .arg(&file)
                .arg(&recovered)
                .output()
                .unwrap();
            assert_ok(&out);
            let fixed = std::fs::read(&recovered).unwrap();
            let stats = mcap::Summary::read(&fixed).unwrap().unwrap().stats.unwrap();
            assert_eq!(
                stats.message_count, streamed as u64,
                "every streamed message kept"
            );
            eprintln!(
                "SIGKILL: {streamed} messages recovered with {}",
                py.display()
            );
        }
        None => eprintln!("no Python with `mcap`: recovery script not run"),
    }
}
