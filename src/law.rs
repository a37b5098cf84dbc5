//! One interface for every guidance law of the crate, so that the simulator,
//! the comparison and the ROS node can swap them: the paper's adaptive LOS
//! ([`AdaptiveLos`]) and the three laws it is compared with
//! ([`Los`], [`Ilos`], [`Alos`]).
//!
//! Pure, like the laws themselves: no I/O, no clock reads, no allocation per
//! step. [`AnyLaw`] dispatches by `match`, so it is `Clone`, `Send` and needs
//! no box.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::error::GuidanceError;
use crate::guidance::{AdaptiveLos, GuidanceOutput, Measurement};
use crate::laws::{Alos, AlosParams, Ilos, IlosParams, Los, LosParams};
use crate::params::AdaptiveLosParams;
use crate::path::Path;

/// A guidance law on a waypoint path: measurements and a time step in,
/// heading and surge references out (nav2's one-call-per-tick controller
/// interface, see `shared/STYLE.md`).
pub trait GuidanceLaw {
    /// Which law this is.
    fn kind(&self) -> LawKind;

    /// Short lowercase name: `adaptive`, `los`, `ilos` or `alos`.
    fn name(&self) -> &'static str {
        self.kind().name()
    }

    /// One guidance step. `dt_s` is the time since the previous step; on the
    /// first step after construction, [`reset`](Self::reset) or
    /// [`set_path`](Self::set_path) the virtual particle starts at the first
    /// waypoint and `dt_s` is only validated.
    ///
    /// # Errors
    /// A non-finite or out-of-range measurement, or `dt_s` not in
    /// (0, `max_step_s`]. The state is then left untouched.
    fn step(&mut self, meas: &Measurement, dt_s: f64) -> Result<GuidanceOutput, GuidanceError>;

    /// What [`step`](Self::step) would return, without changing the state.
    ///
    /// # Errors
    /// As [`step`](Self::step).
    fn preview(&self, meas: &Measurement, dt_s: f64) -> Result<GuidanceOutput, GuidanceError>;

    /// One step after a gap of `gap_s` seconds without usable measurements,
    /// longer than a step the law should integrate over (see
    /// [`AdaptiveLos::step_after_gap`]: the paper's law keeps its particle's
    /// clock running and its learned current, and re-seeds its error
    /// estimates).
    ///
    /// The default, used by the comparison laws, is the documented fallback:
    /// forget everything ([`reset`](Self::reset)) and take a first step, so
    /// the particle restarts at the first waypoint. Their integral states
    /// (y_int, beta_hat) compensate the current for the errors they have
    /// seen, which the gap made meaningless.
    ///
    /// # Errors
    /// A non-finite or out-of-range measurement, or `gap_s` not finite and
    /// > 0. The state is then left untouched.
    fn step_after_gap(
        &mut self,
        meas: &Measurement,
        gap_s: f64,
    ) -> Result<GuidanceOutput, GuidanceError> {
        if !(gap_s.is_finite() && gap_s > 0.0) {
            return Err(GuidanceError::InvalidTimeStep {
                dt_s: gap_s,
                max_s: f64::INFINITY,
            });
        }
        // Validates the measurement before anything is forgotten. On the
        // first step after a reset dt is only validated, so any valid dt
        // will do.
        self.preview(meas, f64::MIN_POSITIVE)?;
        self.reset();
        self.step(meas, f64::MIN_POSITIVE)
    }

    /// One step of Remark 1's ideal vessel, which tracks the heading and
    /// surge references exactly: its relative surge speed *is* the u_rd this
    /// step produces (ur = u_rd, vr = 0; `meas.ur_m_s` and `meas.vr_m_s`
    /// are ignored). That is an algebraic loop, since u_rd depends on Ur
    /// through alpha_y and the observers; `surge` solves it
    /// (see [`IdealSurgeLoop`]).
    ///
    /// The default tries the step with [`preview`](Self::preview), then takes
    /// it at the solution; a law can do better (the paper's law keeps its
    /// last trial).
    ///
    /// # Errors
    /// As [`step`](Self::step).
    fn step_ideal(
        &mut self,
        meas: &Measurement,
        dt_s: f64,
        surge: &mut IdealSurgeLoop,
    ) -> Result<GuidanceOutput, GuidanceError> {
        let mut trial = Measurement {
            vr_m_s: 0.0,
            ..*meas
        };
        let (ur_m_s, ()) = surge.solve(|ur_m_s| {
            trial.ur_m_s = ur_m_s;
            Ok((self.preview(&trial, dt_s)?.u_rd_m_s, ()))
        })?;
        trial.ur_m_s = ur_m_s;
        self.step(&trial, dt_s)
    }

    /// Replaces the path; the particle restarts at its first waypoint on the
    /// next step. What each law keeps across the change is documented on the
    /// law.
    fn set_path(&mut self, path: Path);

    /// Forgets every learned state; the particle restarts at the first
    /// waypoint on the next step.
    fn reset(&mut self);

    /// The path in force.
    fn path(&self) -> &Path;
}

