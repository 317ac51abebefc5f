//! `quadctl`: run the paper's simulations from the command line.
//!
//! ```text
//! quadctl reproduce [--out DIR]
//! quadctl simulate --scenario step|circle --controller ioc|lqr|pd --model paper|rigid
//!                  [--duration S] [--dt S] [--ideal-attitude] [--mcap FILE] [--trace FILE.csv]
//! quadctl montecarlo --runs N --seed S [...]
//! ```

use clap::{Args, Parser, Subcommand, ValueEnum};
use quadctl::progress::Progress;
use quadctl::{report, trace_csv};
use quadctl_core::{LawKind, Vehicle};
use quadctl_sim::mcap_sink::McapSink;
use quadctl_sim::sink::Tee;
use quadctl_sim::{McConfig, ModelKind, Scenario, SimConfig, SimResult, monte_carlo, simulate};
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
    Simulate(SimulateArgs),
    /// Runs a Monte Carlo batch over parameter mismatch, wind and sensor noise.
    Montecarlo(MonteCarloArgs),
}

#[derive(Clone, Copy, ValueEnum)]
enum ScenarioArg {
    Step,
    Circle,
}

#[derive(Clone, Copy, ValueEnum)]
enum ControllerArg {
    Ioc,
    Lqr,
    Pd,
}

#[derive(Clone, Copy, ValueEnum)]
enum ModelArg {
    Paper,
    Rigid,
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
    /// The scenario: step (Figures 3-7) or circle (Figures 8-15).
    #[arg(long, value_enum, default_value = "step")]
    scenario: ScenarioArg,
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
    #[arg(long, value_enum)]
    model: Option<ModelArg>,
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
    /// Position sensor noise standard deviation [m] (velocity: 10x, attitude: 1x rad, rates: 10x).
    #[arg(long, default_value_t = 0.0)]
    noise: f64,
    /// Plant mass / model mass.
    #[arg(long, default_value_t = 1.0)]
    mass_scale: f64,
    /// Seed of the random draws.
    #[arg(long, default_value_t = 0)]
    seed: u64,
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

impl RunArgs {
    fn config(&self) -> Result<SimConfig, quadctl_sim::SimError> {
        let scenario = match self.scenario {
            ScenarioArg::Step => Scenario::Step,
            ScenarioArg::Circle => Scenario::Circle,
        };
        let law = match self.controller {
            ControllerArg::Ioc => LawKind::InverseOptimal,
            ControllerArg::Lqr => LawKind::Lqr,
            ControllerArg::Pd => LawKind::Pd,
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
            c.model = match model {
                ModelArg::Paper => ModelKind::Paper,
                ModelArg::Rigid => ModelKind::Rigid,
            };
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
        c.options.noise.position_std = self.noise;
        c.options.noise.velocity_std = 10.0 * self.noise;
        c.options.noise.attitude_std = self.noise;
        c.options.noise.rate_std = 10.0 * self.noise;
        c.options.mismatch.mass_scale = self.mass_scale;
        c.seed = self.seed;
        Ok(c)
    }
}

/// Runs `config` with a progress bar, optionally into an MCAP file.
fn run(
    label: &str,
    config: &SimConfig,
    mcap: Option<&Path>,
) -> Result<SimResult, Box<dyn std::error::Error>> {
    config.validate()?;
    let mut progress = Progress::new(label, config.ticks() as u64 + 1);
    let result = match mcap {
        Some(path) => {
            let file =
                McapSink::create(path).map_err(|e| format!("MCAP file {}: {e}", path.display()))?;
            let mut sink = Tee(file, &mut progress);
            simulate(config, &mut sink)
        }
        None => simulate(config, &mut progress),
    };
    progress.done();
    Ok(result?)
}

fn reproduce(out: &Path) -> Result<(), Box<dyn std::error::Error>> {
    std::fs::create_dir_all(out).map_err(|e| format!("--out {}: {e}", out.display()))?;
    let mut results = Vec::new();
    let step = SimConfig::paper(Scenario::Step, LawKind::InverseOptimal);
    results.push((
        "step ioc".to_owned(),
        run("step ioc", &step, Some(&out.join("step-ioc.mcap")))?,
    ));
    for law in LawKind::ALL {
        let config = SimConfig::paper(Scenario::Circle, law);
        let label = format!("circle {}", law.name());
        let file = out.join(format!("circle-{}.mcap", law.name()));
        results.push((label.clone(), run(&label, &config, Some(&file))?));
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
    let label = format!("{} {}", config.scenario.name(), config.law.name());
    let result = run(&label, &config, args.mcap.as_deref())?;
    if let Some(path) = &args.trace {
        let file =
            std::fs::File::create(path).map_err(|e| format!("--trace {}: {e}", path.display()))?;
        trace_csv::write(&result.trace, file)?;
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
    let result = match &cli.command {
        Command::Reproduce { out } => reproduce(out),
        Command::Simulate(args) => simulate_cmd(args),
        Command::Montecarlo(args) => montecarlo_cmd(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("quadctl: error: {e}");
            ExitCode::FAILURE
        }
    }
}
