//! Monte Carlo robustness study: many runs of one scenario with the current
//! speed, current direction, initial position and initial heading drawn at
//! random, run in parallel (rayon), each run streamed through a small
//! accumulator so that no trajectory is stored.
//!
//! Deterministic for a given seed: run `i` draws its inputs from a ChaCha8
//! generator seeded with `seed` on stream `i`, independent of the thread
//! that runs it, and results are returned in index order.
//!
//! Pure: no I/O (the files are written by the report layer; the progress
//! bar is the caller's `on_done` callback).

use adaptive_los_core::angle::wrap_to_pi;
use adaptive_los_core::error::check;
use adaptive_los_core::frames::VectorNed;
use adaptive_los_core::{LawKind, LawParams};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use adaptive_los_offline::{Sample, Scenario, SimError, SinceTime};

/// The ranges the inputs are drawn from, uniformly.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct McRanges {
    /// Current speed from this fraction of Ut...
    pub min_current_fraction: f64,
    /// ... to this fraction of Ut.
    pub max_current_fraction: f64,
    /// Start position uniform over a disc of this radius around the first
    /// waypoint, metres.
    pub max_offset_m: f64,
    /// Start heading gamma_p + uniform(-this, +this), degrees (180: any).
    pub max_heading_error_deg: f64,
    /// A run has converged when hypot(xe, ye) < 0.1 m holds from some time
    /// to the end and that time is at least this long before the end, s.
    pub hold_s: f64,
}

impl Default for McRanges {
    /// Current up to 0.9 Ut in any direction, start within 50 m of the first
    /// waypoint with any heading, convergence held for the last 25 s.
    fn default() -> Self {
        Self {
            min_current_fraction: 0.0,
            max_current_fraction: 0.9,
            max_offset_m: 50.0,
            max_heading_error_deg: 180.0,
            hold_s: 25.0,
        }
    }
}

/// A whole study.
#[derive(Debug, Clone, PartialEq)]
pub struct McConfig {
    /// Number of runs.
    pub runs: usize,
    /// Seed of the study.
    pub seed: u64,
    /// The scenario every run starts from (its law, path, tuning, duration,
    /// step and vessel); current and start pose are replaced per run.
    pub base: Scenario,
    /// Input ranges.
    pub ranges: McRanges,
}

impl McConfig {
    /// Checks the ranges and the base scenario.
    ///
    /// # Errors
    /// An invalid range, or an invalid scenario.
    pub fn validate(&self) -> Result<(), SimError> {
        let r = &self.ranges;
        check(
            "min_current_fraction",
            r.min_current_fraction,
            r.min_current_fraction >= 0.0,
            "must be >= 0",
        )?;
        check(
            "max_current_fraction",
            r.max_current_fraction,
            r.max_current_fraction >= r.min_current_fraction,
            "must be >= min_current_fraction",
        )?;
        check(
            "max_offset_m",
            r.max_offset_m,
            r.max_offset_m >= 0.0,
            "must be >= 0",
        )?;
        check(
            "max_heading_error_deg",
            r.max_heading_error_deg,
            (0.0..=180.0).contains(&r.max_heading_error_deg),
            "must lie in [0, 180]",
        )?;
        check("hold_s", r.hold_s, r.hold_s >= 0.0, "must be >= 0")?;
        self.base.validate()
    }

    fn virtual_speed_m_s(&self) -> f64 {
        self.base.law_params().virtual_speed_m_s()
    }

    fn gamma_p_rad(&self) -> Result<f64, SimError> {
        Ok(self.base.path()?.gamma_p_rad(0))
    }
}

/// Sets the paper's law's surge limits to [0, 2 Ut] when the scenario sets
/// neither. Eq. (37) grows with kx xe without bound: a start 50 m behind
/// the particle commands over 25 m/s (times sqrt(1 + xi_t^2)), and a start
/// more than Ut / kx ahead commands astern speed, which the kinematic vessel
/// follows literally (beta_r flips by pi). A real vessel saturates; the
/// limits (with the law's theta_x anti-windup) model that, so that the study
/// maps the current, not the start offset.
pub fn default_surge_limits(base: &mut Scenario) {
    let g = &mut base.guidance;
    if g.u_rd_min_m_s.is_none() && g.u_rd_max_m_s.is_none() {
        g.u_rd_min_m_s = Some(0.0);
        g.u_rd_max_m_s = Some(2.0 * g.virtual_speed_m_s);
    }
}

