//! The sim node's parameters: one table of names and slots, and the checks
//! of the whole configuration.

use adaptive_los_core::{AutopilotParams, VesselMode};

use super::faults::FaultConfig;
use crate::param::{ParamError, ParamValue};
use crate::sim::CurrentSpec;

/// Everything the sim node can be told through parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct SimConfig {
    /// Publications per second of simulated time.
    pub rate_hz: f64,
    /// Simulated seconds per wall second.
    pub time_scale: f64,
    /// Publish `rosgraph_msgs/Clock` on `/clock` (always done when
    /// `time_scale` != 1, so other nodes can follow with `use_sim_time`).
    pub publish_clock: bool,
    /// True current.
    pub current: CurrentSpec,
    /// Start pose: North, East (m), heading (deg), relative surge (m/s).
    pub start: [f64; 4],
    /// `autopilot` (default) or `ideal`.
    pub vessel_mode: String,
    /// Autopilot response.
    pub autopilot: AutopilotParams,
    /// Standard deviations of the sensor noise: position (m), heading (rad),
    /// relative velocity (m/s). Zero turns noise off.
    pub noise_std: [f64; 3],
    /// Seed of the noise generator.
    pub noise_seed: i64,
    /// Wall seconds to wait at t = 0 for a guidance node to match before
    /// starting anyway.
    pub wait_for_guidance_s: f64,
    /// Sensor faults to inject (all off by default).
    pub faults: FaultConfig,
}

impl Default for SimConfig {
    /// The paper's Section VI vessel and current.
    fn default() -> Self {
        Self {
            rate_hz: 20.0,
            time_scale: 1.0,
            publish_clock: false,
            current: CurrentSpec {
                speed_m_s: 1.0,
                direction_deg: -40.0,
            },
            start: [-20.0, 10.0, 0.0, 5.0],
            vessel_mode: "autopilot".to_string(),
            autopilot: AutopilotParams::default(),
            noise_std: [0.0; 3],
            noise_seed: 1,
            wait_for_guidance_s: 10.0,
            faults: FaultConfig::default(),
        }
    }
}

const DOUBLES: &[&str] = &[
    "rate_hz",
    "time_scale",
    "current_speed_m_s",
    "current_direction_deg",
    "start_north_m",
    "start_east_m",
    "start_heading_deg",
    "start_surge_m_s",
    "heading_natural_freq_rad_s",
    "heading_damping",
    "yaw_rate_max_rad_s",
    "surge_time_constant_s",
    "surge_accel_max_m_s2",
    "position_noise_std_m",
    "heading_noise_std_rad",
    "velocity_noise_std_m_s",
    "wait_for_guidance_s",
    "drop_probability",
    "latency_s",
    "jitter_s",
    "stuck_after_s",
    "nan_burst_period_s",
    "heading_step_rad",
    "heading_step_at_s",
    "heading_step_duration_s",
];

impl SimConfig {
    fn double_mut(&mut self, name: &str) -> Option<&mut f64> {
        let a = &mut self.autopilot;
        Some(match name {
            "rate_hz" => &mut self.rate_hz,
            "time_scale" => &mut self.time_scale,
            "current_speed_m_s" => &mut self.current.speed_m_s,
            "current_direction_deg" => &mut self.current.direction_deg,
            "start_north_m" => &mut self.start[0],
            "start_east_m" => &mut self.start[1],
            "start_heading_deg" => &mut self.start[2],
            "start_surge_m_s" => &mut self.start[3],
            "heading_natural_freq_rad_s" => &mut a.heading_natural_freq_rad_s,
            "heading_damping" => &mut a.heading_damping,
            "yaw_rate_max_rad_s" => &mut a.yaw_rate_max_rad_s,
            "surge_time_constant_s" => &mut a.surge_time_constant_s,
            "surge_accel_max_m_s2" => &mut a.surge_accel_max_m_s2,
            "position_noise_std_m" => &mut self.noise_std[0],
            "heading_noise_std_rad" => &mut self.noise_std[1],
            "velocity_noise_std_m_s" => &mut self.noise_std[2],
            "wait_for_guidance_s" => &mut self.wait_for_guidance_s,
            "drop_probability" => &mut self.faults.drop_probability,
            "latency_s" => &mut self.faults.latency_s,
            "jitter_s" => &mut self.faults.jitter_s,
            "stuck_after_s" => &mut self.faults.stuck_after_s,
            "nan_burst_period_s" => &mut self.faults.nan_burst_period_s,
            "heading_step_rad" => &mut self.faults.heading_step_rad,
            "heading_step_at_s" => &mut self.faults.heading_step_at_s,
            "heading_step_duration_s" => &mut self.faults.heading_step_duration_s,
            _ => return None,
        })
    }

