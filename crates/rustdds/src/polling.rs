// Internal polling primitives for the two reactors (dp_event_loop and Discovery).
//
// Sockets are registered with mio 1.2. Everything that is not a socket — command
// queues, writer doorbells, reader commands, discovery sample readiness — shares
// one `Waker` per poll. `wake()` is coalesced, so the token only means "drain
// the queues": the sender enqueues the payload (or entity id) and then wakes.
// Timers are an in-loop deadline map. The poll timeout is the sooner of the next
// deadline and the loop's idle cap. Nothing here is registered as a mio 0.6
// `Evented` source; user-visible sample and status channels stay mio-extras.

use std::{
  collections::BTreeMap,
  sync::{
    atomic::{AtomicBool, Ordering},
    mpsc, Arc, OnceLock,
  },
  time::{Duration, Instant},
};

use mio1::{Poll, Token, Waker};

use crate::structure::guid::EntityId;

/// One waker for one `Poll`. Share clones freely. `wake` before [`install`](Self::install)
/// is a no-op; the event loop drains its queues once after installing so anything
/// enqueued earlier is still observed.
///
/// PATCH(coalesced-loop-wake): a wake while an earlier one is still pending
/// (not yet followed by [`disarm`](Self::disarm)) writes nothing. Every
/// DataWriter write rings this waker, and each ring was one write(2) to the
/// eventfd: a node that publishes nine topics per step made nine syscalls,
/// eight of them while the loop was already due to wake. The loop disarms before it
/// drains its queues, so anything queued after a skipped wake is drained.
#[derive(Clone)]
pub(crate) struct LoopWaker {
  slot: Arc<OnceLock<Waker>>,
  pending: Arc<AtomicBool>,
}

impl LoopWaker {
  pub(crate) fn new() -> Self {
    Self {
      slot: Arc::new(OnceLock::new()),
      pending: Arc::new(AtomicBool::new(false)),
    }
  }

  /// Register the single waker of `poll` under `token`. Debug builds assert this
  /// happens once: mio 1.2 allows only one `Waker` per `Poll`.
  pub(crate) fn install(&self, poll: &Poll, token: Token) -> std::io::Result<()> {
    let waker = Waker::new(poll.registry(), token)?;
    if self.slot.set(waker).is_err() {
      debug_assert!(false, "LoopWaker::install called twice for one poll");
    }
    Ok(())
  }

  pub(crate) fn wake(&self) {
    if self.slot.get().is_some() && defer_on_this_thread(self) {
      return; // PATCH(batched-writes): rung when the batch ends
    }
    self.wake_now();
  }

  fn wake_now(&self) {
    if let Some(waker) = self.slot.get() {
      if self.pending.swap(true, Ordering::AcqRel) {
        return; // PATCH(coalesced-loop-wake): the loop is due to wake anyway
      }
      if let Err(e) = waker.wake() {
        self.pending.store(false, Ordering::Release);
        log::debug!("LoopWaker::wake: {e}");
      }
    }
  }

  /// PATCH(coalesced-loop-wake): the loop calls this before it drains its
  /// queues; the next `wake` after it writes to the poll again. The swap
  /// (acquire) makes every item queued before a skipped wake visible to the
  /// drain that follows.
  pub(crate) fn disarm(&self) {
    self.pending.swap(false, Ordering::AcqRel);
  }
}

// PATCH(batched-writes): the loops to wake when this thread's batch ends;
// `None` outside a batch.
thread_local! {
  static BATCH: std::cell::RefCell<Option<Vec<LoopWaker>>> = const { std::cell::RefCell::new(None) };
}

/// PATCH(batched-writes): rings now what this thread's batch holds back
/// (the batch goes on). A writer about to wait for room in its send window
/// calls this first: the samples it waits on may be the batch's own, not yet
/// sent.
pub(crate) fn ring_batched_wakes() {
  let deferred = BATCH.with(|batch| batch.borrow_mut().as_mut().map(std::mem::take));
  for waker in deferred.into_iter().flatten() {
    waker.wake_now();
  }
}

