//! Fault injection for the simulated vessel's sensors: dropped sample sets,
//! added latency and jitter, a stuck sensor, bursts of NaN and a compass
//! glitch. Pure and seeded: the sim node's event loop asks [`Faults::apply`]
//! what to publish and when, and serves a [`DelayLine`] with its own timer.
//!
//! Every fault is off by default. Times are simulated seconds (the
//! sample's `t_s`); latency and jitter too, so that at `time_scale` 10 a
//! 50 ms jitter is 50 ms of the loop's own time (5 ms of wall time).

use std::collections::VecDeque;
use std::fmt;
use std::str::FromStr;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::sample::SimOutput;
use adaptive_los_params::ParamError;

/// Which sensor [`FaultConfig::stuck_sensor`] freezes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum StuckSensor {
    /// No sensor is stuck.
    #[default]
    None,
    /// `nav/position` keeps its value (stamps still advance).
    Position,
    /// `nav/heading` keeps its value.
    Heading,
    /// `nav/relative_velocity` keeps its value (stamps still advance).
    Velocity,
}

impl StuckSensor {
    /// Every choice, as the parameter spells it.
    pub const ALL: [StuckSensor; 4] = [
        StuckSensor::None,
        StuckSensor::Position,
        StuckSensor::Heading,
        StuckSensor::Velocity,
    ];

    /// The parameter value: `none`, `position`, `heading` or `velocity`.
    pub fn name(self) -> &'static str {
        match self {
            StuckSensor::None => "none",
            StuckSensor::Position => "position",
            StuckSensor::Heading => "heading",
            StuckSensor::Velocity => "velocity",
        }
    }
}

impl fmt::Display for StuckSensor {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for StuckSensor {
    type Err = ParamError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        StuckSensor::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| {
                ParamError::Invalid(format!(
                    "stuck_sensor `{s}` must be none, position, heading or velocity"
                ))
            })
    }
}

/// Longest latency or jitter accepted, s (simulated).
pub const MAX_DELAY_S: f64 = 10.0;

/// The fault parameters of the sim node. [`Default`]: every fault off.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FaultConfig {
    /// Probability that a sample set (heading, relative velocity and
    /// position of one tick) is not published, in [0, 1].
    pub drop_probability: f64,
    /// Delay added to every sample set, s.
    pub latency_s: f64,
    /// A uniform random delay in [0, `jitter_s`] added on top of
    /// `latency_s`, s. Order is kept: a set whose delay would overtake its
    /// predecessor waits for it.
    pub jitter_s: f64,
    /// Which sensor gets stuck.
    pub stuck_sensor: StuckSensor,
    /// From this time on the stuck sensor repeats the value it had then, s.
    pub stuck_after_s: f64,
    /// Every this many seconds a burst of NaN starts (0: never), s.
    pub nan_burst_period_s: f64,
    /// Sample sets in each burst; every published field is NaN in them.
    pub nan_burst_length: i64,
    /// Compass glitch: this is added to the heading (0: never), rad.
    pub heading_step_rad: f64,
    /// Start of the compass glitch, s.
    pub heading_step_at_s: f64,
    /// Length of the compass glitch, s.
    pub heading_step_duration_s: f64,
    /// Seed of the fault generator (drops and jitter).
    pub seed: i64,
}

impl Default for FaultConfig {
    fn default() -> Self {
        Self {
            drop_probability: 0.0,
            latency_s: 0.0,
            jitter_s: 0.0,
            stuck_sensor: StuckSensor::None,
            stuck_after_s: 0.0,
            nan_burst_period_s: 0.0,
            nan_burst_length: 1,
            heading_step_rad: 0.0,
            heading_step_at_s: 0.0,
            heading_step_duration_s: 1.0,
            seed: 1,
        }
    }
}

