//! The node's mission: waiting for a path, tracking it, or done with it
//! (`end_of_path: stop`), and what a step changed that a human should
//! hear (the hull found slow, the route complete, the estimate's status).

use adaptive_los_core::{AnyOutput, EstimateStatus};

use super::config::{GuidanceConfig, WAYPOINTS, WAYPOINTS_GEO};
use super::events::NodeEvent;
use super::GuidanceLogic;
use adaptive_los_params::{ParamError, ParamValue};

/// Where the node is in its managed lifecycle (rcl's primary states; the
/// shell runs the state machine and calls the transitions). Only an active
/// node publishes references; every state keeps checking, counting and
/// ageing the inputs, so diagnostics stay true and activation can steer at
/// once.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Activation {
    /// No law state: cleaned up, or never configured.
    Unconfigured,
    /// Configured, not steering: the law keeps what it learned.
    Inactive,
    /// Steering: one law step per position message.
    Active,
}

impl Activation {
    /// rcl's label of the state.
    pub fn label(self) -> &'static str {
        match self {
            Activation::Unconfigured => "unconfigured",
            Activation::Inactive => "inactive",
            Activation::Active => "active",
        }
    }
}

/// Where the node is in its mission.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mission {
    /// No path given yet (`waypoints` and `waypoints_geo` empty, no
    /// `guidance/path`): no references.
    Waiting,
    /// Steering along the path.
    Tracking,
    /// `end_of_path: stop` and the vessel has passed the last waypoint:
    /// surge reference 0, the estimate held.
    Complete,
}

impl Mission {
    /// The state as diagnostics and `path_status` spell it.
    pub fn label(self) -> &'static str {
        match self {
            Mission::Waiting => "waiting_for_path",
            Mission::Tracking => "tracking",
            Mission::Complete => "route_complete",
        }
    }
}

impl GuidanceLogic {
    /// Where the mission stands.
    pub fn mission(&self) -> Mission {
        if self.law.is_none() {
            Mission::Waiting
        } else if self
            .last
            .and_then(|o| o.adaptive().copied())
            .is_some_and(|a| a.route_complete)
        {
            Mission::Complete
        } else {
            Mission::Tracking
        }
    }

    /// The parameter change a `nav_msgs/Path` (flattened to NED, with its
    /// stamp) asks for, or `None` when it is the path just taken again
    /// (the same sample through the volatile and the latched reader). A
    /// path from the topic replaces a geodetic route: `waypoints_geo` is
    /// cleared, so that `waypoints` always shows the path in force.
    ///
    /// # Errors
    /// A path of fewer than two poses: a mission is ended by setting
    /// `waypoints` to `[]`, not by an empty message (which a planner may
    /// send by mistake).
    pub fn path_change(
        &mut self,
        stamp_s: f64,
        flat_ne: Vec<f64>,
    ) -> Result<Option<Vec<(String, ParamValue)>>, ParamError> {
        if self
            .last_path
            .as_ref()
            .is_some_and(|(t, f)| *t == stamp_s && *f == flat_ne)
        {
            return Ok(None);
        }
        if flat_ne.len() < 4 {
            return Err(ParamError::Invalid(format!(
                "a path needs at least 2 waypoints, got {} (to end the mission, set waypoints to [])",
                flat_ne.len() / 2
            )));
        }
        self.last_path = Some((stamp_s, flat_ne.clone()));
        let mut change = vec![(WAYPOINTS.to_string(), ParamValue::DoubleArray(flat_ne))];
        if !self.config.waypoints_geo.is_empty() {
            change.push((
                WAYPOINTS_GEO.to_string(),
                ParamValue::DoubleArray(Vec::new()),
            ));
        }
        Ok(Some(change))
    }

    /// Events for what changed with this step: the hull found slow, the
    /// route completed, the estimate's status.
    pub(super) fn note_changes(&mut self, out: &AnyOutput) {
        let (Some(now), before) = (
            out.adaptive().copied(),
            self.last.and_then(|o| o.adaptive().copied()),
        ) else {
            return;
        };
        // Said once it has lasted two windows: a start from rest, where
        // the hull is short of u_rd while it accelerates, is not news.
        if !now.following.hull_slow {
            self.hull_slow_since_s = None;
        } else {
            let since = *self.hull_slow_since_s.get_or_insert(out.time_s);
            let lasting = out.time_s - since >= 2.0 * self.config.law.follow_window_s;
            if lasting && !self.hull_slow_said {
                self.hull_slow_said = true;
                self.event(NodeEvent::HullSlow {
                    asked_m_s: self.last.map_or(out.u_rd_m_s, |o| o.u_rd_m_s),
                    makes_m_s: self.velocity.map_or(0.0, |v| v.value.ur_m_s),
                    particle_m_s: now.particle_speed_m_s,
                });
            }
        }
        if now.route_complete && !before.is_some_and(|b| b.route_complete) {
            self.event(NodeEvent::RouteComplete);
        }
        // Converged and invalid are news; converging and held come and go
        // with every turn (the diagnostics and current/status say them).
        let was = before.map(|b| b.estimate.status);
        let news = matches!(
            now.estimate.status,
            EstimateStatus::Converged | EstimateStatus::Invalid
        );
        if was != Some(now.estimate.status) && news {
            self.event(NodeEvent::Estimate {
                status: now.estimate.status,
                uncertainty_m_s: now.estimate.uncertainty_m_s,
            });
        }
    }
}

/// The event for a particle faster than the hull's top speed, when
/// `next` makes it so (and `before` did not): said once, with both
/// numbers; the particle will wait (docs/EQUATIONS.md, 10.1).
pub(super) fn particle_faster_than_hull(
    before: Option<&GuidanceConfig>,
    next: &GuidanceConfig,
) -> Option<NodeEvent> {
    let too_fast = |c: &GuidanceConfig| {
        c.law
            .u_rd_max_m_s
            .filter(|max| c.law.virtual_speed_m_s > *max)
    };
    let max = too_fast(next)?;
    before
        .is_none_or(|b| too_fast(b).is_none())
        .then_some(NodeEvent::ParticleFasterThanHull {
            virtual_speed_m_s: next.law.virtual_speed_m_s,
            u_rd_max_m_s: max,
        })
}
