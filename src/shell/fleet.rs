//! Composition: several nodes of one binary in one process (`--fleet
//! boat1,boat2,...`), as an `rclcpp` component container hosts them.
//!
//! Each member is the node it would be in a process of its own (its name,
//! namespace, parameters, services, lifecycle, diagnostics, its own logic
//! behind its own lock), run side by side in the process's one event loop
//! (the thread a lone node's loop runs on). What they share
//! is the context: one DDS participant (or one Zenoh session) for the
//! process, so discovery grows with the processes, not with the nodes. A
//! member whose logic panics, or that fails, ends alone; the others go on,
//! and the process exits when the last one has ended (with the first
//! failure as its exit status).

use std::future::Future;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

use futures::FutureExt;

use super::NodeError;
use adaptive_los_ros::{Context, RosError, ShutdownSignals};

/// Where a node's lives take their context: a new one from the
/// environment per life (a node of its own), or the process's shared one.
pub(crate) struct ContextSource {
    enclave: Option<String>,
    shared: Option<Arc<SharedContext>>,
    /// The generation of the shared context this node's last life used
    /// (0: none yet).
    used: AtomicU64,
}

/// The context of a fleet, made by the first member that asks, and made
/// anew by the first member whose life ends with a dead DDS side (the
/// others find the new one when their own lives end).
pub(crate) struct SharedContext {
    enclave: Option<String>,
    current: tokio::sync::Mutex<Option<(u64, Context)>>,
}

impl SharedContext {
    /// A fleet's context for `enclave` (all members have one command line,
    /// so one enclave), made on first use.
    pub(crate) fn new(enclave: Option<String>) -> Arc<SharedContext> {
        Arc::new(SharedContext {
            enclave,
            current: tokio::sync::Mutex::new(None),
        })
    }

    /// A member's source of contexts.
    pub(crate) fn source(self: &Arc<SharedContext>) -> ContextSource {
        ContextSource {
            enclave: self.enclave.clone(),
            shared: Some(self.clone()),
            used: AtomicU64::new(0),
        }
    }

    /// The current context if it is newer than generation `used`, else a
    /// new one (the one `used` names died).
    async fn newer_than(&self, used: u64) -> Result<(u64, Context), RosError> {
        let mut current = self.current.lock().await;
        if let Some((generation, context)) = &*current {
            if *generation > used {
                return Ok((*generation, context.clone()));
            }
        }
        let generation = current.as_ref().map_or(0, |(g, _)| *g) + 1;
        let context =
            adaptive_los_ros::context::context_from_env_async(self.enclave.as_deref()).await?;
        *current = Some((generation, context.clone()));
        Ok((generation, context))
    }
}

impl ContextSource {
    /// A node of its own: a new context from the environment per life.
    pub(crate) fn own(enclave: Option<String>) -> ContextSource {
        ContextSource {
            enclave,
            shared: None,
            used: AtomicU64::new(0),
        }
    }

    /// The context of a new life; `None` if a signal came first (a node
    /// waiting for its Zenoh router).
    pub(crate) async fn next(
        &self,
        signals: &mut ShutdownSignals,
    ) -> Result<Option<Context>, RosError> {
        let made = async {
            match &self.shared {
                None => adaptive_los_ros::context::context_from_env_async(self.enclave.as_deref())
                    .await
                    .map_err(RosError::from),
                Some(shared) => {
                    let (generation, context) =
                        shared.newer_than(self.used.load(Ordering::Relaxed)).await?;
                    self.used.store(generation, Ordering::Relaxed);
                    Ok(context)
                }
            }
        };
        tokio::select! {
            c = made => Ok(Some(c?)),
            sig = signals.recv() => {
                log::info!("{sig:?} before the middleware was up: exiting");
                Ok(None)
            }
        }
    }
}

