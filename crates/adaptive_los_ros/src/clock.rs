//! Node clock: wall time, or simulation time from `/clock`.
//!
//! `ros2-client`'s built-in sim time subscribes to `/clock` with type
//! `builtin_interfaces/Time`, but real ROS publishes `rosgraph_msgs/Clock`
//! there, so the two never match. We therefore run our own `/clock`
//! subscription of type [`Clock`] (see [`run_clock_feed`]) and keep the
//! latest time in a [`SimClock`].
//!
//! [`SimClock`] is the plain, synchronous state ("latest sim time", "has the
//! clock started"); [`NodeClock`] is a cheap, cloneable, thread-safe handle
//! around it that also knows whether the node uses sim time.

use std::sync::{
    atomic::{AtomicBool, Ordering},
    Arc, Mutex, MutexGuard,
};

use futures::StreamExt;

use super::msg::{Clock, Time};

/// What happened on one [`SimClock::update`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ClockUpdate {
    /// The first (non-zero) time: the clock has started.
    Started,
    /// Time moved forward or stayed.
    Forward,
    /// Time went backwards (e.g. a bag restarted); the new time is used.
    Backward,
    /// Zero time, which ROS uses for "not started"; ignored before the
    /// start, treated as a backward jump after it.
    Zero,
}

/// Latest simulation time seen on `/clock`.
///
/// As in `rclcpp`, the clock has *started* once a non-zero time arrived;
/// before that [`SimClock::now`] is `None`.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct SimClock {
    latest: Option<Time>,
    updates: u64,
    backward_jumps: u64,
}

impl SimClock {
    /// A clock that has not started.
    pub fn new() -> SimClock {
        SimClock::default()
    }

    /// Record a time received on `/clock`.
    pub fn update(&mut self, t: Time) -> ClockUpdate {
        self.updates += 1;
        let zero = t.to_nanos() == 0;
        match self.latest {
            None if zero => ClockUpdate::Zero,
            None => {
                self.latest = Some(t);
                ClockUpdate::Started
            }
            Some(prev) => {
                self.latest = Some(t);
                if t < prev {
                    self.backward_jumps += 1;
                    if zero {
                        ClockUpdate::Zero
                    } else {
                        ClockUpdate::Backward
                    }
                } else {
                    ClockUpdate::Forward
                }
            }
        }
    }

    /// The latest time, once started.
    pub fn now(&self) -> Option<Time> {
        self.latest
    }

    /// Has a non-zero time been received?
    pub fn started(&self) -> bool {
        self.latest.is_some()
    }

    /// Number of updates received (including ignored zero ones).
    pub fn updates(&self) -> u64 {
        self.updates
    }

    /// Number of times the clock went backwards.
    pub fn backward_jumps(&self) -> u64 {
        self.backward_jumps
    }
}

/// Which time source a node uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ClockMode {
    /// System (wall) time.
    Wall,
    /// Simulation time from `/clock`.
    Sim,
}

/// A shared node clock handle. Clones share state.
#[derive(Debug, Clone)]
pub struct NodeClock {
    use_sim_time: Arc<AtomicBool>,
    sim: Arc<Mutex<SimClock>>,
    started: Arc<tokio::sync::Notify>,
}

impl NodeClock {
    /// A clock in the given mode (`use_sim_time`).
    pub fn new(use_sim_time: bool) -> NodeClock {
        NodeClock {
            use_sim_time: Arc::new(AtomicBool::new(use_sim_time)),
            sim: Arc::new(Mutex::new(SimClock::new())),
            started: Arc::new(tokio::sync::Notify::new()),
        }
    }

    /// A wall clock.
    pub fn wall() -> NodeClock {
        NodeClock::new(false)
    }

    /// A sim-time clock.
    pub fn sim() -> NodeClock {
        NodeClock::new(true)
    }

    fn state(&self) -> MutexGuard<'_, SimClock> {
        // The state is plain data, always consistent: ignore poisoning.
        self.sim.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Current mode.
    pub fn mode(&self) -> ClockMode {
        if self.use_sim_time.load(Ordering::SeqCst) {
            ClockMode::Sim
        } else {
            ClockMode::Wall
        }
    }

    /// Switch between sim and wall time (the `use_sim_time` parameter).
    pub fn set_use_sim_time(&self, use_sim_time: bool) {
        self.use_sim_time.store(use_sim_time, Ordering::SeqCst);
    }

    /// The current time: wall time, or the latest `/clock` time (`None`
    /// until the sim clock has started).
    pub fn now(&self) -> Option<Time> {
        match self.mode() {
            ClockMode::Wall => Some(Time::now()),
            ClockMode::Sim => self.state().now(),
        }
    }