/// The drawn inputs of one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct McInput {
    /// Uc, m/s.
    pub current_speed_m_s: f64,
    /// beta_c (flowing toward), degrees in (-180, 180].
    pub current_direction_deg: f64,
    /// beta_c - gamma_p of the first segment, degrees in (-180, 180].
    pub direction_rel_path_deg: f64,
    /// True theta_x on the first segment, eq. (13), m/s.
    pub theta_x_m_s: f64,
    /// True theta_y on the first segment, eq. (13), m/s.
    pub theta_y_m_s: f64,
    /// Start North, m.
    pub start_north_m: f64,
    /// Start East, m.
    pub start_east_m: f64,
    /// Start heading, degrees in (-180, 180].
    pub start_heading_deg: f64,
}

/// What one run produced.
#[derive(Debug, Clone, PartialEq)]
pub struct McOutcome {
    /// See [`McRanges::hold_s`].
    pub converged: bool,
    /// First time after which hypot(xe, ye) < 0.1 m holds to the end, s.
    pub convergence_time_s: Option<f64>,
    /// xe at the end, m.
    pub final_xe_m: f64,
    /// ye at the end, m.
    pub final_ye_m: f64,
    /// |Uc_hat - Uc| at the end, m/s (law with a current estimate only).
    pub current_speed_error_m_s: Option<f64>,
    /// |V_hat - V| (NED vector) at the end, m/s (law with a current
    /// estimate only).
    pub current_velocity_error_m_s: Option<f64>,
    /// |theta_y_hat| sits at the projection bound M_theta at the end: the
    /// cross-path current exceeds what the law may cancel.
    pub theta_y_hat_at_bound: bool,
    /// |alpha_y| sits at its saturation Delta v_max (eq. 27) at the end.
    pub alpha_y_saturated: bool,
    /// The follow check found the hull slower than u_rd within the last
    /// [`McRanges::hold_s`] of the run (docs/EQUATIONS.md 10.1).
    pub hull_slow_late: bool,
    /// The heading was more than `follow_heading_tol_rad` off psi_d
    /// within the last [`McRanges::hold_s`] of the run.
    pub heading_lag_late: bool,
    /// The vessel's speed through the water, hypot(ur, vr), is below Ut / 2
    /// at the end (a current along the final segment).
    pub low_relative_speed: bool,
    /// The run stopped on this guidance error.
    pub error: Option<String>,
}

/// Why a run did not converge, in the order the causes are checked.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FailureCause {
    /// A guidance step failed (an input out of range).
    Error,
    /// |theta_y_hat| ends at the projection bound M_theta: the cross-path
    /// current is larger than the law may cancel.
    ThetaYHatAtBound,
    /// alpha_y ends saturated (eq. 27): cancelling theta_y would need a
    /// crab angle beyond atan(v_max).
    AlphaYSaturated,
    /// The hull did not make u_rd (eq. (38) assumes u_r = u_rd) within the
    /// last `hold_s` of the run: Ut, plus what the along-track current
    /// takes away, is above what the hull makes.
    HullSlow,
    /// The heading lagged psi_d (eq. (16) assumes psi = psi_d) within the
    /// last `hold_s`: turns sharper than the hull turns, or a current the
    /// crab angle cannot meet.
    HeadingLag,
    /// The vessel moves through the water at less than Ut / 2 at the end
    /// (a current along the final segment): the rate of the cross-track
    /// observer and of (16), k1 + Ur / sqrt(Delta^2 + e^2), falls with Ur,
    /// so the run settles slower than it lasts. Not an assumption of
    /// Theorem 1 broken, the margin of one (|theta_y| < Ur) thin.
    LowRelativeSpeed,
    /// None of the above: still converging, or settled too late, within
    /// the run.
    NotSettled,
}