/// Solves Remark 1's algebraic loop ur = u_rd(ur), one step after another,
/// to [`TOL_M_S`](Self::TOL_M_S) with the secant method.
///
/// u_rd changes smoothly from step to step, and so does the slope of the
/// map, so each solve starts from the quadratic extrapolation of the last
/// three solutions and takes its first step with the last slope (a Newton
/// step); near steady state the start is already a solution and one trial
/// is enough. The solution returned is the last point tried, so a law can
/// keep that trial as its step. Keep one loop per run: it remembers the
/// previous solves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IdealSurgeLoop {
    /// The last three solutions, oldest first, m/s.
    recent_m_s: [Option<f64>; 3],
    /// Start of the first solve, m/s.
    start_m_s: f64,
    /// Last secant slope of u_rd(ur), dimensionless.
    slope: Option<f64>,
    /// Trials over all solves.
    trials: u64,
    /// Solves so far.
    solves: u64,
}

impl IdealSurgeLoop {
    /// |u_rd(ur) - ur| at a solution, m/s.
    pub const TOL_M_S: f64 = 1e-12;

    /// Two trials closer than this (m/s) do not update the slope.
    const SLOPE_MIN_SPAN_M_S: f64 = 1e-9;

    /// Trials per solve at most; the last is used if none met the tolerance.
    const MAX_TRIALS: u32 = 50;

    /// A loop whose first solve starts at `start_m_s` (the initial surge).
    pub fn new(start_m_s: f64) -> Self {
        Self {
            recent_m_s: [None; 3],
            start_m_s,
            slope: None,
            trials: 0,
            solves: 0,
        }
    }

    /// Mean number of trials (law evaluations) per solve.
    pub fn trials_per_solve(&self) -> f64 {
        self.trials as f64 / self.solves.max(1) as f64
    }

    /// Finds ur with |u_rd(ur) - ur| < `TOL_M_S`. `trial(ur)` returns u_rd
    /// and whatever the law computed on the way; the ur returned is the
    /// last one tried, with what its trial returned.
    ///
    /// # Errors
    /// The first error of `trial`.
    pub fn solve<T, E>(
        &mut self,
        mut trial: impl FnMut(f64) -> Result<(f64, T), E>,
    ) -> Result<(f64, T), E> {
        let mut x0 = match self.recent_m_s {
            [Some(a), Some(b), Some(c)] => 3.0 * (c - b) + a,
            [_, Some(b), Some(c)] => 2.0 * c - b,
            [_, _, Some(c)] => c,
            _ => self.start_m_s,
        };
        let (mut g0, mut last) = trial(x0)?;
        let mut tried = 1;
        let mut x = x0;
        if (g0 - x0).abs() >= Self::TOL_M_S {
            // Newton step on f(x) = u_rd(x) - x with the last slope, or a
            // fixed-point step without one.
            x = match self.slope {
                Some(s) if (1.0 - s).abs() > 1e-3 => x0 + (g0 - x0) / (1.0 - s),
                _ => g0,
            };
            while tried < Self::MAX_TRIALS {
                let (g, out) = trial(x)?;
                tried += 1;
                last = out;
                let slope = (g - g0) / (x - x0);
                // Keep the slope for the next solve unless the two points
                // are so close that rounding dominates it.
                if slope.is_finite() && (x - x0).abs() > Self::SLOPE_MIN_SPAN_M_S {
                    self.slope = Some(slope);
                }
                if (g - x).abs() < Self::TOL_M_S {
                    break;
                }
                let next = x + (g - x) / (1.0 - slope);
                (x0, g0) = (x, g);
                x = if next.is_finite() { next } else { g };
            }
        }
        self.recent_m_s = [self.recent_m_s[1], self.recent_m_s[2], Some(x)];
        self.trials += u64::from(tried);
        self.solves += 1;
        Ok((x, last))
    }
}

