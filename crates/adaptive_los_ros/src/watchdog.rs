//! Is the DDS side of this process still alive?
//!
//! RustDDS 0.15 runs each participant on two threads, `RustDDS Participant
//! <id> event loop` and `RustDDS discovery thread`, and leaves either loop
//! on any error of its `poll` (and a panic ends the thread): the process
//! lives on, publishing and receiving nothing. Released 0.15.1 did so on
//! `EINTR` too, which a 50 ms SIGSTOP or a debugger attach causes; the
//! patched copy in `crates/rustdds` retries that one, and this watchdog
//! covers the rest. Nothing in the RustDDS or ros2-client API reports a
//! dead loop, but the threads' names do: Linux lists them in
//! `/proc/self/task/*/comm` (truncated to 15 bytes).
//!
//! [`DdsWatchdog`] compares those names with the ones seen at start. Where
//! `/proc` is missing (not Linux) it reports nothing, ever.

use std::path::Path;

/// Thread names (as `comm` shows them, 15 bytes) of a RustDDS participant.
const EVENT_LOOP_COMM: &str = "RustDDS Partici";
const DISCOVERY_COMM: &str = "RustDDS discove";

/// What a check found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DdsHealth {
    /// Both threads run.
    Alive,
    /// One or both are gone: nothing goes in or out any more.
    Dead {
        /// The event loop (user traffic) thread runs.
        event_loop: bool,
        /// The discovery thread runs.
        discovery: bool,
    },
    /// Cannot tell (no `/proc`, or the threads were never seen).
    Unknown,
}

/// Counts this process's RustDDS threads by name, in `task_dir`
/// (`/proc/self/task`); `None` if it cannot be read.
fn count_threads(task_dir: &Path) -> Option<(usize, usize)> {
    let mut counts = (0, 0);
    for entry in std::fs::read_dir(task_dir).ok()?.flatten() {
        let Ok(comm) = std::fs::read_to_string(entry.path().join("comm")) else {
            // The thread ended between the listing and the read.
            continue;
        };
        match comm.trim_end() {
            EVENT_LOOP_COMM => counts.0 += 1,
            DISCOVERY_COMM => counts.1 += 1,
            _ => {}
        }
    }
    Some(counts)
}

/// Watches the RustDDS threads of this process's participant.
#[derive(Debug, Clone)]
pub struct DdsWatchdog {
    task_dir: std::path::PathBuf,
    /// The counts seen when armed; `None`: cannot tell.
    armed: Option<(usize, usize)>,
}

impl DdsWatchdog {
    /// Arms the watchdog on the threads running now (call it once the
    /// participant exists).
    pub fn arm() -> DdsWatchdog {
        Self::arm_in(Path::new("/proc/self/task"))
    }

    fn arm_in(task_dir: &Path) -> DdsWatchdog {
        let armed = count_threads(task_dir).filter(|&(e, d)| e > 0 && d > 0);
        DdsWatchdog {
            task_dir: task_dir.to_path_buf(),
            armed,
        }
    }

    /// Checks the threads now (a directory listing: a few microseconds).
    pub fn check(&self) -> DdsHealth {
        let Some((e0, d0)) = self.armed else {
            return DdsHealth::Unknown;
        };
        match count_threads(&self.task_dir) {
            Some((e, d)) if e >= e0 && d >= d0 => DdsHealth::Alive,
            Some((e, d)) => DdsHealth::Dead {
                event_loop: e >= e0,
                discovery: d >= d0,
            },
            None => DdsHealth::Unknown,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn task(dir: &Path, tid: u32, comm: &str) {
        let t = dir.join(tid.to_string());
        std::fs::create_dir_all(&t).unwrap();
        std::fs::write(t.join("comm"), format!("{comm}\n")).unwrap();
    }

    #[test]
    fn a_lost_thread_is_dead_and_no_proc_is_unknown() {
        let dir = tempfile::tempdir().unwrap();
        task(dir.path(), 1, "guidance_node");
        task(dir.path(), 2, EVENT_LOOP_COMM);
        task(dir.path(), 3, DISCOVERY_COMM);
        let w = DdsWatchdog::arm_in(dir.path());
        assert_eq!(w.check(), DdsHealth::Alive);
        std::fs::remove_dir_all(dir.path().join("3")).unwrap();
        assert_eq!(
            w.check(),
            DdsHealth::Dead {
                event_loop: true,
                discovery: false
            }
        );
        let none = DdsWatchdog::arm_in(&dir.path().join("missing"));
        assert_eq!(none.check(), DdsHealth::Unknown);
    }

    #[test]
    fn a_process_without_dds_threads_cannot_tell() {
        let dir = tempfile::tempdir().unwrap();
        task(dir.path(), 1, "guidance_node");
        assert_eq!(DdsWatchdog::arm_in(dir.path()).check(), DdsHealth::Unknown);
    }
}