impl FailureCause {
    /// The snake_case name used in `runs.csv` and `summary.json`.
    pub fn name(self) -> &'static str {
        match self {
            FailureCause::Error => "error",
            FailureCause::ThetaYHatAtBound => "theta_y_hat_at_bound",
            FailureCause::AlphaYSaturated => "alpha_y_saturated",
            FailureCause::HullSlow => "hull_slow",
            FailureCause::HeadingLag => "heading_lag",
            FailureCause::LowRelativeSpeed => "low_relative_speed",
            FailureCause::NotSettled => "not_settled",
        }
    }

    /// Every cause, in the order they are checked.
    pub const ALL: [FailureCause; 7] = [
        FailureCause::Error,
        FailureCause::ThetaYHatAtBound,
        FailureCause::AlphaYSaturated,
        FailureCause::HullSlow,
        FailureCause::HeadingLag,
        FailureCause::LowRelativeSpeed,
        FailureCause::NotSettled,
    ];
}

impl McOutcome {
    /// Why the run failed; `None` when it converged.
    pub fn failure(&self) -> Option<FailureCause> {
        if self.converged {
            None
        } else if self.error.is_some() {
            Some(FailureCause::Error)
        } else if self.theta_y_hat_at_bound {
            Some(FailureCause::ThetaYHatAtBound)
        } else if self.alpha_y_saturated {
            Some(FailureCause::AlphaYSaturated)
        } else if self.hull_slow_late {
            Some(FailureCause::HullSlow)
        } else if self.heading_lag_late {
            Some(FailureCause::HeadingLag)
        } else if self.low_relative_speed {
            Some(FailureCause::LowRelativeSpeed)
        } else {
            Some(FailureCause::NotSettled)
        }
    }
}

/// Failed runs per [`FailureCause`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct FailureCounts {
    /// [`FailureCause::Error`].
    pub error: usize,
    /// [`FailureCause::ThetaYHatAtBound`].
    pub theta_y_hat_at_bound: usize,
    /// [`FailureCause::AlphaYSaturated`].
    pub alpha_y_saturated: usize,
    /// [`FailureCause::HullSlow`].
    pub hull_slow: usize,
    /// [`FailureCause::HeadingLag`].
    pub heading_lag: usize,
    /// [`FailureCause::LowRelativeSpeed`].
    pub low_relative_speed: usize,
    /// [`FailureCause::NotSettled`].
    pub not_settled: usize,
}

/// One run: index, inputs, outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct McRun {
    /// Index in the study (also the RNG stream).
    pub index: usize,
    /// Inputs.
    pub input: McInput,
    /// Outcome.
    pub outcome: McOutcome,
}

/// Draws the inputs of run `index`.
///
/// # Errors
/// An invalid base path.
pub fn sample_input(cfg: &McConfig, index: usize) -> Result<McInput, SimError> {
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    rng.set_stream(index as u64);
    let r = &cfg.ranges;
    let ut = cfg.virtual_speed_m_s();
    let gamma_p = cfg.gamma_p_rad()?;
    let uniform = |rng: &mut ChaCha8Rng, lo: f64, hi: f64| lo + (hi - lo) * rng.random::<f64>();
    let speed = ut * uniform(&mut rng, r.min_current_fraction, r.max_current_fraction);
    let direction = wrap_to_pi(uniform(&mut rng, -180.0, 180.0).to_radians());
    let radius = r.max_offset_m * rng.random::<f64>().sqrt();
    let bearing = uniform(&mut rng, -std::f64::consts::PI, std::f64::consts::PI);
    let heading_err = uniform(&mut rng, -r.max_heading_error_deg, r.max_heading_error_deg);
    let wp0 = cfg
        .base
        .waypoints_ned
        .first()
        .copied()
        .unwrap_or([0.0, 0.0]);
    let rel = wrap_to_pi(direction - gamma_p);
    Ok(McInput {
        current_speed_m_s: speed,
        current_direction_deg: direction.to_degrees(),
        direction_rel_path_deg: rel.to_degrees(),
        theta_x_m_s: speed * rel.cos(),
        theta_y_m_s: speed * rel.sin(),
        start_north_m: wp0[0] + radius * bearing.cos(),
        start_east_m: wp0[1] + radius * bearing.sin(),
        start_heading_deg: wrap_to_pi(gamma_p + heading_err.to_radians()).to_degrees(),
    })
}

