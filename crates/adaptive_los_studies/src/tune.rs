//! Gains for a hull the paper did not fly: rules that read the hull's
//! length, top speed, turn rate and surge response and the strongest
//! current to expect, and a Monte Carlo that checks the proposal on that
//! hull (docs/TUNING.md gives each rule and its reason).
//!
//! The rules come from the paper's conditions, not from a fit:
//! - Theorem 1 needs |theta_y| <= M < Ur and M_theta > M; alpha_y stays
//!   unsaturated while |theta_y| < Ut - theta_x, whose worst case over
//!   the current's direction is Vc sqrt(2) < Ut; and the hull must make
//!   the relative speed the line needs, Ut + Vc against the current.
//! - The observers are second-order systems (sections 4 and 5 of
//!   docs/EQUATIONS.md): an injection pole that is fast against the
//!   guidance geometry, and an adaptation pole whose time constant spans
//!   two lookaheads of travel, so the vessel follows the references as
//!   the estimate moves.

use adaptive_los_core::{AdaptiveLosParams, EndOfPath, HullAutopilotParams, HullParams};
use adaptive_los_offline::{CurrentSpec, Scenario, SimError, StartPose, VesselKind};
use thiserror::Error;

use crate::montecarlo::{self, McConfig, McRanges, McRun, McSummary};

/// What the rules read from a hull and its autopilot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HullLimits {
    /// Length L, m.
    pub length_m: f64,
    /// Top speed through the water at full forward thrust, m/s.
    pub top_speed_m_s: f64,
    /// Largest yaw rate the autopilot commands, rad/s.
    pub yaw_rate_max_rad_s: f64,
    /// Time constant of the autopilot's surge response, s.
    pub surge_time_constant_s: f64,
    /// Time constant of the hull's yaw, (I_z - N_rdot) over the yaw
    /// damping at the largest yaw rate, s: how fast a heading can follow.
    pub yaw_time_constant_s: f64,
}

impl HullLimits {
    /// The limits of `hull` under `autopilot`.
    pub fn of(hull: &HullParams, autopilot: &HullAutopilotParams) -> Self {
        Self {
            length_m: hull.length_m,
            top_speed_m_s: top_speed_m_s(hull),
            yaw_rate_max_rad_s: autopilot.yaw_rate_max_rad_s,
            surge_time_constant_s: autopilot.surge_time_constant_s,
            yaw_time_constant_s: yaw_time_constant_s(hull, autopilot.yaw_rate_max_rad_s),
        }
    }
}

/// (I_z - N_rdot) / (-N_r - 2 N_|r|r r_max): the yaw's time constant,
/// its square-law damping linearised at the largest yaw rate `r_max`.
pub fn yaw_time_constant_s(hull: &HullParams, r_max_rad_s: f64) -> f64 {
    let inertia = hull.inertia_z_co_kg_m2() - hull.added_mass.n_rdot_kg_m2;
    let damping =
        -hull.linear_damping.n_r_kg_m2_s - 2.0 * hull.quadratic_damping.n_rr_kg_m2 * r_max_rad_s;
    if damping > 0.0 {
        inertia / damping
    } else {
        f64::INFINITY
    }
}

/// Steady surge at full forward thrust: the root of
/// -X_u u - X_|u|u u^2 = sum of the thrusters' forward components.
pub fn top_speed_m_s(hull: &HullParams) -> f64 {
    let thrust_n: f64 = hull
        .thrusters
        .iter()
        .map(|t| t.max_forward_n * t.direction_rad.cos().max(0.0))
        .sum();
    let (a, b) = (
        -hull.quadratic_damping.x_uu_kg_m,
        -hull.linear_damping.x_u_kg_s,
    );
    if a > 0.0 {
        (-b + (b * b + 4.0 * a * thrust_n).sqrt()) / (2.0 * a)
    } else if b > 0.0 {
        thrust_n / b
    } else {
        f64::INFINITY
    }
}

