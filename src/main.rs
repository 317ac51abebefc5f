//! `quadctl`: run the paper's simulations from the command line.
//!
//! ```text
//! quadctl reproduce [--out DIR]
//! quadctl simulate --scenario step|circle --controller ioc|lqr|pd --model paper|rigid
//!                  [--duration S] [--dt S] [--ideal-attitude] [--mcap FILE] [--trace FILE.csv]
//!                  [--mass-step T:F[:inertia]] [--thrust-factor-step T:F]
//!                  [--external-force FX,FY,FZ[@T]] [--wind-step T:VX,VY,VZ]
//! quadctl montecarlo --runs N --seed S [--lost-control-distance M] [...]
//! ```
//!
//! Output paths (`--mcap`, `--trace`, `--out`) are created before anything runs, so a bad path
//! fails at once; every error names the path and the OS error. Ctrl-C stops a run at the next
//! tick, finishes its MCAP file (footer included) and exits with 130 ([`quadctl::interrupt`]).

use clap::{Args, Parser, Subcommand, ValueEnum};
use quadctl::interrupt::{self, StopSink, Stoppable};
use quadctl::progress::Progress;
use quadctl::{report, trace_csv};
use quadctl_core::{LawKind, Vehicle};
use quadctl_sim::mcap_sink::McapSink;
use quadctl_sim::sink::Tee;
use quadctl_sim::{
    Event, EventKind, Events, Kind, LogError, McConfig, ModelKind, RunInfo, Scenario, SimConfig,
    SimResult, Sink, TickRecord, monte_carlo, simulate,
};
use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "quadctl",
    version,
    about = "Inverse optimal position control of a quadrotor: the paper's simulations"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Runs step, circle and the IOC/LQR/PD comparison on the paper's defaults; writes one MCAP
    /// per run and a metrics table (markdown) to DIR, and prints the table.
    Reproduce {
        /// Output folder (created if missing).
        #[arg(long, default_value = "out")]
        out: PathBuf,
    },
    /// Runs one simulation and prints its metrics.
    #[command(after_help = EVENTS_HELP)]
    Simulate(SimulateArgs),
    /// Runs a Monte Carlo batch over parameter mismatch, wind and sensor noise.
    #[command(after_help = EVENTS_HELP)]
    Montecarlo(MonteCarloArgs),
}

/// How the timed events of `--mass-step` and the like act.
const EVENTS_HELP: &str = "\
Timed events (--mass-step, --thrust-factor-step, --external-force, --wind-step; at most 8 in all,
each repeatable) change the plant, not the controller's model. Each acts at the first control tick
at or after its time T [s], which must be in [0, duration]. Factors compound; a force or wind
replaces the previous one. Example:
  quadctl simulate --duration 20 --mass-step 10:1.2 --drag 0.3 --wind-step 15:2,0,0";

/// The clap value parser of a [`Kind`]: its possible values are the kind's own name table.
fn kind_parser<K: Kind + Send + Sync>() -> impl clap::builder::TypedValueParser<Value = K> {
    use clap::builder::TypedValueParser as _;
    clap::builder::PossibleValuesParser::new(K::NAMES.iter().copied())
        .try_map(|name: String| K::from_name(&name).ok_or("not one of the possible values"))
}

#[derive(Clone, Copy, ValueEnum)]
enum ControllerArg {
    Ioc,
    Lqr,
    Pd,
    /// LQR with the thrust divided by cos(phi) cos(theta) (not in the paper).
    LqrTilt,
}

#[derive(Clone, Copy, ValueEnum)]
enum VehicleArg {
    Paper,
    Crazyflie,
    Hummingbird,
    X500,
}

#[derive(Clone, Copy, ValueEnum)]
enum DesignArg {
    Paper,
    Vehicle,
}

#[derive(Clone, Copy, ValueEnum)]
enum Switch {
    On,
    Off,
}

