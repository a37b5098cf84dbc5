//! Section VI of Lekkas & Fossen (2014) reproduced by the core alone, on
//! its own closed loop, with the numbers the paper reports and the ones
//! physics demands.

use adaptive_los_core::closed_loop::{self, absolute_sideslip_rad, analytic_steady_state};
use adaptive_los_core::section_vi;
use adaptive_los_core::{
    AdaptiveDetail, AdaptiveLos, AdaptiveOutput, AutopilotParams, GuidanceError, GuidanceLaw,
    IdealSurgeLoop, Measurement, Vessel, VesselMode, VesselState, WaypointPath,
};

/// One step of a run: time, the vessel as measured, the law's output.
#[derive(Debug, Clone, Copy)]
struct Step {
    t_s: f64,
    vessel: VesselState,
    out: AdaptiveOutput,
}

fn paper_law() -> AdaptiveLos {
    AdaptiveLos::new(section_vi::params(), section_vi::path().unwrap()).unwrap()
}

/// Every step of the paper's run with this vessel, step and duration.
fn run_on<L: GuidanceLaw<Detail = AdaptiveDetail> + ?Sized>(
    law: &mut L,
    mut vessel: Vessel,
    dt_s: f64,
    duration_s: f64,
) -> Vec<Step> {
    let steps = (duration_s / dt_s).round() as usize;
    let mut out = Vec::with_capacity(steps + 1);
    closed_loop::run(law, &mut vessel, dt_s, steps, |t_s, v, o| {
        out.push(Step {
            t_s,
            vessel: v.state,
            out: o,
        })
    })
    .unwrap();
    out
}

fn paper_run(vessel: Vessel) -> Vec<Step> {
    run_on(
        &mut paper_law(),
        vessel,
        section_vi::DT_S,
        section_vi::DURATION_S,
    )
}

fn autopilot_vessel() -> Vessel {
    Vessel {
        mode: VesselMode::Autopilot(AutopilotParams::default()),
        ..section_vi::vessel()
    }
}

#[test]
fn analytic_steady_state_matches_the_paper() {
    let gamma_p = section_vi::path().unwrap().gamma_p_rad(0);
    let (u, psi, beta) = analytic_steady_state(
        gamma_p,
        section_vi::params().virtual_speed_m_s,
        section_vi::current_ned_m_s(),
    );
    // Paper: u_rd = 5.47 m/s, psi = 82.96 deg, beta = -9.66 deg.
    assert!((u - 5.47).abs() < 0.005, "u = {u}");
    assert!(
        (psi.to_degrees() - 82.96).abs() < 0.01,
        "psi = {}",
        psi.to_degrees()
    );
    assert!(
        (beta.to_degrees() + 9.66).abs() < 0.01,
        "beta = {}",
        beta.to_degrees()
    );
}

#[test]
fn ideal_vessel_reproduces_section_vi_at_250_s() {
    let run = paper_run(section_vi::vessel());
    let f = run.last().unwrap();
    let o = &f.out;
    let psi_deg = f.vessel.heading_rad.to_degrees();
    let beta_deg = absolute_sideslip_rad(&f.vessel, section_vi::current_ned_m_s()).to_degrees();
    let current = o.detail.current;
    assert_eq!(f.t_s, 250.0);
    assert!((o.u_rd_m_s - 5.47).abs() < 0.005, "u_rd = {}", o.u_rd_m_s);
    assert!((psi_deg - 82.96).abs() < 0.01, "psi = {psi_deg}");
    assert!((beta_deg + 9.66).abs() < 0.01, "beta = {beta_deg}");
    let (xe, ye) = (o.errors.xe_m, o.errors.ye_m);
    assert!(xe.abs() < 0.01 && ye.abs() < 0.01, "xe = {xe}, ye = {ye}");
    assert!(
        (current.speed_m_s - 1.0).abs() < 0.002,
        "Uc_hat = {}",
        current.speed_m_s
    );
    assert!(
        (current.direction_rad.to_degrees() + 40.0).abs() < 0.1,
        "beta_c_hat = {}",
        current.direction_rad.to_degrees()
    );

    // And the simulated steady state is the analytic one, to much tighter
    // tolerance than the paper's two decimals.
    let gamma_p = section_vi::path().unwrap().gamma_p_rad(0);
    let (u, psi, beta) = analytic_steady_state(gamma_p, 5.0, section_vi::current_ned_m_s());
    assert!((o.u_rd_m_s - u).abs() < 1e-6);
    assert!((psi_deg - psi.to_degrees()).abs() < 1e-5);
    assert!((beta_deg - beta.to_degrees()).abs() < 1e-5);
    // theta_x, theta_y of eq. (13).
    let rel = (-40f64).to_radians() - gamma_p;
    assert!((o.detail.observer.theta_x_hat_m_s - rel.cos()).abs() < 1e-6);
    assert!((o.detail.observer.theta_y_hat_m_s - rel.sin()).abs() < 1e-6);
}

