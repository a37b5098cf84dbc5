//! The guidance node's `/rosout` lines about its inputs: dropped messages
//! and the node's events, rate limited.

use adaptive_los_core::EstimateStatus;
use adaptive_los_ros::LogLevel;

use adaptive_los_logic::guidance::{DropReason, Input, NoStep, NodeEvent};
use adaptive_los_logic::rate_limit::{RateLimiter, Verdict};
use adaptive_los_logic::Level;
use adaptive_los_ros::RosNode;

/// What a `/rosout` line of the guidance node is about, for rate limiting.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum LogKey {
    Dropped(Input, DropReason),
    ReceiveError(Input),
    Event(u8),
}

fn event_key(e: &NodeEvent) -> LogKey {
    LogKey::Event(match e {
        NodeEvent::SourceRestarted { .. } => 0,
        NodeEvent::ResumedAfterGap { .. } => 1,
        NodeEvent::Internal(_) => 2,
        NodeEvent::Resumed { .. } => 3,
        NodeEvent::SeveralSources { .. } => 4,
        NodeEvent::ParticleFasterThanHull { .. } => 5,
        NodeEvent::HullSlow { .. } => 6,
        NodeEvent::RouteComplete => 7,
        NodeEvent::Estimate { .. } => 8,
    })
}

pub(super) fn ros_level(level: Level) -> LogLevel {
    match level {
        Level::Ok => LogLevel::Info,
        Level::Warn | Level::Stale => LogLevel::Warn,
        Level::Error => LogLevel::Error,
    }
}

/// Logs what one input message did: a rate-limited warning for a dropped
/// message, and the node's own events (restart, gap, internal error).
pub(super) fn log_input<T>(
    node: &RosNode,
    limiter: &mut RateLimiter<LogKey>,
    wall_s: f64,
    result: &Result<T, NoStep>,
    events: Vec<NodeEvent>,
) {
    if let Err(NoStep::Rejected(d)) = result {
        let v = limiter.check(LogKey::Dropped(d.input, d.reason), wall_s);
        if v != Verdict::Suppress {
            node.log(LogLevel::Warn, &format!("{d}{}", v.suffix()));
        }
    }
    for e in events {
        let level = match e {
            NodeEvent::Internal(_) => LogLevel::Error,
            NodeEvent::Resumed { .. } | NodeEvent::RouteComplete => LogLevel::Info,
            NodeEvent::Estimate {
                status: EstimateStatus::Converged,
                ..
            } => LogLevel::Info,
            _ => LogLevel::Warn,
        };
        let v = limiter.check(event_key(&e), wall_s);
        if v != Verdict::Suppress {
            node.log(level, &format!("{e}{}", v.suffix()));
        }
    }
}