fn defer_on_this_thread(waker: &LoopWaker) -> bool {
  BATCH.with(|batch| match batch.borrow_mut().as_mut() {
    Some(deferred) => {
      if !deferred.iter().any(|w| Arc::ptr_eq(&w.slot, &waker.slot)) {
        deferred.push(waker.clone());
      }
      true
    }
    None => false,
  })
}

/// PATCH(batched-writes): runs `f` with the event-loop wakes of this
/// thread's writes held back, and rings each loop once when `f` returns
/// (or panics). A node publishing several topics per step otherwise woke
/// the event loop at its first write, and on a busy CPU the loop preempted
/// the node there and again at each later write. The samples are admitted
/// as they are written; only their transmission waits for the batch's end.
/// Nested batches join the outer one.
pub fn batched_writes<R>(f: impl FnOnce() -> R) -> R {
  // Rings the held-back wakes at the end of the outermost batch, also when
  // `f` unwinds.
  struct Ring;
  impl Drop for Ring {
    fn drop(&mut self) {
      let deferred = BATCH.with(|batch| batch.borrow_mut().take());
      for waker in deferred.into_iter().flatten() {
        waker.wake_now();
      }
    }
  }
  let nested = BATCH.with(|batch| batch.borrow().is_some());
  if nested {
    return f(); // an outer batch keeps collecting
  }
  BATCH.with(|batch| *batch.borrow_mut() = Some(Vec::new()));
  let _ring = Ring;
  f()
}

/// Bounded queue whose send wakes `waker`'s poll.
pub(crate) struct WakeSender<T> {
  tx: mpsc::SyncSender<T>,
  waker: LoopWaker,
}

impl<T> Clone for WakeSender<T> {
  fn clone(&self) -> Self {
    Self {
      tx: self.tx.clone(),
      waker: self.waker.clone(),
    }
  }
}

impl<T> WakeSender<T> {
  pub(crate) fn try_send(&self, value: T) -> Result<(), mpsc::TrySendError<T>> {
    match self.tx.try_send(value) {
      Ok(()) => {
        self.waker.wake();
        Ok(())
      }
      Err(e) => Err(e),
    }
  }

  pub(crate) fn send(&self, value: T) -> Result<(), mpsc::SendError<T>> {
    match self.tx.send(value) {
      Ok(()) => {
        self.waker.wake();
        Ok(())
      }
      Err(e) => Err(e),
    }
  }

  /// Retry a full bounded send for a short time. Wakes the poll on success.
  pub(crate) fn try_send_timeout(
    &self,
    value: T,
    timeout: Duration,
  ) -> Result<(), mpsc::TrySendError<T>> {
    let mut value = value;
    match self.try_send(value) {
      Ok(()) => Ok(()),
      Err(mpsc::TrySendError::Disconnected(v)) => Err(mpsc::TrySendError::Disconnected(v)),
      Err(mpsc::TrySendError::Full(v)) => {
        value = v;
        let start = Instant::now();
        let mut delay = Duration::from_micros(1);
        while start.elapsed() < timeout {
          std::thread::sleep(delay);
          match self.try_send(value) {
            Ok(()) => return Ok(()),
            Err(mpsc::TrySendError::Full(v)) => {
              value = v;
              delay = (delay * 2).min(Duration::from_millis(2));
            }
            Err(other) => return Err(other),
          }
        }
        Err(mpsc::TrySendError::Full(value))
      }
    }
  }
}

pub(crate) struct WakeReceiver<T> {
  rx: mpsc::Receiver<T>,
}

impl<T> WakeReceiver<T> {
  pub(crate) fn try_recv(&self) -> Result<T, mpsc::TryRecvError> {
    self.rx.try_recv()
  }
}

pub(crate) fn wake_channel<T>(
  capacity: usize,
  waker: &LoopWaker,
) -> (WakeSender<T>, WakeReceiver<T>) {
  let (tx, rx) = mpsc::sync_channel(capacity);
  (
    WakeSender {
      tx,
      waker: waker.clone(),
    },
    WakeReceiver { rx },
  )
}

/// Unbounded queue whose send wakes `waker`'s poll. Used for stop commands.
#[derive(Clone)]
pub(crate) struct WakeUnboundedSender<T> {
  tx: mpsc::Sender<T>,
  waker: LoopWaker,
}

