//! `adaptive_los`: offline simulator and tools around the guidance core.

// No panics on input or config paths: `?` and typed errors instead (tests
// may unwrap).
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]

use std::path::PathBuf;

mod bag_cmd;
mod tune;

use adaptive_los::adaptive_los_core::{HullParams, LawKind};
use adaptive_los::shell::demo::{final_table, run_demo, DemoOptions, DemoVessel};
use adaptive_los::shell::{
    cli, exit_with, guidance_main, one_line, read_hull_file, sim_main, NodeError,
};
use adaptive_los_logic::guidance::GuidanceConfig;
use adaptive_los_logic::vessel_sim::SimConfig;
use adaptive_los_offline::{Scenario, SummaryBuilder, VesselKind};
use adaptive_los_report::plot::{self, FigureRecorder, HullRecorder};
use adaptive_los_report::tables::{markdown_table, sideslip_markdown_table};
use adaptive_los_report::{
    write_comparison, write_mc_runs, write_mc_summary, write_sideslip, write_summary,
    TrajectoryWriter,
};
use adaptive_los_studies::montecarlo::{self, McConfig, McRanges};
use adaptive_los_studies::{compare, sideslip};
use anyhow::{bail, Context, Result};
use clap::builder::{PossibleValuesParser, TypedValueParser};
use clap::{Args, Parser, Subcommand};

/// `--law`: the core's names, parsed by the core.
fn law_parser() -> impl TypedValueParser<Value = LawKind> {
    PossibleValuesParser::new(LawKind::NAMES).try_map(|s| s.parse::<LawKind>())
}

/// `--vessel`: the simulator's names, parsed by the simulator.
fn vessel_parser() -> impl TypedValueParser<Value = VesselKind> {
    PossibleValuesParser::new(VesselKind::ALL.map(VesselKind::name))
        .try_map(|s| s.parse::<VesselKind>())
}

