//! The guidance node's parameters: one table (name, unit, description,
//! range, slot), the single source of truth of the declarations, the
//! parameter file `msg_config/guidance_node.yaml`, `describe_parameters`
//! and `--help`, and the checks of the whole configuration.
//!
//! The ranges keep every observer finite (docs/EQUATIONS.md, section 10):
//! with them the fastest observer rate k1 + Ur / Delta, kx + k3, sqrt(k2),
//! sqrt(k4) is at most 2000 1/s, so even a step of max_step_s = 60 s in the
//! largest number of RK4 sub-steps (1e5) has h x rate <= 1.2, inside RK4's
//! stability limit of 2.78 on the real axis.

use adaptive_los_core::{
    AdaptiveLosParams, AnyLaw, EndOfPath, GuidanceError, LawKind, LawParams, WaypointPath,
};

use std::fmt;
use std::str::FromStr;

use crate::frames::{BodyFrame, WorldFrame};
use crate::geodesy::{check_lat_lon, Datum};
use adaptive_los_params::{render_params_file_of, ParamError, ParamSpec, ParamTable, Range, Slot};

fn invalid(reason: String) -> ParamError {
    ParamError::Invalid(reason)
}

/// Everything the guidance node can be told through parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct GuidanceConfig {
    /// Tuning of the law. `u_rd_min_m_s`/`u_rd_max_m_s` are always set here.
    pub law: AdaptiveLosParams,
    /// Waypoints as a flat `[n0, e0, n1, e1, ...]` list, metres NED.
    /// Empty (the default) with `waypoints_geo` empty too: no mission, and
    /// the node publishes no references until a path arrives.
    pub waypoints_ne: Vec<f64>,
    /// Inputs older than this stop the references, s. A position stamp
    /// that goes back by more than this means the source restarted.
    pub input_timeout_s: f64,
    /// Positions farther than this from the NED origin are dropped as
    /// sensor faults, m. Waypoints must lie within it too.
    pub max_position_m: f64,
    /// Most waypoints a path may have (`waypoints` and `waypoints_geo`
    /// together, or a `nav_msgs/Path`): bounds the node's memory, and keeps
    /// the parameter services' replies, 16 bytes per waypoint, below the
    /// 65000 bytes a DDS reply may have (a larger one is refused:
    /// `adaptive_los_ros::endpoints::MAX_DDS_REPLY_BYTES`).
    pub max_waypoints: i64,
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
    /// Configure and activate at start (the managed-node lifecycle); off:
    /// the node waits, unconfigured, for `change_state`.
    pub autostart: bool,
    /// Where position and heading come from (read at start).
    pub pose_input: PoseInput,
    /// The world frame of inputs with an empty `frame_id`.
    pub default_world_frame: WorldFrame,
    /// The body frame of twists with an empty `frame_id`.
    pub default_body_frame: BodyFrame,
    /// The frame of the references and the current estimate.
    pub output_frame: WorldFrame,
    /// Latitude of the local NED origin, deg (WGS84); 0 with
    /// `datum_longitude_deg` 0 means none given.
    pub datum_latitude_deg: f64,
    /// Longitude of the local NED origin, deg (WGS84).
    pub datum_longitude_deg: f64,
    /// A geodetic route `[lat0, lon0, lat1, lon1, ...]`, deg; when not
    /// empty it is the path (converted about the datum) and `waypoints` is
    /// not used.
    pub waypoints_geo: Vec<f64>,
}

/// Where the node reads the vessel's position and heading. The velocity
/// through the water always comes from `nav/relative_velocity`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PoseInput {
    /// `nav/position` (PointStamped) and `nav/heading` (Float64).
    Split,
    /// `nav/odometry` (nav_msgs/Odometry): pose only; its twist is over
    /// ground and is not the relative velocity.
    Odometry,
    /// `nav/fix` (sensor_msgs/NavSatFix) about the datum, heading from
    /// `nav/imu` (sensor_msgs/Imu).
    NavSatFix,
}

impl PoseInput {
    /// Every mode, as the parameter names them.
    pub const NAMES: [&'static str; 3] = ["split", "odometry", "navsatfix"];
}

impl fmt::Display for PoseInput {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(Self::NAMES[*self as usize])
    }
}

