//! Is the "relative" velocity really through the water? The law's
//! kinematics (eqs. (1)-(2)) say the motion over ground is
//! R(psi) (ur, vr) + Vc. Over a sliding window this compares the ground
//! velocity measured from positions with that prediction (the current
//! estimate Vc_hat in place of Vc) and names the likely cause of a
//! persistent mismatch. Pure: stamps in, a finding out.

use std::collections::VecDeque;
use std::fmt;

use adaptive_los_core::frames::unit_ned;
use adaptive_los_core::{PointNed, VectorNed};

/// Length of the comparison window, s: the ground velocity is the mean
/// over it, so 0.5 m of position noise costs only 0.02 m/s.
pub const WINDOW_S: f64 = 30.0;
/// Spacing of the kept samples, s (a window holds about 150).
const SAMPLE_EVERY_S: f64 = 0.2;
/// The fed velocity alone matches the ground track to within this (or
/// 20 % of the current estimate, if more), m/s... With a true feed the
/// mismatch is the true current, which the estimate approaches: only an
/// estimate overshooting five-fold could trip it, and none does.
const OVER_GROUND_MATCH_M_S: f64 = 0.1;
/// ...while the current estimate is at least this, m/s.
const OVER_GROUND_MIN_CURRENT_M_S: f64 = 0.15;
/// For this long, s, before it is reported.
pub const OVER_GROUND_PERSIST_S: f64 = 30.0;
/// Prediction and ground track differ by more than this (or 10 % of the
/// ground speed, if more), m/s...
const MISMATCH_M_S: f64 = 0.25;
/// ...for this long, s: longer than the observers take to learn a current
/// from nothing (a start, a reset), so only a persistent fault reports.
pub const MISMATCH_PERSIST_S: f64 = 120.0;
/// A sway speed below this cannot tell FLU from FRD, m/s.
const MIRROR_MIN_SWAY_M_S: f64 = 0.1;

/// What the check concluded.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WaterFinding {
    /// The fed velocity alone explains the motion over ground while the
    /// law believes in a current: an over-ground velocity (Odometry's
    /// twist, GNSS velocity, DVL bottom track) fed as relative velocity.
    OverGround {
        /// |v_ground - R(psi) v_r|, m/s.
        residual_m_s: f64,
        /// |Vc_hat|, m/s.
        current_m_s: f64,
    },
    /// The ground track fits sway of the opposite sign: an FLU twist under
    /// an FRD frame name, or the reverse.
    MirroredSway {
        /// |v_ground - prediction|, m/s.
        residual_m_s: f64,
        /// The same with vr negated, m/s.
        mirrored_m_s: f64,
    },
    /// Prediction and ground track disagree for long.
    Mismatch {
        /// |v_ground - prediction|, m/s.
        residual_m_s: f64,
        /// Since how long, s.
        for_s: f64,
    },
}

impl fmt::Display for WaterFinding {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            WaterFinding::OverGround { residual_m_s, current_m_s } => write!(
                f,
                "relative velocity alone explains the motion over ground (to {residual_m_s:.2} m/s) while the current estimate is {current_m_s:.2} m/s: it looks like a velocity over ground (Odometry twist, GNSS or DVL bottom-track velocity); feed the velocity through the water, or the current estimate is meaningless"
            ),
            WaterFinding::MirroredSway { residual_m_s, mirrored_m_s } => write!(
                f,
                "the motion over ground fits the relative sway with the opposite sign ({mirrored_m_s:.2} m/s against {residual_m_s:.2} m/s): an FLU twist under an FRD frame name (ending in _frd), or the reverse?"
            ),
            WaterFinding::Mismatch { residual_m_s, for_s } => write!(
                f,
                "relative velocity plus the current estimate miss the motion over ground by {residual_m_s:.2} m/s for {for_s:.0} s: a velocity over ground fed as relative velocity, a wrong body frame, or a stuck speed log?"
            ),
        }
    }
}