#[derive(Parser)]
#[command(
    version,
    about = "Adaptive LOS guidance with ocean current estimation (Lekkas & Fossen 2014)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// The main job: Section VI closed loop over DDS (sim node + guidance
    /// node as separate processes, localhost-only), with a final table;
    /// `--vessel otter`: the Otter route with the 3-DOF hull.
    Demo {
        /// Simulated seconds to run (default: 250, 300 with --vessel otter).
        #[arg(long)]
        duration: Option<f64>,
        /// autopilot: Section VI; otter: the Otter route with the 3-DOF
        /// hull (msg_config/scenarios/otter.yaml, guidance_otter.yaml).
        #[arg(long, value_enum, default_value_t = DemoVessel::Autopilot)]
        vessel: DemoVessel,
        /// Simulated seconds per wall second.
        #[arg(long, default_value_t = 10.0)]
        time_scale: f64,
        /// Folder for the nodes' logs (default: a temporary folder).
        #[arg(long)]
        log_dir: Option<PathBuf>,
    },
    /// Run the guidance node (same as the `guidance_node` binary).
    #[command(hide = true, disable_help_flag = true, disable_version_flag = true)]
    GuidanceNode {
        /// ROS arguments (`--ros-args ...`).
        #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
        args: Vec<String>,
    },
    /// Run the simulated-vessel node (same as the `vessel_sim_node` binary).
    #[command(hide = true, disable_help_flag = true, disable_version_flag = true)]
    VesselSimNode {
        /// ROS arguments (`--ros-args ...`).
        #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
        args: Vec<String>,
    },
    /// Print a node's parameter file with every default, generated from
    /// the node's parameter table (msg_config/*_node.yaml are these).
    ParamsFile {
        /// Which node.
        #[arg(value_enum)]
        node: NodeKind,
    },
    /// Run one closed-loop simulation offline (no ROS) and write its files.
    Simulate {
        #[command(flatten)]
        scenario: ScenarioArgs,
        /// Guidance law (default: the scenario's, normally `adaptive`).
        #[arg(long, value_parser = law_parser())]
        law: Option<LawKind>,
        /// Output folder for trajectory.csv, summary.json, figures.png and
        /// figures.svg (and hull.png with a hull: sway, thrust, estimates).
        #[arg(long)]
        out: PathBuf,
        /// Also write the run as a rosbag2 MCAP file of the live topics (docs/BAGS.md).
        #[arg(long, value_name = "FILE.mcap")]
        mcap: Option<PathBuf>,
    },
    Plot(bag_cmd::PlotArgs),
    /// Run every guidance law on the same scenario and compare them.
    Compare {
        #[command(flatten)]
        scenario: ScenarioArgs,
        /// Output folder for comparison.csv and comparison.png.
        #[arg(long)]
        out: PathBuf,
    },
    /// The sideslip term of eq. (15) on trial: the paper's law against the
    /// same law with beta_r dropped from the heading reference, on one
    /// scenario (default: the Otter route, msg_config/scenarios/otter.yaml;
    /// only a hull sways). Prints the table of cross-track error in turns.
    Sideslip {
        #[command(flatten)]
        scenario: ScenarioArgs,
        /// Output folder for sideslip.csv and sideslip.png.
        #[arg(long)]
        out: PathBuf,
    },
    /// Propose the guidance node's gains for a hull (lookahead, particle
    /// speed, k1-k4, M_theta, u_rd limits) from its length, top speed and
    /// turn rate and the strongest current to expect; check them by a
    /// Monte Carlo on that hull; write guidance_node.yaml (a
    /// `--params-file` for the node), tune.png and verification.json.
    Tune(tune::TuneArgs),
    /// Run a scenario many times with random current and start pose, in
    /// parallel, and map where the law converges. The current and start
    /// options of the scenario are replaced by the random draws.
    Montecarlo {
        #[command(flatten)]
        scenario: ScenarioArgs,
        /// Guidance law (default: the scenario's, normally `adaptive`).
        #[arg(long, value_parser = law_parser())]
        law: Option<LawKind>,
        /// Number of runs.
        #[arg(long)]
        runs: usize,
        /// Seed; the same seed gives the same runs.csv.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Smallest current speed, as a fraction of Ut.
        #[arg(long, value_name = "FRACTION", default_value_t = McRanges::default().min_current_fraction)]
        min_current_fraction: f64,
        /// Largest current speed, as a fraction of Ut.
        #[arg(long, value_name = "FRACTION", default_value_t = McRanges::default().max_current_fraction)]
        max_current_fraction: f64,
        /// Start within this distance of the first waypoint, m.
        #[arg(long, value_name = "M", default_value_t = McRanges::default().max_offset_m)]
        max_offset: f64,
        /// Start heading within gamma_p +- this, degrees (180: any).
        #[arg(long, value_name = "DEG", default_value_t = McRanges::default().max_heading_error_deg)]
        max_heading_error_deg: f64,
        /// Convergence must hold for at least this long before the end, s.
        #[arg(long, value_name = "S", default_value_t = McRanges::default().hold_s)]
        hold: f64,
        /// Output folder for runs.csv, summary.json and map.png.
        #[arg(long)]
        out: PathBuf,
    },
}

/// The two nodes.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum NodeKind {
    /// guidance_node (los_guidance).
    Guidance,
    /// vessel_sim_node (vessel_sim).
    VesselSim,
}