/// Autopilot lag (heading settles in ~10 s, yaw rate <= 10 deg/s, surge lag
/// 2 s): the law still reaches the same steady state. Tolerances: u_rd 1 mm/s,
/// psi 0.01 deg, errors 1 cm, Uc_hat 2 mm/s, beta_c_hat 0.1 deg.
#[test]
fn autopilot_vessel_reaches_the_same_steady_state() {
    let ideal_run = paper_run(section_vi::vessel());
    let ideal = ideal_run.last().unwrap();
    let ap_run = paper_run(autopilot_vessel());
    let ap = ap_run.last().unwrap();
    assert!((ap.out.u_rd_m_s - ideal.out.u_rd_m_s).abs() < 1e-3);
    assert!(
        (ap.vessel.heading_rad - ideal.vessel.heading_rad)
            .to_degrees()
            .abs()
            < 0.01
    );
    assert!(ap.out.errors.xe_m.abs() < 0.01 && ap.out.errors.ye_m.abs() < 0.01);
    let c = ap.out.detail.current;
    assert!((c.speed_m_s - 1.0).abs() < 0.002);
    assert!((c.direction_rad.to_degrees() + 40.0).abs() < 0.1);
    // The autopilot really lagged: at t = 5 s its heading is far from psi_d.
    let s5 = ap_run.iter().find(|s| (s.t_s - 5.0).abs() < 1e-9).unwrap();
    assert!(
        (s5.out.psi_d_rad - s5.vessel.heading_rad)
            .abs()
            .to_degrees()
            > 5.0
    );
}

/// The time step only changes how finely the loop is sampled, not where it
/// settles: 1 ms and 0.5 s both reach the analytic steady state.
#[test]
fn time_steps_from_1_ms_to_half_a_second_converge_alike() {
    for (dt, duration) in [(0.001, 150.0), (0.5, 250.0)] {
        let run = run_on(&mut paper_law(), section_vi::vessel(), dt, duration);
        let f = run.last().unwrap();
        assert!(
            (f.out.u_rd_m_s - 5.473_168_75).abs() < 1e-4,
            "dt {dt}: {}",
            f.out.u_rd_m_s
        );
        assert!(
            f.out.errors.ye_m.abs() < 1e-3 && f.out.errors.xe_m.abs() < 1e-3,
            "dt {dt}"
        );
        assert!(
            (f.out.detail.current.speed_m_s - 1.0).abs() < 1e-3,
            "dt {dt}"
        );
    }
}

/// The paper's law wrapped so that it takes the trait's default
/// `step_ideal` (trial with `preview`, then `step` at the solution), and
/// records the surge every committed step was taken with.
struct DefaultIdeal(AdaptiveLos, Vec<f64>);

impl GuidanceLaw for DefaultIdeal {
    type Detail = AdaptiveDetail;
    fn name(&self) -> &'static str {
        "adaptive"
    }
    fn step(&mut self, meas: &Measurement, dt_s: f64) -> Result<AdaptiveOutput, GuidanceError> {
        self.1.push(meas.ur_m_s);
        self.0.step(meas, dt_s)
    }
    fn preview(&self, meas: &Measurement, dt_s: f64) -> Result<AdaptiveOutput, GuidanceError> {
        self.0.preview(meas, dt_s)
    }
    fn resume_at(&mut self, meas: &Measurement) -> Result<AdaptiveOutput, GuidanceError> {
        self.0.resume_at(meas)
    }
    fn set_path(&mut self, path: WaypointPath) {
        self.0.set_path(path);
    }
    fn reset(&mut self) {
        self.0.reset();
    }
    fn path(&self) -> &WaypointPath {
        self.0.path()
    }
}

/// Remark 1's loop ur = u_rd(ur) is really closed at every step: the
/// surge the law was stepped with (`DefaultIdeal` steps at the solution,
/// which its `step` sees) equals the u_rd it returned to 1e-12 m/s, and
/// the paper's law, which keeps its last trial instead of stepping again,
/// follows the same trajectory.
#[test]
fn ideal_loop_is_closed_at_every_step_by_both_paths() {
    let fast = paper_run(section_vi::vessel());
    let mut seen = DefaultIdeal(paper_law(), Vec::new());
    let slow = run_on(
        &mut seen,
        section_vi::vessel(),
        section_vi::DT_S,
        section_vi::DURATION_S,
    );

    assert_eq!(fast.len(), 25_001);
    assert_eq!(seen.1.len(), slow.len());
    let mut worst_loop = 0.0_f64;
    let mut worst_path = 0.0_f64;
    for ((f, s), ur) in fast.iter().zip(&slow).zip(&seen.1) {
        worst_loop = worst_loop.max((s.out.u_rd_m_s - ur).abs());
        worst_path = worst_path
            .max((f.vessel.position_ned.x - s.vessel.position_ned.x).abs())
            .max((f.vessel.position_ned.y - s.vessel.position_ned.y).abs())
            .max((f.out.u_rd_m_s - s.out.u_rd_m_s).abs());
    }
    assert!(worst_loop < 1e-12, "|u_rd - ur| up to {worst_loop:e} m/s");
    assert!(worst_path < 1e-9, "paths differ by up to {worst_path:e}");
}

/// The solver on a map of known slope (0.3 cos u): every solve meets the
/// tolerance, and a smooth sequence of problems costs about two trials
/// each (the extrapolated start and one Newton step), where plain
/// fixed-point iteration from the previous solution would need about nine
/// (|0.3|^9 * 1e-3 m/s of drift per step < 1e-12 m/s).
#[test]
fn ideal_surge_loop_solves_a_known_map() {
    let mut surge = IdealSurgeLoop::new(5.0);
    // u = a + 0.3 sin(u), with a drifting slowly, as u_rd does.
    for k in 0..2000 {
        let a = 5.0 + 0.5 * (-(k as f64) * 0.005).exp();
        let (x, g) = surge
            .solve(|x| Ok::<_, ()>((a + 0.3 * x.sin(), a + 0.3 * x.sin())))
            .unwrap();
        assert!(
            (g - x).abs() < IdealSurgeLoop::TOL_M_S,
            "step {k}: {x} -> {g}"
        );
    }
    assert!(
        surge.trials_per_solve() < 2.5,
        "{} trials per solve",
        surge.trials_per_solve()
    );
}