/// Largest yaw moment the thrusters make together, N m: each pushes
/// forward or astern, whichever turns the hull the same way.
pub fn max_yaw_moment_n_m(hull: &HullParams) -> f64 {
    hull.thrusters
        .iter()
        .map(|t| {
            // Moment per newton of thrust: x F_y - y F_x for a unit force
            // along the thruster's direction.
            let per_n =
                t.position_m[0] * t.direction_rad.sin() - t.position_m[1] * t.direction_rad.cos();
            (per_n * t.max_forward_n).max(-per_n * t.max_astern_n)
        })
        .sum()
}

/// Reference step the check's heading loop must take without saturating
/// the yaw moment, rad.
const HEADING_STEP_RAD: f64 = 0.2;

/// The simulator's hull autopilot for the check, no faster than the hull
/// can turn: a second-order heading loop of natural frequency w asks a
/// yaw acceleration of about w^2 times a step, so w is at most
/// sqrt(a_max / step) with a_max the largest moment over the yaw inertia
/// (added mass included). The Otter keeps the simulator's 2 rad/s; a
/// heavy boat with a small rudder gets less, or its heading loop
/// saturates and limit-cycles (the check would then judge the autopilot,
/// not the gains). The reference filter is slowed alike.
pub fn autopilot_for(hull: &HullParams, base: HullAutopilotParams) -> HullAutopilotParams {
    let inertia = hull.inertia_z_co_kg_m2() - hull.added_mass.n_rdot_kg_m2;
    let a_max = max_yaw_moment_n_m(hull) / inertia;
    let w = base
        .heading_natural_freq_rad_s
        .min((a_max / HEADING_STEP_RAD).sqrt());
    let slowed = w / base.heading_natural_freq_rad_s;
    HullAutopilotParams {
        heading_natural_freq_rad_s: w,
        heading_ref_natural_freq_rad_s: base.heading_ref_natural_freq_rad_s * slowed,
        ..base
    }
}

/// Why no gains can be proposed.
#[derive(Debug, Error, PartialEq)]
pub enum TuneError {
    /// The current is too strong for the hull: the particle must outrun it
    /// by sqrt(2) (alpha_y unsaturated) and the hull must make Ut + Vc.
    #[error(
        "a {current_m_s} m/s current is too strong for a hull that makes {u_rd_max_m_s:.2} m/s: \
         the rules need Vc <= u_rd_max / (1 + {UT_PER_CURRENT}) = {limit_m_s:.2} m/s"
    )]
    CurrentTooStrong {
        /// The current asked for, m/s.
        current_m_s: f64,
        /// The surge the proposal may ask for, m/s.
        u_rd_max_m_s: f64,
        /// The strongest current the rules accept on this hull, m/s.
        limit_m_s: f64,
    },
    /// An input is not a positive finite number.
    #[error("{what} = {value} must be a positive finite number")]
    NotPositive {
        /// Which input.
        what: &'static str,
        /// Its value.
        value: f64,
    },
}

/// u_rd_max as a fraction of the top speed: headroom for the autopilot to
/// correct with.
pub const SURGE_MAX_FRACTION: f64 = 0.9;
/// u_rd_min as a fraction of the top speed: steerage way.
pub const SURGE_MIN_FRACTION: f64 = 0.1;
/// Ut at least this many times the current: above sqrt(2), the worst case
/// over directions of |theta_y| + theta_x < Ut.
pub const UT_PER_CURRENT: f64 = 1.5;
/// Ut at most this fraction of the top speed when the current allows:
/// the rest is for the turns and the along-track corrections.
pub const UT_FRACTION: f64 = 0.5;
/// Lookahead in hull lengths (Fossen's rule of thumb: 2 to 5).
pub const LOOKAHEAD_LENGTHS: f64 = 4.0;
/// M_theta as a multiple of the strongest current.
pub const THETA_BOUND_PER_CURRENT: f64 = 2.0;

