//! A hull with its autopilot, as one vessel mode: the plant (H1)-(H3) and
//! the controller integrated together by RK4 (the autopilot is continuous,
//! so the closed loop is one ODE), the guidance references held over each
//! call.

use nalgebra::{SVector, Vector3};

use crate::angle::wrap_to_pi;
use crate::frames::VectorNed;
use crate::math::rk4;
use crate::vessel::VesselState;

use super::autopilot::{self, Allocation, ControllerVector, HullAutopilotParams};
use super::model::{HullModel, HullState, PlantVector, HULL_STEP_S};
use super::otter::otter;
use super::params::{HullError, HullParams, MAX_THRUSTERS};

/// Plant and controller, stacked.
type LoopVector = SVector<f64, { 6 + MAX_THRUSTERS + 5 }>;

/// A hull and its autopilot between calls: what [`VesselState`] does not
/// hold (delivered thrusts, controller states).
#[derive(Debug, Clone, PartialEq)]
pub struct HullSim {
    model: HullModel,
    autopilot: HullAutopilotParams,
    alloc: Allocation,
    thrust_n: [f64; MAX_THRUSTERS],
    /// `None` until the first step, which starts the references at the
    /// vessel's own heading, yaw rate and surge.
    controller: Option<ControllerVector>,
}

impl HullSim {
    /// # Errors
    /// An invalid hull or autopilot, or thrusters that cannot steer.
    pub fn new(params: HullParams, autopilot: HullAutopilotParams) -> Result<Self, HullError> {
        autopilot.validate()?;
        let model = HullModel::new(params)?;
        let alloc = Allocation::new(&model)?;
        Ok(Self {
            model,
            autopilot,
            alloc,
            thrust_n: [0.0; MAX_THRUSTERS],
            controller: None,
        })
    }

    /// The Otter with the default autopilot.
    pub fn otter() -> Self {
        // Built-in numbers, checked by the tests.
        Self::new(otter(), HullAutopilotParams::default())
            .unwrap_or_else(|e| panic!("built-in Otter: {e}"))
    }

    /// The hull model.
    pub fn model(&self) -> &HullModel {
        &self.model
    }

    /// The autopilot tuning.
    pub fn autopilot(&self) -> &HullAutopilotParams {
        &self.autopilot
    }

    /// Delivered thrust of each thruster, N.
    pub fn thrust_n(&self) -> &[f64] {
        &self.thrust_n[..self.model.params().thrusters.len()]
    }

    /// Forgets thrusts and controller states: the next step starts them
    /// afresh from the vessel's state (for a vessel moved or restarted
    /// from outside).
    pub fn reset(&mut self) {
        self.thrust_n = [0.0; MAX_THRUSTERS];
        self.controller = None;
    }

    /// Moves `st` over `dt_s` with psi_d and u_rd held, in RK4 sub-steps of
    /// at most [`HULL_STEP_S`].
    pub fn advance(
        &mut self,
        st: &mut VesselState,
        current_ned_m_s: VectorNed,
        psi_d_rad: f64,
        u_rd_m_s: f64,
        dt_s: f64,
    ) {
        self.advance_with_step(st, current_ned_m_s, psi_d_rad, u_rd_m_s, dt_s, HULL_STEP_S);
    }

    /// As [`HullSim::advance`] with sub-steps of at most `max_step_s`.
    pub fn advance_with_step(
        &mut self,
        st: &mut VesselState,
        current_ned_m_s: VectorNed,
        psi_d_rad: f64,
        u_rd_m_s: f64,
        dt_s: f64,
        max_step_s: f64,
    ) {
        if self.controller.is_none() {
            self.start(st);
        }
        let plant = HullState {
            position_ned: st.position_ned,
            heading_rad: st.heading_rad,
            nu_r: Vector3::new(st.ur_m_s, st.vr_m_s, st.yaw_rate_rad_s),
            thrust_n: self.thrust_n,
        }
        .to_vector();
        let mut x0 = LoopVector::zeros();
        x0.fixed_rows_mut::<{ 6 + MAX_THRUSTERS }>(0)
            .copy_from(&plant);
        let c0 = self.controller.unwrap_or_else(ControllerVector::zeros);
        x0.fixed_rows_mut::<5>(6 + MAX_THRUSTERS).copy_from(&c0);
        let (model, alloc, ap) = (&self.model, &self.alloc, &self.autopilot);
        let rates = |x: &LoopVector| {
            let p: PlantVector = x.fixed_rows::<{ 6 + MAX_THRUSTERS }>(0).into_owned();
            let c: ControllerVector = x.fixed_rows::<5>(6 + MAX_THRUSTERS).into_owned();
            let (cmd, dc) = autopilot::control(
                model,
                alloc,
                ap,
                &c,
                p[2],
                &p.fixed_rows::<3>(3).into_owned(),
                (psi_d_rad, u_rd_m_s),
            );
            let dp = model.plant_rates(&p, &cmd, current_ned_m_s);
            let mut dx = LoopVector::zeros();
            dx.fixed_rows_mut::<{ 6 + MAX_THRUSTERS }>(0).copy_from(&dp);
            dx.fixed_rows_mut::<5>(6 + MAX_THRUSTERS).copy_from(&dc);
            dx
        };
        let n = (dt_s / max_step_s).ceil().max(1.0) as usize;
        let x = rk4(x0, dt_s / n as f64, n, rates, |x| x);
        let plant: PlantVector = x.fixed_rows::<{ 6 + MAX_THRUSTERS }>(0).into_owned();
        let h = HullState::from_vector(&plant);
        let mut c: ControllerVector = x.fixed_rows::<5>(6 + MAX_THRUSTERS).into_owned();
        c[0] = wrap_to_pi(c[0]);
        self.controller = Some(c);
        self.thrust_n = h.thrust_n;
        st.position_ned = h.position_ned;
        st.heading_rad = h.heading_rad;
        st.ur_m_s = h.nu_r[0];
        st.vr_m_s = h.nu_r[1];
        st.yaw_rate_rad_s = h.nu_r[2];
    }

    /// References start where the vessel is; thrusts at the surge trim.
    fn start(&mut self, st: &VesselState) {
        let ap = &self.autopilot;
        let u0 = st.ur_m_s.clamp(ap.surge_min_m_s, ap.surge_max_m_s);
        let r0 = st
            .yaw_rate_rad_s
            .clamp(-ap.yaw_rate_max_rad_s, ap.yaw_rate_max_rad_s);
        let x_trim = autopilot::surge_feed_forward_n(&self.model, st.ur_m_s);
        self.thrust_n = self.alloc.allocate(x_trim, 0.0).0;
        self.controller = Some(ControllerVector::new(st.heading_rad, r0, 0.0, u0, 0.0));
    }
}