/// The guidance laws the crate offers. Parsed from and printed as the
/// lowercase names (`--law adaptive|los|ilos|alos`, the node's `law`
/// parameter, scenario files).
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Hash,
    PartialOrd,
    Ord,
    Default,
    Serialize,
    Deserialize,
    clap::ValueEnum,
)]
#[serde(rename_all = "lowercase")]
pub enum LawKind {
    /// Lekkas & Fossen (2014): adaptive LOS with ocean current estimation
    /// and a surge reference that tracks the virtual particle.
    #[default]
    Adaptive,
    /// Conventional LOS, eq. (14) of Lekkas & Fossen (2014), constant surge.
    Los,
    /// Integral LOS, Borhaug, Pavlov & Pettersen (2008), constant surge.
    Ilos,
    /// Adaptive LOS with crab-angle estimation, Fossen, Pettersen &
    /// Galeazzi (2015), constant surge.
    Alos,
}

impl LawKind {
    /// Every law, in the order of the comparison table.
    pub const ALL: [LawKind; 4] = [
        LawKind::Adaptive,
        LawKind::Los,
        LawKind::Ilos,
        LawKind::Alos,
    ];

    /// The lowercase name.
    pub fn name(self) -> &'static str {
        match self {
            LawKind::Adaptive => "adaptive",
            LawKind::Los => "los",
            LawKind::Ilos => "ilos",
            LawKind::Alos => "alos",
        }
    }

    /// Whether the law estimates the ocean current (only the paper's law).
    pub fn estimates_current(self) -> bool {
        matches!(self, LawKind::Adaptive)
    }
}

impl fmt::Display for LawKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for LawKind {
    type Err = GuidanceError;

    /// Parses `adaptive`, `los`, `ilos` or `alos` (case-insensitive).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        LawKind::ALL
            .into_iter()
            .find(|k| k.name().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| GuidanceError::UnknownLaw(s.to_string()))
    }
}

/// The law that produced a [`GuidanceOutput`], with the one state specific
/// to it (the paper's law keeps its states in `GuidanceOutput::observer`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum LawDetail {
    /// Lekkas & Fossen (2014); observer states in `GuidanceOutput::observer`.
    #[default]
    Adaptive,
    /// Conventional LOS: no internal state.
    Los,
    /// Integral LOS.
    Ilos {
        /// Integral state y_int of Borhaug et al. (2008), seconds (its rate
        /// Delta ye / ((ye + sigma y_int)^2 + Delta^2) is dimensionless).
        y_int_s: f64,
    },
    /// Adaptive LOS with crab-angle estimation.
    Alos {
        /// Crab-angle estimate beta_hat of Fossen et al. (2015), radians.
        beta_hat_rad: f64,
    },
}

impl LawDetail {
    /// Which law this detail belongs to.
    pub fn kind(&self) -> LawKind {
        match self {
            LawDetail::Adaptive => LawKind::Adaptive,
            LawDetail::Los => LawKind::Los,
            LawDetail::Ilos { .. } => LawKind::Ilos,
            LawDetail::Alos { .. } => LawKind::Alos,
        }
    }
}

