//! The sim node's parameters: one table (name, unit, description, range,
//! slot), the single source of truth of the declarations, the parameter
//! file `msg_config/vessel_sim_node.yaml`, `describe_parameters` and
//! `--help`, and the checks of the whole configuration.

use adaptive_los_core::vessel::hull::otter::otter;
use adaptive_los_core::{AutopilotParams, HullAutopilotParams, HullParams, HullSim, VesselMode};

use super::faults::{FaultConfig, StuckSensor, MAX_DELAY_S};
use adaptive_los_offline::CurrentSpec;
use adaptive_los_params::{render_params_file, ParamError, ParamSpec, ParamTable, Range, Slot};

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
    /// Also publish `nav/odometry` (nav_msgs/Odometry, REP 105: pose in
    /// ENU `map`, twist over ground in FLU `base_link`), so the sim stands
    /// in for a REP 105 vessel stack.
    pub publish_odometry: bool,
    /// True current.
    pub current: CurrentSpec,
    /// Start pose: North, East (m), heading (deg), relative surge (m/s).
    pub start: [f64; 4],
    /// `autopilot` (default), `ideal` or `otter` (the 3-DOF hull).
    pub vessel_mode: String,
    /// Hull file of the `otter` mode (as `msg_config/vessels/otter.yaml`);
    /// empty: the built-in Otter. The shell reads it into `hull`.
    pub vessel_file: String,
    /// The hull read from `vessel_file` (not a parameter); `None`: the
    /// built-in Otter.
    pub hull: Option<HullParams>,
    /// Autopilot response.
    pub autopilot: AutopilotParams,
    /// The hull's own autopilot (`vessel_mode` otter).
    pub hull_autopilot: HullAutopilotParams,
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
            publish_odometry: false,
            current: CurrentSpec {
                speed_m_s: 1.0,
                direction_deg: -40.0,
            },
            start: [-20.0, 10.0, 0.0, 5.0],
            vessel_mode: "autopilot".to_string(),
            vessel_file: String::new(),
            hull: None,
            autopilot: AutopilotParams::default(),
            hull_autopilot: HullAutopilotParams::default(),
            noise_std: [0.0; 3],
            noise_seed: 1,
            wait_for_guidance_s: 10.0,
            faults: FaultConfig::default(),
        }
    }
}

const NOISE: Range = Range::float(0.0, 100.0);
const DELAY: Range = Range::float(0.0, MAX_DELAY_S);
const TIME: Range = Range::float(0.0, 1e6);

/// The table's rows.
type Spec = ParamSpec<SimConfig>;