/// The base scenario with the current and start pose of `input`.
pub fn scenario_for(cfg: &McConfig, input: &McInput) -> Scenario {
    let mut s = cfg.base.clone();
    s.current.speed_m_s = input.current_speed_m_s;
    s.current.direction_deg = input.current_direction_deg;
    s.start.north_m = input.start_north_m;
    s.start.east_m = input.start_east_m;
    s.start.heading_deg = input.start_heading_deg;
    s
}

/// Streams the samples of one run into an [`McOutcome`].
struct OutcomeBuilder {
    truth_ned: VectorNed,
    truth_speed: f64,
    theta_y_bound: Option<f64>,
    alpha_y_limit: Option<f64>,
    virtual_speed_m_s: f64,
    position: SinceTime,
    /// Last time the follow check found the hull slow / the heading off.
    hull_slow_t_s: Option<f64>,
    heading_off_t_s: Option<f64>,
    last: Option<Sample>,
}

impl OutcomeBuilder {
    fn new(s: &Scenario) -> Self {
        let (theta_y_bound, alpha_y_limit) = match s.law_params() {
            LawParams::Adaptive(p) => {
                (Some(p.theta_y_bound_m_s), Some(p.lookahead_m * p.alpha_sat))
            }
            _ => (None, None),
        };
        Self {
            truth_ned: s.current.velocity_ned_m_s(),
            truth_speed: s.current.speed_m_s,
            theta_y_bound,
            alpha_y_limit,
            virtual_speed_m_s: s.law_params().virtual_speed_m_s(),
            position: SinceTime::default(),
            hull_slow_t_s: None,
            heading_off_t_s: None,
            last: None,
        }
    }

    fn push(&mut self, s: &Sample) {
        let e = s.out.errors;
        self.position.update(s.t_s, e.xe_m.hypot(e.ye_m) < 0.1);
        if let Some(d) = s.out.adaptive() {
            if d.following.hull_slow {
                self.hull_slow_t_s = Some(s.t_s);
            }
            if d.following.heading_off {
                self.heading_off_t_s = Some(s.t_s);
            }
        }
        self.last = Some(*s);
    }

    fn finish(&self, duration_s: f64, hold_s: f64, error: Option<String>) -> McOutcome {
        let Some(s) = self.last else {
            return McOutcome {
                converged: false,
                convergence_time_s: None,
                final_xe_m: f64::NAN,
                final_ye_m: f64::NAN,
                current_speed_error_m_s: None,
                current_velocity_error_m_s: None,
                theta_y_hat_at_bound: false,
                alpha_y_saturated: false,
                hull_slow_late: false,
                heading_lag_late: false,
                low_relative_speed: false,
                error,
            };
        };
        let o = &s.out;
        let t = self.position.0.filter(|_| error.is_none());
        let near = |v: f64, limit: Option<f64>| limit.is_some_and(|l| v.abs() >= l * (1.0 - 1e-9));
        let late = |t: Option<f64>| t.is_some_and(|t| t > duration_s - hold_s);
        McOutcome {
            converged: t.is_some_and(|t| t <= duration_s - hold_s + 1e-9),
            convergence_time_s: t,
            final_xe_m: o.errors.xe_m,
            final_ye_m: o.errors.ye_m,
            current_speed_error_m_s: o.current().map(|c| (c.speed_m_s - self.truth_speed).abs()),
            current_velocity_error_m_s: o
                .current()
                .map(|c| (c.velocity_ned_m_s - self.truth_ned).norm()),
            theta_y_hat_at_bound: o
                .adaptive()
                .is_some_and(|d| near(d.observer.theta_y_hat_m_s, self.theta_y_bound)),
            alpha_y_saturated: o
                .adaptive()
                .is_some_and(|d| near(d.alpha_y_m, self.alpha_y_limit)),
            hull_slow_late: late(self.hull_slow_t_s),
            heading_lag_late: late(self.heading_off_t_s),
            low_relative_speed: s.vessel.ur_m_s.hypot(s.vessel.vr_m_s)
                < 0.5 * self.virtual_speed_m_s,
            error,
        }
    }
}

/// Runs study member `index`. A guidance error ends that run (reported in
/// its outcome), not the study.
///
/// # Errors
/// An invalid base path (the same for every run).
pub fn run_one(cfg: &McConfig, index: usize) -> Result<McRun, SimError> {
    let input = sample_input(cfg, index)?;
    let outcome = outcome_of(cfg, &input);
    Ok(McRun {
        index,
        input,
        outcome,
    })
}

