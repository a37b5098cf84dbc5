//! Offline closed-loop simulation of the law and the kinematic vessel, and
//! the scenario files that describe it.

use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

use crate::angle::wrap_to_pi;
use crate::error::GuidanceError;
use crate::guidance::GuidanceOutput;
use crate::law::{AnyLaw, GuidanceLaw, IdealSurgeLoop, LawKind, LawParams};
use crate::laws::{AlosParams, IlosParams, LosParams};
use crate::params::AdaptiveLosParams;
use crate::path::{Path, PointNed};
use crate::vessel::{AutopilotParams, Vessel, VesselMode, VesselState};

/// The paper's Section VI scenario, as shipped in `msg_config/scenarios/`.
pub const SECTION_VI_YAML: &str = include_str!("../msg_config/scenarios/section_vi.yaml");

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
    pub fn velocity_ned_m_s(&self) -> Vector2<f64> {
        let b = self.direction_deg.to_radians();
        self.speed_m_s * Vector2::new(b.cos(), b.sin())
    }

    /// The true path-frame components of eq. (13):
    /// (theta_x, theta_y) = Uc (cos(beta_c - gamma_p), sin(beta_c - gamma_p)), m/s.
    pub fn in_path_frame(&self, gamma_p_rad: f64) -> (f64, f64) {
        let rel = self.direction_deg.to_radians() - gamma_p_rad;
        (self.speed_m_s * rel.cos(), self.speed_m_s * rel.sin())
    }
}

/// Which vessel model closes the loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum VesselKind {
    /// Remark 1: perfect heading and speed tracking.
    Ideal,
    /// Heading and surge lags with rate limits.
    Autopilot,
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
    /// Tuning of conventional LOS; absent: [`LosParams::matching`] `guidance`.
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
    pub fn from_yaml(text: &str) -> Result<Self, GuidanceError> {
        let s: Self = serde_yaml_ng::from_str(text)
            .map_err(|e| GuidanceError::InvalidScenario(e.to_string()))?;
        s.validate()?;
        Ok(s)
    }

    /// The parameters of `kind` in this scenario: its own section, or the
    /// defaults matching the `guidance` section.
    pub fn law_params_for(&self, kind: LawKind) -> LawParams {
        match kind {
            LawKind::Adaptive => LawParams::Adaptive(self.guidance),
            LawKind::Los => LawParams::Los(
                self.los
                    .unwrap_or_else(|| LosParams::matching(&self.guidance)),
            ),
            LawKind::Ilos => LawParams::Ilos(
                self.ilos
                    .unwrap_or_else(|| IlosParams::matching(&self.guidance)),
            ),
            LawKind::Alos => LawParams::Alos(
                self.alos
                    .unwrap_or_else(|| AlosParams::matching(&self.guidance)),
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
    pub fn validate(&self) -> Result<(), GuidanceError> {
        self.path()?;
        self.guidance.validate()?;
        self.law_params().validate()?;
        self.autopilot.validate()?;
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
            return Err(GuidanceError::InvalidScenario(
                "start pose and current must be finite".into(),
            ));
        }
        if !(self.duration_s.is_finite() && self.duration_s > 0.0) {
            return Err(GuidanceError::InvalidScenario(format!(
                "duration_s = {} must be > 0",
                self.duration_s
            )));
        }
        let max_step_s = self.law_params().max_step_s();
        if !(self.dt_s.is_finite() && self.dt_s > 0.0 && self.dt_s <= max_step_s) {
            return Err(GuidanceError::InvalidScenario(format!(
                "dt_s = {} must be in (0, max_step_s = {}]",
                self.dt_s, max_step_s
            )));
        }
        Ok(())
    }

    /// The waypoint path.
    ///
    /// # Errors
    /// See [`Path::new`].
    pub fn path(&self) -> Result<Path, GuidanceError> {
        Path::new(
            self.waypoints_ned
                .iter()
                .map(|w| PointNed::new(w[0], w[1]))
                .collect(),
        )
    }

    /// The vessel at its start pose.
    pub fn vessel(&self) -> Vessel {
        Vessel {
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
            },
        }
    }
}