#[derive(Args)]
struct RunArgs {
    /// The scenario: step (Figures 3-7), circle (Figures 8-15), figure8 or mission (not in the paper).
    #[arg(long, value_parser = kind_parser::<Scenario>(), default_value = "step")]
    scenario: Scenario,
    /// The position law.
    #[arg(long, value_enum, default_value = "ioc")]
    controller: ControllerArg,
    /// The vehicle: the paper's, or a preset flown with a design derived from it.
    #[arg(long, value_enum, default_value = "paper")]
    vehicle: VehicleArg,
    /// The design: the paper's (Table 1, no integral, no feed-forward) or one derived from the
    /// vehicle (integral action, feed-forward, limits and attitude gains from the vehicle).
    /// Default: paper for the paper's vehicle, vehicle for the others.
    #[arg(long, value_enum)]
    design: Option<DesignArg>,
    /// Integral action on the position errors (default: as the design).
    #[arg(long, value_enum)]
    integral: Option<Switch>,
    /// Reference acceleration feed-forward (default: as the design).
    #[arg(long, value_enum)]
    feedforward: Option<Switch>,
    /// The plant model (default: paper for the paper's vehicle, rigid for the others).
    #[arg(long, value_parser = kind_parser::<ModelKind>())]
    model: Option<ModelKind>,
    /// Simulated time [s] (default: 10 for step, 20 for circle).
    #[arg(long)]
    duration: Option<f64>,
    /// Integration step [s].
    #[arg(long, default_value_t = 1e-3)]
    dt: f64,
    /// Control period [s], a multiple of dt (default: dt).
    #[arg(long)]
    control_period: Option<f64>,
    /// Attitude equals its reference (Assumption 3), for the theorem checks.
    #[arg(long)]
    ideal_attitude: bool,
    /// Linear drag coefficient on every axis [N s/m].
    #[arg(long, default_value_t = 0.0)]
    drag: f64,
    /// Mean wind "x,y,z" [m/s] (acts through --drag).
    #[arg(long, value_parser = parse_vec3)]
    wind: Option<[f64; 3]>,
    /// Standard deviation of the wind gusts [m/s].
    #[arg(long, default_value_t = 0.0)]
    gust_std: f64,
    /// Standard deviation of the position measurement noise [m], in [0, 10].
    #[arg(long, default_value_t = 0.0)]
    position_noise_std: f64,
    /// Standard deviation of the velocity measurement noise [m/s], in [0, 10].
    #[arg(long, default_value_t = 0.0)]
    velocity_noise_std: f64,
    /// Standard deviation of the attitude (roll, pitch, yaw) measurement noise [rad], in [0, 0.5].
    #[arg(long, default_value_t = 0.0)]
    attitude_noise_std: f64,
    /// Standard deviation of the angle rate measurement noise [rad/s], in [0, 10].
    #[arg(long, default_value_t = 0.0)]
    rate_noise_std: f64,
    /// Removed: it set four noises from one number with hidden factors. Kept only to say so.
    #[arg(long, hide = true, value_name = "S")]
    noise: Option<f64>,
    /// Plant mass / model mass.
    #[arg(long, default_value_t = 1.0)]
    mass_scale: f64,
    /// Seed of the random draws.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Mass step: at T [s] the plant's mass is multiplied by F, in [0.1, 10] (payload picked up
    /// or dropped); with ":inertia" its inertia too (else a point payload at the centre of mass).
    #[arg(long, value_name = "T:F[:inertia]", value_parser = parse_mass_step)]
    mass_step: Vec<Event>,
    /// Thrust-factor step: at T [s] the rotors' thrust factor b is multiplied by F, in [0.1, 2]
    /// (battery sag: F < 1; the paper model scales the applied u1, u2, u3 alike).
    #[arg(long, value_name = "T:F", value_parser = parse_thrust_factor_step)]
    thrust_factor_step: Vec<Event>,
    /// Constant external force [N], earth frame (z up), each component in [-100, 100], from T [s]
    /// (default 0).
    #[arg(long, value_name = "FX,FY,FZ[@T]", value_parser = parse_external_force)]
    external_force: Vec<Event>,
    /// Wind step: at T [s] the mean wind becomes (VX, VY, VZ) [m/s] (needs --drag).
    #[arg(long, value_name = "T:VX,VY,VZ", value_parser = parse_wind_step)]
    wind_step: Vec<Event>,
}