impl FaultConfig {
    /// # Errors
    /// The first invalid value, as a sentence.
    pub fn validate(&self) -> Result<(), ParamError> {
        let finite = [
            ("drop_probability", self.drop_probability),
            ("latency_s", self.latency_s),
            ("jitter_s", self.jitter_s),
            ("stuck_after_s", self.stuck_after_s),
            ("nan_burst_period_s", self.nan_burst_period_s),
            ("heading_step_rad", self.heading_step_rad),
            ("heading_step_at_s", self.heading_step_at_s),
            ("heading_step_duration_s", self.heading_step_duration_s),
        ];
        if let Some((n, v)) = finite.iter().find(|(_, v)| !v.is_finite()) {
            return Err(ParamError::Invalid(format!("{n} = {v} must be finite")));
        }
        if !(0.0..=1.0).contains(&self.drop_probability) {
            return Err(ParamError::Invalid(format!(
                "drop_probability = {} must lie in [0, 1]",
                self.drop_probability
            )));
        }
        for (n, v) in [("latency_s", self.latency_s), ("jitter_s", self.jitter_s)] {
            if !(0.0..=MAX_DELAY_S).contains(&v) {
                return Err(ParamError::Invalid(format!(
                    "{n} = {v} must lie in [0, {MAX_DELAY_S}] s"
                )));
            }
        }
        if self.stuck_after_s < 0.0 {
            return Err(ParamError::Invalid(
                "stuck_after_s must be >= 0".to_string(),
            ));
        }
        if self.nan_burst_period_s < 0.0 {
            return Err(ParamError::Invalid(
                "nan_burst_period_s must be >= 0 (0: no bursts)".to_string(),
            ));
        }
        if self.nan_burst_length < 1 {
            return Err(ParamError::Invalid(format!(
                "nan_burst_length = {} must be >= 1 sample",
                self.nan_burst_length
            )));
        }
        if self.heading_step_duration_s <= 0.0 {
            return Err(ParamError::Invalid(
                "heading_step_duration_s must be > 0".to_string(),
            ));
        }
        Ok(())
    }

    /// Whether any fault is on.
    pub fn any(&self) -> bool {
        *self
            != FaultConfig {
                seed: self.seed,
                stuck_after_s: self.stuck_after_s,
                nan_burst_length: self.nan_burst_length,
                heading_step_at_s: self.heading_step_at_s,
                heading_step_duration_s: self.heading_step_duration_s,
                ..FaultConfig::default()
            }
    }
}

/// A sample set to publish after `delay_s` (simulated seconds).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Delayed {
    /// What to publish (the measured state possibly corrupted).
    pub sample: SimOutput,
    /// How long to hold it, s (simulated).
    pub delay_s: f64,
}

/// How many sample sets each fault touched so far.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct FaultCounts {
    /// Sample sets not published.
    pub dropped: u64,
    /// Sample sets published with NaN fields.
    pub nan: u64,
    /// Sample sets with the stuck sensor's old value.
    pub stuck: u64,
    /// Sample sets with the compass glitch.
    pub heading_step: u64,
}

/// The fault generator: decides, sample set by sample set, what the sensors
/// report and when.
#[derive(Debug, Clone)]
pub struct Faults {
    config: FaultConfig,
    rng: ChaCha8Rng,
    /// The stuck sensor's value, once stuck.
    stuck: Option<SimOutput>,
    /// Start of the next NaN burst, s.
    next_burst_s: f64,
    burst_left: i64,
    counts: FaultCounts,
}

impl Faults {
    /// A generator for a valid `config`.
    pub fn new(config: FaultConfig) -> Self {
        Self {
            config,
            rng: ChaCha8Rng::seed_from_u64(config.seed as u64),
            stuck: None,
            next_burst_s: config.nan_burst_period_s,
            burst_left: 0,
            counts: FaultCounts::default(),
        }
    }

    /// The configuration in force.
    pub fn config(&self) -> &FaultConfig {
        &self.config
    }

    /// Replaces the configuration from the next sample on; the generator
    /// keeps its random stream, a new seed restarts it.
    pub fn set_config(&mut self, config: FaultConfig) {
        if config.seed != self.config.seed {
            self.rng = ChaCha8Rng::seed_from_u64(config.seed as u64);
        }
        if config.stuck_sensor != self.config.stuck_sensor
            || config.stuck_after_s != self.config.stuck_after_s
        {
            self.stuck = None;
        }
        if config.nan_burst_period_s != self.config.nan_burst_period_s {
            self.next_burst_s = config.nan_burst_period_s;
        }
        self.config = config;
    }

    /// What each fault did so far.
    pub fn counts(&self) -> FaultCounts {
        self.counts
    }