/// One sample of a run: the vessel at time `t_s` and the law's output there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Simulated time, s.
    pub t_s: f64,
    /// Vessel state at `t_s` (in ideal mode, with psi = psi_d and ur = u_rd).
    pub vessel: VesselState,
    /// Guidance output at `t_s`.
    pub out: GuidanceOutput,
}

/// Runs a scenario with its law (`scenario.law`) and calls `on_sample` at
/// every step, from t = 0 to `duration_s` inclusive. Allocates nothing per
/// step.
///
/// # Errors
/// An invalid scenario, or a guidance step that fails.
pub fn run_with<F: FnMut(&Sample)>(
    scenario: &Scenario,
    mut on_sample: F,
) -> Result<(), GuidanceError> {
    scenario.validate()?;
    let mut law = scenario.build_law()?;
    run_law_with(scenario, &mut law, &mut on_sample)
}

/// As [`run_with`], with a law the caller built (and may inspect
/// afterwards): any [`GuidanceLaw`], including `&mut dyn GuidanceLaw`. The
/// scenario's `law` field is not consulted.
///
/// # Errors
/// A guidance step that fails.
pub fn run_law_with<L: GuidanceLaw + ?Sized, F: FnMut(&Sample)>(
    scenario: &Scenario,
    law: &mut L,
    mut on_sample: F,
) -> Result<(), GuidanceError> {
    let mut vessel = scenario.vessel();
    let dt = scenario.dt_s;
    let steps = (scenario.duration_s / dt).round() as usize;
    // Remark 1: the ideal vessel's surge is the law's own reference.
    let mut surge = IdealSurgeLoop::new(vessel.state.ur_m_s);
    for k in 0..=steps {
        let meas = vessel.state.measurement();
        let out = match vessel.mode {
            VesselMode::Ideal => law.step_ideal(&meas, dt, &mut surge)?,
            VesselMode::Autopilot(_) => law.step(&meas, dt)?,
        };
        if vessel.mode == VesselMode::Ideal {
            vessel.state.heading_rad = out.psi_d_rad;
            vessel.state.ur_m_s = out.u_rd_m_s;
            vessel.state.vr_m_s = 0.0;
        }
        on_sample(&Sample {
            t_s: k as f64 * dt,
            vessel: vessel.state,
            out,
        });
        if k < steps {
            vessel.advance(out.psi_d_rad, out.u_rd_m_s, dt);
        }
    }
    Ok(())
}

/// Runs a scenario and keeps every sample.
///
/// # Errors
/// As [`run_with`].
pub fn run(scenario: &Scenario) -> Result<Vec<Sample>, GuidanceError> {
    let mut samples = Vec::with_capacity((scenario.duration_s / scenario.dt_s) as usize + 2);
    run_with(scenario, |s| samples.push(*s))?;
    Ok(samples)
}

/// Final values of a run, in the units of `summary.json`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FinalValues {
    /// s
    pub t: f64,
    /// m/s
    pub u_rd: f64,
    /// Heading, degrees.
    pub psi_deg: f64,
    /// Absolute sideslip beta = course - heading, degrees.
    pub beta_deg: f64,
    /// m
    pub xe: f64,
    /// m
    pub ye: f64,
    /// m/s; `None` for a law without a current estimate.
    pub theta_x_hat: Option<f64>,
    /// m/s; `None` for a law without a current estimate.
    pub theta_y_hat: Option<f64>,
    /// m/s; `None` for a law without a current estimate.
    pub current_speed_hat: Option<f64>,
    /// Degrees, flowing toward; `None` for a law without a current estimate.
    pub current_direction_hat_deg: Option<f64>,
}

/// First times after which a condition holds to the end of the run (null if never).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ConvergenceTimes {
    /// hypot(xe, ye) < 0.1 m.
    pub position_0p1m: Option<f64>,
    /// |Uc_hat - Uc| < 1 % of Uc (or 0.01 m/s when Uc = 0); null too for a
    /// law without a current estimate.
    pub current_speed_1pct: Option<f64>,
}