/// Scenario options; each overrides the scenario file (default: Section VI).
#[derive(Args, Debug, Clone, Default)]
struct ScenarioArgs {
    /// Scenario YAML file (default: the paper's Section VI).
    #[arg(long, value_name = "FILE.yaml")]
    scenario: Option<PathBuf>,
    /// Current speed Uc, m/s.
    #[arg(long, value_name = "M_S")]
    current_speed: Option<f64>,
    /// Current direction beta_c (flowing toward), degrees from North.
    #[arg(long, value_name = "DEG", allow_hyphen_values = true)]
    current_direction_deg: Option<f64>,
    /// Waypoints as "N,E;N,E;...", metres NED.
    #[arg(long, value_name = "N,E;N,E;...", allow_hyphen_values = true)]
    waypoints: Option<String>,
    /// Start pose as "N,E,HEADING_DEG".
    #[arg(long, value_name = "N,E,HEADING_DEG", allow_hyphen_values = true)]
    start: Option<String>,
    /// Virtual particle speed Ut, m/s.
    #[arg(long, value_name = "M_S")]
    virtual_speed: Option<f64>,
    /// Lookahead distance Delta, m.
    #[arg(long, value_name = "M")]
    lookahead: Option<f64>,
    /// Simulated time, s.
    #[arg(long, value_name = "S")]
    duration: Option<f64>,
    /// Guidance step, s.
    #[arg(long, value_name = "S")]
    dt: Option<f64>,
    /// Vessel model.
    #[arg(long, value_parser = vessel_parser())]
    vessel: Option<VesselKind>,
    /// Hull file (as msg_config/vessels/otter.yaml): the 3-DOF hull model
    /// with this hull (implies --vessel otter).
    #[arg(long, value_name = "FILE.yaml")]
    vessel_file: Option<PathBuf>,
    /// Lower limit on the surge reference u_rd of the paper's law, m/s
    /// (default: the scenario's, else see --no-surge-limits).
    #[arg(long, value_name = "M_S")]
    u_rd_min: Option<f64>,
    /// Upper limit on the surge reference u_rd of the paper's law, m/s
    /// (default: the scenario's, else see --no-surge-limits).
    #[arg(long, value_name = "M_S")]
    u_rd_max: Option<f64>,
    /// Keep the paper's unlimited surge reference u_rd. By default, when
    /// neither the scenario nor --u-rd-min / --u-rd-max sets a limit, u_rd is
    /// limited as guidance_node limits it ([0, 20] m/s; montecarlo: [0, 2 Ut]):
    /// eq. (37) grows with kx xe, so a start far behind the particle commands
    /// tens of m/s and one more than Ut/kx ahead of it commands astern speed.
    #[arg(long)]
    no_surge_limits: bool,
}

/// Reads a hull file; an unreadable or invalid one ends the program with one
/// line on stderr and exit code 2, as a bad argument does.
fn load_vessel_file(path: &std::path::Path) -> HullParams {
    read_hull_file(path).unwrap_or_else(|e| {
        eprintln!("error: --vessel-file {}: {}", path.display(), one_line(&e));
        std::process::exit(2)
    })
}

fn parse_numbers(text: &str, what: &str) -> Result<Vec<f64>> {
    text.split(',')
        .map(|t| {
            t.trim()
                .parse::<f64>()
                .with_context(|| format!("{what}: `{t}` is not a number"))
        })
        .collect()
}

impl ScenarioArgs {
    /// As [`ScenarioArgs::build`], and unless `--no-surge-limits`, the
    /// guidance node's default limits on u_rd when the scenario and the
    /// options set none (so no vessel mode is commanded astern or at tens
    /// of m/s).
    fn build_with_node_surge_limits(&self) -> Result<Scenario> {
        self.with_node_surge_limits(self.build()?)
    }

    /// As [`ScenarioArgs::build_with_node_surge_limits`], with the scenario
    /// file `default_yaml` when `--scenario` is not given.
    fn build_with_node_surge_limits_from(&self, default_yaml: &str) -> Result<Scenario> {
        let base = match &self.scenario {
            Some(_) => None,
            None => Some(Scenario::from_yaml(default_yaml).context("built-in scenario")?),
        };
        self.with_node_surge_limits(self.build_on(base)?)
    }

    fn with_node_surge_limits(&self, mut s: Scenario) -> Result<Scenario> {
        let g = &mut s.guidance;
        if !self.no_surge_limits && g.u_rd_min_m_s.is_none() && g.u_rd_max_m_s.is_none() {
            let node = GuidanceConfig::default().law;
            g.u_rd_min_m_s = node.u_rd_min_m_s;
            g.u_rd_max_m_s = node.u_rd_max_m_s;
            s.validate()?;
        }
        Ok(s)
    }

    fn build(&self) -> Result<Scenario> {
        self.build_on(None)
    }