    /// The sample set `s` through the faults, in this order: stuck sensor,
    /// compass glitch, NaN burst, drop, delay. `None`: not published.
    pub fn apply(&mut self, s: &SimOutput) -> Option<Delayed> {
        let c = self.config;
        let mut out = *s;
        let m = &mut out.measured;
        if c.stuck_sensor != StuckSensor::None && s.t_s >= c.stuck_after_s {
            let held = *self.stuck.get_or_insert(*s);
            let h = &held.measured;
            match c.stuck_sensor {
                StuckSensor::Position => m.position_ned = h.position_ned,
                StuckSensor::Heading => m.heading_rad = h.heading_rad,
                StuckSensor::Velocity => {
                    m.ur_m_s = h.ur_m_s;
                    m.vr_m_s = h.vr_m_s;
                    m.yaw_rate_rad_s = h.yaw_rate_rad_s;
                }
                StuckSensor::None => {}
            }
            self.counts.stuck += 1;
        }
        if c.heading_step_rad != 0.0
            && s.t_s >= c.heading_step_at_s
            && s.t_s < c.heading_step_at_s + c.heading_step_duration_s
        {
            m.heading_rad =
                adaptive_los_core::angle::wrap_to_pi(m.heading_rad + c.heading_step_rad);
            self.counts.heading_step += 1;
        }
        if c.nan_burst_period_s > 0.0 {
            while s.t_s >= self.next_burst_s {
                // A start more than a period ago (the period was just
                // switched on at run time) is skipped, not caught up.
                if s.t_s < self.next_burst_s + c.nan_burst_period_s {
                    self.burst_left = c.nan_burst_length;
                }
                self.next_burst_s += c.nan_burst_period_s;
            }
            if self.burst_left > 0 {
                self.burst_left -= 1;
                m.position_ned.x = f64::NAN;
                m.position_ned.y = f64::NAN;
                m.heading_rad = f64::NAN;
                m.ur_m_s = f64::NAN;
                m.vr_m_s = f64::NAN;
                m.yaw_rate_rad_s = f64::NAN;
                self.counts.nan += 1;
            }
        }
        // Draw both numbers every time, so the drop pattern does not depend
        // on the jitter setting and vice versa.
        let (u_drop, u_jitter): (f64, f64) = (self.rng.random(), self.rng.random());
        if u_drop < c.drop_probability {
            self.counts.dropped += 1;
            return None;
        }
        Some(Delayed {
            sample: out,
            delay_s: c.latency_s + c.jitter_s * u_jitter,
        })
    }
}

/// Most items a [`DelayLine`] holds; beyond it the oldest is published at
/// once (10 s at 1 kHz is 10,000).
pub const DELAY_LINE_CAPACITY: usize = 16_384;

/// Items waiting to be published, in order. Time is any monotonic clock in
/// seconds (the event loop uses wall seconds).
#[derive(Debug, Clone)]
pub struct DelayLine<T> {
    queue: VecDeque<(f64, T)>,
}

impl<T> Default for DelayLine<T> {
    fn default() -> Self {
        Self {
            queue: VecDeque::new(),
        }
    }
}

impl<T> DelayLine<T> {
    /// An empty line.
    pub fn new() -> Self {
        Self::default()
    }

    /// Queues `item` to be due `delay_s` after `now_s`, but not before the
    /// item queued before it (order is kept). Returns an item pushed out
    /// because the line was full (publish it at once).
    pub fn push(&mut self, now_s: f64, delay_s: f64, item: T) -> Option<T> {
        let last_due = self.queue.back().map_or(f64::NEG_INFINITY, |(d, _)| *d);
        let due = (now_s + delay_s).max(last_due);
        let evicted = if self.queue.len() >= DELAY_LINE_CAPACITY {
            self.queue.pop_front().map(|(_, t)| t)
        } else {
            None
        };
        self.queue.push_back((due, item));
        evicted
    }

    /// When the next item is due.
    pub fn next_due(&self) -> Option<f64> {
        self.queue.front().map(|(d, _)| *d)
    }