/// Contents of `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// The guidance law that ran.
    pub law: LawKind,
    /// Values at the last sample.
    #[serde(rename = "final")]
    pub final_values: FinalValues,
    /// Convergence times.
    pub convergence_time_s: ConvergenceTimes,
    /// The true current, for comparison.
    pub current_truth: CurrentSpec,
}

/// Absolute sideslip beta = course - heading (radians, wrapped).
pub fn absolute_sideslip_rad(state: &VesselState, current_ned_m_s: Vector2<f64>) -> f64 {
    let v = state.ground_velocity_ned(current_ned_m_s);
    wrap_to_pi(v.y.atan2(v.x) - state.heading_rad)
}

/// Tracks "first time after which `cond` holds to the end".
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct SinceTime(pub(crate) Option<f64>);

impl SinceTime {
    pub(crate) fn update(&mut self, t_s: f64, cond: bool) {
        match (cond, self.0) {
            (true, None) => self.0 = Some(t_s),
            (false, _) => self.0 = None,
            _ => {}
        }
    }
}

/// Accumulates a [`Summary`] sample by sample, without storing the run.
#[derive(Debug, Clone)]
pub struct SummaryBuilder {
    scenario: String,
    law: LawKind,
    current: CurrentSpec,
    last: Option<Sample>,
    position: SinceTime,
    speed: SinceTime,
}

impl SummaryBuilder {
    /// A builder for `scenario`.
    pub fn new(scenario: &Scenario) -> Self {
        Self {
            scenario: scenario.name.clone(),
            law: scenario.law,
            current: scenario.current,
            last: None,
            position: SinceTime::default(),
            speed: SinceTime::default(),
        }
    }

    /// Takes one sample.
    pub fn push(&mut self, s: &Sample) {
        let e = s.out.errors;
        self.position.update(s.t_s, e.xe_m.hypot(e.ye_m) < 0.1);
        let uc = self.current.speed_m_s;
        let tol = if uc > 0.0 { 0.01 * uc } else { 0.01 };
        if let Some(c) = s.out.current {
            self.speed.update(s.t_s, (c.speed_m_s - uc).abs() < tol);
        }
        self.last = Some(*s);
    }

    /// The summary, or `None` before the first sample.
    pub fn finish(&self) -> Option<Summary> {
        let s = self.last?;
        let o = &s.out;
        let has_current = o.current.is_some();
        Some(Summary {
            scenario: self.scenario.clone(),
            law: self.law,
            final_values: FinalValues {
                t: s.t_s,
                u_rd: o.u_rd_m_s,
                psi_deg: s.vessel.heading_rad.to_degrees(),
                beta_deg: absolute_sideslip_rad(&s.vessel, self.current.velocity_ned_m_s())
                    .to_degrees(),
                xe: o.errors.xe_m,
                ye: o.errors.ye_m,
                theta_x_hat: has_current.then_some(o.observer.theta_x_hat_m_s),
                theta_y_hat: has_current.then_some(o.observer.theta_y_hat_m_s),
                current_speed_hat: o.current.map(|c| c.speed_m_s),
                current_direction_hat_deg: o.current.map(|c| c.direction_rad.to_degrees()),
            },
            convergence_time_s: ConvergenceTimes {
                position_0p1m: self.position.0,
                current_speed_1pct: self.speed.0,
            },
            current_truth: self.current,
        })
    }
}

/// Steady state the law must reach on a straight segment: the ground
/// velocity is Ut along gamma_p, so the water-relative velocity is
/// Ut (cos gamma_p, sin gamma_p) - (Vx, Vy). Returns (speed through the
/// water u_rd, heading psi, absolute sideslip beta), m/s and radians.
pub fn analytic_steady_state(
    gamma_p_rad: f64,
    virtual_speed_m_s: f64,
    current_ned_m_s: Vector2<f64>,
) -> (f64, f64, f64) {
    let ground = virtual_speed_m_s * Vector2::new(gamma_p_rad.cos(), gamma_p_rad.sin());
    let water = ground - current_ned_m_s;
    let psi = water.y.atan2(water.x);
    (water.norm(), psi, wrap_to_pi(gamma_p_rad - psi))
}