/// One kept sample: stamp, position and the integrals of the predicted
/// velocities up to it.
#[derive(Debug, Clone, Copy)]
struct Sample {
    stamp_s: f64,
    position_ned: PointNed,
    /// Integral of R(psi) (ur, vr) + Vc_hat, m.
    predicted_m: VectorNed,
    /// Integral of R(psi) (ur, vr) alone, m.
    water_m: VectorNed,
    /// Integral of R(psi) (ur, -vr) + Vc_hat, m.
    mirrored_m: VectorNed,
    /// Integral of |vr|, m.
    sway_m: f64,
}

impl Sample {
    fn is_finite(&self) -> bool {
        self.stamp_s.is_finite()
            && self.position_ned.iter().all(|x| x.is_finite())
            && self.predicted_m.iter().all(|x| x.is_finite())
            && self.water_m.iter().all(|x| x.is_finite())
            && self.mirrored_m.iter().all(|x| x.is_finite())
            && self.sway_m.is_finite()
    }
}

/// The rates of one guidance step.
#[derive(Debug, Clone, Copy)]
struct Rates {
    predicted: VectorNed,
    water: VectorNed,
    mirrored: VectorNed,
    sway: f64,
}

/// The numbers of the latest full window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindowStats {
    /// Ground speed from positions, m/s.
    pub ground_speed_m_s: f64,
    /// |v_ground - (R(psi) v_r + Vc_hat)|, m/s.
    pub residual_m_s: f64,
    /// |v_ground - R(psi) v_r|, m/s.
    pub water_only_m_s: f64,
}

/// The sliding-window check (see the module doc).
#[derive(Debug, Clone, Default)]
pub struct WaterCheck {
    samples: VecDeque<Sample>,
    /// The latest step: its sample (integrals up to it) and rates.
    last: Option<(Sample, Rates)>,
    over_ground_since_s: Option<f64>,
    mismatch_since_s: Option<f64>,
    stats: Option<WindowStats>,
    finding: Option<WaterFinding>,
}

impl WaterCheck {
    /// Forget everything (a restart, a gap, a lifecycle pause).
    pub fn reset(&mut self) {
        *self = WaterCheck::default();
    }

    /// The current finding, if any.
    pub fn finding(&self) -> Option<WaterFinding> {
        self.finding
    }

    /// The latest full window.
    pub fn stats(&self) -> Option<WindowStats> {
        self.stats
    }

    /// One guidance step: the stepped position and stamp, the heading and
    /// relative velocity it used, and the current estimate it produced.
    pub fn on_step(
        &mut self,
        stamp_s: f64,
        position_ned: PointNed,
        heading_rad: f64,
        (ur_m_s, vr_m_s): (f64, f64),
        current_ned_m_s: VectorNed,
    ) {
        let forward = unit_ned(heading_rad);
        let starboard = VectorNed::new(-forward.y, forward.x);
        let water = ur_m_s * forward + vr_m_s * starboard;
        let rates = Rates {
            predicted: water + current_ned_m_s,
            water,
            mirrored: ur_m_s * forward - vr_m_s * starboard + current_ned_m_s,
            sway: vr_m_s.abs(),
        };
        let sample = match self.last {
            None => Sample {
                stamp_s,
                position_ned,
                predicted_m: VectorNed::zeros(),
                water_m: VectorNed::zeros(),
                mirrored_m: VectorNed::zeros(),
                sway_m: 0.0,
            },
            Some((prev, r)) => {
                let dt = stamp_s - prev.stamp_s;
                // Trapezoid: the mean of the two steps' rates.
                let mid = |a: VectorNed, b: VectorNed| 0.5 * dt * (a + b);
                Sample {
                    stamp_s,
                    position_ned,
                    predicted_m: prev.predicted_m + mid(r.predicted, rates.predicted),
                    water_m: prev.water_m + mid(r.water, rates.water),
                    mirrored_m: prev.mirrored_m + mid(r.mirrored, rates.mirrored),
                    sway_m: prev.sway_m + 0.5 * dt * (r.sway + rates.sway),
                }
            }
        };
        // Integrals of huge (accepted) inputs can overflow: such a window
        // proves nothing, so it is forgotten rather than reported as inf.
        if !sample.is_finite() {
            self.reset();
            return;
        }
        self.last = Some((sample, rates));
        if self
            .samples
            .back()
            .is_some_and(|b| stamp_s - b.stamp_s < SAMPLE_EVERY_S)
        {
            return;
        }
        self.samples.push_back(sample);
        while self
            .samples
            .get(1)
            .is_some_and(|s| stamp_s - s.stamp_s >= WINDOW_S)
        {
            self.samples.pop_front();
        }
        let Some(first) = self.samples.front().copied() else {
            return;
        };
        let span_s = stamp_s - first.stamp_s;
        if span_s < WINDOW_S {
            return;
        }
        self.judge(&first, &sample, span_s, current_ned_m_s.norm());
    }

