//! Who publishes each input, and what the middleware lost on the way.
//!
//! Every DDS sample names its writer (a 16-byte GID) and carries that
//! writer's sequence number. Two writers on one input within a short window
//! mean two sources (two sims, a stale navigation stack still running, a
//! bag replayed beside the live feed): the node would follow whichever
//! spoke last, so it says so. A jump in one writer's sequence numbers is
//! samples lost between it and us (best-effort transport): counted. Pure:
//! ids, numbers and times in.

use super::inputs::Input;

/// Most writers remembered per input (older ones are forgotten first).
const MAX_WRITERS: usize = 8;

/// One writer seen on one input.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Writer {
    gid: [u8; 16],
    last_sequence: i64,
    last_seen_s: f64,
}

/// The writers and losses of every input, and the writer in use.
///
/// The rule with two writers on one input: the node keeps following the
/// writer it used before the second appeared, and ignores the other until
/// the one in use has been silent for the window (`input_timeout_s`).
/// Neither can be told to be the real vessel, but the one in use steered
/// the vessel so far and switching would jump the references; the estimate
/// is held meanwhile (its inputs are in doubt). A path may come from
/// anywhere (a planner, an operator): the rule is for the navigation
/// inputs only.
#[derive(Debug, Clone, Default)]
pub struct SourceWatch {
    writers: [Vec<Writer>; Input::ALL.len()],
    lost: [u64; Input::ALL.len()],
    in_use: [Option<[u8; 16]>; Input::ALL.len()],
}

/// What a sample's writer means.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SourceVerdict {
    /// This sample makes the writers within the window more than one (the
    /// moment to warn).
    pub second_appeared: bool,
    /// The sample is from the writer in use (or the input takes any).
    pub use_it: bool,
}

impl SourceWatch {
    /// One sample of `input` from writer `gid` with `sequence`, at
    /// `now_s`: counted, and judged by the rule above.
    pub fn on_sample(
        &mut self,
        input: Input,
        gid: [u8; 16],
        sequence: i64,
        now_s: f64,
        window_s: f64,
    ) -> SourceVerdict {
        let i = input.index();
        let before = self.active(input, now_s, window_s);
        let in_use_alive = self.in_use[i].is_some_and(|g| {
            self.writers[i]
                .iter()
                .any(|w| w.gid == g && (now_s - w.last_seen_s).abs() <= window_s)
        });
        let use_it = input == Input::Path || self.in_use[i] == Some(gid) || !in_use_alive;
        if use_it {
            self.in_use[i] = Some(gid);
        }
        let writers = &mut self.writers[i];
        match writers.iter_mut().find(|w| w.gid == gid) {
            Some(w) => {
                // Sequence numbers start at 1 and rise by 1 per sample; a
                // step back is a reordered or repeated sample, not a loss.
                if sequence > w.last_sequence {
                    self.lost[i] += (sequence - w.last_sequence - 1) as u64;
                    w.last_sequence = sequence;
                }
                w.last_seen_s = now_s;
            }
            None => {
                if writers.len() == MAX_WRITERS {
                    let oldest = writers
                        .iter()
                        .enumerate()
                        .min_by(|a, b| a.1.last_seen_s.total_cmp(&b.1.last_seen_s))
                        .map_or(0, |(k, _)| k);
                    writers.swap_remove(oldest);
                }
                writers.push(Writer {
                    gid,
                    last_sequence: sequence,
                    last_seen_s: now_s,
                });
            }
        }
        SourceVerdict {
            second_appeared: before <= 1 && self.active(input, now_s, window_s) > 1,
            use_it,
        }
    }

    /// More than one writer of a navigation input within `window_s`.
    pub fn mixed(&self, now_s: f64, window_s: f64) -> bool {
        Input::ALL
            .into_iter()
            .filter(|i| *i != Input::Path)
            .any(|i| self.active(i, now_s, window_s) > 1)
    }

    /// Writers of `input` heard within `window_s` before `now_s`.
    pub fn active(&self, input: Input, now_s: f64, window_s: f64) -> usize {
        self.writers[input.index()]
            .iter()
            .filter(|w| (now_s - w.last_seen_s).abs() <= window_s)
            .count()
    }

    /// Samples of `input` lost in transport so far (sequence gaps).
    pub fn lost(&self, input: Input) -> u64 {
        self.lost[input.index()]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const A: [u8; 16] = [1; 16];
    const B: [u8; 16] = [2; 16];

    #[test]
    fn a_second_writer_is_reported_once_and_ages_out() {
        let mut s = SourceWatch::default();
        let seen = |second_appeared, use_it| SourceVerdict {
            second_appeared,
            use_it,
        };
        for k in 1..=20 {
            let v = s.on_sample(Input::Position, A, k, 0.05 * k as f64, 2.0);
            assert_eq!(v, seen(false, true));
        }
        // B is ignored while A, in use, still speaks.
        assert_eq!(
            s.on_sample(Input::Position, B, 1, 1.05, 2.0),
            seen(true, false)
        );
        assert_eq!(
            s.on_sample(Input::Position, B, 2, 1.1, 2.0),
            seen(false, false)
        );
        assert_eq!(
            s.on_sample(Input::Position, A, 21, 1.1, 2.0),
            seen(false, true)
        );
        assert_eq!(s.active(Input::Position, 1.1, 2.0), 2);
        assert!(s.mixed(1.1, 2.0));
        // A stops; 2 s later only B is heard, and B is followed.
        assert_eq!(
            s.on_sample(Input::Position, B, 3, 3.2, 2.0),
            seen(false, true)
        );
        assert_eq!(s.active(Input::Position, 3.2, 2.0), 1);
        assert!(!s.mixed(3.2, 2.0));
        assert_eq!(s.active(Input::Heading, 3.2, 2.0), 0);
    }

    #[test]
    fn sequence_gaps_are_losses_and_reordering_is_not() {
        let mut s = SourceWatch::default();
        for (k, seq) in [1, 2, 3, 7, 6, 8, 8, 20].into_iter().enumerate() {
            s.on_sample(Input::RelativeVelocity, A, seq, k as f64 * 0.05, 2.0);
        }
        // 4, 5, 6 were missing when 7 came (6 arrived later, already
        // counted), 9-19 never came: 3 + 11.
        assert_eq!(s.lost(Input::RelativeVelocity), 3 + 11);
        assert_eq!(s.lost(Input::Position), 0);
    }

    #[test]
    fn memory_is_bounded_by_max_writers() {
        let mut s = SourceWatch::default();
        for k in 0..100u8 {
            s.on_sample(Input::Heading, [k; 16], 1, f64::from(k), 1000.0);
        }
        assert_eq!(s.writers[Input::Heading.index()].len(), MAX_WRITERS);
    }
}