/// The proposal: the law's parameters and, per parameter, the rule with
/// its numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct Proposal {
    /// The hull's limits the rules read.
    pub limits: HullLimits,
    /// The strongest current the proposal is for, m/s.
    pub max_current_m_s: f64,
    /// The parameters (the other fields keep their defaults).
    pub params: AdaptiveLosParams,
    /// (parameter, rule and numbers), in the order of the file.
    pub rules: Vec<(&'static str, String)>,
}

/// Rounds to two significant digits: a gain is a design choice, and
/// 0.1875 reads as more than it is.
fn round2(x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    // Through the decimal text, so 0.19 is the double nearest 0.19 (what
    // the parameter file prints), not 19 * 0.01.
    format!("{x:.1e}").parse().unwrap_or(x)
}

/// Proposes the law's parameters for `limits` in currents up to
/// `max_current_m_s` (any direction).
///
/// # Errors
/// A non-positive input, or a current the hull cannot outrun.
pub fn propose(limits: &HullLimits, max_current_m_s: f64) -> Result<Proposal, TuneError> {
    propose_with_lookahead_scale(limits, max_current_m_s, 1.0)
}

/// Each step of the check's search for a lookahead: the rule's Delta is a
/// floor (geometry and turning), not a bound on what the heading loop
/// can follow; a hull whose heading and sway respond slowly needs a
/// slower LOS loop, Ut / Delta, and the check finds how much slower.
pub const LOOKAHEAD_SEARCH_FACTOR: f64 = 1.5;