    /// The next item, if it is due at `now_s`.
    pub fn pop_due(&mut self, now_s: f64) -> Option<T> {
        if self.next_due().is_some_and(|d| d <= now_s) {
            self.queue.pop_front().map(|(_, t)| t)
        } else {
            None
        }
    }

    /// Items waiting.
    pub fn len(&self) -> usize {
        self.queue.len()
    }

    /// Nothing waiting.
    pub fn is_empty(&self) -> bool {
        self.queue.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vessel_sim::{SimConfig, VesselSimLogic};

    fn samples(n: usize) -> Vec<SimOutput> {
        // Turning and slowing down, so every sensor's value changes.
        let mut sim = VesselSimLogic::new(SimConfig::default()).unwrap();
        sim.on_heading_ref(1.0);
        sim.on_surge_ref(3.0);
        (0..n).map(|_| sim.tick()).collect()
    }

    #[test]
    fn off_by_default_passes_everything_unchanged_and_at_once() {
        let mut f = Faults::new(FaultConfig::default());
        assert!(!FaultConfig::default().any());
        for s in samples(200) {
            assert_eq!(
                f.apply(&s),
                Some(Delayed {
                    sample: s,
                    delay_s: 0.0
                })
            );
        }
        assert_eq!(f.counts(), FaultCounts::default());
    }

    #[test]
    fn drops_at_the_configured_rate_reproducibly() {
        let config = FaultConfig {
            drop_probability: 0.2,
            ..FaultConfig::default()
        };
        assert!(config.any());
        let s = samples(20_000);
        let run = || {
            let mut f = Faults::new(config);
            s.iter().map(|s| f.apply(s).is_none()).collect::<Vec<_>>()
        };
        let a = run();
        assert_eq!(a, run());
        let rate = a.iter().filter(|d| **d).count() as f64 / a.len() as f64;
        assert!((rate - 0.2).abs() < 0.01, "{rate}");
        let mut f = Faults::new(FaultConfig { seed: 2, ..config });
        let b: Vec<_> = s.iter().map(|s| f.apply(s).is_none()).collect();
        assert_ne!(a, b, "the seed changes the pattern");
    }

    #[test]
    fn latency_and_jitter_are_uniform_on_top_of_the_latency() {
        let mut f = Faults::new(FaultConfig {
            latency_s: 0.02,
            jitter_s: 0.05,
            ..FaultConfig::default()
        });
        let d: Vec<f64> = samples(10_000)
            .iter()
            .map(|s| f.apply(s).unwrap().delay_s)
            .collect();
        let (lo, hi) = d
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(*x), b.max(*x)));
        assert!(lo >= 0.02 && hi <= 0.07, "{lo} {hi}");
        assert!(lo < 0.021 && hi > 0.069, "{lo} {hi}");
        let mean = d.iter().sum::<f64>() / d.len() as f64;
        assert!((mean - 0.045).abs() < 0.001, "{mean}");
    }

    #[test]
    fn a_stuck_sensor_repeats_its_value_and_only_its_own() {
        for sensor in [
            StuckSensor::Position,
            StuckSensor::Heading,
            StuckSensor::Velocity,
        ] {
            let mut f = Faults::new(FaultConfig {
                stuck_sensor: sensor,
                stuck_after_s: 1.0,
                ..FaultConfig::default()
            });
            let s = samples(100);
            let out: Vec<SimOutput> = s.iter().map(|s| f.apply(s).unwrap().sample).collect();
            let at = s.iter().position(|s| s.t_s >= 1.0).unwrap();
            let held = s[at].measured;
            for (k, (o, s)) in out.iter().zip(&s).enumerate() {
                let (m, t) = (&o.measured, &s.measured);
                if k < at {
                    assert_eq!(m, t);
                    continue;
                }
                assert_eq!(o.t_s, s.t_s, "stamps still advance");
                let (pos, hdg, vel) = match sensor {
                    StuckSensor::Position => (held.position_ned, t.heading_rad, t.ur_m_s),
                    StuckSensor::Heading => (t.position_ned, held.heading_rad, t.ur_m_s),
                    StuckSensor::Velocity => (t.position_ned, t.heading_rad, held.ur_m_s),
                    StuckSensor::None => unreachable!(),
                };
                assert_eq!((m.position_ned, m.heading_rad, m.ur_m_s), (pos, hdg, vel));
            }
            // The vessel moves and turns: the held value differs from the truth.
            let last = (&out[99].measured, &s[99].measured);
            assert_ne!(last.0, last.1, "{sensor}");
            assert_eq!(f.counts().stuck, (100 - at) as u64);
        }
        assert_eq!("velocity".parse::<StuckSensor>(), Ok(StuckSensor::Velocity));
        assert!("gps".parse::<StuckSensor>().is_err());
    }

    #[test]
    fn nan_bursts_come_every_period_with_the_configured_length() {
        let mut f = Faults::new(FaultConfig {
            nan_burst_period_s: 2.0,
            nan_burst_length: 3,
            ..FaultConfig::default()
        });
        let s = samples(20 * 10); // 10 s at 20 Hz, t = 0.05 .. 10.0
        let nan_t: Vec<f64> = s
            .iter()
            .filter_map(|s| {
                let m = f.apply(s).unwrap().sample.measured;
                m.position_ned.x.is_nan().then_some(s.t_s)
            })
            .collect();
        // Bursts at 2, 4, 6, 8 and 10 s, three samples each (the last one
        // starts at the final sample).
        assert_eq!(nan_t.len(), 4 * 3 + 1, "{nan_t:?}");
        // Each burst starts at the first sample at or after k * period.
        for (k, first) in [(1.0, nan_t[0]), (2.0, nan_t[3]), (3.0, nan_t[6])] {
            assert!(first >= 2.0 * k && first < 2.0 * k + 0.05 + 1e-9, "{first}");
        }
        assert!(
            (nan_t[2] - nan_t[0] - 0.1).abs() < 1e-9,
            "three consecutive samples"
        );
        assert_eq!(f.counts().nan, 13);
    }

    #[test]
    fn the_compass_glitch_steps_the_heading_for_its_duration() {
        let mut f = Faults::new(FaultConfig {
            heading_step_rad: 0.5,
            heading_step_at_s: 1.0,
            heading_step_duration_s: 0.5,
            ..FaultConfig::default()
        });
        for s in samples(60) {
            let o = f.apply(&s).unwrap().sample;
            let d = o.measured.heading_rad - s.measured.heading_rad;
            let inside = s.t_s >= 1.0 && s.t_s < 1.5;
            assert!(
                (d - if inside { 0.5 } else { 0.0 }).abs() < 1e-12,
                "{} {d}",
                s.t_s
            );
        }
        assert_eq!(f.counts().heading_step, 10);
    }

    #[test]
    fn invalid_fault_parameters_are_rejected() {
        let bad = |f: fn(&mut FaultConfig)| {
            let mut c = FaultConfig::default();
            f(&mut c);
            c.validate().unwrap_err().to_string()
        };
        assert!(bad(|c| c.drop_probability = 1.5).contains("drop_probability"));
        assert!(bad(|c| c.latency_s = -0.1).contains("latency_s"));
        assert!(bad(|c| c.jitter_s = f64::NAN).contains("jitter_s"));
        assert!(bad(|c| c.nan_burst_length = 0).contains("nan_burst_length"));
        assert!(bad(|c| c.heading_step_duration_s = 0.0).contains("heading_step_duration_s"));
        FaultConfig::default().validate().unwrap();
    }

    #[test]
    fn the_delay_line_keeps_order_and_releases_when_due() {
        let mut l = DelayLine::new();
        assert!(l.push(0.0, 0.05, 1).is_none());
        // Would be due at 0.03, before item 1: waits for it.
        l.push(0.01, 0.02, 2);
        l.push(0.02, 0.0, 3);
        assert_eq!(l.next_due(), Some(0.05));
        assert_eq!(l.pop_due(0.049), None);
        assert_eq!(l.pop_due(0.05), Some(1));
        assert_eq!(l.pop_due(0.05), Some(2));
        assert_eq!(l.pop_due(0.05), Some(3));
        assert!(l.is_empty());
        for k in 0..DELAY_LINE_CAPACITY {
            assert!(l.push(1.0, 1.0, k).is_none());
        }
        assert_eq!(l.push(1.0, 1.0, 99), Some(0));
        assert_eq!(l.len(), DELAY_LINE_CAPACITY);
    }
}
