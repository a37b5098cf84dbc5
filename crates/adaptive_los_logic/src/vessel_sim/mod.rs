//! Simulated-vessel node logic: the core's vessel (kinematic, or the 3-DOF
//! hull of `vessel_mode: otter`) in a constant current, driven by the
//! latest references, with optional Gaussian sensor
//! noise and injected sensor faults ([`faults`]). No DDS and no clock
//! reads: the shell calls [`VesselSimLogic::tick`].

pub mod config;
pub mod faults;
pub mod sample;

pub use config::SimConfig;
pub use sample::SimOutput;

use adaptive_los_core::angle::wrap_to_pi;
use adaptive_los_core::{PointNed, VectorNed, Vessel, VesselMode, VesselState};
use rand::rngs::StdRng;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

use crate::NodeLogic;
use adaptive_los_params::{ParamError, ParamTable, ParamValue};
use faults::{Delayed, FaultCounts, Faults};

/// The simulated vessel between ticks.
#[derive(Debug, Clone)]
pub struct VesselSimLogic {
    config: SimConfig,
    vessel: Vessel,
    t_s: f64,
    refs: Option<(f64, f64)>,
    rng: StdRng,
    faults: Faults,
}

impl VesselSimLogic {
    /// A vessel at the start pose.
    ///
    /// # Errors
    /// The configuration is invalid.
    pub fn new(config: SimConfig) -> Result<Self, ParamError> {
        config.validate()?;
        let mode = config.mode()?;
        let [n, e, h, u] = config.start;
        let vessel = Vessel {
            state: VesselState {
                position_ned: PointNed::new(n, e),
                heading_rad: wrap_to_pi(h.to_radians()),
                yaw_rate_rad_s: 0.0,
                ur_m_s: u,
                vr_m_s: 0.0,
            },
            current_ned_m_s: config.current.velocity_ned_m_s(),
            mode,
        };
        let rng = StdRng::seed_from_u64(config.noise_seed as u64);
        let faults = Faults::new(config.faults);
        Ok(Self {
            config,
            vessel,
            t_s: 0.0,
            refs: None,
            rng,
            faults,
        })
    }

    /// The configuration in force.
    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// Applies one parameter. Current, mode, autopilot and noise apply on
    /// the next tick; start-pose parameters only on a restart.
    ///
    /// # Errors
    /// The reason the value is rejected; nothing changes then.
    pub fn set_param(&mut self, name: &str, value: &ParamValue) -> Result<(), ParamError> {
        self.set_params(&[(name.to_string(), value.clone())])
    }

    /// A sample through the configured sensor faults: what to publish and
    /// after how long (simulated seconds), or `None` if it is dropped.
    /// `/clock` and the current truth are not sensors: publish them from
    /// the sample itself, at once.
    pub fn through_faults(&mut self, s: &SimOutput) -> Option<Delayed> {
        self.faults.apply(s)
    }

    /// What the sensor faults did so far.
    pub fn fault_counts(&self) -> FaultCounts {
        self.faults.counts()
    }

    /// Latest heading reference, rad.
    pub fn on_heading_ref(&mut self, psi_d_rad: f64) {
        if psi_d_rad.is_finite() {
            let u = self.refs.map_or(self.vessel.state.ur_m_s, |r| r.1);
            self.refs = Some((psi_d_rad, u));
        }
    }

    /// Latest surge reference, m/s.
    pub fn on_surge_ref(&mut self, u_rd_m_s: f64) {
        if u_rd_m_s.is_finite() {
            let psi = self.refs.map_or(self.vessel.state.heading_rad, |r| r.0);
            self.refs = Some((psi, u_rd_m_s));
        }
    }

    /// The sample at the present time, without advancing.
    pub fn sample(&mut self) -> SimOutput {
        let truth = self.vessel.state;
        let mut measured = truth;
        let [sp, sh, sv] = self.config.noise_std;
        let mut noise = |s: f64| -> f64 {
            if s > 0.0 {
                Normal::new(0.0, s).map_or(0.0, |d| d.sample(&mut self.rng))
            } else {
                0.0
            }
        };
        measured.position_ned += VectorNed::new(noise(sp), noise(sp));
        measured.heading_rad = wrap_to_pi(measured.heading_rad + noise(sh));
        measured.ur_m_s += noise(sv);
        measured.vr_m_s += noise(sv);
        SimOutput {
            t_s: self.t_s,
            measured,
            truth,
            current_ned_m_s: self.vessel.current_ned_m_s,
        }
    }

    /// Advances one tick of `1 / rate_hz` simulated seconds with the latest
    /// references (the start heading and surge before any arrive) and
    /// returns the new sample.
    pub fn tick(&mut self) -> SimOutput {
        let dt = self.config.tick_s();
        let (psi_d, u_rd) = self
            .refs
            .unwrap_or((self.vessel.state.heading_rad, self.vessel.state.ur_m_s));
        self.vessel.advance(psi_d, u_rd, dt);
        self.t_s += dt;
        self.sample()
    }
}

impl NodeLogic for VesselSimLogic {
    type Config = SimConfig;