impl FromStr for PoseInput {
    type Err = ParamError;
    fn from_str(s: &str) -> Result<Self, ParamError> {
        match s {
            "split" => Ok(PoseInput::Split),
            "odometry" => Ok(PoseInput::Odometry),
            "navsatfix" => Ok(PoseInput::NavSatFix),
            _ => Err(invalid(format!(
                "pose_input {s:?} is none of split, odometry, navsatfix"
            ))),
        }
    }
}

impl Default for GuidanceConfig {
    /// The paper's Section VI gains, with a vessel speed range of [0, 20]
    /// m/s that is never active there; no path (the node waits for one)
    /// and a route that stops at its last waypoint. [`GuidanceConfig::paper`]
    /// is the paper's scenario whole.
    fn default() -> Self {
        Self {
            law: AdaptiveLosParams {
                u_rd_min_m_s: Some(0.0),
                u_rd_max_m_s: Some(20.0),
                end_of_path: EndOfPath::Stop,
                ..AdaptiveLosParams::default()
            },
            waypoints_ne: Vec::new(),
            input_timeout_s: 1.0,
            max_position_m: 1e6,
            max_waypoints: DEFAULT_MAX_WAYPOINTS,
            reset_after_s: 5.0,
            law_kind: LawKind::Adaptive,
            autostart: true,
            pose_input: PoseInput::Split,
            default_world_frame: WorldFrame::Ned,
            default_body_frame: BodyFrame::Frd,
            output_frame: WorldFrame::Ned,
            datum_latitude_deg: 0.0,
            datum_longitude_deg: 0.0,
            waypoints_geo: Vec::new(),
        }
    }
}

/// Name of the waypoint parameter.
pub const WAYPOINTS: &str = "waypoints";
/// Name of the geodetic waypoint parameter.
pub const WAYPOINTS_GEO: &str = "waypoints_geo";

/// Default of `max_waypoints`: a 2000-point path (a 10 km route every
/// 5 m) makes a 32 kB parameter reply.
pub const DEFAULT_MAX_WAYPOINTS: i64 = 2000;

/// The largest `max_waypoints`: 3500 waypoints are 56 kB of doubles in a
/// reply, still under the 65000 bytes a DDS reply may have.
pub const MAX_WAYPOINTS_LIMIT: i64 = 3500;
/// Name of the law parameter.
pub const LAW: &str = "law";
/// Name of the lifecycle start parameter.
pub const AUTOSTART: &str = "autostart";

/// The table's rows.
type Spec = ParamSpec<GuidanceConfig>;