/// The outcome of the study's base scenario with these inputs (one row of
/// `runs.csv` reproduced, or a case of one's own).
pub fn outcome_of(cfg: &McConfig, input: &McInput) -> McOutcome {
    let scenario = scenario_for(cfg, input);
    let mut acc = OutcomeBuilder::new(&scenario);
    let error = adaptive_los_offline::run_with(&scenario, |s| acc.push(s))
        .err()
        .map(|e| e.to_string());
    acc.finish(scenario.duration_s, cfg.ranges.hold_s, error)
}

/// Runs the whole study on all cores; `on_done` is called once per finished
/// run, from any thread (for a progress bar). Results in index order.
///
/// # Errors
/// An invalid configuration.
pub fn run_all(cfg: &McConfig, on_done: &(dyn Fn() + Sync)) -> Result<Vec<McRun>, SimError> {
    cfg.validate()?;
    (0..cfg.runs)
        .into_par_iter()
        .map(|i| {
            let r = run_one(cfg, i);
            on_done();
            r
        })
        .collect()
}

/// Percentiles of the convergence times of the converged runs (nearest
/// rank), s.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Percentiles {
    /// Median.
    pub p50: Option<f64>,
    /// 90th percentile.
    pub p90: Option<f64>,
    /// 95th percentile.
    pub p95: Option<f64>,
    /// 99th percentile.
    pub p99: Option<f64>,
    /// Slowest.
    pub max: Option<f64>,
}

/// A worst value and the run it came from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Worst {
    /// The value.
    pub value: f64,
    /// Index of the run.
    pub run: usize,
}

/// Contents of the Monte Carlo `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct McSummary {
    /// Base scenario name.
    pub scenario: String,
    /// Law under study.
    pub law: LawKind,
    /// Number of runs.
    pub runs: usize,
    /// Seed.
    pub seed: u64,
    /// Ranges the inputs were drawn from.
    pub ranges: McRanges,
    /// Simulated time of each run, s.
    pub duration_s: f64,
    /// Step, s.
    pub dt_s: f64,
    /// Ut, m/s.
    pub virtual_speed_m_s: f64,
    /// M_theta of the paper's law, m/s (for the map's limit curve).
    pub theta_y_bound_m_s: f64,
    /// Runs that converged ([`McRanges::hold_s`]).
    pub converged: usize,
    /// converged / runs.
    pub convergence_rate: f64,
    /// Convergence-time percentiles over the converged runs.
    pub convergence_time_s: Percentiles,
    /// Largest final hypot(xe, ye) over all runs, m.
    pub worst_final_position_error_m: Option<Worst>,
    /// Largest final |xe| over all runs, m.
    pub worst_final_xe_m: Option<Worst>,
    /// Largest final |ye| over all runs, m.
    pub worst_final_ye_m: Option<Worst>,
    /// Largest final |V_hat - V| over all runs, m/s (null for a law without
    /// current estimate).
    pub worst_current_velocity_error_m_s: Option<Worst>,
    /// Largest final |V_hat - V| over the converged runs, m/s.
    pub worst_current_velocity_error_converged_m_s: Option<Worst>,
    /// Largest final |Uc_hat - Uc| over all runs, m/s.
    pub worst_current_speed_error_m_s: Option<Worst>,
    /// Failed runs by cause.
    pub failures: FailureCounts,
    /// Indices of the failed runs (at most 200).
    pub failed_runs: Vec<usize>,
}

fn percentile(sorted: &[f64], p: f64) -> Option<f64> {
    if sorted.is_empty() {
        return None;
    }
    let rank = ((p / 100.0) * sorted.len() as f64).ceil() as usize;
    Some(sorted[rank.clamp(1, sorted.len()) - 1])
}

fn worst<'a>(
    runs: impl Iterator<Item = &'a McRun>,
    f: impl Fn(&McRun) -> Option<f64>,
) -> Option<Worst> {
    runs.filter_map(|r| {
        f(r).filter(|v| !v.is_nan()).map(|v| Worst {
            value: v,
            run: r.index,
        })
    })
    .max_by(|a, b| a.value.total_cmp(&b.value))
}

