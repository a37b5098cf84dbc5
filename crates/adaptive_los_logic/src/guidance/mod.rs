//! Guidance node logic: parameters ([`config`]), inputs with their checks
//! and ages ([`inputs`]), one law step per position message, what happened
//! ([`events`]) and the diagnostics report ([`diagnostics`]). No DDS, no
//! clock reads: times come in as arguments (seconds on the node's clock),
//! so tests drive it directly. Messages are converted to these inputs by
//! the shell.

pub mod admission;
pub mod config;
pub mod diagnostics;
pub mod estimate;
pub mod events;
pub mod inputs;
mod mission;
pub mod nav;
pub mod sources;
mod step;
mod water_check;

pub use config::{GuidanceConfig, PoseInput, AUTOSTART, LAW, WAYPOINTS, WAYPOINTS_GEO};
pub use events::{NoStep, NodeEvent};
pub use inputs::{DropReason, Dropped, Input, RelativeVelocity, FROZEN_POSITION_MIN_SPEED_M_S};
pub use mission::{Activation, Mission};
pub use nav::GeoFix;
pub use step::output_is_finite;
pub use water_check::{WaterCheck, WaterFinding};

use adaptive_los_core::{AnyLaw, AnyOutput, GuidanceLaw, LawKind, PointNed, WaypointPath};

use crate::NodeLogic;
use adaptive_los_params::{ParamError, ParamTable, ParamValue};
use admission::{ClockRate, LateCheck, QueueCheck, SurgeGlitch, SurgeVerdict};
use diagnostics::Counters;
use inputs::{Received, Stamped, SuspectRun};
use mission::particle_faster_than_hull;
use sources::SourceWatch;

/// Most events kept between two [`GuidanceLogic::take_events`] calls.
const MAX_EVENTS: usize = 16;

/// The guidance node's state between messages.
#[derive(Debug, Clone)]
pub struct GuidanceLogic {
    config: GuidanceConfig,
    /// The law on the path in force; `None` while there is no path.
    law: Option<AnyLaw>,
    /// The latest `guidance/path` sample taken (stamp, NED waypoints).
    last_path: Option<(f64, Vec<f64>)>,
    heading: Option<Received<f64>>,
    velocity: Option<Received<RelativeVelocity>>,
    /// Latest position that passed every check (arrival time for staleness).
    position: Option<Received<PointNed>>,
    /// Arrival time of the first of the identical positions ending with
    /// `position` (frozen-sensor check).
    position_same_since_s: f64,
    /// Latest position that produced a step: dt and the stamp checks are
    /// relative to it.
    last_step: Option<Stamped>,
    /// Positions held since `last_step` because their stamps jumped far
    /// back or ahead, until enough agree.
    suspect: Option<SuspectRun>,
    activation: Activation,
    /// The law has state from a step since it was built or reset.
    law_started: bool,
    /// The next step is the first after an activation.
    resume: bool,
    last: Option<AnyOutput>,
    last_drop: Option<Dropped>,
    events: Vec<NodeEvent>,
    steps: u64,
    counters: Counters,
    counters_at_last_report: Counters,
    steps_at_last_report: (u64, f64),
    /// Is the relative velocity really through the water?
    water: WaterCheck,
    /// Writers and transport losses of each input.
    sources: SourceWatch,
    /// With `use_sim_time`: wall seconds since `/clock` last advanced
    /// (`Some(None)`: never received); `None`: wall time, or `/clock` fine.
    clock_stalled: Option<Option<f64>>,
    /// `/clock` updates seen, the wall time the count last changed, and
    /// the latest wall time the shell gave.
    clock_seen: (u64, f64, f64),
    /// Header stamps of the heading and velocity in use, where their
    /// messages have one; and how far each was from the position stamp at
    /// the last step (s, > 0: older). Per [`Input`].
    input_stamps: [Option<f64>; Input::ALL.len()],
    stamp_lags_s: [Option<f64>; Input::ALL.len()],
    /// Positions answered long after their stamp.
    late: LateCheck,
    /// Positions that waited in a queue, and the node clock's rate.
    queue: QueueCheck,
    clock_rate: ClockRate,
    /// Lone surge glitches.
    surge: SurgeGlitch,
    /// With sim time, after the node did not run for a while: the
    /// `/clock` count then and how long it did not run, until `/clock`
    /// advances.
    clock_behind: Option<(u64, f64)>,
    /// Path time since the hull has been slow, and whether it was said
    /// (once per path).
    hull_slow_since_s: Option<f64>,
    hull_slow_said: bool,
}