impl<T> WakeUnboundedSender<T> {
  pub(crate) fn send(&self, value: T) -> Result<(), mpsc::SendError<T>> {
    match self.tx.send(value) {
      Ok(()) => {
        self.waker.wake();
        Ok(())
      }
      Err(e) => Err(e),
    }
  }
}

pub(crate) fn wake_channel_unbounded<T>(
  waker: &LoopWaker,
) -> (WakeUnboundedSender<T>, WakeReceiver<T>) {
  let (tx, rx) = mpsc::channel();
  (
    WakeUnboundedSender {
      tx,
      waker: waker.clone(),
    },
    WakeReceiver { rx },
  )
}

/// Unbounded "something became ready" queue. The payload is the reason (an
/// entity id or a discovery token). Duplicate reasons in one drain are collapsed.
#[derive(Clone)]
pub(crate) struct ReadySender<T> {
  tx: mpsc::Sender<T>,
  waker: LoopWaker,
}

impl<T> ReadySender<T> {
  pub(crate) fn waker(&self) -> LoopWaker {
    self.waker.clone()
  }

  pub(crate) fn notify(&self, value: T) {
    if self.tx.send(value).is_ok() {
      self.waker.wake();
    }
  }
}

pub(crate) struct ReadyReceiver<T> {
  rx: mpsc::Receiver<T>,
}

impl<T: Eq> ReadyReceiver<T> {
  /// Drain every queued reason, keeping the first occurrence of each.
  pub(crate) fn drain_unique(&self) -> Vec<T> {
    let mut out = Vec::new();
    while let Ok(value) = self.rx.try_recv() {
      if !out.contains(&value) {
        out.push(value);
      }
    }
    out
  }
}

pub(crate) fn ready_channel<T>(waker: &LoopWaker) -> (ReadySender<T>, ReadyReceiver<T>) {
  let (tx, rx) = mpsc::channel();
  (
    ReadySender {
      tx,
      waker: waker.clone(),
    },
    ReadyReceiver { rx },
  )
}

/// Bounded command queue plus a shared ready-queue of entity ids. A successful
/// send records `entity_id` so the event loop, which has only one waker, knows
/// which endpoint to drain.
/// Reader commands are not sent today (`ResetRequestedDeadlineStatus` is
/// unimplemented). The sender stays so a future send still wakes the right
/// reader.
#[allow(dead_code)]
#[derive(Clone)]
pub(crate) struct BoundSender<T> {
  tx: WakeSender<T>,
  ready: ReadySender<EntityId>,
  entity_id: EntityId,
}

#[allow(dead_code)]
impl<T> BoundSender<T> {
  pub(crate) fn new(tx: WakeSender<T>, ready: ReadySender<EntityId>, entity_id: EntityId) -> Self {
    Self {
      tx,
      ready,
      entity_id,
    }
  }

  pub(crate) fn try_send(&self, value: T) -> Result<(), mpsc::TrySendError<T>> {
    self.tx.try_send(value)?;
    self.ready.notify(self.entity_id);
    Ok(())
  }
}

/// Writer doorbell. Ringing enqueues the writer's entity id and wakes the
/// participant poll. Replaces the mio 0.6 `Registration` previously registered
/// under the writer token.
#[derive(Clone)]
pub(crate) struct Doorbell {
  entity_id: EntityId,
  ready: ReadySender<EntityId>,
}

impl Doorbell {
  pub(crate) fn new(entity_id: EntityId, ready: ReadySender<EntityId>) -> Self {
    Self { entity_id, ready }
  }

  pub(crate) fn ring(&self) {
    self.ready.notify(self.entity_id);
  }
}

/// In-loop deadlines. Not registered with `Poll`. `set_timeout` / `poll` keep
/// the call pattern readers, writers, and tests already use. Deadlines are
/// absolute `Instant`s, so there is no timer-wheel tick to round them up.
pub(crate) struct Timer<E> {
  next_id: u64,
  deadlines: BTreeMap<(Instant, u64), E>,
}

impl<E> Timer<E> {
  pub(crate) fn new() -> Self {
    Self {
      next_id: 0,
      deadlines: BTreeMap::new(),
    }
  }

