//! The guidance node's diagnostics: counters of what went wrong and the
//! report published on `/diagnostics` (level, one line, every value).

use super::inputs::{DropReason, Input, FROZEN_POSITION_MIN_SPEED_M_S};
use super::{Activation, GuidanceLogic, WaterFinding};
use crate::{Level, Report};

/// Counters that the diagnostics report "since the previous report".
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(super) struct Counters {
    pub dropped: [u64; DropReason::ALL.len()],
    /// Messages the middleware could not deliver, per [`Input`].
    pub receive_errors: [u64; Input::ALL.len()],
    pub restarts: u64,
    pub gap_resumes: u64,
    /// Times the shell rebuilt a DDS side that had died.
    pub dds_rebuilds: u64,
    /// Steps that used an input (per [`Input`]) with an unset header stamp,
    /// and with one more than `input_timeout_s` from the position's.
    pub stamps_unset: [u64; Input::ALL.len()],
    pub stamps_skewed: [u64; Input::ALL.len()],
    pub internal: u64,
}

impl Counters {
    fn dropped_total(&self) -> u64 {
        self.dropped.iter().sum()
    }

    fn receive_errors_total(&self) -> u64 {
        self.receive_errors.iter().sum()
    }
}

impl GuidanceLogic {
    /// Diagnostics at `now_s`: level, message and every internal state.
    /// "Since the previous report" counts restart at every call.
    pub fn report(&mut self, now_s: f64) -> Report {
        let timeout = self.config.input_timeout_s;
        let age = |at: Option<f64>| at.map(|t| now_s - t);
        let ages = [
            (Input::Position, age(self.position.map(|r| r.at_s))),
            (Input::Heading, age(self.heading.map(|r| r.at_s))),
            (Input::RelativeVelocity, age(self.velocity.map(|r| r.at_s))),
        ];
        let (last_steps, last_t) = self.steps_at_last_report;
        let rate_hz = if now_s > last_t {
            (self.steps - last_steps) as f64 / (now_s - last_t)
        } else {
            0.0
        };
        self.steps_at_last_report = (self.steps, now_s);
        let c = self.counters;
        let since = std::mem::replace(&mut self.counters_at_last_report, c);
        let dropped_since = c.dropped_total() - since.dropped_total();

        let missing: Vec<&str> = ages
            .iter()
            .filter(|(_, a)| a.is_none())
            .map(|(n, _)| n.name())
            .collect();
        let stale: Vec<String> = ages
            .iter()
            .filter_map(|(n, a)| {
                a.filter(|a| a.abs() > timeout).map(|a| {
                    if a > 0.0 {
                        format!("{n} ({a:.1} s old)")
                    } else {
                        format!(
                            "{n} (received before the node clock jumped back {:.1} s)",
                            -a
                        )
                    }
                })
            })
            .collect();
        let converged = self.last.is_some_and(|o| {
            let e = o.errors;
            let small = |x: f64, limit: f64| x.abs() < limit;
            small(e.ye_m, 0.5)
                && small(e.xe_m, 0.5)
                && match o.adaptive() {
                    // The observers agree with the measured errors.
                    Some(a) => {
                        small(e.ye_m - a.observer.ye_hat_m, 0.05)
                            && small(e.xe_m - a.observer.xe_hat_m, 0.05)
                    }
                    // A law without observers: on the line.
                    None => small(e.ye_m, 0.05) && small(e.xe_m, 0.05),
                }
        });
        let frozen_s = self
            .position
            .map_or(0.0, |p| p.at_s - self.position_same_since_s);
        let moving = self
            .velocity
            .is_some_and(|v| v.value.ur_m_s.hypot(v.value.vr_m_s) >= FROZEN_POSITION_MIN_SPEED_M_S);
        let theta_y_bound = self.config.law.theta_y_bound_m_s;
        let at_bound = self
            .last
            .and_then(|o| o.adaptive().copied())
            .is_some_and(|a| a.observer.theta_y_hat_m_s.abs() >= theta_y_bound * (1.0 - 1e-9));

        // Every problem with its level; the report takes the worst level and
        // lists them all.
        let mut problems: Vec<(Level, String)> = Vec::new();
        if self.activation != Activation::Active {
            // Commanded, not a fault: the level is set by the other problems.
            problems.push((
                Level::Ok,
                format!(
                    "{}: publishing no references (lifecycle)",
                    self.activation.label()
                ),
            ));
        }
        let no_path = self.law.is_none();
        if no_path {
            problems.push((
                Level::Warn,
                "waiting for a path (nav_msgs/Path on guidance/path, or waypoints): no references"
                    .to_string(),
            ));
        }
        if !missing.is_empty() {
            problems.push((Level::Stale, format!("waiting for {}", missing.join(", "))));
        }
        if !stale.is_empty() {
            problems.push((
                Level::Stale,
                format!("no references: stale {}", stale.join(", ")),
            ));
        }
        match self.clock_stalled {
            Some(None) => problems.push((
                Level::Stale,
                "no references: use_sim_time is on and no /clock has arrived".to_string(),
            )),
            Some(Some(for_s)) => {
                let wall_now = self.clock_seen.2;
                let wall_stale: Vec<String> = [
                    (Input::Position, self.position.map(|r| r.wall_s)),
                    (Input::Heading, self.heading.map(|r| r.wall_s)),
                    (Input::RelativeVelocity, self.velocity.map(|r| r.wall_s)),
                ]
                .iter()
                .filter_map(|(n, w)| {
                    w.map(|w| wall_now - w)
                        .filter(|a| *a > timeout)
                        .map(|a| format!("{n} ({a:.1} s old on the wall clock)"))
                })
                .collect();
                problems.push(if wall_stale.is_empty() {
                    (
                        Level::Warn,
                        format!("use_sim_time is on and /clock has not advanced for {for_s:.1} s (wall time): a paused simulation? inputs are aged on the wall clock meanwhile"),
                    )
                } else {
                    (
                        Level::Stale,
                        format!(
                            "no references: use_sim_time is on, /clock has not advanced for {for_s:.1} s (wall time) and inputs stopped: {}",
                            wall_stale.join(", ")
                        ),
                    )
                });
            }
            None => {}
        }
        let window = self.config.input_timeout_s;
        for input in Input::ALL {
            let n = self.sources.active(input, now_s, window);
            if n > 1 {
                problems.push((
                    Level::Warn,
                    format!("{n} publishers on {input} in the last {window} s: two sources?"),
                ));
            }
        }
        if c.internal > since.internal {
            problems.push((
                Level::Error,
                format!(
                    "{} non-finite law outputs withheld, guidance reset",
                    c.internal - since.internal
                ),
            ));
        }
        if dropped_since > 0 {
            let per: Vec<String> = DropReason::ALL
                .iter()
                .filter_map(|r| {
                    let n = c.dropped[r.index()] - since.dropped[r.index()];
                    (n > 0).then(|| format!("{} {n}", r.key()))
                })
                .collect();
            let last = self
                .last_drop
                .as_ref()
                .map_or(String::new(), |d| format!("; last: {d}"));
            problems.push((
                Level::Warn,
                format!(
                    "dropped {dropped_since} input messages since the last report ({}){last}",
                    per.join(", ")
                ),
            ));
        }
        let receive_since = c.receive_errors_total() - since.receive_errors_total();
        if receive_since > 0 {
            let per: Vec<String> = Input::ALL
                .iter()
                .filter_map(|i| {
                    let n = c.receive_errors[i.index()] - since.receive_errors[i.index()];
                    (n > 0).then(|| format!("{i} {n}"))
                })
                .collect();
            problems.push((
                Level::Warn,
                format!(
                    "{receive_since} input messages could not be received since the last report ({})",
                    per.join(", ")
                ),
            ));
        }
        if c.restarts > since.restarts {
            problems.push((
                Level::Warn,
                "position stamps jumped back: source restarted, guidance restarted".to_string(),
            ));
        }
        if c.dds_rebuilds > since.dds_rebuilds {
            problems.push((
                Level::Warn,
                "the DDS side had stopped (a RustDDS thread left its loop) and was rebuilt; law state kept".to_string(),
            ));
        }
        for input in Input::BESIDE_POSITION {
            let i = input.index();
            let unset = c.stamps_unset[i] - since.stamps_unset[i];
            if unset > 0 {
                problems.push((
                    Level::Warn,
                    format!("{input} header stamps are unset (0) in {unset} steps since the last report: its age is judged on arrival only"),
                ));
            }
            let skewed = c.stamps_skewed[i] - since.stamps_skewed[i];
            if let (true, Some(lag_s)) = (skewed > 0, self.stamp_lags_s[i]) {
                problems.push((
                    Level::Warn,
                    format!(
                        "{input} stamped {:.1} s {} the position it was used with (more than input_timeout_s in {skewed} steps since the last report): a lagging or replayed source?",
                        lag_s.abs(),
                        if lag_s > 0.0 { "before" } else { "after" }
                    ),
                ));
            }
        }
        if c.gap_resumes > since.gap_resumes {
            problems.push((
                Level::Warn,
                format!(
                    "resumed after a gap longer than reset_after_s = {} s: observers re-initialised",
                    self.config.reset_after_s
                ),
            ));
        }
        if frozen_s > timeout && moving {
            problems.push((
                Level::Warn,
                format!("position unchanged for {frozen_s:.1} s while moving through the water: frozen position sensor?"),
            ));
        }
        if self.last.is_some_and(|o| o.current_exceeds_speed()) {
            problems.push((Level::Warn, "current estimate exceeds the vessel's speed through the water (|theta_y_hat| >= Ur, the assumption |theta_y| < Ur is violated): cannot hold the path".to_string()));
        }
        if at_bound {
            problems.push((
                Level::Warn,
                format!("cross-path current estimate at the projection bound theta_y_bound_m_s = {theta_y_bound} m/s: the true cross current may be stronger"),
            ));
        }
        if let Some(f) = self.water.finding() {
            problems.push((Level::Warn, format!("through-water check: {f}")));
        }
        if self.last.is_some_and(|o| o.u_rd_limited()) {
            problems.push((
                Level::Warn,
                "surge reference limited to the vessel speed range (the particle waits)"
                    .to_string(),
            ));
        }
        // Waiting for inputs (or for the first /clock) that never came yet
        // are the only problems above OK: how every start begins.
        let waiting = usize::from(!missing.is_empty())
            + usize::from(matches!(self.clock_stalled, Some(None)))
            + usize::from(no_path);
        let only_waiting =
            waiting > 0 && problems.iter().filter(|(l, _)| *l != Level::Ok).count() == waiting;
        let (level, message) = match problems.iter().map(|(l, _)| *l).max() {
            Some(level) => (
                level,
                problems
                    .into_iter()
                    .map(|(_, m)| m)
                    .collect::<Vec<_>>()
                    .join("; "),
            ),
            None if converged => (
                Level::Ok,
                "tracking; current estimate converged".to_string(),
            ),
            None => (Level::Ok, "tracking; estimating current".to_string()),
        };

        let mut values: Vec<(String, String)> = Vec::with_capacity(40);
        let mut kv = |k: &str, v: String| values.push((k.to_string(), v));
        if let Some(o) = &self.last {
            kv("psi_d_rad", format!("{:.6}", o.psi_d_rad));
            kv("u_rd_m_s", format!("{:.6}", o.u_rd_m_s));
            kv("xe_m", format!("{:.6}", o.errors.xe_m));
            kv("ye_m", format!("{:.6}", o.errors.ye_m));
            if let Some(a) = o.adaptive() {
                kv("xe_hat_m", format!("{:.6}", a.observer.xe_hat_m));
                kv("ye_hat_m", format!("{:.6}", a.observer.ye_hat_m));
                kv(
                    "theta_x_hat_m_s",
                    format!("{:.6}", a.observer.theta_x_hat_m_s),
                );
                kv(
                    "theta_y_hat_m_s",
                    format!("{:.6}", a.observer.theta_y_hat_m_s),
                );
                kv("alpha_x_m_s", format!("{:.6}", a.alpha_x_m_s));
                kv("alpha_y_m", format!("{:.6}", a.alpha_y_m));
                kv("current_speed_m_s", format!("{:.6}", a.current.speed_m_s));
                kv(
                    "current_direction_rad",
                    format!("{:.6}", a.current.direction_rad),
                );
            }
            kv("active_segment", o.segment.to_string());
            kv("gamma_p_rad", format!("{:.6}", o.gamma_p_rad));
            kv("path_time_s", format!("{:.3}", o.time_s));
            kv("u_rd_limited", o.u_rd_limited().to_string());
            kv(
                "current_exceeds_speed",
                o.current_exceeds_speed().to_string(),
            );
            kv("theta_y_at_bound", at_bound.to_string());
            if let Some(a) = o.adaptive() {
                kv("particle_speed_m_s", format!("{:.6}", a.particle_speed_m_s));
                kv("particle_lag_m", format!("{:.3}", a.particle_lag_m));
                kv("hull_slow", a.following.hull_slow.to_string());
                kv("estimate_status", a.estimate.status.name().to_string());
                kv(
                    "estimate_uncertainty_m_s",
                    format!("{:.6}", a.estimate.uncertainty_m_s),
                );
            }
        }
        kv("mission", self.mission().label().to_string());
        for (input, a) in ages {
            kv(
                &format!("{input}_age_s"),
                a.map_or("never".to_string(), |a| format!("{a:.3}")),
            );
        }
        kv("position_unchanged_s", format!("{frozen_s:.3}"));
        if let Some(w) = self.water.stats() {
            kv("ground_speed_m_s", format!("{:.3}", w.ground_speed_m_s));
            kv(
                "through_water_residual_m_s",
                format!("{:.3}", w.residual_m_s),
            );
            kv(
                "relative_velocity_vs_ground_m_s",
                format!("{:.3}", w.water_only_m_s),
            );
        }
        kv(
            "through_water_check",
            match self.water.finding() {
                None if self.water.stats().is_none() => "warming_up",
                None => "ok",
                Some(WaterFinding::OverGround { .. }) => "over_ground",
                Some(WaterFinding::MirroredSway { .. }) => "mirrored_sway",
                Some(WaterFinding::Mismatch { .. }) => "mismatch",
            }
            .to_string(),
        );
        kv("step_rate_hz", format!("{rate_hz:.1}"));
        kv("steps", self.steps.to_string());
        kv("rejected_messages", c.dropped_total().to_string());
        kv("dropped_since_last_report", dropped_since.to_string());
        for r in DropReason::ALL {
            kv(
                &format!("dropped_{}", r.key()),
                c.dropped[r.index()].to_string(),
            );
        }
        for i in Input::ALL {
            kv(
                &format!("receive_errors_{i}"),
                c.receive_errors[i.index()].to_string(),
            );
        }
        for input in Input::BESIDE_POSITION {
            let i = input.index();
            kv(
                &format!("stamps_unset_{input}"),
                c.stamps_unset[i].to_string(),
            );
            kv(
                &format!("stamps_skewed_{input}"),
                c.stamps_skewed[i].to_string(),
            );
            kv(
                &format!("stamp_lag_{input}_s"),
                self.stamp_lags_s[i].map_or("-".to_string(), |l| format!("{l:.3}")),
            );
        }
        kv("source_restarts", c.restarts.to_string());
        kv("gap_resumes", c.gap_resumes.to_string());
        for input in Input::ALL {
            kv(
                &format!("publishers_{input}"),
                self.sources.active(input, now_s, window).to_string(),
            );
            kv(
                &format!("lost_in_transport_{input}"),
                self.sources.lost(input).to_string(),
            );
        }
        kv(
            "clock",
            match self.clock_stalled {
                None => "ok".to_string(),
                Some(None) => "no /clock".to_string(),
                Some(Some(s)) => format!("stalled {s:.1} s"),
            },
        );
        kv("dds_rebuilds", c.dds_rebuilds.to_string());
        kv("internal_errors", c.internal.to_string());
        kv("converged", converged.to_string());
        kv("law", self.config.law_kind.to_string());
        kv("lifecycle_state", self.activation.label().to_string());
        Report {
            level,
            message,
            values,
            only_waiting,
        }
    }
}
