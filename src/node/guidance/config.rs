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
    AdaptiveLosParams, AnyLaw, GuidanceError, LawKind, LawParams, WaypointPath,
};

use crate::param::{render_params_file, ParamError, ParamSpec, ParamTable, Range, Slot};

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
    /// Configure and activate at start (the managed-node lifecycle); off:
    /// the node waits, unconfigured, for `change_state`.
    pub autostart: bool,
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
            autostart: true,
        }
    }
}

/// Name of the waypoint parameter.
pub const WAYPOINTS: &str = "waypoints";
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
                choices: &["adaptive", "los", "ilos", "alos"],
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
    Spec::double("u_rd_max_m_s", "m/s", "Upper limit of u_rd; while a limit binds, theta_x_hat is frozen (anti-windup).", Range::float(0.01, 100.0), |c| c.law.u_rd_max_m_s.get_or_insert(100.0)),
    Spec::double("max_relative_speed_m_s", "m/s", "Faster ur or vr readings are dropped as sensor faults.", Range::float(0.1, 100.0), |c| &mut c.law.max_relative_speed_m_s).first_of("Input checks and timing"),
    Spec::double("max_position_m", "m", "Positions (and waypoints) farther than this from the NED origin are faults.", Range::float(1.0, 1e8), |c| &mut c.max_position_m),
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
];

/// The comment at the head of `msg_config/guidance_node.yaml`.
const PARAMS_FILE_HEADER: &str = "\
Parameters of guidance_node (node `los_guidance`): the paper's Section VI
values. They equal the built-in defaults, so a bare start behaves the same.
Units in brackets and in the names; frames: local NED (x North, y East).
Generated from the node's parameter table (`adaptive_los params-file guidance`);
`guidance_node --help` and `describe_parameters` say the same.

  ros2 run adaptive_los guidance_node --ros-args --params-file guidance_node.yaml
  guidance_node --ros-args --params-file msg_config/guidance_node.yaml
";

impl GuidanceConfig {
    /// The node's parameter file with every default (what
    /// `msg_config/guidance_node.yaml` holds).
    pub fn params_file() -> String {
        render_params_file::<Self>(PARAMS_FILE_HEADER, "los_guidance")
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