    /// The scenario: `--scenario`, else `base`, else Section VI; with the
    /// options applied.
    fn build_on(&self, base: Option<Scenario>) -> Result<Scenario> {
        let mut s = match (&self.scenario, base) {
            (Some(path), _) => {
                let text = std::fs::read_to_string(path)
                    .with_context(|| format!("cannot read scenario {}", path.display()))?;
                Scenario::from_yaml(&text)
                    .with_context(|| format!("scenario {}", path.display()))?
            }
            (None, Some(base)) => base,
            (None, None) => Scenario::section_vi(),
        };
        if let Some(v) = self.current_speed {
            s.current.speed_m_s = v;
        }
        if let Some(v) = self.current_direction_deg {
            s.current.direction_deg = v;
        }
        if let Some(text) = &self.waypoints {
            s.waypoints_ned = text
                .split(';')
                .filter(|t| !t.trim().is_empty())
                .map(
                    |pair| match parse_numbers(pair, "--waypoints")?.as_slice() {
                        [n, e] => Ok([*n, *e]),
                        _ => bail!("--waypoints: `{pair}` is not N,E"),
                    },
                )
                .collect::<Result<_>>()?;
        }
        if let Some(text) = &self.start {
            match parse_numbers(text, "--start")?.as_slice() {
                [n, e, h] => {
                    s.start.north_m = *n;
                    s.start.east_m = *e;
                    s.start.heading_deg = *h;
                }
                _ => bail!("--start: `{text}` is not N,E,HEADING_DEG"),
            }
        }
        if let Some(v) = self.virtual_speed {
            s.guidance.virtual_speed_m_s = v;
            s.los.iter_mut().for_each(|p| p.virtual_speed_m_s = v);
            s.ilos.iter_mut().for_each(|p| p.virtual_speed_m_s = v);
            s.alos.iter_mut().for_each(|p| p.virtual_speed_m_s = v);
        }
        if let Some(v) = self.lookahead {
            s.guidance.lookahead_m = v;
            s.los.iter_mut().for_each(|p| p.lookahead_m = v);
            s.ilos.iter_mut().for_each(|p| p.lookahead_m = v);
            s.alos.iter_mut().for_each(|p| p.lookahead_m = v);
        }
        if let Some(v) = self.duration {
            s.duration_s = v;
        }
        if let Some(v) = self.dt {
            s.dt_s = v;
        }
        if let Some(v) = self.vessel {
            s.vessel = v;
        }
        if let Some(path) = &self.vessel_file {
            s.hull = Some(load_vessel_file(path));
            s.vessel = VesselKind::Otter;
        }
        if let Some(v) = self.u_rd_min {
            s.guidance.u_rd_min_m_s = Some(v);
        }
        if let Some(v) = self.u_rd_max {
            s.guidance.u_rd_max_m_s = Some(v);
        }
        s.validate()?;
        Ok(s)
    }
}

fn simulate(
    args: &ScenarioArgs,
    law: Option<LawKind>,
    out: &std::path::Path,
    mcap: &Option<PathBuf>,
) -> Result<()> {
    let mut scenario = args.build_with_node_surge_limits()?;
    if let Some(law) = law {
        scenario.law = law;
        scenario.validate()?;
    }
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let mut csv = TrajectoryWriter::create(&out.join("trajectory.csv"))?;
    let mut summary = SummaryBuilder::new(&scenario);
    let mut figures = FigureRecorder::new(&scenario);
    let mut mcap_out = bag_cmd::McapOut::create(mcap.as_deref(), &scenario)?;
    let mut hull = match scenario.vessel {
        VesselKind::Otter => Some(HullRecorder::new(
            &scenario,
            scenario.hull_sim()?.model().params().thrusters.len(),
        )),
        VesselKind::Ideal | VesselKind::Autopilot => None,
    };
    let mut write_err = None;
    adaptive_los_offline::run_with(&scenario, |s| {
        summary.push(s);
        figures.push(s);
        if let Some(h) = &mut hull {
            h.push(s);
        }
        if write_err.is_none() {
            write_err = csv.write(s).err();
        }
        mcap_out.write(s);
    })?;
    if let Some(e) = write_err {
        return Err(e.into());
    }
    csv.finish()?;
    mcap_out.finish()?;
    let summary = summary.finish().context("simulation produced no samples")?;
    write_summary(&out.join("summary.json"), &summary)?;
    if let Some(f) = &summary.feasibility {
        eprintln!("note: {}", f.note);
    }
    let title = if scenario.name.is_empty() {
        "Paper-style figures (Lekkas & Fossen 2014, Figs. 2-7)".to_string()
    } else {
        format!("{}: paper-style figures (Figs. 2-7)", scenario.name)
    };
    let drawing = plot::write_figures(
        &out.join("figures.png"),
        &out.join("figures.svg"),
        &figures.finish(),
        &title,
        &plot::figure_notes(&scenario, &summary),
    )?;
    warn_clipped(&out.join("figures.png"), &drawing);
    if let Some(h) = hull {
        let name = if scenario.name.is_empty() {
            "hull"
        } else {
            &scenario.name
        };
        let drawing = plot::write_hull_png(
            &out.join("hull.png"),
            &h.finish(),
            &format!(
                "{name}: {} on the 3-DOF hull, Uc = {} m/s toward {}°",
                scenario.law, scenario.current.speed_m_s, scenario.current.direction_deg
            ),
        )?;
        warn_clipped(&out.join("hull.png"), &drawing);
    }
    let f = &summary.final_values;
    let current = match (f.current_speed_hat, f.current_direction_hat_deg) {
        (Some(speed), Some(dir)) => {
            format!(", Uc_hat = {speed:.4} m/s, beta_c_hat = {dir:.2} deg")
        }
        _ => String::new(),
    };
    println!(
        "{}, t = {:.1} s: u_rd = {:.3} m/s, psi = {:.2} deg, beta = {:.2} deg, xe = {:.2e} m, ye = {:.2e} m{current}",
        summary.law, f.t, f.u_rd, f.psi_deg, f.beta_deg, f.xe, f.ye
    );
    println!("wrote {}", out.display());
    Ok(())
}