/// Summarises a study.
pub fn summarize(cfg: &McConfig, runs: &[McRun]) -> McSummary {
    let converged: Vec<&McRun> = runs.iter().filter(|r| r.outcome.converged).collect();
    let mut times: Vec<f64> = converged
        .iter()
        .filter_map(|r| r.outcome.convergence_time_s)
        .collect();
    times.sort_by(f64::total_cmp);
    let failed: Vec<&McRun> = runs.iter().filter(|r| !r.outcome.converged).collect();
    let theta_y_bound_m_s = match cfg.base.law_params_for(LawKind::Adaptive) {
        LawParams::Adaptive(p) => p.theta_y_bound_m_s,
        _ => cfg.base.guidance.theta_y_bound_m_s,
    };
    McSummary {
        scenario: cfg.base.name.clone(),
        law: cfg.base.law,
        runs: runs.len(),
        seed: cfg.seed,
        ranges: cfg.ranges,
        duration_s: cfg.base.duration_s,
        dt_s: cfg.base.dt_s,
        virtual_speed_m_s: cfg.virtual_speed_m_s(),
        theta_y_bound_m_s,
        converged: converged.len(),
        convergence_rate: if runs.is_empty() {
            0.0
        } else {
            converged.len() as f64 / runs.len() as f64
        },
        convergence_time_s: Percentiles {
            p50: percentile(&times, 50.0),
            p90: percentile(&times, 90.0),
            p95: percentile(&times, 95.0),
            p99: percentile(&times, 99.0),
            max: times.last().copied(),
        },
        worst_final_position_error_m: worst(runs.iter(), |r| {
            Some(r.outcome.final_xe_m.hypot(r.outcome.final_ye_m))
        }),
        worst_final_xe_m: worst(runs.iter(), |r| Some(r.outcome.final_xe_m.abs())),
        worst_final_ye_m: worst(runs.iter(), |r| Some(r.outcome.final_ye_m.abs())),
        worst_current_velocity_error_m_s: worst(runs.iter(), |r| {
            r.outcome.current_velocity_error_m_s
        }),
        worst_current_velocity_error_converged_m_s: worst(converged.iter().copied(), |r| {
            r.outcome.current_velocity_error_m_s
        }),
        worst_current_speed_error_m_s: worst(runs.iter(), |r| r.outcome.current_speed_error_m_s),
        failures: failed.iter().filter_map(|r| r.outcome.failure()).fold(
            FailureCounts::default(),
            |mut c, f| {
                match f {
                    FailureCause::Error => c.error += 1,
                    FailureCause::ThetaYHatAtBound => c.theta_y_hat_at_bound += 1,
                    FailureCause::AlphaYSaturated => c.alpha_y_saturated += 1,
                    FailureCause::HullSlow => c.hull_slow += 1,
                    FailureCause::HeadingLag => c.heading_lag += 1,
                    FailureCause::LowRelativeSpeed => c.low_relative_speed += 1,
                    FailureCause::NotSettled => c.not_settled += 1,
                }
                c
            },
        ),
        failed_runs: failed.iter().take(200).map(|r| r.index).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank_percentiles() {
        let v: Vec<f64> = (1..=10).map(f64::from).collect();
        assert_eq!(percentile(&v, 50.0), Some(5.0));
        assert_eq!(percentile(&v, 90.0), Some(9.0));
        assert_eq!(percentile(&v, 99.0), Some(10.0));
        assert_eq!(percentile(&[], 50.0), None);
    }

    #[test]
    fn inputs_stay_in_range_and_depend_only_on_seed_and_index() {
        let cfg = McConfig {
            runs: 50,
            seed: 7,
            base: Scenario::section_vi(),
            ranges: McRanges::default(),
        };
        for i in 0..50 {
            let a = sample_input(&cfg, i).unwrap();
            assert_eq!(a, sample_input(&cfg, i).unwrap());
            assert!(a.current_speed_m_s >= 0.0 && a.current_speed_m_s <= 0.9 * 5.0);
            assert!(a.start_north_m.hypot(a.start_east_m) <= 50.0 + 1e-9);
            assert!(a.current_direction_deg.abs() <= 180.0);
        }
        assert_ne!(
            sample_input(&cfg, 0).unwrap(),
            sample_input(&cfg, 1).unwrap()
        );
    }
}
