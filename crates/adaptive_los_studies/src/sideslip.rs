//! Does the sideslip term of eq. (15) earn its place? The paper's law
//! against the same law with beta_r dropped from the heading reference,
//! psi_d = gamma_p - atan(e / Delta), on one scenario (the Otter route:
//! only a hull sways, so only there does beta_r = atan2(vr, ur) differ
//! from zero).
//!
//! The ablation changes eq. (15) only: the observers, alpha_y and the
//! surge reference of eqs. (34)-(37) are the paper's. It is a study, not a
//! law to fly, so it lives here and not in the core.
//!
//! Pure: runs the simulator and keeps statistics and a thinned trace.

use adaptive_los_core::angle::wrap_to_pi;
use adaptive_los_core::interface::{GuidanceLaw, IdealSurgeLoop};
use adaptive_los_core::laws::{AdaptiveLos, AdaptiveOutput};
use adaptive_los_core::{GuidanceError, Measurement, PointNed, WaypointPath};

use super::compare::Thinning;
use adaptive_los_offline::{Sample, Scenario, SimError};

/// A sample counts as "in a turn" within this distance of an interior
/// waypoint, m (on the Otter route: 15 m of each 60 m leg's ends, about
/// two lookahead distances, where the hull turns and sways).
pub const TURN_RADIUS_M: f64 = 15.0;

/// Most points kept per trace.
pub const TRACE_POINTS: usize = 3000;

/// The paper's law with beta_r dropped from eq. (15).
#[derive(Debug, Clone)]
pub struct WithoutSideslip(pub AdaptiveLos);

impl WithoutSideslip {
    /// psi_d = gamma_p - atan((ye + alpha_y) / Delta): eq. (15) without
    /// beta_r, from the paper's own e = ye + alpha_y.
    fn drop_beta_r(&self, mut out: AdaptiveOutput) -> AdaptiveOutput {
        let e_m = out.errors.ye_m + out.detail.alpha_y_m;
        out.psi_d_rad = wrap_to_pi(out.gamma_p_rad - (e_m / self.0.params().lookahead_m).atan());
        out
    }
}

impl GuidanceLaw for WithoutSideslip {
    type Detail = <AdaptiveLos as GuidanceLaw>::Detail;

    fn name(&self) -> &'static str {
        "adaptive-without-beta_r"
    }

    fn step(&mut self, meas: &Measurement, dt_s: f64) -> Result<AdaptiveOutput, GuidanceError> {
        let out = self.0.step(meas, dt_s)?;
        Ok(self.drop_beta_r(out))
    }

    fn preview(&self, meas: &Measurement, dt_s: f64) -> Result<AdaptiveOutput, GuidanceError> {
        let out = self.0.preview(meas, dt_s)?;
        Ok(self.drop_beta_r(out))
    }

    fn step_after_gap(
        &mut self,
        meas: &Measurement,
        gap_s: f64,
    ) -> Result<AdaptiveOutput, GuidanceError> {
        let out = self.0.step_after_gap(meas, gap_s)?;
        Ok(self.drop_beta_r(out))
    }

    fn step_ideal(
        &mut self,
        meas: &Measurement,
        dt_s: f64,
        surge: &mut IdealSurgeLoop,
    ) -> Result<AdaptiveOutput, GuidanceError> {
        // The ideal vessel has vr = 0, so beta_r = 0 and nothing differs.
        let out = self.0.step_ideal(meas, dt_s, surge)?;
        Ok(self.drop_beta_r(out))
    }

    fn resume_at(&mut self, meas: &Measurement) -> Result<AdaptiveOutput, GuidanceError> {
        let out = self.0.resume_at(meas)?;
        Ok(self.drop_beta_r(out))
    }

    fn set_path(&mut self, path: WaypointPath) {
        self.0.set_path(path);
    }

    fn reset(&mut self) {
        self.0.reset();
    }

    fn path(&self) -> &WaypointPath {
        self.0.path()
    }
}

/// Which heading law ran.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variant {
    /// Eq. (15) as printed: psi_d = gamma_p - beta_r - atan(e / Delta).
    Paper,
    /// beta_r dropped: psi_d = gamma_p - atan(e / Delta).
    WithoutBetaR,
}

impl Variant {
    /// Both, paper first.
    pub const ALL: [Variant; 2] = [Variant::Paper, Variant::WithoutBetaR];

    /// The label of tables, files and legends.
    pub fn label(self) -> &'static str {
        match self {
            Variant::Paper => "paper (with beta_r)",
            Variant::WithoutBetaR => "beta_r dropped",
        }
    }
}

/// Cross-track error and sway of one variant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SideslipStats {
    /// Which law.
    pub variant: Variant,
    /// Largest |ye| in the turns (within [`TURN_RADIUS_M`] of an interior
    /// waypoint, after the first turn is reached), m.
    pub max_ye_in_turns_m: f64,
    /// Root mean square of ye in the turns, m.
    pub rms_ye_in_turns_m: f64,
    /// Largest |vr| over the run, m/s.
    pub max_vr_m_s: f64,
    /// Largest |beta_r| over the run, degrees.
    pub max_beta_r_deg: f64,
    /// |xe|, |ye| at the end, m.
    pub final_xe_m: f64,
    /// |ye| at the end, m.
    pub final_ye_m: f64,
    /// |Uc_hat - Uc| at the end, m/s.
    pub current_speed_error_m_s: f64,
    /// beta_c_hat - beta_c at the end, degrees in (-180, 180].
    pub current_direction_error_deg: f64,
}

