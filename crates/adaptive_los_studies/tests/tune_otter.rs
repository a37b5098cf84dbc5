//! The tuner on the Otter: its proposal flies the Otter at least as well
//! as the hand-tuned gains of the Otter route (msg_config/scenarios/
//! otter.yaml, the same as msg_config/guidance_otter.yaml) on the same
//! Monte Carlo.

use adaptive_los_core::vessel::hull::otter::otter;
use adaptive_los_offline::{Scenario, OTTER_SCENARIO_YAML};
use adaptive_los_studies::tune::{
    autopilot_for, propose, verification_scenario, verify, HullLimits,
};

const RUNS: usize = 40;
const SEED: u64 = 11;
const MAX_CURRENT_M_S: f64 = 0.5;

#[test]
fn the_proposal_for_the_otter_does_at_least_as_well_as_the_hand_tuned_gains() {
    let hand = Scenario::from_yaml(OTTER_SCENARIO_YAML).unwrap();
    let mut autopilot = autopilot_for(&otter(), hand.hull_autopilot);
    // The Otter keeps the simulator's heading loop.
    assert_eq!(autopilot, hand.hull_autopilot);
    let limits = HullLimits::of(&otter(), &autopilot);
    autopilot.surge_max_m_s = limits.top_speed_m_s;
    let p = propose(&limits, MAX_CURRENT_M_S).unwrap();
    // The rules land next to the hand-tuned values: the same lookahead,
    // particle speed, M_theta and u_rd_max.
    let h = &hand.guidance;
    assert_eq!(p.params.lookahead_m, h.lookahead_m);
    assert_eq!(p.params.virtual_speed_m_s, h.virtual_speed_m_s);
    assert_eq!(p.params.theta_y_bound_m_s, h.theta_y_bound_m_s);
    assert_eq!(p.params.u_rd_max_m_s, h.u_rd_max_m_s);

    // The same route, ranges, seed and hull autopilot for both; only the
    // gains differ.
    let flown = |params| {
        let s = verification_scenario(None, autopilot, params, "otter");
        verify(&s, MAX_CURRENT_M_S, RUNS, SEED).unwrap().1
    };
    let ours = flown(p.params);
    let theirs = flown(*h);
    println!(
        "proposal: {:.3} converged, worst position {:?}, current {:?}\nhand:     {:.3} converged, worst position {:?}, current {:?}",
        ours.convergence_rate,
        ours.worst_final_position_error_m,
        ours.worst_current_velocity_error_m_s,
        theirs.convergence_rate,
        theirs.worst_final_position_error_m,
        theirs.worst_current_velocity_error_m_s
    );
    assert!(ours.convergence_rate >= theirs.convergence_rate);
    assert_eq!(ours.convergence_rate, 1.0);
    let worst = |w: &Option<adaptive_los_studies::montecarlo::Worst>| w.as_ref().unwrap().value;
    // Converged means within 0.1 m; the estimate within 1 cm/s.
    assert!(worst(&ours.worst_final_position_error_m) < 0.1);
    assert!(worst(&ours.worst_current_velocity_error_m_s) < 0.01);
    // The median convergence time no worse than the hand-tuned one by more
    // than a tenth.
    let (a, b) = (
        ours.convergence_time_s.p50.unwrap(),
        theirs.convergence_time_s.p50.unwrap(),
    );
    assert!(a <= 1.1 * b, "median convergence {a} s against {b} s");
}