/// [`propose`] with the rule's lookahead times `scale` (>= 1) and the gains
/// that follow from it.
///
/// # Errors
/// As [`propose`].
pub fn propose_with_lookahead_scale(
    limits: &HullLimits,
    max_current_m_s: f64,
    scale: f64,
) -> Result<Proposal, TuneError> {
    for (what, value) in [
        ("length_m", limits.length_m),
        ("top_speed_m_s", limits.top_speed_m_s),
        ("yaw_rate_max_rad_s", limits.yaw_rate_max_rad_s),
        ("surge_time_constant_s", limits.surge_time_constant_s),
        ("yaw_time_constant_s", limits.yaw_time_constant_s),
        ("max_current_m_s", max_current_m_s),
    ] {
        if !(value.is_finite() && value > 0.0) {
            return Err(TuneError::NotPositive { what, value });
        }
    }
    let vc = max_current_m_s;
    let top = limits.top_speed_m_s;
    let u_max = round2(SURGE_MAX_FRACTION * top);
    let u_min = round2(SURGE_MIN_FRACTION * top);
    let limit = u_max / (1.0 + UT_PER_CURRENT);
    if vc > limit {
        return Err(TuneError::CurrentTooStrong {
            current_m_s: vc,
            u_rd_max_m_s: u_max,
            limit_m_s: limit,
        });
    }
    // Ut: half the top speed, but fast enough to outrun the current and
    // slow enough that the hull makes Ut + Vc.
    let ut = round2((UT_FRACTION * top).clamp(UT_PER_CURRENT * vc, u_max - vc));
    // Delta: a few hull lengths, and no shorter than the turn the hull
    // makes at Ut (radius Ut / r_max), or it overshoots every corner.
    let turn_radius = ut / limits.yaw_rate_max_rad_s;
    let floor = (LOOKAHEAD_LENGTHS * limits.length_m).max(turn_radius);
    let delta = round2(floor * scale.max(1.0));
    // The guidance geometry's rate: how fast LOS closes a cross-track
    // error, Ur / Delta at Ur = Ut.
    let geometry = ut / delta;
    // kx: the along-track loop (38) at about the geometry's rate, but no
    // faster than the hull's surge response can follow.
    let kx = round2((1.5 * geometry).min(0.5 / limits.surge_time_constant_s));
    // Injection k1, k3: fast against the geometry (10x), within [0.5, 5]
    // 1/s so a 10-20 Hz guidance step resolves it.
    let injection = round2((10.0 * geometry).clamp(0.5, 5.0));
    // Adaptation k2, k4: the slow pole k2 / (k1 + Ur/Delta) has the time
    // constant of two lookaheads of travel, and at least five surge and
    // ten yaw time constants: the observers read a heading or a speed the
    // hull has not reached yet as current, and a hull that turns slowly
    // then limit-cycles with its own estimate.
    let t_est = (2.0 * delta / ut)
        .max(5.0 * limits.surge_time_constant_s)
        .max(10.0 * limits.yaw_time_constant_s);
    let k2 = round2((injection + geometry) / t_est);
    let k4 = round2((kx + injection) / t_est);
    let m_theta = round2((THETA_BOUND_PER_CURRENT * vc).min(ut));
    let params = AdaptiveLosParams {
        lookahead_m: delta,
        virtual_speed_m_s: ut,
        kx,
        k1: injection,
        k2,
        k3: injection,
        k4,
        theta_y_bound_m_s: m_theta,
        u_rd_min_m_s: Some(u_min),
        u_rd_max_m_s: Some(u_max),
        end_of_path: EndOfPath::Stop,
        ..AdaptiveLosParams::default()
    };
    params.validate().map_err(|_| TuneError::NotPositive {
        what: "the proposal (a rule produced an invalid parameter)",
        value: f64::NAN,
    })?;
    let rules = vec![
        (
            "u_rd_max_m_s",
            format!("{SURGE_MAX_FRACTION} x top speed {top:.2} m/s, rounded: {u_max}"),
        ),
        (
            "u_rd_min_m_s",
            format!("{SURGE_MIN_FRACTION} x top speed, rounded: {u_min}"),
        ),
        (
            "virtual_speed_m_s",
            format!(
                "{UT_FRACTION} x top speed, within [{UT_PER_CURRENT} Vc, u_rd_max - Vc] = [{:.2}, {:.2}]: {ut}",
                UT_PER_CURRENT * vc,
                u_max - vc
            ),
        ),
        (
            "lookahead_m",
            format!(
                "max({LOOKAHEAD_LENGTHS} L = {:.2} m, turn radius Ut / r_max = {turn_radius:.2} m){}: {delta}",
                LOOKAHEAD_LENGTHS * limits.length_m,
                if scale > 1.0 {
                    format!(" x {scale:.3} (the check's search)")
                } else {
                    String::new()
                }
            ),
        ),
        (
            "kx",
            format!(
                "min(1.5 Ut / Delta = {:.3}, 0.5 / T_surge = {:.3}) 1/s: {kx}",
                1.5 * geometry,
                0.5 / limits.surge_time_constant_s
            ),
        ),
        (
            "k1, k3",
            format!("10 Ut / Delta in [0.5, 5] 1/s: {injection}"),
        ),
        (
            "k2, k4",
            format!(
                "(k1 + Ut / Delta) / T and (kx + k3) / T, T = max(2 Delta / Ut, 5 T_surge, 10 T_yaw) = {t_est:.1} s: {k2}, {k4}"
            ),
        ),
        (
            "theta_y_bound_m_s",
            format!("min({THETA_BOUND_PER_CURRENT} Vc, Ut): {m_theta}"),
        ),
    ];
    Ok(Proposal {
        limits: *limits,
        max_current_m_s: vc,
        params,
        rules,
    })
}

/// The route the verification flies, in lookaheads: three 90 deg turns
/// (the Otter route's shape, whose legs are 7.5 lookaheads), North-East.
pub const ROUTE_IN_LOOKAHEADS: [[f64; 2]; 5] =
    [[0.0, 0.0], [7.5, 0.0], [7.5, 7.5], [0.0, 7.5], [0.0, 15.0]];