static SPECS: &[ParamSpec<GuidanceConfig>] = &[
    Spec {
            name: LAW,
            unit: "",
            description: "Guidance law: adaptive (the paper's) or a comparison law with its default gains.",
            range: Range::None,
            read_only: false,
            section: None,
            slot: Slot::Choice {
                choices: &LawKind::NAMES,
                get: |c| c.law_kind.to_string(),
                set: |c, s| {
                    c.law_kind = s.parse()?;
                    Ok(())
                },
            },
        }.first_of("Law and path"),
    Spec {
        name: WAYPOINTS,
        unit: "m",
        description: "Path as a flat [n0, e0, n1, e1, ...] list in local NED, at least 2 distinct points.",
        range: Range::None,
        read_only: false,
        section: None,
        slot: Slot::DoubleArray(|c| &mut c.waypoints_ne),
    },
    Spec {
        name: WAYPOINTS_GEO,
        unit: "deg",
        description: "Geodetic path [lat0, lon0, lat1, lon1, ...] (WGS84); when not empty it replaces waypoints, converted about the datum (the first point if no datum is set).",
        range: Range::None,
        read_only: false,
        section: None,
        slot: Slot::DoubleArray(|c| &mut c.waypoints_geo),
    },
    Spec::double("datum_latitude_deg", "deg", "Latitude of the local NED origin (WGS84); 0 with datum_longitude_deg 0 means no datum.", Range::float(-90.0, 90.0), |c| &mut c.datum_latitude_deg),
    Spec::double("datum_longitude_deg", "deg", "Longitude of the local NED origin (WGS84).", Range::float(-180.0, 180.0), |c| &mut c.datum_longitude_deg),
    Spec::double("lookahead_m", "m", "Lookahead distance Delta, eq. (15).", Range::float(0.1, 1e4), |c| &mut c.law.lookahead_m).first_of("Guidance law, eqs. (15)-(45)"),
    Spec::double("virtual_speed_m_s", "m/s", "Speed Ut of the virtual particle, eqs. (6)-(7).", Range::float(0.01, 50.0), |c| &mut c.law.virtual_speed_m_s),
    Spec::double("kx", "1/s", "Along-track error gain kx, eq. (37).", Range::float(1e-3, 100.0), |c| &mut c.law.kx),
    Spec::double("k1", "1/s", "Cross-track observer injection gain k1, eq. (17).", Range::float(0.0, 1e3), |c| &mut c.law.k1),
    Spec::double("k2", "1/s^2", "Cross-track adaptation gain k2, eq. (18).", Range::float(1e-6, 1e6), |c| &mut c.law.k2),
    Spec::double("k3", "1/s", "Along-track observer injection gain k3, eq. (39); (41) needs kx + k3 > 0.", Range::float(-100.0, 1e3), |c| &mut c.law.k3),
    Spec::double("k4", "1/s^2", "Along-track adaptation gain k4, eq. (40); (41) needs k4 > 0.", Range::float(1e-6, 1e6), |c| &mut c.law.k4),
    Spec::double("theta_y_bound_m_s", "m/s", "Projection bound M_theta on |theta_y_hat|, eq. (18); keep it below the vessel speed.", Range::float(1e-3, 50.0), |c| &mut c.law.theta_y_bound_m_s),
    Spec::double("alpha_sat", "", "Saturation v_max of eq. (27): |alpha_y| <= alpha_sat Delta.", Range::float(1e-3, 100.0), |c| &mut c.law.alpha_sat),
    Spec::double("s_max", "", "Bound on |s| = |theta_y_hat / Ur| in eq. (26), so its root stays real.", Range::float(0.01, 0.999), |c| &mut c.law.s_max),
    Spec::double("epsilon_m_s", "m/s", "sigma of eq. (28), added to Ur below it so eq. (26) stays finite.", Range::float(1e-6, 1.0), |c| &mut c.law.epsilon_m_s),
    Spec::double("u_rd_min_m_s", "m/s", "Lower limit of the surge reference u_rd, eq. (37) (the vessel's speed range).", Range::float(0.0, 100.0), |c| c.law.u_rd_min_m_s.get_or_insert(0.0)),
    Spec::double("u_rd_max_m_s", "m/s", "Upper limit of u_rd (the hull's top speed through the water); while a limit binds, the particle waits for the vessel.", Range::float(0.01, 100.0), |c| c.law.u_rd_max_m_s.get_or_insert(100.0)),
    Spec {
        name: "end_of_path",
        unit: "",
        description: "Past the last waypoint: stop (the particle stops there; once the vessel has passed it, surge_ref is 0 and the route is complete) or continue (the paper's: on along the last segment).",
        range: Range::None,
        read_only: false,
        section: None,
        slot: Slot::Choice {
            choices: &EndOfPath::NAMES,
            get: |c| c.law.end_of_path.name().to_string(),
            set: |c, s| {
                c.law.end_of_path = EndOfPath::from_name(s)
                    .ok_or_else(|| invalid(format!("end_of_path {s:?} is neither stop nor continue")))?;
                Ok(())
            },
        },
    },
    Spec::double("follow_window_s", "s", "Time constant of the follow check (is the vessel making u_rd and psi_d?) and of the estimate's uncertainty envelope.", Range::float(0.1, 600.0), |c| &mut c.law.follow_window_s).first_of("Following and the estimate's status (docs/EQUATIONS.md, 10.1)"),
    Spec::double("follow_surge_tol_m_s", "m/s", "u_rd - ur, low-passed over follow_window_s, above half of this holds theta_x_hat; above all of it, the hull is slow and the particle waits for it.", Range::float(0.01, 10.0), |c| &mut c.law.follow_surge_tol_m_s),
    Spec::double("follow_heading_tol_rad", "rad", "A heading this far off psi_d holds theta_y_hat.", Range::float(0.01, 3.2), |c| &mut c.law.follow_heading_tol_rad),
    Spec::double("converged_tol_m_s", "m/s", "The current estimate is converged once its uncertainty stays below this.", Range::float(1e-6, 10.0), |c| &mut c.law.converged_tol_m_s),
    Spec::double("max_relative_speed_m_s", "m/s", "Faster ur or vr readings are dropped as sensor faults.", Range::float(0.1, 100.0), |c| &mut c.law.max_relative_speed_m_s).first_of("Input checks and timing"),
    Spec::double("max_position_m", "m", "Positions (and waypoints) farther than this from the NED origin are faults.", Range::float(1.0, 1e8), |c| &mut c.max_position_m),
    Spec::integer("max_waypoints", "Most waypoints of a path (waypoints and waypoints_geo together, or a nav_msgs/Path); a longer one is refused whole. At most 3500: a DDS parameter reply above 65000 bytes is refused.", Range::integer(2, MAX_WAYPOINTS_LIMIT), |c| &mut c.max_waypoints),
    Spec::double("max_step_s", "s", "Longest dt the observers integrate over.", Range::float(1e-3, 60.0), |c| &mut c.law.max_step_s),
    Spec::double("reset_after_s", "s", "A longer gap between steps re-initialises the observers (current kept); also the stamp-glitch threshold; <= max_step_s.", Range::float(1e-3, 60.0), |c| &mut c.reset_after_s),
    Spec::double("input_timeout_s", "s", "Older heading, velocity or position stop the references; a stamp this far back means the source restarted.", Range::float(1e-3, 3600.0), |c| &mut c.input_timeout_s),
    Spec {
            name: AUTOSTART,
            unit: "",
            description: "Configure and activate at start; false: wait unconfigured for lifecycle change_state.",
            range: Range::None,
            read_only: true,
            section: None,
            slot: Slot::Bool(|c| &mut c.autostart),
        }.first_of("Lifecycle"),
    Spec {
        name: "pose_input",
        unit: "",
        description: "Position and heading from: split (nav/position + nav/heading), odometry (nav/odometry pose; its twist is over ground, unused) or navsatfix (nav/fix about the datum + nav/imu heading).",
        range: Range::None,
        read_only: true,
        section: None,
        slot: Slot::Choice {
            choices: &PoseInput::NAMES,
            get: |c| c.pose_input.to_string(),
            set: |c, s| {
                c.pose_input = s.parse()?;
                Ok(())
            },
        },
    }.first_of("Inputs, frames and outputs (REP 103/105)"),
    Spec {
        name: "default_world_frame",
        unit: "",
        description: "World frame of inputs whose frame_id is empty (a named frame is NED if it is ned or ends in _ned, else ENU).",
        range: Range::None,
        read_only: false,
        section: None,
        slot: Slot::Choice {
            choices: &["ned", "enu"],
            get: |c| c.default_world_frame.to_string(),
            set: |c, s| {
                c.default_world_frame = s.parse().map_err(invalid)?;
                Ok(())
            },
        },
    },
    Spec {
        name: "default_body_frame",
        unit: "",
        description: "Body frame of twists whose frame_id is empty (a named frame is FRD if it ends in _frd, else FLU).",
        range: Range::None,
        read_only: false,
        section: None,
        slot: Slot::Choice {
            choices: &["frd", "flu"],
            get: |c| c.default_body_frame.to_string(),
            set: |c, s| {
                c.default_body_frame = s.parse().map_err(invalid)?;
                Ok(())
            },
        },
    },
    Spec {
        name: "output_frame",
        unit: "",
        description: "Frame of heading_ref, current direction and vectors: ned (heading clockwise from North) or enu (REP 103 yaw, counter-clockwise from East).",
        range: Range::None,
        read_only: false,
        section: None,
        slot: Slot::Choice {
            choices: &["ned", "enu"],
            get: |c| c.output_frame.to_string(),
            set: |c, s| {
                c.output_frame = s.parse().map_err(invalid)?;
                Ok(())
            },
        },
    },
];