impl GuidanceLogic {
    /// An active node with a valid configuration (what an unmanaged node,
    /// a test or the demo wants: it steers from the first message).
    ///
    /// # Errors
    /// The configuration is invalid.
    pub fn new(config: GuidanceConfig) -> Result<Self, ParamError> {
        let mut node = Self::unconfigured(config)?;
        node.configure();
        node.activate();
        Ok(node)
    }

    /// A node in the lifecycle's first state, unconfigured: it checks and
    /// ages inputs but steers only once configured and activated.
    ///
    /// # Errors
    /// The configuration is invalid.
    pub fn unconfigured(config: GuidanceConfig) -> Result<Self, ParamError> {
        config.validate()?;
        let law = config.build_law()?;
        let mut events = Vec::new();
        if let Some(e) = particle_faster_than_hull(None, &config) {
            events.push(e);
        }
        Ok(Self {
            config,
            law,
            last_path: None,
            heading: None,
            velocity: None,
            position: None,
            position_same_since_s: 0.0,
            last_step: None,
            suspect: None,
            activation: Activation::Unconfigured,
            law_started: false,
            resume: false,
            last: None,
            last_drop: None,
            events,
            steps: 0,
            counters: Counters::default(),
            sources: SourceWatch::default(),
            clock_stalled: None,
            clock_seen: (0, 0.0, 0.0),
            input_stamps: [None; Input::ALL.len()],
            stamp_lags_s: [None; Input::ALL.len()],
            counters_at_last_report: Counters::default(),
            steps_at_last_report: (0, 0.0),
            water: WaterCheck::default(),
            late: LateCheck::default(),
            queue: QueueCheck::default(),
            clock_rate: ClockRate::default(),
            surge: SurgeGlitch::default(),
            clock_behind: None,
            hull_slow_since_s: None,
            hull_slow_said: false,
        })
    }

    /// The configuration in force.
    pub fn config(&self) -> &GuidanceConfig {
        &self.config
    }

    /// The lifecycle state.
    pub fn activation(&self) -> Activation {
        self.activation
    }

    /// Transition `configure` (unconfigured to inactive): a law from the
    /// parameters in force, with nothing learned.
    pub fn configure(&mut self) {
        self.forget();
        self.activation = Activation::Inactive;
    }

    /// Transition `activate` (inactive to active). The first step after it
    /// restarts the particle at the path point nearest the vessel and keeps
    /// what the law learned ([`GuidanceLaw::resume_at`]); on a law that
    /// never stepped it is an ordinary first step.
    pub fn activate(&mut self) {
        self.resume = self.law_started;
        self.activation = Activation::Active;
    }

    /// Transition `deactivate` (active to inactive): no references until
    /// the next activation; the law keeps its state, nothing is integrated
    /// across the pause.
    pub fn deactivate(&mut self) {
        self.last_step = None;
        self.suspect = None;
        self.water.reset();
        self.activation = Activation::Inactive;
    }

    /// One sample of `input` from the writer `publisher` with its
    /// `sequence` number, at `now_s`: counts transport losses and notices a
    /// second source (an event, and a WARN on the diagnostics while it
    /// lasts).
    ///
    /// Returns whether to use the sample: with two writers on a navigation
    /// input, only the one in use steers ([`sources::SourceWatch`]); the
    /// other's samples are dropped and counted.
    pub fn on_source(
        &mut self,
        input: Input,
        publisher: [u8; 16],
        sequence: i64,
        now_s: f64,
    ) -> bool {
        let window = self.config.input_timeout_s;
        let v = self
            .sources
            .on_sample(input, publisher, sequence, now_s, window);
        if v.second_appeared {
            let writers = self.sources.active(input, now_s, window);
            self.event(NodeEvent::SeveralSources { input, writers });
        }
        if !v.use_it {
            self.drop_input(Dropped {
                input,
                reason: DropReason::OtherSource,
                detail: format!("a sample from a second publisher of {input}"),
            });
        }
        v.use_it
    }

