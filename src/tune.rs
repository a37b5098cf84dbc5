//! `adaptive_los tune`: the guidance node's gains for a hull, proposed by
//! the rules of `adaptive_los_studies::tune` (docs/TUNING.md) and checked
//! by a Monte Carlo on that hull; writes a `--params-file` and a figure.

use std::path::{Path, PathBuf};

use adaptive_los::adaptive_los_core::vessel::hull::otter::otter;
use adaptive_los::adaptive_los_core::HullParams;
use adaptive_los_logic::guidance::GuidanceConfig;
use adaptive_los_offline::{Scenario, OTTER_SCENARIO_YAML};
use adaptive_los_report::plot;
use adaptive_los_report::write_mc_summary;
use adaptive_los_studies::montecarlo::McSummary;
use adaptive_los_studies::tune::{
    autopilot_for, propose_with_lookahead_scale, verification_scenario, verify, HullLimits,
    Proposal, LOOKAHEAD_SEARCH_FACTOR,
};
use anyhow::{bail, Context, Result};
use clap::Args;

/// `adaptive_los tune` options.
#[derive(Args)]
pub struct TuneArgs {
    /// Hull file (msg_config/vessels/otter.yaml is the format; default:
    /// the built-in Otter).
    #[arg(long, value_name = "FILE")]
    pub vessel_file: Option<PathBuf>,
    /// Strongest current to expect, any direction, m/s.
    #[arg(long, value_name = "M_S")]
    pub max_current: f64,
    /// Output folder: guidance_node.yaml, tune.png, verification.json and
    /// scenario.yaml (the checked scenario, for `simulate --scenario`).
    #[arg(long, default_value = "out/tune")]
    pub out: PathBuf,
    /// Monte Carlo runs of the check.
    #[arg(long, default_value_t = 200)]
    pub runs: usize,
    /// Seed of the check.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Largest yaw rate the vessel's autopilot commands, deg/s (default:
    /// 15, the simulator's hull autopilot).
    #[arg(long, value_name = "DEG_S")]
    pub yaw_rate_max: Option<f64>,
}

/// Share of the check's runs that must converge for the proposal to pass.
pub const PASS_RATE: f64 = 0.9;

/// Longer lookaheads the check tries when the rules' one fails.
pub const LOOKAHEAD_SEARCH_STEPS: usize = 5;

/// The tuning of one hull: what the rules proposed and how it flew.
pub struct Tuned {
    /// The rules' proposal.
    pub proposal: Proposal,
    /// The Monte Carlo of the proposal on the hull.
    pub summary: McSummary,
}

/// The command: [`tune`], the rules and the check on stdout, and an error
/// (exit 1) when the check fails.
///
/// # Errors
/// As [`tune`], and a failed check (the files are written).
pub fn run(args: &TuneArgs, load: impl Fn(&Path) -> HullParams) -> Result<()> {
    let t = tune(args, load)?;
    for (name, rule) in &t.proposal.rules {
        println!("{name:>18}: {rule}");
    }
    print!("{}", check_line(&t.summary));
    println!("wrote {}", args.out.display());
    if t.summary.convergence_rate < PASS_RATE {
        bail!(
            "the check failed: {:.1} % of {} runs converged, at least {:.0} % wanted \
             ({} shows where); the files are written for inspection",
            100.0 * t.summary.convergence_rate,
            t.summary.runs,
            100.0 * PASS_RATE,
            args.out.join("tune.png").display()
        );
    }
    Ok(())
}