    /// Applies several parameters as one change, checked on the combined
    /// configuration: all are taken or none.
    ///
    /// # Errors
    /// The reason the change is rejected; nothing changes then.
    fn set_params(&mut self, changes: &[(String, ParamValue)]) -> Result<(), ParamError> {
        let next = self.config.with_all(changes)?;
        let hull_kept = next.vessel_mode == self.config.vessel_mode
            && matches!(self.vessel.mode, VesselMode::Hull(_));
        // The hull's thrusts and controller states carry over while it
        // stays the mode (its file is start-only); the kinematic modes
        // take their gains afresh.
        if !hull_kept {
            let mode = next.mode()?;
            if matches!(self.vessel.mode, VesselMode::Hull(_)) {
                // Only the hull has sway dynamics.
                self.vessel.state.vr_m_s = 0.0;
            }
            self.vessel.mode = mode;
        }
        self.vessel.current_ned_m_s = next.current.velocity_ned_m_s();
        self.faults.set_config(next.faults);
        self.config = next;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use adaptive_los_offline::CurrentSpec;

    #[test]
    fn holds_course_until_references_arrive_then_follows_them() {
        let mut sim = VesselSimLogic::new(SimConfig::default()).unwrap();
        let s = sim.tick();
        // Heading 0, 5 m/s through the water plus the current, for 50 ms.
        let c = CurrentSpec {
            speed_m_s: 1.0,
            direction_deg: -40.0,
        }
        .velocity_ned_m_s();
        let expected = PointNed::new(-20.0, 10.0) + 0.05 * (VectorNed::new(5.0, 0.0) + c);
        assert!((s.truth.position_ned - expected).norm() < 1e-9);
        sim.on_heading_ref(1.0);
        sim.on_surge_ref(4.0);
        for _ in 0..2000 {
            sim.tick();
        }
        let s = sim.sample();
        assert!((s.truth.heading_rad - 1.0).abs() < 1e-6 && (s.truth.ur_m_s - 4.0).abs() < 1e-6);
        assert!((s.t_s - 100.05).abs() < 1e-9);
    }

    #[test]
    fn noise_has_the_configured_spread_and_is_seeded() {
        let config = SimConfig {
            noise_std: [0.5, 0.0, 0.0],
            ..SimConfig::default()
        };
        let mut a = VesselSimLogic::new(config.clone()).unwrap();
        let mut b = VesselSimLogic::new(config).unwrap();
        let n = 20_000;
        let mut sum2 = 0.0;
        for _ in 0..n {
            let (sa, sb) = (a.sample(), b.sample());
            assert_eq!(sa.measured, sb.measured);
            sum2 += (sa.measured.position_ned.x - sa.truth.position_ned.x).powi(2);
        }
        let std = (sum2 / n as f64).sqrt();
        assert!((std - 0.5).abs() < 0.02, "std = {std}");
    }

    fn otter() -> VesselSimLogic {
        VesselSimLogic::new(SimConfig {
            vessel_mode: "otter".into(),
            current: CurrentSpec {
                speed_m_s: 0.4,
                direction_deg: 120.0,
            },
            start: [0.0, 0.0, 0.0, 1.0],
            ..SimConfig::default()
        })
        .unwrap()
    }

    #[test]
    fn otter_mode_sways_in_a_turn_and_keeps_its_hull_over_parameter_sets() {
        let mut sim = otter();
        sim.on_heading_ref(std::f64::consts::FRAC_PI_2);
        sim.on_surge_ref(1.5);
        let mut max_vr: f64 = 0.0;
        let mut max_r: f64 = 0.0;
        for i in 0..400 {
            let s = sim.tick();
            max_vr = max_vr.max(s.truth.vr_m_s.abs());
            max_r = max_r.max(s.truth.yaw_rate_rad_s.abs());
            if i == 100 {
                // A run-time set of another parameter keeps the hull's
                // thrusts and controller (no jump in the turn).
                let before = sim.sample().truth;
                sim.set_param("current_speed_m_s", &ParamValue::Double(0.4))
                    .unwrap();
                let after = sim.tick().truth;
                assert!((after.yaw_rate_rad_s - before.yaw_rate_rad_s).abs() < 0.01);
            }
        }
        let s = sim.sample();
        assert!(max_vr > 0.05, "max |vr| = {max_vr}");
        assert!(max_r > 0.1, "max |r| = {max_r}");
        assert!((s.truth.heading_rad - std::f64::consts::FRAC_PI_2).abs() < 0.02);
        assert!(
            (s.truth.ur_m_s - 1.5).abs() < 0.05,
            "ur = {}",
            s.truth.ur_m_s
        );
        // Back to a kinematic mode: no sway left over.
        sim.set_param("vessel_mode", &ParamValue::String("autopilot".into()))
            .unwrap();
        assert_eq!(sim.tick().truth.vr_m_s, 0.0);
    }

    #[test]
    fn an_invalid_hull_is_refused() {
        let mut hull = adaptive_los_core::vessel::hull::otter::otter();
        hull.mass_kg = -1.0;
        let config = SimConfig {
            vessel_mode: "otter".into(),
            hull: Some(hull),
            ..SimConfig::default()
        };
        assert!(VesselSimLogic::new(config).is_err());
    }

    #[test]
    fn rejects_bad_values_and_keeps_the_old_ones() {
        let mut sim = VesselSimLogic::new(SimConfig::default()).unwrap();
        assert!(sim.set_param("rate_hz", &ParamValue::Double(-1.0)).is_err());
        assert!(sim
            .set_param("vessel_mode", &ParamValue::String("boat".into()))
            .is_err());
        assert!(sim
            .set_param("rate_hz", &ParamValue::String("fast".into()))
            .is_err());
        assert_eq!(sim.config().rate_hz, 20.0);
        sim.set_param("current_speed_m_s", &ParamValue::Double(0.5))
            .unwrap();
        assert!((sim.sample().current_ned_m_s.norm() - 0.5).abs() < 1e-12);
    }
}