    fn judge(&mut self, a: &Sample, b: &Sample, span_s: f64, current_m_s: f64) {
        let ground = (b.position_ned - a.position_ned) / span_s;
        let mean = |x: VectorNed, y: VectorNed| (y - x) / span_s;
        let residual_m_s = (ground - mean(a.predicted_m, b.predicted_m)).norm();
        let water_only_m_s = (ground - mean(a.water_m, b.water_m)).norm();
        let mirrored_m_s = (ground - mean(a.mirrored_m, b.mirrored_m)).norm();
        let sway_m_s = (b.sway_m - a.sway_m) / span_s;
        if ![
            ground.norm(),
            residual_m_s,
            water_only_m_s,
            mirrored_m_s,
            sway_m_s,
        ]
        .iter()
        .all(|x| x.is_finite())
        {
            self.reset();
            return;
        }
        let now = b.stamp_s;
        self.stats = Some(WindowStats {
            ground_speed_m_s: ground.norm(),
            residual_m_s,
            water_only_m_s,
        });

        let over_ground = current_m_s >= OVER_GROUND_MIN_CURRENT_M_S
            && water_only_m_s < OVER_GROUND_MATCH_M_S.max(0.2 * current_m_s);
        let mismatch = residual_m_s > MISMATCH_M_S.max(0.1 * ground.norm());
        let since = |slot: &mut Option<f64>, on: bool| {
            if !on {
                *slot = None;
            } else if slot.is_none() {
                *slot = Some(now);
            }
            slot.map_or(0.0, |t| now - t)
        };
        let over_ground_s = since(&mut self.over_ground_since_s, over_ground);
        let mismatch_s = since(&mut self.mismatch_since_s, mismatch);
        self.finding = if over_ground_s >= OVER_GROUND_PERSIST_S {
            Some(WaterFinding::OverGround {
                residual_m_s: water_only_m_s,
                current_m_s,
            })
        } else if mismatch_s >= MISMATCH_PERSIST_S {
            if sway_m_s >= MIRROR_MIN_SWAY_M_S && mirrored_m_s < 0.5 * residual_m_s {
                Some(WaterFinding::MirroredSway {
                    residual_m_s,
                    mirrored_m_s,
                })
            } else {
                Some(WaterFinding::Mismatch {
                    residual_m_s,
                    for_s: mismatch_s,
                })
            }
        } else {
            None
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A vessel heading 30 deg at 2 m/s through the water in a current of
    /// 0.8 m/s toward East; positions every 0.05 s for `seconds`.
    fn run(
        check: &mut WaterCheck,
        seconds: f64,
        fed: impl Fn(VectorNed, VectorNed) -> (f64, f64),
        vr_m_s: f64,
        current_hat: VectorNed,
    ) {
        let heading = 30f64.to_radians();
        let current = VectorNed::new(0.0, 0.8);
        let forward = unit_ned(heading);
        let starboard = VectorNed::new(-forward.y, forward.x);
        let water = 2.0 * forward + vr_m_s * starboard;
        let n = (seconds / 0.05) as u32;
        for k in 0..=n {
            let t = f64::from(k) * 0.05;
            let p = PointNed::origin() + t * (water + current);
            check.on_step(t, p, heading, fed(water, water + current), current_hat);
        }
    }

    fn body(v: VectorNed) -> (f64, f64) {
        let f = unit_ned(30f64.to_radians());
        (v.dot(&f), v.dot(&VectorNed::new(-f.y, f.x)))
    }

    #[test]
    fn overflowing_positions_forget_the_window_instead_of_reporting_inf() {
        let mut c = WaterCheck::default();
        run(&mut c, 60.0, |w, _| body(w), 0.3, VectorNed::new(0.0, 0.8));
        assert!(c.stats().is_some());
        // Positions of opposite sign near f64::MAX: their difference is inf.
        for (k, x) in [f64::MAX, -f64::MAX, f64::MAX].into_iter().enumerate() {
            let t = 61.0 + 31.0 * k as f64;
            c.on_step(
                t,
                PointNed::new(x, 0.0),
                0.0,
                (1e300, 1e300),
                VectorNed::zeros(),
            );
            assert!(c.stats().is_none_or(|s| s.residual_m_s.is_finite()));
        }
        assert_eq!(c.finding(), None);
    }

    #[test]
    fn a_true_feed_with_a_learned_current_is_quiet() {
        let mut c = WaterCheck::default();
        run(&mut c, 300.0, |w, _| body(w), 0.3, VectorNed::new(0.0, 0.8));
        assert_eq!(c.finding(), None);
        assert!(c.stats().unwrap().residual_m_s < 1e-9);
    }

    #[test]
    fn an_over_ground_feed_is_named_after_30_s_of_a_full_window() {
        let mut c = WaterCheck::default();
        // The law learned some current although the feed leaves none.
        run(&mut c, 65.0, |_, g| body(g), 0.0, VectorNed::new(-0.3, 0.4));
        assert!(
            matches!(c.finding(), Some(WaterFinding::OverGround { current_m_s, .. }) if (current_m_s - 0.5).abs() < 1e-9),
            "{:?}",
            c.finding()
        );
        let mut short = WaterCheck::default();
        run(
            &mut short,
            25.0,
            |_, g| body(g),
            0.0,
            VectorNed::new(-0.3, 0.4),
        );
        assert_eq!(short.finding(), None);
    }

    #[test]
    fn a_mirrored_sway_is_named() {
        let mut c = WaterCheck::default();
        run(
            &mut c,
            200.0,
            |w, _| {
                let (u, v) = body(w);
                (u, -v)
            },
            0.6,
            VectorNed::new(0.0, 0.8),
        );
        assert!(
            matches!(c.finding(), Some(WaterFinding::MirroredSway { .. })),
            "{:?}",
            c.finding()
        );
    }

    #[test]
    fn an_unlearned_current_is_a_mismatch_after_120_s_of_full_windows() {
        let mut c = WaterCheck::default();
        run(&mut c, 155.0, |w, _| body(w), 0.0, VectorNed::new(0.0, 0.0));
        // The fed velocity misses the 0.8 m/s current, and the law
        // believes in none: not "over ground", a mismatch.
        assert!(
            matches!(c.finding(), Some(WaterFinding::Mismatch { residual_m_s, .. }) if (residual_m_s - 0.8).abs() < 1e-6),
            "{:?}",
            c.finding()
        );
        let mut early = WaterCheck::default();
        run(&mut early, 145.0, |w, _| body(w), 0.0, VectorNed::zeros());
        assert_eq!(early.finding(), None);
    }
}