static SPECS: &[ParamSpec<SimConfig>] = &[
    Spec::double(
        "rate_hz",
        "Hz",
        "Publications per simulated second.",
        Range::float(0.1, 1000.0),
        |c| &mut c.rate_hz,
    )
    .start_only()
    .first_of("Timing"),
    Spec::double(
        "time_scale",
        "",
        "Simulated seconds per wall second; != 1 publishes /clock.",
        Range::float(1e-3, 1000.0),
        |c| &mut c.time_scale,
    )
    .start_only(),
    Spec {
        name: "publish_clock",
        unit: "",
        description: "Publish /clock also at time_scale 1.",
        range: Range::None,
        read_only: false,
        section: None,
        slot: Slot::Bool(|c| &mut c.publish_clock),
    },
    Spec {
        name: "publish_odometry",
        unit: "",
        description: "Also publish nav/odometry (REP 105: pose in ENU map, twist over ground in FLU base_link).",
        range: Range::None,
        read_only: true,
        section: None,
        slot: Slot::Bool(|c| &mut c.publish_odometry),
    },
    Spec::double(
        "wait_for_guidance_s",
        "s",
        "Hold t = 0 until a guidance node matches, at most this long (wall time).",
        Range::float(0.0, 3600.0),
        |c| &mut c.wait_for_guidance_s,
    )
    .start_only(),
    Spec::double(
        "current_speed_m_s",
        "m/s",
        "Current speed Uc.",
        Range::float(0.0, 20.0),
        |c| &mut c.current.speed_m_s,
    )
    .first_of("Current and start"),
    Spec::double(
        "current_direction_deg",
        "deg",
        "Current direction beta_c, flowing toward, clockwise from North.",
        Range::float(-360.0, 360.0),
        |c| &mut c.current.direction_deg,
    ),
    Spec::double(
        "start_north_m",
        "m",
        "Start position North.",
        Range::float(-1e7, 1e7),
        |c| &mut c.start[0],
    )
    .start_only(),
    Spec::double(
        "start_east_m",
        "m",
        "Start position East.",
        Range::float(-1e7, 1e7),
        |c| &mut c.start[1],
    )
    .start_only(),
    Spec::double(
        "start_heading_deg",
        "deg",
        "Start heading, clockwise from North.",
        Range::float(-360.0, 360.0),
        |c| &mut c.start[2],
    )
    .start_only(),
    Spec::double(
        "start_surge_m_s",
        "m/s",
        "Start relative surge speed ur.",
        Range::float(-30.0, 30.0),
        |c| &mut c.start[3],
    )
    .start_only(),
    Spec {
        name: "vessel_mode",
        unit: "",
        description: "autopilot (lags the references), ideal (psi = psi_d, ur = u_rd at once, \
            Remark 1) or otter (3-DOF hull with two propellers and its heading and surge \
            autopilot: sways, vr != 0; the gains below are the autopilot mode's).",
        range: Range::None,
        read_only: false,
        section: None,
        slot: Slot::Choice {
            choices: &["autopilot", "ideal", "otter"],
            get: |c| c.vessel_mode.clone(),
            set: |c, s| {
                c.vessel_mode = s.to_string();
                Ok(())
            },
        },
    }
    .first_of("Vessel and autopilot"),
    Spec::new(
        "vessel_file",
        "",
        "Hull file of vessel_mode otter (as msg_config/vessels/otter.yaml: mass, inertia, \
         added mass, damping, thrusters); empty: the built-in Otter USV.",
        Range::None,
        Slot::Text(|c| &mut c.vessel_file),
    )
    .start_only(),
    Spec::double(
        "heading_natural_freq_rad_s",
        "rad/s",
        "Natural frequency omega_n of the heading response.",
        Range::float(1e-3, 100.0),
        |c| &mut c.autopilot.heading_natural_freq_rad_s,
    ),
    Spec::double(
        "heading_damping",
        "",
        "Damping ratio zeta of the heading response.",
        Range::float(1e-3, 100.0),
        |c| &mut c.autopilot.heading_damping,
    ),
    Spec::double(
        "yaw_rate_max_rad_s",
        "rad/s",
        "Yaw-rate limit.",
        Range::float(1e-3, 10.0),
        |c| &mut c.autopilot.yaw_rate_max_rad_s,
    ),
    Spec::double(
        "surge_time_constant_s",
        "s",
        "Time constant T of the surge response.",
        Range::float(1e-3, 1000.0),
        |c| &mut c.autopilot.surge_time_constant_s,
    ),
    Spec::double(
        "surge_accel_max_m_s2",
        "m/s^2",
        "Surge acceleration limit.",
        Range::float(1e-3, 100.0),
        |c| &mut c.autopilot.surge_accel_max_m_s2,
    ),
    Spec::double(
        "hull_heading_ref_natural_freq_rad_s",
        "rad/s",
        "vessel_mode otter: natural frequency of the heading reference model.",
        Range::float(1e-3, 100.0),
        |c| &mut c.hull_autopilot.heading_ref_natural_freq_rad_s,
    )
    .start_only()
    .first_of("Hull autopilot (vessel_mode otter; read at start)"),
    Spec::double(
        "hull_yaw_rate_max_rad_s",
        "rad/s",
        "vessel_mode otter: yaw-rate limit of the heading reference model.",
        Range::float(1e-3, 10.0),
        |c| &mut c.hull_autopilot.yaw_rate_max_rad_s,
    )
    .start_only(),
    Spec::double(
        "hull_heading_natural_freq_rad_s",
        "rad/s",
        "vessel_mode otter: natural frequency w of the heading PID loop.",
        Range::float(1e-3, 100.0),
        |c| &mut c.hull_autopilot.heading_natural_freq_rad_s,
    )
    .start_only(),
    Spec::double(
        "hull_heading_damping",
        "",
        "vessel_mode otter: damping ratio zeta of the heading PID loop.",
        Range::float(1e-3, 100.0),
        |c| &mut c.hull_autopilot.heading_damping,
    )
    .start_only(),
    Spec::double(
        "hull_surge_time_constant_s",
        "s",
        "vessel_mode otter: time constant of the surge reference lag.",
        Range::float(1e-3, 1000.0),
        |c| &mut c.hull_autopilot.surge_time_constant_s,
    )
    .start_only(),
    Spec::double(
        "hull_surge_accel_max_m_s2",
        "m/s^2",
        "vessel_mode otter: limit on the surge reference's rate.",
        Range::float(1e-3, 100.0),
        |c| &mut c.hull_autopilot.surge_accel_max_m_s2,
    )
    .start_only(),
    Spec::double(
        "hull_surge_natural_freq_rad_s",
        "rad/s",
        "vessel_mode otter: natural frequency of the surge PI loop.",
        Range::float(1e-3, 100.0),
        |c| &mut c.hull_autopilot.surge_natural_freq_rad_s,
    )
    .start_only(),
    Spec::double(
        "hull_surge_min_m_s",
        "m/s",
        "vessel_mode otter: lowest surge reference followed.",
        Range::float(-10.0, 50.0),
        |c| &mut c.hull_autopilot.surge_min_m_s,
    )
    .start_only(),
    Spec::double(
        "hull_surge_max_m_s",
        "m/s",
        "vessel_mode otter: highest surge reference followed (inside the hull's top speed, so thrust is left for steering).",
        Range::float(0.01, 50.0),
        |c| &mut c.hull_autopilot.surge_max_m_s,
    )
    .start_only(),
    Spec::double(
        "position_noise_std_m",
        "m",
        "Standard deviation of the position noise.",
        NOISE,
        |c| &mut c.noise_std[0],
    )
    .first_of("Sensor noise (Gaussian, 0 = off)"),
    Spec::double(
        "heading_noise_std_rad",
        "rad",
        "Standard deviation of the heading noise.",
        Range::float(0.0, 3.2),
        |c| &mut c.noise_std[1],
    ),
    Spec::double(
        "velocity_noise_std_m_s",
        "m/s",
        "Standard deviation of the ur and vr noise.",
        NOISE,
        |c| &mut c.noise_std[2],
    ),
    Spec::integer(
        "noise_seed",
        "Seed of the noise generator.",
        Range::None,
        |c| &mut c.noise_seed,
    )
    .start_only(),
    Spec::double(
        "drop_probability",
        "",
        "Each tick's sample set (heading, velocity, position) is not published.",
        Range::float(0.0, 1.0),
        |c| &mut c.faults.drop_probability,
    )
    .first_of("Fault injection (all off by default; times are simulated seconds)"),
    Spec::double(
        "latency_s",
        "s",
        "Added delay of every sample set.",
        DELAY,
        |c| &mut c.faults.latency_s,
    ),
    Spec::double(
        "jitter_s",
        "s",
        "Plus a uniform delay in [0, jitter_s]; order is kept.",
        DELAY,
        |c| &mut c.faults.jitter_s,
    ),
    Spec {
        name: "stuck_sensor",
        unit: "",
        description: "This sensor repeats its value from stuck_after_s on (stamps still advance).",
        range: Range::None,
        read_only: false,
        section: None,
        slot: Slot::Choice {
            choices: &["none", "position", "heading", "velocity"],
            get: |c| c.faults.stuck_sensor.to_string(),
            set: |c, s| {
                c.faults.stuck_sensor = s.parse::<StuckSensor>()?;
                Ok(())
            },
        },
    },
    Spec::double(
        "stuck_after_s",
        "s",
        "When the stuck sensor freezes.",
        TIME,
        |c| &mut c.faults.stuck_after_s,
    ),
    Spec::double(
        "nan_burst_period_s",
        "s",
        "Every period (0 = never) a burst of NaN in every field ...",
        TIME,
        |c| &mut c.faults.nan_burst_period_s,
    ),
    Spec::integer(
        "nan_burst_length",
        "... lasting this many sample sets.",
        Range::integer(1, 1_000_000),
        |c| &mut c.faults.nan_burst_length,
    ),
    Spec::double(
        "heading_step_rad",
        "rad",
        "Compass glitch: added to the heading (0 = never) ...",
        Range::float(-10.0, 10.0),
        |c| &mut c.faults.heading_step_rad,
    ),
    Spec::double(
        "heading_step_at_s",
        "s",
        "... from this time ...",
        TIME,
        |c| &mut c.faults.heading_step_at_s,
    ),
    Spec::double(
        "heading_step_duration_s",
        "s",
        "... for this long.",
        Range::float(1e-3, 1e6),
        |c| &mut c.faults.heading_step_duration_s,
    ),
    Spec::integer(
        "fault_seed",
        "Seed of the drop and jitter draws.",
        Range::None,
        |c| &mut c.faults.seed,
    ),
];