#[derive(Args)]
struct SimulateArgs {
    #[command(flatten)]
    run: RunArgs,
    /// Write the run to this MCAP file (open it in Foxglove).
    #[arg(long)]
    mcap: Option<PathBuf>,
    /// Write the trace to this CSV file (floats in shortest round-trip form).
    #[arg(long)]
    trace: Option<PathBuf>,
}

#[derive(Args)]
struct MonteCarloArgs {
    #[command(flatten)]
    run: RunArgs,
    /// Number of runs.
    #[arg(long, default_value_t = 100)]
    runs: usize,
    /// Batch seed.
    #[arg(long = "mc-seed", default_value_t = 0)]
    mc_seed: u64,
    /// Relative mass spread (+-).
    #[arg(long, default_value_t = 0.1)]
    mass_spread: f64,
    /// Relative inertia spread (+-).
    #[arg(long, default_value_t = 0.2)]
    inertia_spread: f64,
    /// Largest extra mean wind speed [m/s] (needs --drag).
    #[arg(long, default_value_t = 0.0)]
    wind_max: f64,
    /// A run has lost control if its 3-D position error exceeds this [m] (or its tilt 90 deg).
    #[arg(long, default_value_t = quadctl_sim::monte_carlo::DEFAULT_LOST_CONTROL_DISTANCE)]
    lost_control_distance: f64,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
}

fn parse_vec3(s: &str) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = s.split(',').collect();
    let [x, y, z] = parts.as_slice() else {
        return Err(format!(
            "expected three comma-separated numbers \"x,y,z\", got {s:?}"
        ));
    };
    let num = |p: &str| p.trim().parse::<f64>().map_err(|e| format!("{p:?}: {e}"));
    Ok([num(x)?, num(y)?, num(z)?])
}

/// `"T:REST"` split at the first colon, with `T` parsed [s].
fn time_and<'a>(s: &'a str, form: &str) -> Result<(f64, &'a str), String> {
    let (t, rest) = s
        .split_once(':')
        .ok_or_else(|| format!("expected {form}, got {s:?}"))?;
    let t = t
        .trim()
        .parse::<f64>()
        .map_err(|e| format!("time {t:?}: {e}"))?;
    Ok((t, rest))
}

fn parse_number(s: &str, what: &str) -> Result<f64, String> {
    s.trim()
        .parse::<f64>()
        .map_err(|e| format!("{what} {s:?}: {e}"))
}

fn parse_mass_step(s: &str) -> Result<Event, String> {
    let (t, rest) = time_and(s, "\"T:FACTOR\" or \"T:FACTOR:inertia\"")?;
    let (factor, scale_inertia) = match rest.split_once(':') {
        Some((f, "inertia")) => (f, true),
        Some((_, other)) => {
            return Err(format!(
                "expected \"inertia\" after the factor, got {other:?}"
            ));
        }
        None => (rest, false),
    };
    let factor = parse_number(factor, "factor")?;
    Ok(Event {
        t,
        kind: EventKind::MassStep {
            factor,
            scale_inertia,
        },
    })
}

fn parse_thrust_factor_step(s: &str) -> Result<Event, String> {
    let (t, factor) = time_and(s, "\"T:FACTOR\"")?;
    Ok(Event::thrust_factor_step(
        t,
        parse_number(factor, "factor")?,
    ))
}

fn parse_external_force(s: &str) -> Result<Event, String> {
    let (force, t) = match s.split_once('@') {
        Some((f, t)) => (f, parse_number(t, "time")?),
        None => (s, 0.0),
    };
    Ok(Event::external_force(t, parse_vec3(force)?))
}

fn parse_wind_step(s: &str) -> Result<Event, String> {
    let (t, mean) = time_and(s, "\"T:VX,VY,VZ\"")?;
    Ok(Event::wind_step(t, parse_vec3(mean)?))
}

