//! A scenario: the route, the start, the current, the vessel and the
//! tuning of one closed-loop run, as read from a scenario YAML file
//! (`msg_config/scenarios/`).

use std::fmt;
use std::str::FromStr;

use adaptive_los_core::angle::wrap_to_pi;
use adaptive_los_core::current;
use adaptive_los_core::frames::{unit_ned, PointNed, VectorNed};
use adaptive_los_core::vessel::hull::otter::otter;
use adaptive_los_core::{
    AdaptiveLosParams, AlosParams, AnyLaw, AutopilotParams, GuidanceError, HullAutopilotParams,
    HullParams, HullSim, IlosParams, LawKind, LawParams, LosParams, Vessel, VesselMode,
    VesselState, WaypointPath,
};
use serde::{Deserialize, Serialize};

use super::SimError;

/// The paper's Section VI scenario, as shipped in `msg_config/scenarios/`.
pub const SECTION_VI_YAML: &str = include_str!("../../../msg_config/scenarios/section_vi.yaml");

/// The Otter route, as shipped in `msg_config/scenarios/`.
pub const OTTER_SCENARIO_YAML: &str = include_str!("../../../msg_config/scenarios/otter.yaml");

/// The Otter hull file, as shipped in `msg_config/vessels/` (equal to the
/// core's built-in Otter; a test keeps them so).
pub const OTTER_HULL_YAML: &str = include_str!("../../../msg_config/vessels/otter.yaml");

/// Reads and checks a hull file (`msg_config/vessels/*.yaml`).
///
/// # Errors
/// Malformed YAML, an unknown or missing field, or an invalid hull.
pub fn hull_from_yaml(text: &str) -> Result<HullParams, SimError> {
    let h: HullParams =
        serde_yaml_ng::from_str(text).map_err(|e| SimError::InvalidHull(e.to_string()))?;
    HullSim::new(h.clone(), HullAutopilotParams::default())?;
    Ok(h)
}

/// Initial pose of the vessel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartPose {
    /// North, metres.
    pub north_m: f64,
    /// East, metres.
    pub east_m: f64,
    /// Heading, degrees clockwise from North.
    pub heading_deg: f64,
    /// Initial relative surge speed, m/s; the virtual speed Ut when absent.
    #[serde(default)]
    pub surge_m_s: Option<f64>,
}

/// A constant ocean current.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CurrentSpec {
    /// Uc, m/s.
    pub speed_m_s: f64,
    /// beta_c: direction the current flows toward, degrees clockwise from North.
    pub direction_deg: f64,
}

impl CurrentSpec {
    /// (Vx North, Vy East), m/s.
    pub fn velocity_ned_m_s(&self) -> VectorNed {
        self.speed_m_s * unit_ned(self.direction_deg.to_radians())
    }

    /// The true path-frame components of eqs. (13), (42)-(43):
    /// (theta_x, theta_y) = Uc (cos(beta_c - gamma_p), sin(beta_c - gamma_p)), m/s.
    pub fn in_path_frame(&self, gamma_p_rad: f64) -> (f64, f64) {
        current::in_path_frame(self.speed_m_s, self.direction_deg.to_radians(), gamma_p_rad)
    }
}

/// Which vessel model closes the loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum VesselKind {
    /// Remark 1: perfect heading and speed tracking.
    Ideal,
    /// Heading and surge lags with rate limits.
    Autopilot,
    /// A 3-DOF hull with thrusters and its autopilot: the Otter USV, or the
    /// scenario's `hull`.
    Otter,
}

impl VesselKind {
    /// Every vessel model.
    pub const ALL: [VesselKind; 3] = [VesselKind::Ideal, VesselKind::Autopilot, VesselKind::Otter];

    /// The lowercase name, as in scenario files and `--vessel`.
    pub fn name(self) -> &'static str {
        match self {
            VesselKind::Ideal => "ideal",
            VesselKind::Autopilot => "autopilot",
            VesselKind::Otter => "otter",
        }
    }
}

impl fmt::Display for VesselKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for VesselKind {
    type Err = SimError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        VesselKind::ALL
            .into_iter()
            .find(|k| k.name().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| {
                SimError::InvalidScenario(format!(
                    "unknown vessel `{s}`: expected ideal, autopilot or otter"
                ))
            })
    }
}

/// One simulation run, as read from a scenario YAML file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Label for outputs.
    #[serde(default)]
    pub name: String,
    /// Waypoints (North, East), metres.
    pub waypoints_ned: Vec<[f64; 2]>,
    /// Initial pose.
    pub start: StartPose,
    /// Constant current.
    pub current: CurrentSpec,
    /// Simulated time, s.
    pub duration_s: f64,
    /// Step of the guidance loop, s.
    pub dt_s: f64,
    /// Vessel model.
    pub vessel: VesselKind,
    /// Which guidance law closes the loop (default: the paper's).
    #[serde(default)]
    pub law: LawKind,
    /// Tuning of the paper's law. Its lookahead, virtual speed and input
    /// limits also apply to the other laws unless they have their own section.
    #[serde(default)]
    pub guidance: AdaptiveLosParams,
    /// Tuning of conventional LOS; absent: the common parameters of `guidance`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub los: Option<LosParams>,
    /// Tuning of integral LOS; absent: [`IlosParams::matching`] `guidance`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ilos: Option<IlosParams>,
    /// Tuning of ALOS; absent: [`AlosParams::matching`] `guidance`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alos: Option<AlosParams>,
    /// Autopilot response, used when `vessel` is `autopilot`.
    #[serde(default)]
    pub autopilot: AutopilotParams,
    /// The hull, used when `vessel` is `otter`; absent: the built-in Otter.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hull: Option<HullParams>,
    /// The hull's autopilot, used when `vessel` is `otter`.
    #[serde(default, skip_serializing_if = "is_default")]
    pub hull_autopilot: HullAutopilotParams,
}