/// The parameters of one law, tagged by the law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LawParams {
    /// Lekkas & Fossen (2014).
    Adaptive(AdaptiveLosParams),
    /// Conventional LOS.
    Los(LosParams),
    /// Integral LOS.
    Ilos(IlosParams),
    /// Adaptive LOS with crab-angle estimation.
    Alos(AlosParams),
}

impl LawParams {
    /// Default parameters of `kind`, with the lookahead, virtual speed and
    /// input limits taken from `shared` so that all laws run on equal terms.
    pub fn matching(kind: LawKind, shared: &AdaptiveLosParams) -> Self {
        match kind {
            LawKind::Adaptive => LawParams::Adaptive(*shared),
            LawKind::Los => LawParams::Los(LosParams::matching(shared)),
            LawKind::Ilos => LawParams::Ilos(IlosParams::matching(shared)),
            LawKind::Alos => LawParams::Alos(AlosParams::matching(shared)),
        }
    }

    /// Which law these parameters are for.
    pub fn kind(&self) -> LawKind {
        match self {
            LawParams::Adaptive(_) => LawKind::Adaptive,
            LawParams::Los(_) => LawKind::Los,
            LawParams::Ilos(_) => LawKind::Ilos,
            LawParams::Alos(_) => LawKind::Alos,
        }
    }

    /// Checks every field.
    ///
    /// # Errors
    /// The first invalid field.
    pub fn validate(&self) -> Result<(), GuidanceError> {
        match self {
            LawParams::Adaptive(p) => p.validate(),
            LawParams::Los(p) => p.validate(),
            LawParams::Ilos(p) => p.validate(),
            LawParams::Alos(p) => p.validate(),
        }
    }

    /// Speed Ut of the virtual particle, m/s.
    pub fn virtual_speed_m_s(&self) -> f64 {
        match self {
            LawParams::Adaptive(p) => p.virtual_speed_m_s,
            LawParams::Los(p) => p.virtual_speed_m_s,
            LawParams::Ilos(p) => p.virtual_speed_m_s,
            LawParams::Alos(p) => p.virtual_speed_m_s,
        }
    }

    /// Lookahead distance Delta, metres.
    pub fn lookahead_m(&self) -> f64 {
        match self {
            LawParams::Adaptive(p) => p.lookahead_m,
            LawParams::Los(p) => p.lookahead_m,
            LawParams::Ilos(p) => p.lookahead_m,
            LawParams::Alos(p) => p.lookahead_m,
        }
    }

    /// Longest time step one call accepts, s.
    pub fn max_step_s(&self) -> f64 {
        match self {
            LawParams::Adaptive(p) => p.max_step_s,
            LawParams::Los(p) => p.max_step_s,
            LawParams::Ilos(p) => p.max_step_s,
            LawParams::Alos(p) => p.max_step_s,
        }
    }
}

/// Any of the crate's laws, dispatched by `match`.
#[derive(Debug, Clone)]
pub enum AnyLaw {
    /// Lekkas & Fossen (2014).
    Adaptive(AdaptiveLos),
    /// Conventional LOS.
    Los(Los),
    /// Integral LOS.
    Ilos(Ilos),
    /// Adaptive LOS with crab-angle estimation.
    Alos(Alos),
}

impl AnyLaw {
    /// Builds the law the parameters are for, on `path`, with all its
    /// states at zero.
    ///
    /// # Errors
    /// Invalid parameters.
    pub fn new(params: LawParams, path: Path) -> Result<Self, GuidanceError> {
        Ok(match params {
            LawParams::Adaptive(p) => AnyLaw::Adaptive(AdaptiveLos::new(p, path)?),
            LawParams::Los(p) => AnyLaw::Los(Los::new(p, path)?),
            LawParams::Ilos(p) => AnyLaw::Ilos(Ilos::new(p, path)?),
            LawParams::Alos(p) => AnyLaw::Alos(Alos::new(p, path)?),
        })
    }

    fn inner(&self) -> &dyn GuidanceLaw {
        match self {
            AnyLaw::Adaptive(l) => l,
            AnyLaw::Los(l) => l,
            AnyLaw::Ilos(l) => l,
            AnyLaw::Alos(l) => l,
        }
    }