/// The scenario the Monte Carlo varies: `hull` (`None`: the built-in
/// Otter) under `autopilot`, flying `params` on [`ROUTE_IN_LOOKAHEADS`],
/// long enough to pass the route twice over at Ut and for the estimate to
/// settle after it.
pub fn verification_scenario(
    hull: Option<HullParams>,
    autopilot: HullAutopilotParams,
    params: AdaptiveLosParams,
    name: &str,
) -> Scenario {
    let delta = params.lookahead_m;
    let ut = params.virtual_speed_m_s;
    let route_m: f64 = ROUTE_IN_LOOKAHEADS
        .windows(2)
        .map(|w| delta * (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
        .sum();
    let mut s = Scenario::section_vi();
    s.name = name.to_string();
    s.waypoints_ned = ROUTE_IN_LOOKAHEADS
        .iter()
        .map(|p| [delta * p[0], delta * p[1]])
        .collect();
    s.start = StartPose {
        north_m: 0.0,
        east_m: 0.0,
        heading_deg: 0.0,
        surge_m_s: Some(ut),
    };
    s.current = CurrentSpec {
        speed_m_s: 0.0,
        direction_deg: 0.0,
    };
    // Twice the route, and at least eight of the estimate's time
    // constants past its end (the slow pole k2 / (k1 + Ut / Delta)).
    let t_est = (params.k1 + ut / delta) / params.k2;
    s.duration_s = (2.0 * route_m / ut).max(route_m / ut + 8.0 * t_est).ceil();
    s.dt_s = 0.05;
    s.vessel = VesselKind::Otter;
    s.hull = hull;
    s.hull_autopilot = autopilot;
    // The offline particle goes on past the end (the paper's), so a run
    // is judged on a line it can hold, not on a stop.
    s.guidance = AdaptiveLosParams {
        end_of_path: EndOfPath::Continue,
        ..params
    };
    s
}

/// The Monte Carlo of a verification: `runs` runs of `scenario` with a
/// current of up to `max_current_m_s` in any direction, a start within
/// five lookaheads of the first waypoint with any heading; converged when
/// the position error stays under 0.1 m for the last ten lookaheads of
/// travel.
///
/// # Errors
/// An invalid scenario.
pub fn verify(
    scenario: &Scenario,
    max_current_m_s: f64,
    runs: usize,
    seed: u64,
) -> Result<(Vec<McRun>, McSummary), SimError> {
    let g = &scenario.guidance;
    let cfg = McConfig {
        runs,
        seed,
        base: scenario.clone(),
        ranges: McRanges {
            min_current_fraction: 0.0,
            max_current_fraction: max_current_m_s / g.virtual_speed_m_s,
            max_offset_m: 5.0 * g.lookahead_m,
            max_heading_error_deg: 180.0,
            hold_s: (10.0 * g.lookahead_m / g.virtual_speed_m_s).min(0.25 * scenario.duration_s),
        },
    };
    let results = montecarlo::run_all(&cfg, &|| {})?;
    let summary = montecarlo::summarize(&cfg, &results);
    Ok((results, summary))
}

#[cfg(test)]
mod tests {
    use super::*;
    use adaptive_los_core::vessel::hull::otter::otter;

    #[test]
    fn the_otters_top_speed_is_its_published_six_knots() {
        assert!((top_speed_m_s(&otter()) - 3.0864).abs() < 1e-3);
    }

    #[test]
    fn a_current_the_hull_cannot_outrun_is_refused_with_the_limit() {
        let limits = HullLimits::of(&otter(), &HullAutopilotParams::default());
        let err = propose(&limits, 1.5).unwrap_err();
        let TuneError::CurrentTooStrong { limit_m_s, .. } = err else {
            panic!("{err}");
        };
        assert!((limit_m_s - 2.8 / 2.5).abs() < 1e-12);
        assert!(matches!(
            propose(&limits, 0.0),
            Err(TuneError::NotPositive { .. })
        ));
    }

    #[test]
    fn rounding_keeps_two_significant_digits() {
        assert_eq!(round2(0.1875), 0.19);
        assert_eq!(round2(2.7778), 2.8);
        assert_eq!(round2(8.0), 8.0);
        assert_eq!(round2(12.34), 12.0);
    }
}
