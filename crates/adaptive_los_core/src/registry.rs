//! Every law of the crate by name: [`LawKind`] to choose one, [`LawParams`]
//! to tune it, [`AnyLaw`] to run it and [`LawDetail`] for what it reports.
//! The one place that lists all laws; a new law adds a variant to each.
//!
//! [`AnyLaw`] dispatches by `match`, so it is `Clone`, `Send` and needs no
//! box.

use std::fmt;
use std::str::FromStr;

use crate::current::CurrentEstimate;
use crate::error::GuidanceError;
use crate::interface::{GuidanceLaw, GuidanceOutput, IdealSurgeLoop, Measurement};
use crate::laws::{
    AdaptiveDetail, AdaptiveLos, AdaptiveLosParams, Alos, AlosDetail, AlosParams, Ilos, IlosDetail,
    IlosParams, Los, LosParams,
};
use crate::path::WaypointPath;

/// The guidance laws the crate offers. Parsed from and printed as the
/// lowercase names (`--law adaptive|los|ilos|alos`, the node's `law`
/// parameter, scenario files).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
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

    /// The lowercase names of [`LawKind::ALL`], in its order: the one
    /// list of law names (parameter choices, `--law`, error messages).
    pub const NAMES: [&'static str; 4] = [
        Self::ALL[0].name(),
        Self::ALL[1].name(),
        Self::ALL[2].name(),
        Self::ALL[3].name(),
    ];

    /// The lowercase name.
    pub const fn name(self) -> &'static str {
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

/// The law that produced an output, with what it reports of itself.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LawDetail {
    /// Lekkas & Fossen (2014): observers, current estimate, flags.
    Adaptive(AdaptiveDetail),
    /// Conventional LOS: no internal state.
    Los,
    /// Integral LOS.
    Ilos(IlosDetail),
    /// Adaptive LOS with crab-angle estimation.
    Alos(AlosDetail),
}

impl LawDetail {
    /// Which law this detail belongs to.
    pub fn kind(&self) -> LawKind {
        match self {
            LawDetail::Adaptive(_) => LawKind::Adaptive,
            LawDetail::Los => LawKind::Los,
            LawDetail::Ilos(_) => LawKind::Ilos,
            LawDetail::Alos(_) => LawKind::Alos,
        }
    }
}

impl From<AdaptiveDetail> for LawDetail {
    fn from(d: AdaptiveDetail) -> Self {
        LawDetail::Adaptive(d)
    }
}

impl From<()> for LawDetail {
    fn from((): ()) -> Self {
        LawDetail::Los
    }
}

impl From<IlosDetail> for LawDetail {
    fn from(d: IlosDetail) -> Self {
        LawDetail::Ilos(d)
    }
}

impl From<AlosDetail> for LawDetail {
    fn from(d: AlosDetail) -> Self {
        LawDetail::Alos(d)
    }
}

/// One step of any law.
pub type AnyOutput = GuidanceOutput<LawDetail>;

impl AnyOutput {
    /// The paper's law's detail, `None` for the other laws.
    pub fn adaptive(&self) -> Option<&AdaptiveDetail> {
        match &self.detail {
            LawDetail::Adaptive(d) => Some(d),
            _ => None,
        }
    }

    /// The current estimate, eqs. (44)-(45); `None` for a law that does not
    /// estimate the current.
    pub fn current(&self) -> Option<CurrentEstimate> {
        self.adaptive().map(|d| d.current)
    }

    /// The surge reference was limited (theta_x_hat frozen); always false
    /// for the laws with a constant surge reference.
    pub fn u_rd_limited(&self) -> bool {
        self.adaptive().is_some_and(|d| d.u_rd_limited)
    }