impl ParamTable for SimConfig {
    fn specs() -> &'static [ParamSpec<Self>] {
        SPECS
    }

    /// The rules beyond each parameter's own range: the autopilot's, the
    /// faults', and a known vessel mode.
    fn validate(&self) -> Result<(), ParamError> {
        self.autopilot.validate()?;
        self.faults.validate()?;
        self.mode()?;
        Ok(())
    }
}

/// The comment at the head of `msg_config/vessel_sim_node.yaml`.
const PARAMS_FILE_HEADER: &str = "\
Parameters of vessel_sim_node (node `vessel_sim`): the paper's Section VI
vessel and current, with an autopilot that lags the references. They equal
the built-in defaults. Generated from the node's parameter table
(`adaptive_los params-file vessel-sim`); `vessel_sim_node --help` and
`describe_parameters` say the same.

  ros2 run adaptive_los vessel_sim_node --ros-args --params-file vessel_sim_node.yaml
  vessel_sim_node --ros-args --params-file msg_config/vessel_sim_node.yaml
";

impl SimConfig {
    /// The node's parameter file with every default (what
    /// `msg_config/vessel_sim_node.yaml` holds).
    pub fn params_file() -> String {
        render_params_file::<Self>(PARAMS_FILE_HEADER, "vessel_sim")
    }

    /// The vessel model `vessel_mode` names.
    ///
    /// # Errors
    /// An unknown mode.
    pub fn mode(&self) -> Result<VesselMode, ParamError> {
        match self.vessel_mode.as_str() {
            "autopilot" => Ok(VesselMode::Autopilot(self.autopilot)),
            "ideal" => Ok(VesselMode::Ideal),
            "otter" => Ok(VesselMode::Hull(Box::new(self.hull_sim()?))),
            other => Err(ParamError::Invalid(format!(
                "vessel_mode `{other}` must be `autopilot`, `ideal` or `otter`"
            ))),
        }
    }

    /// The hull of the `otter` mode (`hull`, or the built-in Otter) with
    /// `hull_autopilot`, at rest.
    ///
    /// # Errors
    /// An invalid hull.
    pub fn hull_sim(&self) -> Result<HullSim, ParamError> {
        let hull = self.hull.clone().unwrap_or_else(otter);
        HullSim::new(hull, self.hull_autopilot)
            .map_err(|e| ParamError::Invalid(format!("hull: {e}")))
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