/// The error for the removed `--noise S`: what it meant, and the flags that say it.
fn removed_noise_flag(s: f64) -> String {
    let fast = 10.0 * s;
    format!(
        "--noise was removed: it set the position noise to S [m] and, unsaid, the velocity noise \
         to 10 S [m/s], the attitude noise to S [rad] and the rate noise to 10 S [rad/s]. \
         Give each its own flag; --noise {s} was --position-noise-std {s} \
         --velocity-noise-std {fast} --attitude-noise-std {s} --rate-noise-std {fast}"
    )
}

impl RunArgs {
    /// The configuration; an error if the vehicle cannot fly the design, if there are more than
    /// 8 events or one is invalid (named by its option; the other fields are checked by
    /// `SimConfig::validate`).
    fn config(&self) -> Result<SimConfig, Box<dyn std::error::Error>> {
        let scenario = self.scenario;
        let law = match self.controller {
            ControllerArg::Ioc => LawKind::InverseOptimal,
            ControllerArg::Lqr => LawKind::Lqr,
            ControllerArg::Pd => LawKind::Pd,
            ControllerArg::LqrTilt => LawKind::LqrTilt,
        };
        let vehicle = match self.vehicle {
            VehicleArg::Paper => Vehicle::paper(),
            VehicleArg::Crazyflie => Vehicle::crazyflie(),
            VehicleArg::Hummingbird => Vehicle::hummingbird(),
            VehicleArg::X500 => Vehicle::x500(),
        };
        let derived = match self.design {
            Some(DesignArg::Vehicle) => true,
            Some(DesignArg::Paper) => false,
            None => !matches!(self.vehicle, VehicleArg::Paper),
        };
        let mut c = if derived {
            SimConfig::for_vehicle(scenario, law, &vehicle)?
        } else {
            let mut c = SimConfig::paper(scenario, law);
            c.design.vehicle = vehicle;
            c.model = if matches!(self.vehicle, VehicleArg::Paper) {
                ModelKind::Paper
            } else {
                ModelKind::Rigid
            };
            c
        };
        if let Some(model) = self.model {
            c.model = model;
        }
        if let Some(s) = self.integral {
            c.design.integral.enabled = matches!(s, Switch::On);
        }
        if let Some(s) = self.feedforward {
            c.design.acceleration_feedforward = matches!(s, Switch::On);
        }
        c.duration = self.duration.unwrap_or(c.duration);
        c.dt = self.dt;
        c.control_period = self.control_period.unwrap_or(self.dt);
        c.ideal_attitude = self.ideal_attitude;
        c.options.drag = [self.drag; 3];
        if let Some(w) = self.wind {
            c.options.wind.mean = w;
        }
        c.options.wind.gust_std = self.gust_std;
        if let Some(s) = self.noise {
            return Err(removed_noise_flag(s).into());
        }
        c.options.noise.position_std = self.position_noise_std;
        c.options.noise.velocity_std = self.velocity_noise_std;
        c.options.noise.attitude_std = self.attitude_noise_std;
        c.options.noise.rate_std = self.rate_noise_std;
        c.options.mismatch.mass_scale = self.mass_scale;
        c.seed = self.seed;
        let options = [
            ("--mass-step", &self.mass_step),
            ("--thrust-factor-step", &self.thrust_factor_step),
            ("--external-force", &self.external_force),
            ("--wind-step", &self.wind_step),
        ];
        let (names, events): (Vec<&str>, Vec<Event>) = options
            .iter()
            .flat_map(|(name, list)| list.iter().map(|e| (*name, *e)))
            .unzip();
        c.events = Events::new(&events)?;
        for (i, (e, name)) in events.iter().zip(names).enumerate() {
            e.validate_at(i, c.duration, &c.options.drag)
                .map_err(|err| format!("{name} (events[{i}]): {err}"))?;
        }
        Ok(c)
    }
}