fn is_default<T: Default + PartialEq>(v: &T) -> bool {
    *v == T::default()
}

impl Scenario {
    /// The paper's Section VI scenario.
    pub fn section_vi() -> Self {
        // The embedded file is part of the build and covered by a test.
        Self::from_yaml(SECTION_VI_YAML).unwrap_or_else(|e| panic!("embedded scenario: {e}"))
    }

    /// Parses and validates a scenario.
    ///
    /// # Errors
    /// Malformed YAML or an invalid scenario (see [`Scenario::validate`]).
    pub fn from_yaml(text: &str) -> Result<Self, SimError> {
        let s: Self =
            serde_yaml_ng::from_str(text).map_err(|e| SimError::InvalidScenario(e.to_string()))?;
        s.validate()?;
        Ok(s)
    }

    /// The parameters of `kind` in this scenario: its own section, or the
    /// defaults matching the `guidance` section.
    pub fn law_params_for(&self, kind: LawKind) -> LawParams {
        match kind {
            LawKind::Adaptive => LawParams::Adaptive(self.guidance),
            LawKind::Los => LawParams::Los(self.los.unwrap_or_else(|| self.guidance.following())),
            LawKind::Ilos => LawParams::Ilos(
                self.ilos
                    .unwrap_or_else(|| IlosParams::matching(&self.guidance.following())),
            ),
            LawKind::Alos => LawParams::Alos(
                self.alos
                    .unwrap_or_else(|| AlosParams::matching(&self.guidance.following())),
            ),
        }
    }

    /// The parameters of the active law (`law`).
    pub fn law_params(&self) -> LawParams {
        self.law_params_for(self.law)
    }

    /// The same scenario with `kind` closing the loop.
    pub fn with_law(&self, kind: LawKind) -> Scenario {
        Scenario {
            law: kind,
            ..self.clone()
        }
    }

    /// The active law at its initial state, on the scenario's path.
    ///
    /// # Errors
    /// An invalid path or law parameters.
    pub fn build_law(&self) -> Result<AnyLaw, GuidanceError> {
        AnyLaw::new(self.law_params(), self.path()?)
    }

    /// # Errors
    /// Invalid path, guidance or autopilot parameters, or a non-positive
    /// duration or step.
    pub fn validate(&self) -> Result<(), SimError> {
        self.path()?;
        self.guidance.validate()?;
        self.law_params().validate()?;
        self.autopilot.validate()?;
        if self.vessel == VesselKind::Otter {
            self.hull_sim()?;
        }
        let finite = [
            self.start.north_m,
            self.start.east_m,
            self.start.heading_deg,
            self.current.speed_m_s,
            self.current.direction_deg,
        ]
        .iter()
        .chain(self.start.surge_m_s.iter())
        .all(|v| v.is_finite());
        if !finite {
            return Err(SimError::InvalidScenario(
                "start pose and current must be finite".into(),
            ));
        }
        if !(self.duration_s.is_finite() && self.duration_s > 0.0) {
            return Err(SimError::InvalidScenario(format!(
                "duration_s = {} must be > 0",
                self.duration_s
            )));
        }
        let max_step_s = self.law_params().max_step_s();
        if !(self.dt_s.is_finite() && self.dt_s > 0.0 && self.dt_s <= max_step_s) {
            return Err(SimError::InvalidScenario(format!(
                "dt_s = {} must be in (0, max_step_s = {}]",
                self.dt_s, max_step_s
            )));
        }
        Ok(())
    }

    /// The waypoint path.
    ///
    /// # Errors
    /// See [`WaypointPath::new`].
    pub fn path(&self) -> Result<WaypointPath, GuidanceError> {
        WaypointPath::new(
            self.waypoints_ned
                .iter()
                .map(|w| PointNed::new(w[0], w[1]))
                .collect(),
        )
    }

    /// The hull and its autopilot: `hull`, or the built-in Otter.
    ///
    /// # Errors
    /// An invalid hull or hull autopilot.
    pub fn hull_sim(&self) -> Result<HullSim, SimError> {
        let hull = self.hull.clone().unwrap_or_else(otter);
        Ok(HullSim::new(hull, self.hull_autopilot)?)
    }

    /// The vessel at its start pose.
    ///
    /// # Errors
    /// An invalid hull (only with `vessel: otter`).
    pub fn vessel(&self) -> Result<Vessel, SimError> {
        Ok(Vessel {
            state: VesselState {
                position_ned: PointNed::new(self.start.north_m, self.start.east_m),
                heading_rad: wrap_to_pi(self.start.heading_deg.to_radians()),
                yaw_rate_rad_s: 0.0,
                ur_m_s: self
                    .start
                    .surge_m_s
                    .unwrap_or(self.law_params().virtual_speed_m_s()),
                vr_m_s: 0.0,
            },
            current_ned_m_s: self.current.velocity_ned_m_s(),
            mode: match self.vessel {
                VesselKind::Ideal => VesselMode::Ideal,
                VesselKind::Autopilot => VesselMode::Autopilot(self.autopilot),
                VesselKind::Otter => VesselMode::Hull(Box::new(self.hull_sim()?)),
            },
        })
    }
}