/// Proposes and checks; writes `guidance_node.yaml`, `tune.png` and
/// `verification.json` into `args.out`.
///
/// # Errors
/// A bad hull file, a current the hull cannot outrun, or a file that
/// cannot be written.
pub fn tune(args: &TuneArgs, load: impl Fn(&Path) -> HullParams) -> Result<Tuned> {
    let file = args.vessel_file.as_deref();
    let hull = file.map(&load);
    let params = hull.clone().unwrap_or_else(otter);
    // The hull autopilot of the Otter route (the simulator's), free to
    // command the hull's own top speed: u_rd_max is the proposal's.
    let base = Scenario::from_yaml(OTTER_SCENARIO_YAML)
        .context("built-in Otter scenario")?
        .hull_autopilot;
    let mut autopilot = autopilot_for(&params, base);
    if let Some(deg_s) = args.yaw_rate_max {
        autopilot.yaw_rate_max_rad_s = deg_s.to_radians();
    }
    let limits = HullLimits::of(&params, &autopilot);
    autopilot.surge_max_m_s = limits.top_speed_m_s;
    // The rules' lookahead first; while the check fails, a longer one
    // (a slower LOS loop), up to LOOKAHEAD_SEARCH_STEPS times.
    let mut scale = 1.0;
    let mut tried = Vec::new();
    let (proposal, scenario, runs, summary) = loop {
        let proposal = propose_with_lookahead_scale(&limits, args.max_current, scale)?;
        let scenario =
            verification_scenario(hull.clone(), autopilot, proposal.params, &params.name);
        let (runs, summary) = verify(&scenario, args.max_current, args.runs, args.seed)?;
        let passed = summary.convergence_rate >= PASS_RATE;
        if passed || tried.len() == LOOKAHEAD_SEARCH_STEPS {
            break (proposal, scenario, runs, summary);
        }
        tried.push((proposal.params.lookahead_m, summary.convergence_rate));
        scale *= LOOKAHEAD_SEARCH_FACTOR;
    };
    let mut proposal = proposal;
    if !tried.is_empty() {
        let failed: Vec<String> = tried
            .iter()
            .map(|(d, rate)| format!("{d} m: {:.0} %", 100.0 * rate))
            .collect();
        proposal.rules.push((
            "lookahead search",
            format!(
                "the check failed with {} converged, so Delta grew by {LOOKAHEAD_SEARCH_FACTOR}x per try",
                failed.join(", ")
            ),
        ));
    }

    let out = &args.out;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let source = file.map_or("the built-in Otter".to_string(), |p| {
        p.display().to_string()
    });
    let yaml = out.join("guidance_node.yaml");
    std::fs::write(
        &yaml,
        params_file(&proposal, &summary, &params.name, &source),
    )
    .with_context(|| format!("cannot write {}", yaml.display()))?;
    let png = out.join("tune.png");
    let title = format!(
        "tune: {} in currents up to {} m/s: {:.1} % of {} runs converged",
        params.name,
        args.max_current,
        100.0 * summary.convergence_rate,
        summary.runs
    );
    let drawing = plot::write_map_png_titled(&png, &runs, &summary, &title)?;
    for c in &drawing.clipped {
        eprintln!("warning: {}: {c}", png.display());
    }
    write_mc_summary(&out.join("verification.json"), &summary)?;
    // The scenario the check varied, to fly one case again with
    // `simulate --scenario` (its current set by --current-speed etc.).
    let scenario_yaml = out.join("scenario.yaml");
    std::fs::write(
        &scenario_yaml,
        serde_yaml_ng::to_string(&scenario).context("scenario as YAML")?,
    )
    .with_context(|| format!("cannot write {}", scenario_yaml.display()))?;
    Ok(Tuned { proposal, summary })
}

/// The proposal as the node's parameter file: every parameter (the rest at
/// the node's defaults, no path), under a header that gives each rule with
/// its numbers and the check's outcome.
pub fn params_file(p: &Proposal, check: &McSummary, hull: &str, source: &str) -> String {
    let l = &p.limits;
    let mut header = format!(
        "Parameters of guidance_node (node `los_guidance`) proposed by `adaptive_los tune`\n\
         for the hull `{hull}` ({source}): L = {} m, top speed {:.2} m/s, yaw rate up to\n\
         {:.1} deg/s, time constants {} s (surge) and {:.2} s (yaw); currents up to\n\
         {} m/s in any direction. Rules (docs/TUNING.md), with their numbers:\n",
        l.length_m,
        l.top_speed_m_s,
        l.yaw_rate_max_rad_s.to_degrees(),
        l.surge_time_constant_s,
        l.yaw_time_constant_s,
        p.max_current_m_s
    );
    for (name, rule) in &p.rules {
        header.push_str(&format!("  {name}: {rule}\n"));
    }
    header.push_str(&check_line(check));
    if check.convergence_rate < PASS_RATE {
        header.push_str(&format!(
            "THE CHECK FAILED (fewer than {:.0} % converged): do not fly these gains as they\n\
             are; see docs/TUNING.md, \"When the check fails\".\n",
            100.0 * PASS_RATE
        ));
    }
    header.push_str(
        "No path: the node waits for one on guidance/path (or set waypoints); it stops at\n\
         the end of the route. Units in brackets and in the names; frames: local NED.\n\
         \n  guidance_node --ros-args --params-file guidance_node.yaml\n",
    );
    let config = GuidanceConfig {
        law: p.params,
        ..GuidanceConfig::default()
    };
    config.params_file_of(&header)
}

/// One line on the Monte Carlo check.
pub fn check_line(s: &McSummary) -> String {
    let worst = |w: &Option<adaptive_los_studies::montecarlo::Worst>| {
        w.as_ref()
            .map_or("-".to_string(), |w| format!("{:.3}", w.value))
    };
    format!(
        "Checked on that hull by a Monte Carlo of {} runs (seed {}): {:.1} % converged;\n\
         worst final position error {} m, worst final current error {} m/s.\n",
        s.runs,
        s.seed,
        100.0 * s.convergence_rate,
        worst(&s.worst_final_position_error_m),
        worst(&s.worst_current_velocity_error_m_s),
    )
}