    /// |theta_y_hat| >= Ur; always false for the laws without a current
    /// estimate.
    pub fn current_exceeds_speed(&self) -> bool {
        self.adaptive().is_some_and(|d| d.current_exceeds_speed)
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
        let f = shared.following();
        match kind {
            LawKind::Adaptive => LawParams::Adaptive(*shared),
            LawKind::Los => LawParams::Los(f),
            LawKind::Ilos => LawParams::Ilos(IlosParams::matching(&f)),
            LawKind::Alos => LawParams::Alos(AlosParams::matching(&f)),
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

    /// Lookahead, particle speed and input limits.
    pub fn following(&self) -> crate::laws::FollowingParams {
        match self {
            LawParams::Adaptive(p) => p.following(),
            LawParams::Los(p) => *p,
            LawParams::Ilos(p) => p.following(),
            LawParams::Alos(p) => p.following(),
        }
    }

    /// Speed Ut of the virtual particle, m/s.
    pub fn virtual_speed_m_s(&self) -> f64 {
        self.following().virtual_speed_m_s
    }

    /// Lookahead distance Delta, metres.
    pub fn lookahead_m(&self) -> f64 {
        self.following().lookahead_m
    }

    /// Longest time step one call accepts, s.
    pub fn max_step_s(&self) -> f64 {
        self.following().max_step_s
    }
}

/// Any of the crate's laws, dispatched by `match`.
// The paper's law is the large one and the one that runs: a node holds one
// AnyLaw, so boxing it would save nothing and add a pointer chase per step.
#[allow(clippy::large_enum_variant)]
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

/// `$body` with `$law` bound to the law inside `$any`, whichever it is.
macro_rules! each_law {
    ($any:expr, $law:ident => $body:expr) => {
        match $any {
            AnyLaw::Adaptive($law) => $body,
            AnyLaw::Los($law) => $body,
            AnyLaw::Ilos($law) => $body,
            AnyLaw::Alos($law) => $body,
        }
    };
}

/// A law's output as an [`AnyOutput`].
#[inline]
fn any<D: Into<LawDetail>>(
    r: Result<GuidanceOutput<D>, GuidanceError>,
) -> Result<AnyOutput, GuidanceError> {
    r.map(|out| out.map_detail(Into::into))
}

impl AnyLaw {
    /// Builds the law the parameters are for, on `path`, with all its
    /// states at zero.
    ///
    /// # Errors
    /// Invalid parameters.
    pub fn new(params: LawParams, path: WaypointPath) -> Result<Self, GuidanceError> {
        Ok(match params {
            LawParams::Adaptive(p) => AnyLaw::Adaptive(AdaptiveLos::new(p, path)?),
            LawParams::Los(p) => AnyLaw::Los(Los::new(p, path)?),
            LawParams::Ilos(p) => AnyLaw::Ilos(Ilos::new(p, path)?),
            LawParams::Alos(p) => AnyLaw::Alos(Alos::new(p, path)?),
        })
    }

    /// Which law this is.
    pub fn kind(&self) -> LawKind {
        match self {
            AnyLaw::Adaptive(_) => LawKind::Adaptive,
            AnyLaw::Los(_) => LawKind::Los,
            AnyLaw::Ilos(_) => LawKind::Ilos,
            AnyLaw::Alos(_) => LawKind::Alos,
        }
    }

    /// Holds (or releases) the current estimate's adaptation from the
    /// next step on (see [`AdaptiveLos::hold_adaptation`]); the laws
    /// without a current estimate have nothing to hold.
    pub fn hold_adaptation(&mut self, on: bool) {
        if let AnyLaw::Adaptive(l) = self {
            l.hold_adaptation(on);
        }
    }
}

impl GuidanceLaw for AnyLaw {
    type Detail = LawDetail;

    fn name(&self) -> &'static str {
        self.kind().name()
    }

    fn step(&mut self, meas: &Measurement, dt_s: f64) -> Result<AnyOutput, GuidanceError> {
        each_law!(self, l => any(l.step(meas, dt_s)))
    }

    fn preview(&self, meas: &Measurement, dt_s: f64) -> Result<AnyOutput, GuidanceError> {
        each_law!(self, l => any(l.preview(meas, dt_s)))
    }

    fn step_after_gap(
        &mut self,
        meas: &Measurement,
        gap_s: f64,
    ) -> Result<AnyOutput, GuidanceError> {
        each_law!(self, l => any(l.step_after_gap(meas, gap_s)))
    }

    fn step_ideal(
        &mut self,
        meas: &Measurement,
        dt_s: f64,
        surge: &mut IdealSurgeLoop,
    ) -> Result<AnyOutput, GuidanceError> {
        each_law!(self, l => any(l.step_ideal(meas, dt_s, surge)))
    }

    fn resume_at(&mut self, meas: &Measurement) -> Result<AnyOutput, GuidanceError> {
        each_law!(self, l => any(l.resume_at(meas)))
    }

    fn set_path(&mut self, path: WaypointPath) {
        each_law!(self, l => l.set_path(path));
    }

    fn reset(&mut self) {
        each_law!(self, l => l.reset());
    }

    fn path(&self) -> &WaypointPath {
        each_law!(self, l => l.path())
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
        }
        assert_eq!(" ILOS ".parse::<LawKind>().unwrap(), LawKind::Ilos);
        assert_eq!(LawKind::NAMES, LawKind::ALL.map(LawKind::name));
        let e = "pid".parse::<LawKind>().unwrap_err().to_string();
        assert_eq!(
            e,
            "unknown guidance law `pid`: expected one of adaptive, los, ilos, alos"
        );
    }

    #[test]
    fn any_law_reports_its_kind() {
        let path = WaypointPath::from_flat(&[0.0, 0.0, 100.0, 0.0]).unwrap();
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