/// A thinned history of one variant.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SideslipTrace {
    /// Time, s.
    pub t_s: Vec<f64>,
    /// Cross-track error ye, m.
    pub ye_m: Vec<f64>,
    /// Relative sideslip beta_r = atan2(vr, ur), degrees.
    pub beta_r_deg: Vec<f64>,
    /// Vessel North, m.
    pub north_m: Vec<f64>,
    /// Vessel East, m.
    pub east_m: Vec<f64>,
}

/// One variant's statistics and trace.
#[derive(Debug, Clone, PartialEq)]
pub struct SideslipRun {
    /// Statistics.
    pub stats: SideslipStats,
    /// Thinned trace.
    pub trace: SideslipTrace,
}

/// Runs the paper's law and the ablation on `scenario` (whose law is
/// ignored: both are the adaptive law with the scenario's gains).
///
/// # Errors
/// An invalid scenario or a failing guidance step.
pub fn ablation(scenario: &Scenario) -> Result<[SideslipRun; 2], SimError> {
    scenario.validate()?;
    let corners: Vec<PointNed> = scenario
        .waypoints_ned
        .iter()
        .skip(1)
        .take(scenario.waypoints_ned.len().saturating_sub(2))
        .map(|w| PointNed::new(w[0], w[1]))
        .collect();
    let run = |variant: Variant| -> Result<SideslipRun, SimError> {
        let paper = AdaptiveLos::new(scenario.guidance, scenario.path()?)?;
        let mut acc = Accumulator::new(variant, scenario, &corners);
        match variant {
            Variant::Paper => {
                let mut law = paper;
                adaptive_los_offline::run_law_with(scenario, &mut law, |s| acc.push(s))?;
            }
            Variant::WithoutBetaR => {
                let mut law = WithoutSideslip(paper);
                adaptive_los_offline::run_law_with(scenario, &mut law, |s| acc.push(s))?;
            }
        }
        acc.finish()
    };
    Ok([run(Variant::Paper)?, run(Variant::WithoutBetaR)?])
}

struct Accumulator<'a> {
    variant: Variant,
    scenario: &'a Scenario,
    corners: &'a [PointNed],
    thin: Thinning,
    turn_ye2: f64,
    turn_n: usize,
    max_ye_turn: f64,
    max_vr: f64,
    max_beta_r: f64,
    last: Option<Sample>,
    trace: SideslipTrace,
}

impl<'a> Accumulator<'a> {
    fn new(variant: Variant, scenario: &'a Scenario, corners: &'a [PointNed]) -> Self {
        Self {
            variant,
            scenario,
            corners,
            thin: Thinning::new(scenario, TRACE_POINTS),
            turn_ye2: 0.0,
            turn_n: 0,
            max_ye_turn: 0.0,
            max_vr: 0.0,
            max_beta_r: 0.0,
            last: None,
            trace: SideslipTrace::default(),
        }
    }

    fn push(&mut self, s: &Sample) {
        let v = &s.vessel;
        let ye = s.out.errors.ye_m;
        let beta_r = v.vr_m_s.atan2(v.ur_m_s);
        // The approach to the first leg is not a turn: count a corner only
        // once the path in force has reached it.
        let in_turn = self
            .corners
            .iter()
            .enumerate()
            .any(|(i, c)| s.out.segment >= i && (v.position_ned - c).norm() <= TURN_RADIUS_M);
        if in_turn {
            self.turn_ye2 += ye * ye;
            self.turn_n += 1;
            self.max_ye_turn = self.max_ye_turn.max(ye.abs());
        }
        self.max_vr = self.max_vr.max(v.vr_m_s.abs());
        self.max_beta_r = self.max_beta_r.max(beta_r.abs());
        if self.thin.keeps(self.scenario, s.t_s) {
            let t = &mut self.trace;
            t.t_s.push(s.t_s);
            t.ye_m.push(ye);
            t.beta_r_deg.push(beta_r.to_degrees());
            t.north_m.push(v.position_ned.x);
            t.east_m.push(v.position_ned.y);
        }
        self.last = Some(*s);
    }

    fn finish(self) -> Result<SideslipRun, SimError> {
        let s = self
            .last
            .ok_or_else(|| SimError::InvalidScenario("the run produced no samples".into()))?;
        let c = s
            .out
            .current()
            .ok_or_else(|| SimError::InvalidScenario("the law made no current estimate".into()))?;
        let truth = self.scenario.current;
        Ok(SideslipRun {
            stats: SideslipStats {
                variant: self.variant,
                max_ye_in_turns_m: self.max_ye_turn,
                rms_ye_in_turns_m: if self.turn_n == 0 {
                    0.0
                } else {
                    (self.turn_ye2 / self.turn_n as f64).sqrt()
                },
                max_vr_m_s: self.max_vr,
                max_beta_r_deg: self.max_beta_r.to_degrees(),
                final_xe_m: s.out.errors.xe_m.abs(),
                final_ye_m: s.out.errors.ye_m.abs(),
                current_speed_error_m_s: (c.speed_m_s - truth.speed_m_s).abs(),
                current_direction_error_deg: wrap_to_pi(
                    c.direction_rad - truth.direction_deg.to_radians(),
                )
                .to_degrees(),
            },
            trace: self.trace,
        })
    }
}