/// The comment at the head of `msg_config/guidance_node.yaml`.
const PARAMS_FILE_HEADER: &str = "\
Parameters of guidance_node (node `los_guidance`): the paper's Section VI,
its path and end_of_path: continue. The built-in defaults differ in these
two only: a bare node has no path (it waits for one) and stops at the end.
Units in brackets and in the names; frames: local NED (x North, y East).
Generated from the node's parameter table (`adaptive_los params-file guidance`);
`guidance_node --help` and `describe_parameters` say the same.

  ros2 run adaptive_los guidance_node --ros-args --params-file guidance_node.yaml
  guidance_node --ros-args --params-file msg_config/guidance_node.yaml
";

impl GuidanceConfig {
    /// The paper's Section VI whole: the defaults with its path and its
    /// particle that goes on past the last waypoint.
    pub fn paper() -> Self {
        let mut c = Self {
            waypoints_ne: vec![0.0, 0.0, 60.0, 200.0],
            ..Self::default()
        };
        c.law.end_of_path = EndOfPath::Continue;
        c
    }

    /// The node's parameter file of the paper's scenario (what
    /// `msg_config/guidance_node.yaml` holds).
    pub fn params_file() -> String {
        render_params_file_of(PARAMS_FILE_HEADER, "los_guidance", &Self::paper())
    }

