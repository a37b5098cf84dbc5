//! Every law on the same scenario, side by side: the numbers behind
//! `comparison.csv` and the table `adaptive_los compare` prints, and thinned
//! traces for `comparison.png` (written by [`adaptive_los_report`]).
//!
//! Pure: runs the simulator, keeps statistics sample by sample and a trace
//! of at most [`TRACE_POINTS`] points per law.

use adaptive_los_core::angle::wrap_to_pi;
use adaptive_los_core::LawKind;

use adaptive_los_offline::{Sample, Scenario, SimError, SinceTime};

/// Most points kept per trace for the plots.
pub const TRACE_POINTS: usize = 2500;

/// Outcome of one law on the scenario.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LawStats {
    /// The law.
    pub law: LawKind,
    /// Along-track error xe at the end, metres (signed).
    pub final_xe_m: f64,
    /// Cross-track error ye at the end, metres (signed).
    pub final_ye_m: f64,
    /// Root mean square of ye over all samples, metres.
    pub rms_ye_m: f64,
    /// First time after which |ye| < 0.1 m holds to the end, s.
    pub time_ye_0p1m_s: Option<f64>,
    /// |Uc_hat - Uc| at the end, m/s, for a law with a current estimate.
    pub current_speed_error_m_s: Option<f64>,
    /// beta_c_hat - beta_c at the end, degrees in (-180, 180], for a law
    /// with a current estimate.
    pub current_direction_error_deg: Option<f64>,
}

/// Accumulates [`LawStats`] sample by sample.
#[derive(Debug, Clone)]
pub struct StatsBuilder {
    law: LawKind,
    truth: adaptive_los_offline::CurrentSpec,
    sum_ye2: f64,
    n: usize,
    ye_small: SinceTime,
    last: Option<Sample>,
}

impl StatsBuilder {
    /// A builder for the scenario's law and current.
    pub fn new(scenario: &Scenario) -> Self {
        Self {
            law: scenario.law,
            truth: scenario.current,
            sum_ye2: 0.0,
            n: 0,
            ye_small: SinceTime::default(),
            last: None,
        }
    }

    /// Takes one sample.
    pub fn push(&mut self, s: &Sample) {
        let ye = s.out.errors.ye_m;
        self.sum_ye2 += ye * ye;
        self.n += 1;
        self.ye_small.update(s.t_s, ye.abs() < 0.1);
        self.last = Some(*s);
    }

    /// The statistics, or `None` before the first sample.
    pub fn finish(&self) -> Option<LawStats> {
        let s = self.last?;
        let c = s.out.current();
        Some(LawStats {
            law: self.law,
            final_xe_m: s.out.errors.xe_m,
            final_ye_m: s.out.errors.ye_m,
            rms_ye_m: (self.sum_ye2 / self.n as f64).sqrt(),
            time_ye_0p1m_s: self.ye_small.0,
            current_speed_error_m_s: c.map(|c| (c.speed_m_s - self.truth.speed_m_s).abs()),
            current_direction_error_deg: c.map(|c| {
                wrap_to_pi(c.direction_rad - self.truth.direction_deg.to_radians()).to_degrees()
            }),
        })
    }
}

/// A thinned time history of one run, for plots.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trace {
    /// Time, s.
    pub t_s: Vec<f64>,
    /// Along-track error xe, m.
    pub xe_m: Vec<f64>,
    /// Cross-track error ye, m.
    pub ye_m: Vec<f64>,
    /// Vessel North, m.
    pub north_m: Vec<f64>,
    /// Vessel East, m.
    pub east_m: Vec<f64>,
}

impl Trace {
    /// Adds one sample.
    pub fn push(&mut self, s: &Sample) {
        self.t_s.push(s.t_s);
        self.xe_m.push(s.out.errors.xe_m);
        self.ye_m.push(s.out.errors.ye_m);
        self.north_m.push(s.vessel.position_ned.x);
        self.east_m.push(s.vessel.position_ned.y);
    }
}

/// Keep-every-k-th rule that leaves at most about `max_points` of a run of
/// `scenario`, always including the first and the last sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Thinning {
    every: usize,
    last: usize,
}

impl Thinning {
    /// The rule for `scenario`.
    pub fn new(scenario: &Scenario, max_points: usize) -> Self {
        let last = (scenario.duration_s / scenario.dt_s).round() as usize;
        Self {
            every: last.div_ceil(max_points.max(2)).max(1),
            last,
        }
    }

    /// Whether the sample at `t_s` is kept.
    pub fn keeps(&self, scenario: &Scenario, t_s: f64) -> bool {
        let k = (t_s / scenario.dt_s).round() as usize;
        k.is_multiple_of(self.every) || k == self.last
    }
}

/// One law's statistics and trace.
#[derive(Debug, Clone, PartialEq)]
pub struct LawRun {
    /// Statistics over the whole run.
    pub stats: LawStats,
    /// Thinned trace.
    pub trace: Trace,
}

/// Runs `scenario` with every law of [`LawKind::ALL`], in that order.
///
/// # Errors
/// An invalid scenario or a failing guidance step.
pub fn compare(scenario: &Scenario) -> Result<Vec<LawRun>, SimError> {
    LawKind::ALL
        .iter()
        .map(|&kind| run_law(&scenario.with_law(kind)))
        .collect()
}

/// Runs `scenario` with its own law.
///
/// # Errors
/// An invalid scenario or a failing guidance step.
pub fn run_law(scenario: &Scenario) -> Result<LawRun, SimError> {
    let thin = Thinning::new(scenario, TRACE_POINTS);
    let mut stats = StatsBuilder::new(scenario);
    let mut trace = Trace::default();
    adaptive_los_offline::run_with(scenario, |s| {
        stats.push(s);
        if thin.keeps(scenario, s.t_s) {
            trace.push(s);
        }
    })?;
    let stats = stats
        .finish()
        .ok_or_else(|| SimError::InvalidScenario("the run produced no samples".into()))?;
    Ok(LawRun { stats, trace })
}