    /// `/clock` messages taken so far (a count that stops rising means the
    /// sim clock stopped).
    pub fn sim_updates(&self) -> u64 {
        self.state().updates()
    }

    /// [`NodeClock::now`] in seconds since the epoch.
    pub fn now_secs(&self) -> Option<f64> {
        self.now().map(|t| super::msg::time_to_secs(&t))
    }

    /// [`NodeClock::now`], or zero time before the sim clock started (what
    /// `rclcpp` returns).
    pub fn now_or_zero(&self) -> Time {
        self.now().unwrap_or(Time::ZERO)
    }

    /// Wall clocks are always started; sim clocks once `/clock` ticked.
    pub fn has_started(&self) -> bool {
        match self.mode() {
            ClockMode::Wall => true,
            ClockMode::Sim => self.state().started(),
        }
    }

    /// A copy of the sim-time state.
    pub fn sim_state(&self) -> SimClock {
        self.state().clone()
    }

    /// Record a `/clock` time (done by [`run_clock_feed`]).
    pub fn feed(&self, t: Time) -> ClockUpdate {
        let update = self.state().update(t);
        if self.state().started() {
            self.started.notify_waiters();
        }
        update
    }

    /// Wait until [`NodeClock::has_started`].
    pub async fn wait_started(&self) {
        loop {
            let notified = self.started.notified();
            if self.has_started() {
                return;
            }
            // Mode switches do not notify; poll now and then as well (a
            // timeout is the poll, not a failure).
            let _ = tokio::time::timeout(std::time::Duration::from_millis(200), notified).await;
        }
    }
}

/// Feed `clock` from a `/clock` subscription until the stream ends.
pub async fn run_clock_feed(
    subscription: super::middleware::Subscription<Clock>,
    clock: NodeClock,
) {
    let stream = subscription.async_stream();
    futures::pin_mut!(stream);
    while let Some(item) = stream.next().await {
        match item {
            Ok((msg, _info)) => {
                if clock.feed(msg.clock) == ClockUpdate::Backward {
                    log::warn!("/clock jumped backwards to {:?}", msg.clock);
                }
            }
            Err(e) => log::warn!("/clock receive error: {e:?}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sim_clock_starts_on_first_nonzero_time() {
        let mut c = SimClock::new();
        assert!(!c.started());
        assert_eq!(c.now(), None);
        assert_eq!(c.update(Time::ZERO), ClockUpdate::Zero);
        assert!(!c.started());
        assert_eq!(c.update(Time::new(10, 0)), ClockUpdate::Started);
        assert!(c.started());
        assert_eq!(c.now(), Some(Time::new(10, 0)));
        assert_eq!(c.update(Time::new(10, 5)), ClockUpdate::Forward);
        assert_eq!(c.update(Time::new(10, 5)), ClockUpdate::Forward);
        assert_eq!(c.update(Time::new(3, 0)), ClockUpdate::Backward);
        assert_eq!(c.now(), Some(Time::new(3, 0)));
        assert_eq!(c.backward_jumps(), 1);
        assert_eq!(c.update(Time::ZERO), ClockUpdate::Zero);
        assert!(c.started());
        assert_eq!(c.updates(), 6);
    }

    #[test]
    fn node_clock_modes() {
        let c = NodeClock::sim();
        assert_eq!(c.mode(), ClockMode::Sim);
        assert!(!c.has_started());
        assert_eq!(c.now(), None);
        assert_eq!(c.now_or_zero(), Time::ZERO);
        let shared = c.clone();
        shared.feed(Time::new(42, 0));
        assert!(c.has_started());
        assert_eq!(c.now(), Some(Time::new(42, 0)));
        assert_eq!(c.now_secs(), Some(42.0));

        c.set_use_sim_time(false);
        assert_eq!(shared.mode(), ClockMode::Wall);
        let wall = c.now().unwrap();
        assert!(wall.to_nanos() > 1_600_000_000 * 1_000_000_000);
        assert!(NodeClock::wall().has_started());
    }

    #[tokio::test]
    async fn wait_started_wakes_up() {
        let c = NodeClock::sim();
        let feeder = c.clone();
        let task = tokio::spawn(async move {
            tokio::time::sleep(std::time::Duration::from_millis(20)).await;
            feeder.feed(Time::new(1, 0));
        });
        tokio::time::timeout(std::time::Duration::from_secs(5), c.wait_started())
            .await
            .unwrap();
        task.await.unwrap();
    }
}
