//! The shipped Section VI scenario file is the paper's, as the core holds
//! it (`adaptive_los_core::section_vi`; the reproduction of the paper's
//! results is the core's own test, `crates/adaptive_los_core/tests/
//! section_vi.rs`), and the offline simulator runs it bit for bit as the
//! core's closed loop does.

use adaptive_los_core::closed_loop;
use adaptive_los_core::section_vi;
use adaptive_los_offline::Scenario;

#[test]
fn shipped_scenario_file_is_section_vi() {
    let s = Scenario::section_vi();
    let wp: Vec<[f64; 2]> = section_vi::WAYPOINTS_NED
        .iter()
        .map(|&(n, e)| [n, e])
        .collect();
    assert_eq!(s.waypoints_ned, wp);
    assert_eq!(s.waypoints_ned, vec![[0.0, 0.0], [60.0, 200.0]]);
    assert_eq!(
        (s.start.north_m, s.start.east_m, s.start.heading_deg),
        (-20.0, 10.0, 0.0)
    );
    assert_eq!((s.current.speed_m_s, s.current.direction_deg), (1.0, -40.0));
    assert_eq!(
        (s.duration_s, s.dt_s),
        (section_vi::DURATION_S, section_vi::DT_S)
    );
    assert_eq!(s.guidance, section_vi::params());
    assert_eq!(s.guidance, adaptive_los_core::AdaptiveLosParams::default());
    assert_eq!(s.vessel().unwrap(), section_vi::vessel());
}

/// `adaptive_los_offline::run_with` on the shipped file and the core's loop on the core's
/// data give the same samples, to the bit.
#[test]
fn the_simulator_is_the_cores_closed_loop() {
    let mut ours = Vec::new();
    adaptive_los_offline::run_with(&Scenario::section_vi(), |s| {
        ours.push((s.t_s, s.vessel, s.out.u_rd_m_s, s.out.psi_d_rad))
    })
    .unwrap();
    let mut law =
        adaptive_los_core::AdaptiveLos::new(section_vi::params(), section_vi::path().unwrap())
            .unwrap();
    let mut vessel = section_vi::vessel();
    let mut core = Vec::new();
    closed_loop::run(
        &mut law,
        &mut vessel,
        section_vi::DT_S,
        section_vi::steps(),
        |t, v, o| core.push((t, v.state, o.u_rd_m_s, o.psi_d_rad)),
    )
    .unwrap();
    assert_eq!(ours.len(), 25_001);
    assert!(ours == core, "the runs differ");
}
