//! Running until SIGINT (Ctrl-C), SIGTERM or SIGHUP.
//!
//! Install the handlers *before* announcing readiness (e.g. printing a
//! "ready" line a supervisor waits for): a signal that arrives before
//! [`ShutdownSignals::install`] kills the process the default way.

use std::future::Future;

use tokio::signal::unix::{signal, Signal, SignalKind};

use super::error::RosError;

/// Which signal asked us to stop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShutdownSignal {
    /// SIGINT (Ctrl-C).
    Interrupt,
    /// SIGTERM (e.g. `kill`, `ros2 launch` shutdown, container stop).
    Terminate,
    /// SIGHUP (the terminal or SSH session went away): a clean shutdown
    /// too, as `rclcpp` and `rclpy` do not reload on it either.
    Hangup,
}

/// How [`ShutdownSignals::run_until`] / [`run_until_shutdown`] ended.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Finished<T> {
    /// The future completed with this value.
    Completed(T),
    /// A signal arrived first; the future was dropped.
    Signalled(ShutdownSignal),
}

/// Installed SIGINT, SIGTERM and SIGHUP handlers. From installation on,
/// these signals no longer terminate the process; they are delivered here.
#[derive(Debug)]
pub struct ShutdownSignals {
    interrupt: Signal,
    terminate: Signal,
    hangup: Signal,
}

fn io(what: &str) -> impl FnOnce(std::io::Error) -> RosError + '_ {
    move |source| RosError::Io {
        what: what.to_string(),
        source,
    }
}

impl ShutdownSignals {
    /// Install the handlers now. Must be called within a tokio runtime.
    pub fn install() -> Result<ShutdownSignals, RosError> {
        if tokio::runtime::Handle::try_current().is_err() {
            return Err(RosError::NoRuntime);
        }
        Ok(ShutdownSignals {
            interrupt: signal(SignalKind::interrupt())
                .map_err(io("cannot install SIGINT handler"))?,
            terminate: signal(SignalKind::terminate())
                .map_err(io("cannot install SIGTERM handler"))?,
            hangup: signal(SignalKind::hangup()).map_err(io("cannot install SIGHUP handler"))?,
        })
    }

    /// Wait for the next SIGINT, SIGTERM or SIGHUP.
    pub async fn recv(&mut self) -> ShutdownSignal {
        tokio::select! {
            _ = self.interrupt.recv() => ShutdownSignal::Interrupt,
            _ = self.terminate.recv() => ShutdownSignal::Terminate,
            _ = self.hangup.recv() => ShutdownSignal::Hangup,
        }
    }

    /// Run `fut` until it completes or a signal arrives, whichever is first.
    pub async fn run_until<F: Future>(mut self, fut: F) -> Finished<F::Output> {
        tokio::select! {
            out = fut => Finished::Completed(out),
            sig = self.recv() => Finished::Signalled(sig),
        }
    }
}

/// Wait for SIGINT, SIGTERM or SIGHUP (handlers installed on the first poll).
pub async fn wait_for_shutdown_signal() -> Result<ShutdownSignal, RosError> {
    Ok(ShutdownSignals::install()?.recv().await)
}

/// Run `fut` until it completes or SIGINT/SIGTERM/SIGHUP arrives. The handlers are
/// installed on the first poll, before `fut` is polled; use
/// [`ShutdownSignals::install`] to install them earlier.
pub async fn run_until_shutdown<F: Future>(fut: F) -> Result<Finished<F::Output>, RosError> {
    Ok(ShutdownSignals::install()?.run_until(fut).await)
}

/// Drops DDS entities one at a time, giving RustDDS's event loop a moment
/// between them: it takes reader and writer removals through channels of
/// capacity 4, and a node dropping more at once logs `Cannot remove Writer
/// ... TrySendError::Full` (and leaves the entity to the participant's end).
pub async fn drop_entities(entities: Vec<Box<dyn Send>>) {
    for e in entities {
        drop(e);
        tokio::time::sleep(std::time::Duration::from_millis(5)).await;
    }
}

/// Awaits a task that was just aborted: cancelled is its expected end; a
/// panic before the abort is a bug, logged as an ERROR rather than lost.
pub async fn reap<T>(task: tokio::task::JoinHandle<T>, what: &str) {
    if let Err(e) = task.await {
        if e.is_panic() {
            log::error!("{what} panicked: {e}");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[tokio::test]
    async fn completes_without_signal() {
        let r = run_until_shutdown(async { 7 }).await.unwrap();
        assert_eq!(r, Finished::Completed(7));
    }

    #[test]
    fn install_needs_a_runtime() {
        assert!(matches!(
            ShutdownSignals::install(),
            Err(RosError::NoRuntime)
        ));
    }
}
