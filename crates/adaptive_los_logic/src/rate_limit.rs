//! A log rate limiter: at most one line per key per period, with the number
//! of lines held back reported on the next one. Pure: time comes in as
//! seconds on any monotonic clock, so tests drive it directly.

/// What a line with `key` may do at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// Write the line; `suppressed` lines with this key were held back
    /// since the previous one written.
    Write {
        /// Lines held back since the previous line written.
        suppressed: u64,
    },
    /// Hold the line back (it is counted).
    Suppress,
}

impl Verdict {
    /// `" (N more suppressed)"` when lines were held back, else empty: the
    /// suffix for the line being written.
    pub fn suffix(&self) -> String {
        match self {
            Verdict::Write { suppressed } if *suppressed > 0 => {
                format!(" ({suppressed} more suppressed)")
            }
            _ => String::new(),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Entry<K> {
    key: K,
    last_written_s: f64,
    suppressed: u64,
}

/// At most one line per key per `period_s`.
#[derive(Debug, Clone, PartialEq)]
pub struct RateLimiter<K> {
    period_s: f64,
    entries: Vec<Entry<K>>,
}

impl<K: Copy + PartialEq> RateLimiter<K> {
    /// A limiter that lets one line per key through every `period_s`.
    pub fn new(period_s: f64) -> Self {
        Self {
            period_s,
            entries: Vec::new(),
        }
    }

    /// Whether a line with `key` may be written at `now_s`. The first line
    /// of a key always is; then one per period. A clock that went backwards
    /// counts as a new period.
    pub fn check(&mut self, key: K, now_s: f64) -> Verdict {
        let period_s = self.period_s;
        match self.entries.iter_mut().find(|e| e.key == key) {
            None => {
                self.entries.push(Entry {
                    key,
                    last_written_s: now_s,
                    suppressed: 0,
                });
                Verdict::Write { suppressed: 0 }
            }
            Some(e) => {
                let elapsed = now_s - e.last_written_s;
                if elapsed >= period_s || elapsed < 0.0 {
                    let suppressed = std::mem::take(&mut e.suppressed);
                    e.last_written_s = now_s;
                    Verdict::Write { suppressed }
                } else {
                    e.suppressed += 1;
                    Verdict::Suppress
                }
            }
        }
    }

    /// Keys whose period has ended with lines still held back, with their
    /// counts, so a caller can write "N more suppressed" even when no new
    /// line of that key comes. Counts as the line written for the period.
    pub fn flush(&mut self, now_s: f64) -> Vec<(K, u64)> {
        let period_s = self.period_s;
        self.entries
            .iter_mut()
            .filter(|e| e.suppressed > 0)
            .filter(|e| {
                let elapsed = now_s - e.last_written_s;
                elapsed >= period_s || elapsed < 0.0
            })
            .map(|e| {
                e.last_written_s = now_s;
                (e.key, std::mem::take(&mut e.suppressed))
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_line_per_key_per_period_with_the_count_held_back() {
        let mut l = RateLimiter::new(5.0);
        assert_eq!(l.check("a", 0.0), Verdict::Write { suppressed: 0 });
        for k in 1..=10 {
            assert_eq!(l.check("a", 0.1 * k as f64), Verdict::Suppress);
        }
        // Another key is independent.
        assert_eq!(l.check("b", 1.0), Verdict::Write { suppressed: 0 });
        let v = l.check("a", 5.0);
        assert_eq!(v, Verdict::Write { suppressed: 10 });
        assert_eq!(v.suffix(), " (10 more suppressed)");
        assert_eq!(l.check("a", 6.0), Verdict::Suppress);
        // A clock that went back (sim time restarted) starts a new period.
        assert_eq!(l.check("a", 1.0), Verdict::Write { suppressed: 1 });
        assert_eq!(Verdict::Write { suppressed: 0 }.suffix(), "");
    }

    #[test]
    fn flush_reports_held_back_lines_once_the_period_ended() {
        let mut l = RateLimiter::new(5.0);
        l.check(1, 0.0);
        l.check(1, 1.0);
        l.check(1, 2.0);
        l.check(2, 0.0);
        assert!(l.flush(4.9).is_empty());
        assert_eq!(l.flush(5.0), vec![(1, 2)]);
        assert!(l.flush(20.0).is_empty());
        // The flush counted as the period's line.
        assert_eq!(l.check(1, 21.0), Verdict::Write { suppressed: 0 });
    }
}