/// A figure whose axes cut data says so (the tests keep every figure whole;
/// this is for data they did not foresee).
fn warn_clipped(path: &std::path::Path, drawing: &plot::Drawing) {
    for c in &drawing.clipped {
        eprintln!("warning: {}: {c}", path.display());
    }
}

fn compare_laws(args: &ScenarioArgs, out: &std::path::Path) -> Result<()> {
    let scenario = args.build_with_node_surge_limits()?;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let runs = compare::compare(&scenario)?;
    let stats: Vec<_> = runs.iter().map(|r| r.stats).collect();
    write_comparison(&out.join("comparison.csv"), &stats)?;
    let drawing = plot::write_comparison_png(
        &out.join("comparison.png"),
        &runs,
        &scenario,
        &format!(
            "All laws on `{}`: Uc = {} m/s toward {}°",
            scenario.name, scenario.current.speed_m_s, scenario.current.direction_deg
        ),
    )?;
    warn_clipped(&out.join("comparison.png"), &drawing);
    print!("{}", markdown_table(&stats));
    println!("wrote {}", out.display());
    Ok(())
}

fn sideslip_ablation(args: &ScenarioArgs, out: &std::path::Path) -> Result<()> {
    let scenario =
        args.build_with_node_surge_limits_from(adaptive_los_offline::OTTER_SCENARIO_YAML)?;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let runs = sideslip::ablation(&scenario)?;
    write_sideslip(&out.join("sideslip.csv"), &runs)?;
    let drawing = plot::write_sideslip_png(
        &out.join("sideslip.png"),
        &runs,
        &scenario,
        &format!(
            "eq. (15) with and without beta_r on `{}`: Uc = {} m/s toward {}°",
            scenario.name, scenario.current.speed_m_s, scenario.current.direction_deg
        ),
    )?;
    warn_clipped(&out.join("sideslip.png"), &drawing);
    print!("{}", sideslip_markdown_table(&runs));
    println!("wrote {}", out.display());
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn monte_carlo(
    args: &ScenarioArgs,
    law: Option<LawKind>,
    runs: usize,
    seed: u64,
    ranges: McRanges,
    out: &std::path::Path,
) -> Result<()> {
    let mut base = args.build()?;
    if let Some(law) = law {
        base.law = law;
    }
    if !args.no_surge_limits {
        montecarlo::default_surge_limits(&mut base);
    }
    let cfg = McConfig {
        runs,
        seed,
        base,
        ranges,
    };
    cfg.validate()?;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let bar = indicatif::ProgressBar::new(runs as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{elapsed_precise} [{wide_bar}] {pos}/{len} runs, eta {eta}",
        )
        .context("progress bar template")?,
    );
    let started = std::time::Instant::now();
    let results = montecarlo::run_all(&cfg, &|| bar.inc(1))?;
    bar.finish_and_clear();
    let elapsed = started.elapsed();
    let summary = montecarlo::summarize(&cfg, &results);
    write_mc_runs(&out.join("runs.csv"), &results)?;
    write_mc_summary(&out.join("summary.json"), &summary)?;
    let map = out.join("map.png");
    warn_clipped(&map, &plot::write_map_png(&map, &results, &summary)?);
    let p = &summary.convergence_time_s;
    let fmt = |v: Option<f64>| v.map_or_else(|| "-".to_string(), |v| format!("{v:.1} s"));
    println!(
        "{} runs of {} in {:.1} s on {} threads: {} converged ({:.1} %), convergence time p50 {}, p95 {}, max {}",
        summary.runs,
        summary.law,
        elapsed.as_secs_f64(),
        rayon::current_num_threads(),
        summary.converged,
        100.0 * summary.convergence_rate,
        fmt(p.p50),
        fmt(p.p95),
        fmt(p.max)
    );
    println!("wrote {}", out.display());
    Ok(())
}