    /// This configuration as a parameter file under `header` (a comment
    /// block; `adaptive_los tune` writes its proposal so).
    pub fn params_file_of(&self, header: &str) -> String {
        render_params_file_of(header, "los_guidance", self)
    }

    /// A path is given (`waypoints` or `waypoints_geo`).
    pub fn has_path(&self) -> bool {
        !(self.waypoints_ne.is_empty() && self.waypoints_geo.is_empty())
    }

    /// The law this configuration asks for, on its path, with zero state;
    /// `None` without a path.
    ///
    /// # Errors
    /// Invalid parameters or path.
    pub fn build_law(&self) -> Result<Option<AnyLaw>, GuidanceError> {
        if !self.has_path() {
            return Ok(None);
        }
        AnyLaw::new(
            LawParams::matching(self.law_kind, &self.law),
            WaypointPath::from_flat(&self.path_ne()?)?,
        )
        .map(Some)
    }

    /// The local NED origin: the datum parameters if either is non-zero,
    /// else the first point of `waypoints_geo`, else none.
    pub fn datum(&self) -> Option<Datum> {
        if self.datum_latitude_deg != 0.0 || self.datum_longitude_deg != 0.0 {
            return Datum::new(self.datum_latitude_deg, self.datum_longitude_deg).ok();
        }
        match self.waypoints_geo.as_slice() {
            [lat, lon, ..] => Datum::new(*lat, *lon).ok(),
            _ => None,
        }
    }

    /// The path in force as a flat NED list: `waypoints_geo` about the
    /// datum when given, else `waypoints`.
    ///
    /// # Errors
    /// A geodetic route with an odd count or an angle out of range.
    pub fn path_ne(&self) -> Result<Vec<f64>, GuidanceError> {
        if self.waypoints_geo.is_empty() {
            return Ok(self.waypoints_ne.clone());
        }
        let bad = GuidanceError::InvalidPath;
        if !self.waypoints_geo.len().is_multiple_of(2) {
            return Err(bad(format!(
                "waypoints_geo has {} numbers: pairs of latitude, longitude expected",
                self.waypoints_geo.len()
            )));
        }
        for (k, p) in self.waypoints_geo.chunks_exact(2).enumerate() {
            check_lat_lon(p[0], p[1]).map_err(|e| bad(format!("waypoints_geo point {k}: {e}")))?;
        }
        let datum = self
            .datum()
            .ok_or_else(|| bad("waypoints_geo: no datum".to_string()))?;
        Ok(self
            .waypoints_geo
            .chunks_exact(2)
            .flat_map(|p| {
                let q = datum.to_ned(p[0], p[1]);
                [q.x, q.y]
            })
            .collect())
    }
}

impl ParamTable for GuidanceConfig {
    fn specs() -> &'static [ParamSpec<Self>] {
        SPECS
    }

    /// The rules beyond each parameter's own range: the law's (the
    /// Hurwitz condition (41), u_rd limits in order), a valid path inside
    /// `max_position_m`, and `reset_after_s <= max_step_s`.
    fn validate(&self) -> Result<(), ParamError> {
        self.law.validate()?;
        let points = (self.waypoints_ne.len() + self.waypoints_geo.len()) / 2;
        if points as i64 > self.max_waypoints {
            return Err(invalid(format!(
                "a path of {points} waypoints is longer than max_waypoints = {} (at most {MAX_WAYPOINTS_LIMIT}: a longer parameter reply would not be delivered)",
                self.max_waypoints
            )));
        }
        let path_ne = self.path_ne()?;
        if self.has_path() {
            WaypointPath::from_flat(&path_ne)?;
        }
        if self.pose_input == PoseInput::NavSatFix && self.datum().is_none() {
            return Err(invalid(
                "pose_input navsatfix needs a datum: set datum_latitude_deg and datum_longitude_deg (or give waypoints_geo)".to_string(),
            ));
        }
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
        if let Some((k, w)) = path_ne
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