/// An MCAP file opened before its run. Keeps the message of a failed `finish`, which the runner
/// does not return when the run already stopped with an error (a Ctrl-C stop is one).
struct McapFile {
    path: PathBuf,
    sink: McapSink,
    finish_error: Option<String>,
}

impl McapFile {
    /// Creates the file (its errors name the path and the OS error).
    fn create(flag: &str, path: &Path) -> Result<Self, String> {
        let sink = McapSink::create(path).map_err(|e| format!("{flag}: {e}"))?;
        Ok(Self {
            path: path.to_owned(),
            sink,
            finish_error: None,
        })
    }
}

impl Sink for McapFile {
    fn begin(&mut self, info: &RunInfo<'_>) -> Result<(), LogError> {
        self.sink.begin(info)
    }
    fn record(&mut self, rec: &TickRecord<'_>) -> Result<(), LogError> {
        self.sink.record(rec)
    }
    fn event(&mut self, event: &quadctl_sim::AppliedEvent) -> Result<(), LogError> {
        self.sink.event(event)
    }
    fn finish(&mut self) -> Result<(), LogError> {
        let result = self.sink.finish();
        if let Err(e) = &result {
            self.finish_error = Some(e.to_string());
        }
        result
    }
}

/// Runs `config` (validated by the caller) with a progress bar, into `mcap` if given. Ctrl-C
/// stops it at the next tick; the MCAP file is finished and the error says so.
fn run(
    label: &str,
    config: &SimConfig,
    mcap: Option<McapFile>,
) -> Result<SimResult, Box<dyn std::error::Error>> {
    let mut progress = Progress::new(label, config.ticks() as u64 + 1);
    let stoppable = Stoppable::begin();
    // The file records each tick before the stop check fails it.
    let (result, mcap) = match mcap {
        Some(file) => {
            let mut sink = Tee(file, Tee(&mut progress, StopSink));
            let result = simulate(config, &mut sink);
            (result, Some(sink.0))
        }
        None => (simulate(config, &mut Tee(&mut progress, StopSink)), None),
    };
    drop(stoppable);
    progress.done();
    if interrupt::requested() {
        let t = progress.ticks().saturating_sub(1) as f64 * config.control_period;
        let file = match &mcap {
            None => String::new(),
            Some(McapFile {
                path,
                finish_error: None,
                ..
            }) => format!("; {} was finished and is readable", path.display()),
            Some(McapFile {
                path,
                finish_error: Some(e),
                ..
            }) => format!("; {} could not be finished: {e}", path.display()),
        };
        return Err(format!("{label}: interrupted by Ctrl-C at t = {t:.3} s{file}").into());
    }
    Ok(result?)
}

fn reproduce(out: &Path) -> Result<(), Box<dyn std::error::Error>> {
    std::fs::create_dir_all(out).map_err(|e| format!("--out {}: {e}", out.display()))?;
    let mut results = Vec::new();
    for (name, config) in report::reproduce_runs() {
        let label = name.replace('-', " ");
        let file = McapFile::create("--out", &out.join(format!("{name}.mcap")))?;
        results.push((label.clone(), run(&label, &config, Some(file))?));
    }
    let rows: Vec<(&str, &SimResult)> = results.iter().map(|(l, r)| (l.as_str(), r)).collect();
    let table = report::metrics_table(&rows);
    let table_path = out.join("metrics.md");
    std::fs::write(&table_path, &table).map_err(|e| format!("{}: {e}", table_path.display()))?;
    print!("{table}");
    println!(
        "\nWrote {} and {} MCAP files to {}",
        table_path.display(),
        results.len(),
        out.display()
    );
    Ok(())
}