/// Runs a node in this process, with the node's own exit codes (and its
/// own console logger).
fn node_main(name: &str, args: &[String], run: fn(Vec<String>) -> Result<(), NodeError>) -> ! {
    let argv = std::iter::once(name.to_string())
        .chain(args.iter().cloned())
        .collect();
    exit_with(name, run(argv))
}

fn demo(
    duration_s: f64,
    time_scale: f64,
    log_dir: Option<PathBuf>,
    vessel: DemoVessel,
) -> Result<()> {
    if !(duration_s > 0.0 && time_scale > 0.0) {
        bail!("--duration and --time-scale must be > 0");
    }
    let log_dir = log_dir.unwrap_or_else(|| {
        std::env::temp_dir().join(format!("adaptive_los_demo_{}", std::process::id()))
    });
    let what = match vessel {
        DemoVessel::Autopilot => "Section VI",
        DemoVessel::Otter => "Otter route (3-DOF hull)",
    };
    println!(
        "{what} closed loop over DDS: vessel_sim and los_guidance as separate processes, \
         {duration_s} s simulated at {time_scale}x (about {:.0} s)",
        duration_s / time_scale
    );
    let opts = DemoOptions {
        exe: std::env::current_exe().context("cannot find this executable")?,
        duration_s,
        time_scale,
        log_dir: log_dir.clone(),
        progress: true,
        vessel,
    };
    let r = run_demo(&opts)?;
    println!("{}", final_table(&r, vessel));
    println!("node logs: {}", log_dir.display());
    Ok(())
}

fn main() -> Result<()> {
    let cli = Cli::parse();
    match &cli.command {
        Command::GuidanceNode { args } => node_main("guidance_node", args, guidance_main),
        Command::VesselSimNode { args } => node_main("vessel_sim_node", args, sim_main),
        _ => {}
    }
    // The nodes' console (RUST_LOG, the harmless upstream lines demoted).
    cli::init_logging(&cli::LogLevels::default());
    match &cli.command {
        Command::Demo {
            duration,
            time_scale,
            log_dir,
            vessel,
        } => demo(
            duration.unwrap_or(vessel.default_duration_s()),
            *time_scale,
            log_dir.clone(),
            *vessel,
        ),
        Command::GuidanceNode { .. } | Command::VesselSimNode { .. } => Ok(()),
        Command::ParamsFile { node } => {
            print!(
                "{}",
                match node {
                    NodeKind::Guidance => GuidanceConfig::params_file(),
                    NodeKind::VesselSim => SimConfig::params_file(),
                }
            );
            Ok(())
        }
        Command::Simulate {
            scenario,
            law,
            out,
            mcap,
        } => simulate(scenario, *law, out, mcap),
        Command::Plot(args) => bag_cmd::plot(&args.bag, &args.out),
        Command::Compare { scenario, out } => compare_laws(scenario, out),
        Command::Sideslip { scenario, out } => sideslip_ablation(scenario, out),
        Command::Tune(args) => tune::run(args, load_vessel_file),
        Command::Montecarlo {
            scenario,
            law,
            runs,
            seed,
            min_current_fraction,
            max_current_fraction,
            max_offset,
            max_heading_error_deg,
            hold,
            out,
        } => monte_carlo(
            scenario,
            *law,
            *runs,
            *seed,
            McRanges {
                min_current_fraction: *min_current_fraction,
                max_current_fraction: *max_current_fraction,
                max_offset_m: *max_offset,
                max_heading_error_deg: *max_heading_error_deg,
                hold_s: *hold,
            },
            out,
        ),
    }
}