    /// The node clock's health, from the shell: `sim_time` (use_sim_time
    /// on), how many `/clock` messages arrived so far, and the wall time.
    /// With sim time, inputs age on that clock, so a `/clock` that stopped
    /// would keep them fresh forever: once it has not advanced for
    /// `input_timeout_s` of wall time, inputs must be fresh on the wall
    /// clock as well (a lockstep harness that holds the clock while it
    /// feeds every input still steers; a stack whose heading stopped does
    /// not). A `/clock` that never came stops the references.
    ///
    /// A node that has not run for `input_timeout_s` of wall time (stopped,
    /// starved) holds a sim clock as old as its last `/clock`: until a
    /// new one arrives, no position can be judged fresh on it, and none is
    /// answered ([`Self::check_late`]).
    pub fn on_clock(&mut self, sim_time: bool, updates: u64, wall_s: f64) {
        let not_run_s = wall_s - self.clock_seen.2;
        if sim_time && self.clock_seen.2 > 0.0 && not_run_s > self.config.input_timeout_s {
            self.clock_behind = Some((self.clock_seen.0, not_run_s));
        }
        if self.clock_behind.is_some_and(|(n, _)| n != updates) {
            self.clock_behind = None;
        }
        if updates != self.clock_seen.0 {
            self.clock_seen = (updates, wall_s, wall_s);
        }
        self.clock_seen.2 = wall_s;
        self.clock_stalled = if !sim_time {
            None
        } else if updates == 0 {
            Some(None)
        } else {
            let for_s = wall_s - self.clock_seen.1;
            (for_s > self.config.input_timeout_s).then_some(Some(for_s))
        };
    }

    /// The shell rebuilt its DDS side after it died (reported on the
    /// diagnostics); nothing of the law changes.
    pub fn note_dds_rebuild(&mut self) {
        self.counters.dds_rebuilds += 1;
    }

    /// Transition `cleanup` (inactive to unconfigured): everything the law
    /// learned is forgotten.
    pub fn cleanup(&mut self) {
        self.forget();
        self.activation = Activation::Unconfigured;
    }

    /// The law as the parameters build it, with no state.
    fn forget(&mut self) {
        self.reset_law();
        self.law_started = false;
        self.resume = false;
        self.last_step = None;
        self.suspect = None;
        self.last = None;
        self.water.reset();
    }

    /// Applies one parameter (validated here). A new waypoint list restarts
    /// the particle at its first waypoint on the next step; gains apply on
    /// the next step.
    ///
    /// # Errors
    /// The reason the value is rejected; nothing changes then.
    pub fn set_param(&mut self, name: &str, value: &ParamValue) -> Result<(), ParamError> {
        self.set_params(&[(name.to_string(), value.clone())])
    }

    /// The law in force.
    pub fn law_kind(&self) -> LawKind {
        self.config.law_kind
    }

    /// A heading message, radians from North.
    ///
    /// # Errors
    /// The message is dropped (and counted): not finite.
    pub fn on_heading(&mut self, heading_rad: f64, now_s: f64) -> Result<(), NoStep> {
        inputs::check_heading(heading_rad).map_err(|d| self.drop_input(d))?;
        self.heading = Some(Received {
            value: heading_rad,
            at_s: now_s,
            wall_s: self.clock_seen.2,
        });
        Ok(())
    }

    /// The header stamp of the heading or velocity just accepted (`None`:
    /// its message has no header, as `std_msgs/Float64`), checked against
    /// the position stamp at each step.
    pub fn on_input_stamp(&mut self, input: Input, stamp_s: Option<f64>) {
        self.input_stamps[input.index()] = stamp_s;
    }

    /// A relative-velocity message.
    ///
    /// # Errors
    /// The message is dropped (and counted): not finite, or beyond
    /// `max_relative_speed_m_s`.
    pub fn on_velocity(&mut self, v: RelativeVelocity, now_s: f64) -> Result<(), NoStep> {
        inputs::check_velocity(&v, self.config.law.max_relative_speed_m_s)
            .map_err(|d| self.drop_input(d))?;
        let v = match self.surge.admit(v, self.velocity.map(|r| r.value)) {
            SurgeVerdict::Use(v) => v,
            SurgeVerdict::Hold => return Ok(()),
            SurgeVerdict::UseAfterGlitch(v) => {
                self.drop_input(Dropped {
                    input: Input::RelativeVelocity,
                    reason: DropReason::SurgeGlitch,
                    detail: "a lone surge sample a quarter off its neighbours".to_string(),
                });
                v
            }
        };
        self.velocity = Some(Received {
            value: v,
            at_s: now_s,
            wall_s: self.clock_seen.2,
        });
        Ok(())
    }