    /// Every parameter with its current value, for declaration.
    pub fn declarations(&self) -> Vec<(&'static str, ParamValue)> {
        let mut c = self.clone();
        let mut out: Vec<_> = DOUBLES
            .iter()
            .map(|&n| {
                (
                    n,
                    ParamValue::Double(c.double_mut(n).map_or(f64::NAN, |v| *v)),
                )
            })
            .collect();
        out.push(("vessel_mode", ParamValue::String(self.vessel_mode.clone())));
        out.push(("noise_seed", ParamValue::Integer(self.noise_seed)));
        out.push(("publish_clock", ParamValue::Bool(self.publish_clock)));
        out.push((
            "stuck_sensor",
            ParamValue::String(self.faults.stuck_sensor.to_string()),
        ));
        out.push((
            "nan_burst_length",
            ParamValue::Integer(self.faults.nan_burst_length),
        ));
        out.push(("fault_seed", ParamValue::Integer(self.faults.seed)));
        out
    }

    /// This configuration with one parameter changed, if valid.
    ///
    /// # Errors
    /// A reason for the user.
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
        let wrong = |expected: &str| ParamError::wrong_type(name, expected);
        match name {
            "vessel_mode" => {
                next.vessel_mode = value.as_str().ok_or_else(|| wrong("a string"))?.to_string()
            }
            "publish_clock" => {
                next.publish_clock = value.as_bool().ok_or_else(|| wrong("a bool"))?
            }
            "noise_seed" => next.noise_seed = value.as_i64().ok_or_else(|| wrong("an integer"))?,
            "stuck_sensor" => {
                next.faults.stuck_sensor = value
                    .as_str()
                    .ok_or_else(|| wrong("a string: none, position, heading or velocity"))?
                    .parse()?
            }
            "nan_burst_length" => {
                next.faults.nan_burst_length = value.as_i64().ok_or_else(|| wrong("an integer"))?
            }
            "fault_seed" => next.faults.seed = value.as_i64().ok_or_else(|| wrong("an integer"))?,
            _ => {
                let slot = next
                    .double_mut(name)
                    .ok_or_else(|| ParamError::Unknown(name.to_string()))?;
                *slot = value
                    .as_f64()
                    .ok_or_else(|| ParamError::not_a_double(name, value))?;
            }
        }
        Ok(())
    }

    /// # Errors
    /// The first invalid value, as a sentence.
    pub fn validate(&self) -> Result<(), ParamError> {
        let invalid = |reason: String| Err(ParamError::Invalid(reason));
        let mut c = self.clone();
        for &n in DOUBLES {
            let v = c.double_mut(n).map_or(f64::NAN, |v| *v);
            if !v.is_finite() {
                return invalid(format!("{n} = {v} must be finite"));
            }
        }
        if self.rate_hz <= 0.0 || self.rate_hz > 1000.0 {
            return invalid(format!("rate_hz = {} must be in (0, 1000]", self.rate_hz));
        }
        if self.time_scale <= 0.0 || self.time_scale > 1000.0 {
            return invalid(format!(
                "time_scale = {} must be in (0, 1000]",
                self.time_scale
            ));
        }
        if self.current.speed_m_s < 0.0 {
            return invalid("current_speed_m_s must be >= 0".to_string());
        }
        if self.wait_for_guidance_s < 0.0 {
            return invalid("wait_for_guidance_s must be >= 0".to_string());
        }
        if self.noise_std.iter().any(|s| *s < 0.0) {
            return invalid("noise standard deviations must be >= 0".to_string());
        }
        self.autopilot.validate()?;
        self.faults.validate()?;
        self.mode()?;
        Ok(())
    }

    /// The vessel model `vessel_mode` names.
    ///
    /// # Errors
    /// An unknown mode.
    pub fn mode(&self) -> Result<VesselMode, ParamError> {
        match self.vessel_mode.as_str() {
            "autopilot" => Ok(VesselMode::Autopilot(self.autopilot)),
            "ideal" => Ok(VesselMode::Ideal),
            other => Err(ParamError::Invalid(format!(
                "vessel_mode `{other}` must be `autopilot` or `ideal`"
            ))),
        }
    }

    /// Whether `/clock` is published.
    pub fn clock_published(&self) -> bool {
        self.publish_clock || self.time_scale != 1.0
    }

    /// Simulated seconds per tick.
    pub fn tick_s(&self) -> f64 {
        1.0 / self.rate_hz
    }
}
