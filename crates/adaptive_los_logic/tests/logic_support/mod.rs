//! Shared by the tests of the nodes' logic without DDS (`faults_logic`,
//! `faults_logic_motion`): feeding a guidance node, and the closed loop of
//! the sim node's and the guidance node's logic through the sim's faults.
//!
//! Times are the node clock in seconds, passed in (the sim's stamps here).

#![allow(dead_code)]

use adaptive_los_core::{AnyOutput, PointNed};
use adaptive_los_logic::guidance::{
    output_is_finite, GuidanceConfig, GuidanceLogic, NoStep, RelativeVelocity,
};
use adaptive_los_logic::vessel_sim::faults::DelayLine;
use adaptive_los_logic::vessel_sim::{SimConfig, SimOutput, VesselSimLogic};
use adaptive_los_logic::Report;

pub const DT: f64 = 0.05;

pub fn value<'a>(r: &'a Report, key: &str) -> &'a str {
    r.values
        .iter()
        .find(|(k, _)| k == key)
        .map(|(_, v)| v.as_str())
        .unwrap_or_else(|| panic!("no diagnostics key {key} in {:?}", r.values))
}

pub fn vel(ur: f64, vr: f64) -> RelativeVelocity {
    RelativeVelocity {
        ur_m_s: ur,
        vr_m_s: vr,
    }
}

/// Heading, velocity and position for time `t` (stamp = node time).
pub fn feed(node: &mut GuidanceLogic, t: f64, p: PointNed) -> Result<AnyOutput, NoStep> {
    node.on_heading(0.0, t).unwrap();
    node.on_velocity(vel(5.0, 0.0), t).unwrap();
    node.on_position(t, p, t)
}

/// The paper's configuration for an open-loop feed (a fixed heading and
/// surge, not a vessel following the references): the follow check
/// (docs/EQUATIONS.md 10.1) would hold the adaptation all along, so its
/// tolerances are opened wide.
pub fn open_loop_config() -> GuidanceConfig {
    let mut c = GuidanceConfig::paper();
    c.law.follow_surge_tol_m_s = 10.0;
    c.law.follow_heading_tol_rad = std::f64::consts::PI;
    c
}

/// A node that has run 10 s near the path, so its observers hold state.
pub fn warmed_up() -> (GuidanceLogic, f64) {
    let mut node = GuidanceLogic::new(open_loop_config()).unwrap();
    let mut t = 0.0;
    for k in 0..200 {
        t = k as f64 * DT;
        feed(&mut node, t, PointNed::new(-3.0 + 4.0 * t, 2.0 + 4.0 * t)).unwrap();
    }
    (node, t)
}

/// The closed loop of the two nodes' logic, as over DDS: each tick's sample
/// set goes through the sim's faults and a delay line (simulated seconds),
/// reaches the guidance node when due, and its references reach the sim on
/// the next tick. Every output is checked finite.
pub struct Loop {
    pub sim: VesselSimLogic,
    pub guidance: GuidanceLogic,
    line: DelayLine<SimOutput>,
    started: bool,
    /// The first sample beyond the last `run_until`, not yet published.
    pending: Option<SimOutput>,
    pub outputs: u64,
}

impl Loop {
    pub fn new(sim: SimConfig, guidance: GuidanceConfig) -> Self {
        Self {
            sim: VesselSimLogic::new(sim).unwrap(),
            guidance: GuidanceLogic::new(guidance).unwrap(),
            line: DelayLine::new(),
            started: false,
            pending: None,
            outputs: 0,
        }
    }

    /// A new sim (restarted: its time back to 0, the vessel at the start)
    /// in place of the running one.
    pub fn restart_sim(&mut self, sim: SimConfig) {
        self.sim = VesselSimLogic::new(sim).unwrap();
        self.started = false;
        self.pending = None;
    }

    pub fn deliver(&mut self, s: &SimOutput, now: f64) -> Option<AnyOutput> {
        let m = &s.measured;
        let g = &mut self.guidance;
        let _ = g.on_heading(m.heading_rad, now);
        let _ = g.on_velocity(vel(m.ur_m_s, m.vr_m_s), now);
        g.on_position(s.t_s, m.position_ned, now).ok()
    }

    /// Runs until the sim's time reaches `until_s`; `each` sees every output.
    pub fn run_until(&mut self, until_s: f64, mut each: impl FnMut(f64, &AnyOutput)) {
        let tick = self.sim.config().tick_s();
        loop {
            let s = match self.pending.take() {
                Some(s) => s,
                None if self.started => self.sim.tick(),
                None => {
                    self.started = true;
                    self.sim.sample()
                }
            };
            if s.t_s > until_s + 1e-9 {
                self.pending = Some(s);
                break;
            }
            if let Some(d) = self.sim.through_faults(&s) {
                self.line.push(s.t_s, d.delay_s, d.sample);
            }
            // Everything due before the next tick arrives now.
            while let Some(due) = self.line.next_due() {
                if due >= s.t_s + tick - 1e-9 {
                    break;
                }
                let d = self.line.pop_due(due).unwrap();
                if let Some(out) = self.deliver(&d, due) {
                    assert!(output_is_finite(&out), "{out:?}");
                    self.outputs += 1;
                    self.sim.on_heading_ref(out.psi_d_rad);
                    self.sim.on_surge_ref(out.u_rd_m_s);
                    each(due, &out);
                }
            }
        }
    }

    pub fn last(&self) -> AnyOutput {
        *self.guidance.last_output().expect("an output")
    }
}

pub fn current_error(out: &AnyOutput, speed: f64, direction_deg: f64) -> (f64, f64) {
    let c = out
        .current()
        .expect("the adaptive law estimates the current");
    let d = (c.direction_rad.to_degrees() - direction_deg + 540.0).rem_euclid(360.0) - 180.0;
    ((c.speed_m_s - speed).abs(), d.abs())
}