    fn inner_mut(&mut self) -> &mut dyn GuidanceLaw {
        match self {
            AnyLaw::Adaptive(l) => l,
            AnyLaw::Los(l) => l,
            AnyLaw::Ilos(l) => l,
            AnyLaw::Alos(l) => l,
        }
    }
}

impl GuidanceLaw for AnyLaw {
    fn kind(&self) -> LawKind {
        self.inner().kind()
    }

    fn step(&mut self, meas: &Measurement, dt_s: f64) -> Result<GuidanceOutput, GuidanceError> {
        self.inner_mut().step(meas, dt_s)
    }

    fn preview(&self, meas: &Measurement, dt_s: f64) -> Result<GuidanceOutput, GuidanceError> {
        self.inner().preview(meas, dt_s)
    }

    fn step_after_gap(
        &mut self,
        meas: &Measurement,
        gap_s: f64,
    ) -> Result<GuidanceOutput, GuidanceError> {
        self.inner_mut().step_after_gap(meas, gap_s)
    }

    fn step_ideal(
        &mut self,
        meas: &Measurement,
        dt_s: f64,
        surge: &mut IdealSurgeLoop,
    ) -> Result<GuidanceOutput, GuidanceError> {
        self.inner_mut().step_ideal(meas, dt_s, surge)
    }

    fn set_path(&mut self, path: Path) {
        self.inner_mut().set_path(path);
    }

    fn reset(&mut self) {
        self.inner_mut().reset();
    }

    fn path(&self) -> &Path {
        self.inner().path()
    }
}

/// The paper's law behind the common interface; every method delegates to
/// the inherent one of the same name.
impl GuidanceLaw for AdaptiveLos {
    fn kind(&self) -> LawKind {
        LawKind::Adaptive
    }

    fn step(&mut self, meas: &Measurement, dt_s: f64) -> Result<GuidanceOutput, GuidanceError> {
        AdaptiveLos::step(self, meas, dt_s)
    }

    fn preview(&self, meas: &Measurement, dt_s: f64) -> Result<GuidanceOutput, GuidanceError> {
        AdaptiveLos::preview(self, meas, dt_s)
    }

    fn step_after_gap(
        &mut self,
        meas: &Measurement,
        gap_s: f64,
    ) -> Result<GuidanceOutput, GuidanceError> {
        AdaptiveLos::step_after_gap(self, meas, gap_s)
    }

    fn step_ideal(
        &mut self,
        meas: &Measurement,
        dt_s: f64,
        surge: &mut IdealSurgeLoop,
    ) -> Result<GuidanceOutput, GuidanceError> {
        AdaptiveLos::step_ideal(self, meas, dt_s, surge)
    }

    fn set_path(&mut self, path: Path) {
        AdaptiveLos::set_path(self, path);
    }

    fn reset(&mut self) {
        AdaptiveLos::reset(self);
    }

    fn path(&self) -> &Path {
        AdaptiveLos::path(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for k in LawKind::ALL {
            assert_eq!(k.name().parse::<LawKind>().unwrap(), k);
            assert_eq!(k.to_string(), k.name());
            let yaml = serde_yaml_ng::to_string(&k).unwrap();
            assert_eq!(yaml.trim(), k.name());
        }
        assert_eq!(" ILOS ".parse::<LawKind>().unwrap(), LawKind::Ilos);
        assert!("pid".parse::<LawKind>().is_err());
    }

    #[test]
    fn any_law_reports_its_kind() {
        let path = Path::from_flat(&[0.0, 0.0, 100.0, 0.0]).unwrap();
        let shared = AdaptiveLosParams::default();
        for k in LawKind::ALL {
            let params = LawParams::matching(k, &shared);
            assert_eq!(params.kind(), k);
            assert_eq!(params.lookahead_m(), shared.lookahead_m);
            let law = AnyLaw::new(params, path.clone()).unwrap();
            assert_eq!(law.kind(), k);
            assert_eq!(law.name(), k.name());
        }
    }
}
