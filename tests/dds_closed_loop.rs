//! The main job, as the README runs it: the sim node and the guidance node
//! as separate processes over real DDS, Section VI at 20x. Only inside the
//! private network namespace that `tests/run_all.sh` creates.

use adaptive_los::shell::demo::{final_table, run_demo, DemoOptions, DemoVessel};

fn inside_private_net() -> bool {
    if std::env::var("PRIVATE_NET_INSIDE").as_deref() == Ok("1") {
        return true;
    }
    eprintln!("skipped: DDS tests run only inside tests/run_all.sh's private network namespace");
    false
}

/// The demos share one DDS domain: one at a time.
fn serial() -> std::sync::MutexGuard<'static, ()> {
    static ONE: std::sync::Mutex<()> = std::sync::Mutex::new(());
    ONE.lock().unwrap_or_else(|e| e.into_inner())
}

#[test]
fn section_vi_closed_loop_over_dds_converges() {
    if !inside_private_net() {
        return;
    }
    let _one = serial();
    let log_dir = tempfile::tempdir().unwrap();
    let r = run_demo(&DemoOptions {
        exe: env!("CARGO_BIN_EXE_adaptive_los").into(),
        duration_s: 250.0,
        time_scale: 20.0,
        log_dir: log_dir.path().to_path_buf(),
        progress: false,
        vessel: DemoVessel::Autopilot,
    })
    .unwrap_or_else(|e| panic!("demo failed: {e}"));
    println!("{}", final_table(&r, DemoVessel::Autopilot));
    assert!(r.t_s >= 250.0);
    // A quiet console: a normal run, /clock included (the sim publishes it
    // at this time scale, the guidance node follows it), logs no warning
    // and no error in either node.
    for node in ["guidance_node", "vessel_sim_node"] {
        let log = std::fs::read_to_string(log_dir.path().join(format!("{node}.log"))).unwrap();
        let loud: Vec<&str> = log
            .lines()
            .filter(|l| l.contains(" WARN ") || l.contains(" ERROR "))
            .collect();
        assert!(loud.is_empty(), "{node} logged:\n{}", loud.join("\n"));
    }
    assert!(
        (r.current_speed_m_s - 1.0).abs() < 0.02,
        "Uc_hat = {}",
        r.current_speed_m_s
    );
    assert!(
        (r.current_direction_rad.to_degrees() + 40.0).abs() < 1.0,
        "beta_c_hat = {} deg",
        r.current_direction_rad.to_degrees()
    );
    assert!(
        r.ye_m.abs() < 0.1 && r.xe_m.abs() < 0.1,
        "xe = {}, ye = {}",
        r.xe_m,
        r.ye_m
    );
    // The steady state the paper reports (autopilot vessel, 50 ms DDS loop).
    assert!((r.u_rd_m_s - 5.47).abs() < 0.01, "u_rd = {}", r.u_rd_m_s);
    assert!(
        (r.psi_rad.to_degrees() - 82.96).abs() < 0.1,
        "psi = {}",
        r.psi_rad.to_degrees()
    );
}

/// `adaptive_los demo --vessel otter`: the Otter route with the 3-DOF hull
/// over DDS, at 20x.
#[test]
fn otter_demo_over_dds_converges() {
    if !inside_private_net() {
        return;
    }
    let _one = serial();
    let log_dir = tempfile::tempdir().unwrap();
    let vessel = DemoVessel::Otter;
    let r = run_demo(&DemoOptions {
        exe: env!("CARGO_BIN_EXE_adaptive_los").into(),
        duration_s: vessel.default_duration_s(),
        time_scale: 20.0,
        log_dir: log_dir.path().to_path_buf(),
        progress: false,
        vessel,
    })
    .unwrap_or_else(|e| panic!("demo failed: {e}"));
    println!("{}", final_table(&r, vessel));
    let sim_log = std::fs::read_to_string(log_dir.path().join("vessel_sim_node.log")).unwrap();
    assert!(sim_log.contains(" up: vessel otter"), "{sim_log}");
    assert!(r.t_s >= 300.0);
    // The Otter scenario's current: 0.4 m/s toward 120 deg.
    assert!(
        (r.current_speed_m_s - 0.4).abs() < 0.004,
        "Uc_hat = {}",
        r.current_speed_m_s
    );
    assert!(
        (r.current_direction_rad.to_degrees() - 120.0).abs() < 1.0,
        "beta_c_hat = {} deg",
        r.current_direction_rad.to_degrees()
    );
    assert!(
        r.ye_m.abs() < 0.1 && r.xe_m.abs() < 0.1,
        "xe = {}, ye = {}",
        r.xe_m,
        r.ye_m
    );
}
