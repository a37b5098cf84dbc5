//! Shared by the benches: the measurements a law sees in a closed loop.

use adaptive_los_core::{
    AnyLaw, AnyOutput, GuidanceError, GuidanceLaw, LawDetail, Measurement, WaypointPath,
};
use adaptive_los_offline::{run_law_with, Scenario};

/// Wraps a law and records every (measurement, dt) its `step` receives.
struct Recorder<'a> {
    law: &'a mut AnyLaw,
    seen: Vec<(Measurement, f64)>,
}

impl GuidanceLaw for Recorder<'_> {
    type Detail = LawDetail;
    fn name(&self) -> &'static str {
        self.law.name()
    }
    fn step(&mut self, meas: &Measurement, dt_s: f64) -> Result<AnyOutput, GuidanceError> {
        self.seen.push((*meas, dt_s));
        self.law.step(meas, dt_s)
    }
    fn preview(&self, meas: &Measurement, dt_s: f64) -> Result<AnyOutput, GuidanceError> {
        self.law.preview(meas, dt_s)
    }
    fn resume_at(&mut self, meas: &Measurement) -> Result<AnyOutput, GuidanceError> {
        self.law.resume_at(meas)
    }
    fn set_path(&mut self, path: WaypointPath) {
        self.law.set_path(path);
    }
    fn reset(&mut self) {
        self.law.reset();
    }
    fn path(&self) -> &WaypointPath {
        self.law.path()
    }
}

/// Every (measurement, dt) the scenario's own law steps with in its closed
/// loop (the scenario's vessel; through `step`, so an autopilot vessel).
pub fn recorded(sc: &Scenario) -> Vec<(Measurement, f64)> {
    let mut law = sc.build_law().expect("law");
    let mut rec = Recorder {
        law: &mut law,
        seen: Vec::with_capacity((sc.duration_s / sc.dt_s) as usize + 2),
    };
    run_law_with(sc, &mut rec, |_| {}).expect("closed loop");
    rec.seen
}
