//! The guidance node's parameters: one table of names, their slots in the
//! configuration, and the checks of the whole configuration.

use adaptive_los_core::{
    AdaptiveLosParams, AnyLaw, GuidanceError, LawKind, LawParams, WaypointPath,
};

use crate::param::{ParamError, ParamValue};

fn invalid(reason: String) -> ParamError {
    ParamError::Invalid(reason)
}

/// Everything the guidance node can be told through parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct GuidanceConfig {
    /// Tuning of the law. `u_rd_min_m_s`/`u_rd_max_m_s` are always set here.
    pub law: AdaptiveLosParams,
    /// Waypoints as a flat `[n0, e0, n1, e1, ...]` list, metres NED.
    pub waypoints_ne: Vec<f64>,
    /// Inputs older than this stop the references, s. A position stamp
    /// that goes back by more than this means the source restarted.
    pub input_timeout_s: f64,
    /// Positions farther than this from the NED origin are dropped as
    /// sensor faults, m. Waypoints must lie within it too.
    pub max_position_m: f64,
    /// A gap between stepped position stamps longer than this re-initialises
    /// the observers (`GuidanceLaw::step_after_gap`) instead of
    /// integrating across it, s. In (0, `max_step_s`]. Also the threshold of
    /// the stamp-glitch test: a position stamp more than this ahead of the
    /// previous one, when less than this has passed on the node clock, is
    /// dropped.
    pub reset_after_s: f64,
    /// Which law runs: the paper's (`adaptive`, default) or one of the
    /// comparison laws (`los`, `ilos`, `alos`) with their default gains and
    /// this configuration's lookahead, virtual speed and limits.
    pub law_kind: LawKind,
}

impl Default for GuidanceConfig {
    /// The paper's Section VI, with a vessel speed range of [0, 20] m/s that
    /// is never active there.
    fn default() -> Self {
        Self {
            law: AdaptiveLosParams {
                u_rd_min_m_s: Some(0.0),
                u_rd_max_m_s: Some(20.0),
                ..AdaptiveLosParams::default()
            },
            waypoints_ne: vec![0.0, 0.0, 60.0, 200.0],
            input_timeout_s: 1.0,
            max_position_m: 1e6,
            reset_after_s: 5.0,
            law_kind: LawKind::Adaptive,
        }
    }
}

/// Names of the double parameters, with what they set. One table, so that
/// declaration, validation and application cannot drift apart.
const DOUBLE_PARAMS: &[&str] = &[
    "lookahead_m",
    "virtual_speed_m_s",
    "kx",
    "k1",
    "k2",
    "k3",
    "k4",
    "theta_y_bound_m_s",
    "alpha_sat",
    "s_max",
    "epsilon_m_s",
    "u_rd_min_m_s",
    "u_rd_max_m_s",
    "max_relative_speed_m_s",
    "max_step_s",
    "input_timeout_s",
    "max_position_m",
    "reset_after_s",
];

/// Name of the waypoint parameter.
pub const WAYPOINTS: &str = "waypoints";
/// Name of the law parameter.
pub const LAW: &str = "law";

impl GuidanceConfig {
    fn double_mut(&mut self, name: &str) -> Option<&mut f64> {
        let l = &mut self.law;
        Some(match name {
            "lookahead_m" => &mut l.lookahead_m,
            "virtual_speed_m_s" => &mut l.virtual_speed_m_s,
            "kx" => &mut l.kx,
            "k1" => &mut l.k1,
            "k2" => &mut l.k2,
            "k3" => &mut l.k3,
            "k4" => &mut l.k4,
            "theta_y_bound_m_s" => &mut l.theta_y_bound_m_s,
            "alpha_sat" => &mut l.alpha_sat,
            "s_max" => &mut l.s_max,
            "epsilon_m_s" => &mut l.epsilon_m_s,
            "u_rd_min_m_s" => l.u_rd_min_m_s.get_or_insert(0.0),
            "u_rd_max_m_s" => l.u_rd_max_m_s.get_or_insert(f64::INFINITY),
            "max_relative_speed_m_s" => &mut l.max_relative_speed_m_s,
            "max_step_s" => &mut l.max_step_s,
            "input_timeout_s" => &mut self.input_timeout_s,
            "max_position_m" => &mut self.max_position_m,
            "reset_after_s" => &mut self.reset_after_s,
            _ => return None,
        })
    }