    /// A message on `input` could not be received (the middleware failed
    /// to deserialize or deliver it). Counted in the diagnostics.
    pub fn on_receive_error(&mut self, input: Input) {
        self.counters.receive_errors[input.index()] += 1;
    }

    /// Counts a dropped message; the observer state is not touched.
    fn drop_input(&mut self, d: Dropped) -> NoStep {
        self.counters.dropped[d.reason.index()] += 1;
        self.last_drop = Some(d.clone());
        NoStep::Rejected(d)
    }

    fn event(&mut self, e: NodeEvent) {
        if self.events.len() >= MAX_EVENTS {
            self.events.remove(0);
        }
        self.events.push(e);
    }

    /// Events since the previous call, oldest first (at most 16 are kept).
    pub fn take_events(&mut self) -> Vec<NodeEvent> {
        std::mem::take(&mut self.events)
    }

    /// A position message stamped `stamp_s`: one guidance step with the
    /// latest heading and velocity, dt from consecutive stamps.
    ///
    /// # Errors
    /// Why no references come out of this message.
    pub fn on_position(
        &mut self,
        stamp_s: f64,
        position_ned: PointNed,
        now_s: f64,
    ) -> Result<AnyOutput, NoStep> {
        let out = self.try_step(stamp_s, position_ned, now_s)?;
        self.steps += 1;
        self.last = Some(out);
        Ok(out)
    }

    /// Keeps a position that passed its checks (its age, and how long it
    /// has not changed).
    fn record_position(&mut self, position_ned: PointNed, now_s: f64) {
        if self.position.is_none_or(|p| p.value != position_ned) {
            self.position_same_since_s = now_s;
        }
        self.position = Some(Received {
            value: position_ned,
            at_s: now_s,
            wall_s: self.clock_seen.2,
        });
    }

    fn internal(&mut self, what: String) -> NoStep {
        self.counters.internal += 1;
        self.water.reset();
        self.reset_law();
        self.law_started = false;
        self.last_step = None;
        self.suspect = None;
        self.event(NodeEvent::Internal(what.clone()));
        NoStep::Internal(what)
    }

    fn reset_law(&mut self) {
        if let Some(law) = self.law.as_mut() {
            law.reset();
        }
    }

    /// The latest output, if any.
    pub fn last_output(&self) -> Option<&AnyOutput> {
        self.last.as_ref()
    }

    /// Messages dropped so far for `reason`.
    pub fn dropped(&self, reason: DropReason) -> u64 {
        self.counters.dropped[reason.index()]
    }

    /// What the through-water check concludes now.
    pub fn water_finding(&self) -> Option<WaterFinding> {
        self.water.finding()
    }

    /// Messages on `input` the middleware could not deliver so far.
    pub fn receive_errors(&self, input: Input) -> u64 {
        self.counters.receive_errors[input.index()]
    }
}

impl NodeLogic for GuidanceLogic {
    type Config = GuidanceConfig;

    /// Applies several parameters as one change, checked on the combined
    /// configuration: all are taken or none.
    ///
    /// # Errors
    /// The reason the change is rejected; nothing changes then.
    fn set_params(&mut self, changes: &[(String, ParamValue)]) -> Result<(), ParamError> {
        let next = self.config.with_all(changes)?;
        let next_path_ne = next.path_ne()?;
        let new_path = next_path_ne != self.config.path_ne()?;
        let restart = next.law_kind != self.config.law_kind || new_path;
        // Build what can fail before anything changes.
        let path = if new_path && next.has_path() {
            Some(WaypointPath::from_flat(&next_path_ne)?)
        } else {
            None
        };
        match &mut self.law {
            // The paper's law takes new gains without losing its estimate.
            Some(AnyLaw::Adaptive(l)) if next.law_kind == LawKind::Adaptive && next.has_path() => {
                l.set_params(next.law)?;
                if let Some(path) = path {
                    l.set_path(path);
                }
            }
            // The comparison laws are rebuilt (their states restart), and
            // a law comes and goes with the path.
            law if restart || next.law != self.config.law || law.is_some() != next.has_path() => {
                *law = next.build_law()?;
            }
            _ => {}
        }
        if restart {
            self.last_step = None;
            self.suspect = None;
            self.last = None;
            self.hull_slow_said = false;
        }
        if let Some(e) = particle_faster_than_hull(Some(&self.config), &next) {
            self.event(e);
        }
        self.config = next;
        Ok(())
    }
}