/// Runs the members, named by their fully qualified names, until each has
/// ended: a lone node directly (its error is the process's), a fleet side
/// by side, each behind its own `catch_unwind`, so that one member's panic
/// or failure ends that member only.
///
/// # Errors
/// The lone node's error; in a fleet, the first member's failure (logged
/// when it happened; the others ran on). A panic counts as a failure.
pub(crate) async fn run<F>(members: Vec<(String, F)>, fleet: bool) -> Result<(), NodeError>
where
    F: Future<Output = Result<(), NodeError>> + 'static,
{
    if !fleet {
        for (_, member) in members {
            member.await?;
        }
        return Ok(());
    }
    let names: Vec<String> = members.iter().map(|(n, _)| n.clone()).collect();
    log::info!("fleet of {}: {}", names.len(), names.join(", "));
    // All members in this one future, on the thread that runs the
    // runtime, as a lone node's loop is: the nodes' futures hold the
    // `!Send` borrows of their event loops, and Zenoh's blocking calls
    // (`block_in_place`) are allowed there but not in a `LocalSet`.
    // `FuturesUnordered` polls only the members that were woken. Each
    // member runs outside tokio's cooperative budget, which is per task:
    // one task's 128 operations per turn shared by 50 nodes held the
    // fleet below its rate (a member alone in its own process, or in a
    // task of its own, has a whole budget).
    let mut running_members: futures::stream::FuturesUnordered<_> = members
        .into_iter()
        .enumerate()
        .map(|(i, (_, member))| async move {
            let caught = std::panic::AssertUnwindSafe(member).catch_unwind();
            (i, tokio::task::unconstrained(caught).await)
        })
        .collect();
    let mut first_failure = None;
    while let Some((i, ended)) = futures::StreamExt::next(&mut running_members).await {
        let running = running_members.len();
        let name = &names[i];
        match ended {
            Ok(Ok(())) => log::info!("{name} ended; {running} of the fleet still run"),
            Ok(Err(e)) => {
                log::error!(
                    "{name} failed: {}; {running} of the fleet still run",
                    super::one_line(&e)
                );
                first_failure.get_or_insert(e);
            }
            Err(panic) => {
                let what = panic_text(&*panic);
                log::error!("{name} panicked: {what}; {running} of the fleet still run");
                first_failure.get_or_insert(NodeError::Panicked {
                    node: name.clone(),
                    what,
                });
            }
        }
    }
    first_failure.map_or(Ok(()), Err)
}

/// A panic's message, where it has one.
fn panic_text(panic: &(dyn std::any::Any + Send)) -> String {
    panic
        .downcast_ref::<&str>()
        .map(|s| (*s).to_string())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "(no message)".to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::pin::Pin;
    use std::sync::atomic::AtomicUsize;

    type Member = Pin<Box<dyn Future<Output = Result<(), NodeError>>>>;

    #[test]
    fn one_members_panic_or_failure_leaves_the_others_running() {
        let finished = Arc::new(AtomicUsize::new(0));
        let steady = |ticks: usize| -> Member {
            let finished = finished.clone();
            Box::pin(async move {
                for _ in 0..ticks {
                    tokio::time::sleep(std::time::Duration::from_millis(5)).await;
                }
                finished.fetch_add(1, Ordering::SeqCst);
                Ok(())
            })
        };
        let members: Vec<(String, Member)> = vec![
            ("/a/n".into(), steady(20)),
            (
                "/b/n".into(),
                Box::pin(async {
                    tokio::time::sleep(std::time::Duration::from_millis(5)).await;
                    panic!("logic bug in b")
                }),
            ),
            (
                "/c/n".into(),
                Box::pin(async { Err(NodeError::Usage("c cannot start".into())) }),
            ),
            ("/d/n".into(), steady(20)),
        ];
        let rt = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .unwrap();
        let r = rt.block_on(run(members, true));
        // Both steady members ran to their end after b and c were gone.
        assert_eq!(finished.load(Ordering::SeqCst), 2);
        // The first failure is the process's: c failed before b panicked.
        match r {
            Err(NodeError::Usage(m)) => assert_eq!(m, "c cannot start"),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn a_panic_is_reported_with_the_members_name() {
        let members: Vec<(String, Member)> = vec![
            ("/a/n".into(), Box::pin(async { Ok(()) })),
            ("/b/n".into(), Box::pin(async { panic!("bad {}", 7) })),
        ];
        let rt = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .unwrap();
        match rt.block_on(run(members, true)) {
            Err(NodeError::Panicked { node, what }) => {
                assert_eq!(node, "/b/n");
                assert_eq!(what, "bad 7");
            }
            other => panic!("{other:?}"),
        }
    }
}