    /// Every parameter with its current value, for declaration.
    pub fn declarations(&self) -> Vec<(&'static str, ParamValue)> {
        let mut c = self.clone();
        let mut out: Vec<_> = DOUBLE_PARAMS
            .iter()
            .map(|&n| {
                (
                    n,
                    ParamValue::Double(c.double_mut(n).map_or(f64::NAN, |v| *v)),
                )
            })
            .collect();
        out.push((
            WAYPOINTS,
            ParamValue::DoubleArray(self.waypoints_ne.clone()),
        ));
        out.push((LAW, ParamValue::String(self.law_kind.to_string())));
        out
    }

    /// The law this configuration asks for, on its path, with zero state.
    ///
    /// # Errors
    /// Invalid parameters or path.
    pub fn build_law(&self) -> Result<AnyLaw, GuidanceError> {
        AnyLaw::new(
            LawParams::matching(self.law_kind, &self.law),
            WaypointPath::from_flat(&self.waypoints_ne)?,
        )
    }

    /// This configuration with one parameter changed, if the result is valid.
    ///
    /// # Errors
    /// A reason for the user: wrong type, unknown name, or the first check of
    /// the whole configuration that fails (so cross-field rules such as the
    /// Hurwitz condition (41) are checked too).
    pub fn with(&self, name: &str, value: &ParamValue) -> Result<Self, ParamError> {
        let mut next = self.clone();
        next.assign(name, value)?;
        next.validate()?;
        Ok(next)
    }

    /// Sets one parameter after checking only its type; call
    /// [`validate`](Self::validate) once all are set (start-up overrides are
    /// only valid together).
    ///
    /// # Errors
    /// Unknown name or wrong type.
    pub fn assign(&mut self, name: &str, value: &ParamValue) -> Result<(), ParamError> {
        let next = self;
        if name == LAW {
            next.law_kind = value
                .as_str()
                .ok_or_else(|| {
                    ParamError::wrong_type(LAW, "a string: adaptive, los, ilos or alos")
                })?
                .parse()?;
        } else if name == WAYPOINTS {
            next.waypoints_ne = value.as_f64_array().ok_or_else(|| {
                ParamError::wrong_type(WAYPOINTS, "a double array [n0, e0, n1, e1, ...]")
            })?;
        } else if let Some(slot) = next.double_mut(name) {
            *slot = value
                .as_f64()
                .ok_or_else(|| ParamError::not_a_double(name, value))?;
        } else {
            return Err(ParamError::Unknown(name.to_string()));
        }
        Ok(())
    }

    /// # Errors
    /// The first invalid value, as a sentence.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.law.validate()?;
        WaypointPath::from_flat(&self.waypoints_ne)?;
        if !(self.input_timeout_s.is_finite() && self.input_timeout_s > 0.0) {
            return Err(invalid(format!(
                "input_timeout_s = {} must be > 0",
                self.input_timeout_s
            )));
        }
        if !(self.max_position_m.is_finite() && self.max_position_m > 0.0) {
            return Err(invalid(format!(
                "max_position_m = {} must be > 0",
                self.max_position_m
            )));
        }
        if let Some((k, w)) = self
            .waypoints_ne
            .chunks_exact(2)
            .enumerate()
            .find(|(_, w)| w[0].hypot(w[1]) > self.max_position_m)
        {
            return Err(invalid(format!(
                "waypoint {k} ({}, {}) lies beyond max_position_m = {} m",
                w[0], w[1], self.max_position_m
            )));
        }
        let max_step_s = self.law.max_step_s;
        if !(self.reset_after_s.is_finite()
            && self.reset_after_s > 0.0
            && self.reset_after_s <= max_step_s)
        {
            return Err(invalid(format!(
                "reset_after_s = {} must be > 0 and <= max_step_s = {max_step_s} (the law integrates no longer step)",
                self.reset_after_s
            )));
        }
        Ok(())
    }
}
