//! Reference inputs and outputs of the Rust core for the Python comparison
//! (`benches/python/compare_core.py`), so that the Python step is checked to
//! compute exactly what Rust computes on the same inputs before it is timed.
//!
//! ```text
//! cargo bench --bench reference            # writes target/bench/reference.json
//! BENCH_REFERENCE_OUT=FILE cargo bench --bench reference
//! ```
//!
//! Contents:
//!
//! * `params`, `waypoints`: the law's tuning and path per case.
//! * `cases[]`: step-by-step input sequences with every Rust output:
//!   `section_vi_autopilot` (the measurements the law saw in its Section VI
//!   closed loop, the sequence `step/adaptive` of `benches/core.rs`
//!   replays) and `polyline_sway` (a four-waypoint path, so segment
//!   switches, with a sway speed vr != 0 added and dt varying from 0.01 s to
//!   0.5 s, so several RK4 sub-steps).
//! * `scenarios[]`: the 250 s Section VI run in `ideal` and `autopilot`
//!   modes, every 500th sample, for the Python closed loop.
//!
//! Without `--bench` (as under `cargo test --all-targets`) it only checks
//! that the cases can be built and writes nothing.

mod common;

use std::io::Write;

use adaptive_los_core::{
    AdaptiveLos, AdaptiveLosParams, AdaptiveOutput, Measurement, PointNed, WaypointPath,
};
use adaptive_los_offline::{run_with, Scenario, VesselKind};
use serde_json::{json, Value};

fn params_json(p: &AdaptiveLosParams) -> Value {
    serde_json::to_value(p).expect("params")
}

fn output_json(o: &AdaptiveOutput) -> Value {
    let (d, c) = (&o.detail, &o.detail.current);
    json!([
        o.psi_d_rad,
        o.u_rd_m_s,
        o.errors.xe_m,
        o.errors.ye_m,
        d.observer.xe_hat_m,
        d.observer.ye_hat_m,
        d.observer.theta_x_hat_m_s,
        d.observer.theta_y_hat_m_s,
        d.alpha_y_m,
        c.speed_m_s,
        c.direction_rad,
        c.velocity_ned_m_s.x,
        c.velocity_ned_m_s.y,
        o.segment,
    ])
}

/// Steps `inputs` through a fresh law and records inputs and outputs.
fn case(
    name: &str,
    params: AdaptiveLosParams,
    waypoints: &[[f64; 2]],
    inputs: &[(Measurement, f64)],
) -> Value {
    let path = WaypointPath::new(
        waypoints
            .iter()
            .map(|w| PointNed::new(w[0], w[1]))
            .collect(),
    )
    .expect("path");
    let mut law = AdaptiveLos::new(params, path).expect("law");
    let mut ins = Vec::with_capacity(inputs.len());
    let mut outs = Vec::with_capacity(inputs.len());
    for (m, dt) in inputs {
        let out = law.step(m, *dt).expect("step");
        ins.push(json!([
            m.position_ned.x,
            m.position_ned.y,
            m.heading_rad,
            m.ur_m_s,
            m.vr_m_s,
            dt
        ]));
        outs.push(output_json(&out));
    }
    json!({
        "name": name,
        "params": params_json(&params),
        "waypoints": waypoints,
        "inputs": ins,
        "inputs_fields": ["north", "east", "heading", "ur", "vr", "dt"],
        "outputs": outs,
        "outputs_fields": ["psi_d", "u_rd", "xe", "ye", "xe_hat", "ye_hat", "theta_x_hat",
            "theta_y_hat", "alpha_y", "current_speed", "current_direction", "vx", "vy", "segment"],
    })
}

fn scenario_json(mode: VesselKind, name: &str) -> Value {
    let sc = Scenario {
        vessel: mode,
        ..Scenario::section_vi()
    };
    let mut samples = Vec::new();
    let mut k = 0usize;
    run_with(&sc, |s| {
        if k.is_multiple_of(500) {
            let v = &s.vessel;
            samples.push(json!([
                s.t_s,
                v.position_ned.x,
                v.position_ned.y,
                v.heading_rad,
                v.yaw_rate_rad_s,
                v.ur_m_s,
                s.out.psi_d_rad,
                s.out.u_rd_m_s,
                s.out.adaptive().map(|a| a.observer.theta_x_hat_m_s),
                s.out.adaptive().map(|a| a.observer.theta_y_hat_m_s),
            ]));
        }
        k += 1;
    })
    .expect("run");
    json!({
        "name": name,
        "mode": name,
        "waypoints": sc.waypoints_ned,
        "start": [sc.start.north_m, sc.start.east_m, sc.start.heading_deg, sc.start.surge_m_s],
        "current": [sc.current.speed_m_s, sc.current.direction_deg],
        "duration_s": sc.duration_s,
        "dt_s": sc.dt_s,
        "params": params_json(&sc.guidance),
        "autopilot": serde_json::to_value(sc.autopilot).expect("autopilot"),
        "every": 500,
        "steps": k,
        "samples": samples,
        "samples_fields": ["t", "north", "east", "heading", "yaw_rate", "ur", "psi_d", "u_rd",
            "theta_x_hat", "theta_y_hat"],
    })
}

fn main() {
    let full = std::env::args().any(|a| a == "--bench");
    let section_vi = Scenario {
        vessel: VesselKind::Autopilot,
        ..Scenario::section_vi()
    };
    let poly_wp = vec![[0.0, 0.0], [60.0, 200.0], [220.0, 260.0], [300.0, 120.0]];
    let poly = Scenario {
        waypoints_ned: poly_wp.clone(),
        duration_s: if full { 150.0 } else { 1.0 },
        ..section_vi.clone()
    };
    // The closed loop's measurements at dt = 0.01 s, taken 1, 5, 10 and 50
    // samples apart in turn (dt from 0.01 s to 0.5 s: 1 to 26 RK4
    // sub-steps), with a sway speed added.
    let all = common::recorded(&poly);
    let mut poly_inputs = Vec::new();
    let (mut k, mut step_dt) = (0usize, all[0].1);
    for jump in [1usize, 5, 10, 50].iter().cycle() {
        let Some(&(mut m, dt)) = all.get(k) else {
            break;
        };
        m.vr_m_s = 0.3 * (0.1 * k as f64 * dt).sin();
        poly_inputs.push((m, step_dt));
        k += jump;
        step_dt = *jump as f64 * dt;
    }
    if !full {
        assert!(!poly_inputs.is_empty());
        return;
    }
    let vi_inputs = common::recorded(&section_vi);
    let doc = json!({
        "generator": "cargo bench --bench reference",
        "cases": [
            case("section_vi_autopilot", section_vi.guidance, &section_vi.waypoints_ned, &vi_inputs),
            case("polyline_sway", poly.guidance, &poly_wp, &poly_inputs),
        ],
        "scenarios": [
            scenario_json(VesselKind::Ideal, "ideal"),
            scenario_json(VesselKind::Autopilot, "autopilot"),
        ],
    });
    let out = std::env::var("BENCH_REFERENCE_OUT")
        .unwrap_or_else(|_| "target/bench/reference.json".to_string());
    if let Some(dir) = std::path::Path::new(&out).parent() {
        std::fs::create_dir_all(dir).expect("output folder");
    }
    let mut f = std::fs::File::create(&out).expect("output file");
    f.write_all(serde_json::to_string(&doc).expect("json").as_bytes())
        .expect("write");
    println!("reference: wrote {out}");
}