  pub(crate) fn set_timeout(&mut self, delay: Duration, event: E) {
    let when = Instant::now()
      .checked_add(delay)
      .unwrap_or_else(Instant::now);
    let id = self.next_id;
    self.next_id = self.next_id.wrapping_add(1);
    self.deadlines.insert((when, id), event);
  }

  /// The earliest event whose deadline has passed, if any.
  pub(crate) fn poll(&mut self) -> Option<E> {
    let key = *self.deadlines.keys().next()?;
    if key.0 <= Instant::now() {
      self.deadlines.remove(&key)
    } else {
      None
    }
  }

  pub(crate) fn next_deadline(&self) -> Option<Instant> {
    self.deadlines.keys().next().map(|(when, _)| *when)
  }
}

pub(crate) type SharedTimer<E> = std::rc::Rc<std::cell::RefCell<Timer<E>>>;

pub(crate) fn new_shared_timer<E>() -> SharedTimer<E> {
  std::rc::Rc::new(std::cell::RefCell::new(Timer::new()))
}

/// Poll timeout: the sooner of `deadline` and `cap`. A deadline already due
/// yields a zero timeout so the loop drains it immediately.
pub(crate) fn timeout_until(deadline: Option<Instant>, cap: Duration) -> Duration {
  match deadline {
    Some(when) => {
      let now = Instant::now();
      if when <= now {
        Duration::ZERO
      } else {
        (when - now).min(cap)
      }
    }
    None => cap,
  }
}

#[cfg(test)]
mod tests {
  // PATCH(coalesced-loop-wake): tests.
  use super::*;

  fn woke(poll: &mut Poll) -> bool {
    let mut events = mio1::Events::with_capacity(4);
    poll.poll(&mut events, Some(Duration::from_millis(50))).unwrap();
    !events.is_empty()
  }

  #[test]
  fn wakes_coalesce_until_the_loop_disarms() {
    let mut poll = Poll::new().unwrap();
    let waker = LoopWaker::new();
    waker.wake(); // before install: nothing, and nothing left pending
    waker.install(&poll, Token(1)).unwrap();
    waker.wake();
    assert!(woke(&mut poll));
    waker.wake(); // still pending: no second write
    assert!(!woke(&mut poll));
    waker.disarm();
    waker.wake();
    assert!(woke(&mut poll), "a wake after disarm reaches the poll");
  }

  // PATCH(batched-writes)
  #[test]
  fn a_batch_rings_each_loop_once_when_it_ends() {
    let mut poll = Poll::new().unwrap();
    let waker = LoopWaker::new();
    waker.install(&poll, Token(1)).unwrap();
    let (tx, rx) = wake_channel::<u32>(8, &waker);
    batched_writes(|| {
      tx.try_send(1).unwrap();
      batched_writes(|| tx.try_send(2).unwrap()); // joins the outer batch
      assert!(!woke(&mut poll), "nothing rung inside the batch");
    });
    assert!(woke(&mut poll), "rung once the batch ended");
    waker.disarm();
    assert_eq!((rx.try_recv().ok(), rx.try_recv().ok()), (Some(1), Some(2)));
    // A batch that unwinds still rings.
    let unwound = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
      batched_writes(|| {
        tx.try_send(3).unwrap();
        panic!("in the batch");
      })
    }));
    assert!(unwound.is_err());
    assert!(woke(&mut poll));
    tx.try_send(4).unwrap();
    waker.disarm(); // outside a batch, wakes are immediate again
    assert_eq!(rx.try_recv().ok(), Some(3));
  }

  #[test]
  fn an_item_queued_behind_a_skipped_wake_is_drained_after_disarm() {
    let mut poll = Poll::new().unwrap();
    let waker = LoopWaker::new();
    waker.install(&poll, Token(1)).unwrap();
    let (tx, rx) = wake_channel::<u32>(8, &waker);
    tx.try_send(1).unwrap();
    tx.try_send(2).unwrap(); // its wake is skipped
    assert!(woke(&mut poll));
    waker.disarm();
    assert_eq!(rx.try_recv().ok(), Some(1));
    assert_eq!(rx.try_recv().ok(), Some(2));
    tx.try_send(3).unwrap();
    assert!(woke(&mut poll));
  }
}