fn simulate_cmd(args: &SimulateArgs) -> Result<(), Box<dyn std::error::Error>> {
    let config = args.run.config()?;
    config.validate()?;
    // Open every output before the run, the CSV first: a bad path fails in milliseconds, not
    // after the run, and a failed MCAP open leaves no MCAP file behind.
    let trace = match &args.trace {
        Some(path) => {
            let file =
                File::create(path).map_err(|e| format!("--trace {}: {e}", path.display()))?;
            Some((path, file))
        }
        None => None,
    };
    let remove_trace = || {
        if let Some((path, _)) = &trace {
            let _ = std::fs::remove_file(path);
        }
    };
    let mcap = match args.mcap.as_deref().map(|p| McapFile::create("--mcap", p)) {
        Some(Err(e)) => {
            remove_trace();
            return Err(e.into());
        }
        Some(Ok(file)) => Some(file),
        None => None,
    };
    let label = format!("{} {}", config.scenario.name(), config.law.name());
    let result = match run(&label, &config, mcap) {
        Ok(result) => result,
        Err(e) => {
            // A run that did not finish has no trace to write: leave no empty CSV.
            remove_trace();
            return Err(e);
        }
    };
    if let Some((path, file)) = trace {
        trace_csv::write(&result.trace, file)
            .map_err(|e| format!("--trace {}: {e}", path.display()))?;
    }
    print!("{}", report::metrics_table(&[(&label, &result)]));
    Ok(())
}

fn montecarlo_cmd(args: &MonteCarloArgs) -> Result<(), Box<dyn std::error::Error>> {
    let mut mc = McConfig::new(args.run.config()?);
    mc.runs = args.runs;
    mc.seed = args.mc_seed;
    mc.mass_spread = args.mass_spread;
    mc.inertia_spread = args.inertia_spread;
    mc.wind_speed_max = args.wind_max;
    mc.lost_control_distance = args.lost_control_distance;
    mc.validate()?;
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(n) = args.threads {
        if n == 0 {
            return Err("--threads must be >= 1".into());
        }
        pool = pool.num_threads(n);
    }
    let pool = pool.build()?;
    let spinner = Progress::spinner(&format!("{} runs", mc.runs));
    let summary = pool.install(|| monte_carlo(&mc));
    spinner.done();
    let summary = summary?;
    println!(
        "runs: {}  converged: {} ({:.1} %)  diverged: {}",
        summary.runs,
        summary.converged,
        100.0 * summary.converged_share,
        summary.diverged
    );
    let within: Vec<String> = summary
        .within
        .iter()
        .map(|w| {
            format!(
                "within {} m: {} ({:.1} %)",
                w.bound,
                w.count,
                100.0 * w.share
            )
        })
        .collect();
    println!(
        "lost control (error > {} m or tilt > 90 deg): {} ({:.1} %)  diverged (NaN): {} ({:.1} %)",
        summary.lost_control_distance,
        summary.lost_control,
        100.0 * summary.lost_control_share,
        summary.diverged,
        100.0 * summary.diverged_share
    );
    println!(
        "largest error over the last {} s: {}",
        mc.converged_window,
        within.join("  ")
    );
    println!("| metric | p5 | p50 | p95 | max |\n|---|---:|---:|---:|---:|");
    for (name, p) in [
        ("RMSE 3-D [m]", summary.rmse_3d),
        ("settling [s]", summary.settling_time),
        ("final error [m]", summary.final_error),
        ("max tilt [rad]", summary.max_tilt),
    ] {
        match p {
            Some(p) => println!(
                "| {name} | {:.4} | {:.4} | {:.4} | {:.4} |",
                p.p5, p.p50, p.p95, p.max
            ),
            None => println!("| {name} | - | - | - | - |"),
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if let Err(e) = interrupt::install() {
        eprintln!("quadctl: warning: no Ctrl-C handler ({e}); Ctrl-C will not finish MCAP files");
    }
    let result = match &cli.command {
        Command::Reproduce { out } => reproduce(out),
        Command::Simulate(args) => simulate_cmd(args),
        Command::Montecarlo(args) => montecarlo_cmd(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if interrupt::requested() => {
            eprintln!("quadctl: {e}");
            ExitCode::from(interrupt::EXIT_CODE)
        }
        Err(e) => {
            eprintln!("quadctl: error: {e}");
            ExitCode::FAILURE
        }
    }
}
