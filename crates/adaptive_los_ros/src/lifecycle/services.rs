//! The `lifecycle_msgs` interface of a managed node: `change_state`,
//! `get_state`, `get_available_states`, `get_available_transitions`,
//! `get_transition_graph` under the node's name, and the
//! `transition_event` topic, around a [`StateMachine`].

use crate::middleware::{Publisher, Server};
use futures::StreamExt;

use super::{Callback, Outcome, State, StateMachine, Transition, GRAPH};
use crate::endpoints::{create_server, reply};
use crate::msg::srv;
use crate::msg::{
    ChangeStateRequest, ChangeStateResponse, EmptyRequest, GetAvailableStatesResponse,
    GetAvailableTransitionsResponse, GetStateResponse, TransitionEvent,
};
use crate::{qos, RosError, RosNode};

/// The node's answer to a callback.
pub type LifecycleCallback = Box<dyn FnMut(Callback) -> Outcome + Send>;

/// The five services and the event topic of one managed node.
pub struct LifecycleServices {
    machine: StateMachine,
    change_state: Server<ChangeStateRequest, ChangeStateResponse>,
    get_state: Server<EmptyRequest, GetStateResponse>,
    get_available_states: Server<EmptyRequest, GetAvailableStatesResponse>,
    get_available_transitions: Server<EmptyRequest, GetAvailableTransitionsResponse>,
    get_transition_graph: Server<EmptyRequest, GetAvailableTransitionsResponse>,
    events: Publisher<TransitionEvent>,
    clock: crate::NodeClock,
    fqn: String,
}

impl LifecycleServices {
    /// The interface of `node`, in state `unconfigured`.
    ///
    /// # Errors
    /// An entity cannot be created.
    pub fn new(node: &mut RosNode) -> Result<LifecycleServices, RosError> {
        let fqn = node.fully_qualified_name();
        let events = node.create_publisher("~/transition_event", qos::publisher())?;
        let clock = node.clock();
        let n = node.node_mut();
        Ok(LifecycleServices {
            machine: StateMachine::default(),
            change_state: create_server(n, &fqn, "change_state", &srv::CHANGE_STATE)?,
            get_state: create_server(n, &fqn, "get_state", &srv::GET_STATE)?,
            get_available_states: create_server(
                n,
                &fqn,
                "get_available_states",
                &srv::GET_AVAILABLE_STATES,
            )?,
            get_available_transitions: create_server(
                n,
                &fqn,
                "get_available_transitions",
                &srv::GET_AVAILABLE_TRANSITIONS,
            )?,
            // rcl_lifecycle serves the graph with this type too.
            get_transition_graph: create_server(
                n,
                &fqn,
                "get_transition_graph",
                &srv::GET_AVAILABLE_TRANSITIONS,
            )?,
            events,
            clock,
            fqn,
        })
    }

    /// The state now.
    pub fn state(&self) -> State {
        self.machine.state()
    }

    /// Puts the machine in the primary state `state` without running a
    /// transition or publishing events: a node whose DDS side was rebuilt
    /// is still where it was. Other states are ignored.
    pub fn restore(&mut self, state: State) {
        self.machine.restore(state);
    }

    /// Runs the transition `label` from the state now (the node's own
    /// start, `autostart`), publishing its events.
    ///
    /// # Returns
    /// Whether it exists here and its callback succeeded.
    pub fn trigger(&mut self, label: &str, callback: &mut LifecycleCallback) -> bool {
        match self.machine.find(0, label) {
            Some(t) => self.run(t, callback),
            None => false,
        }
    }

    fn run(&mut self, t: Transition, callback: &mut LifecycleCallback) -> bool {
        let (events, success) = self.machine.run(t, callback);
        let timestamp = self
            .clock
            .now_secs()
            .map_or(0, |s| (s.max(0.0) * 1e9) as u64);
        for e in events {
            let msg = TransitionEvent {
                timestamp,
                transition: e.msg(),
                start_state: e.start.msg(),
                goal_state: e.goal.msg(),
            };
            if let Err(err) = self.events.publish(msg) {
                log::warn!("{}: cannot publish transition_event: {err}", self.fqn);
            }
        }
        log::info!(
            "{}: lifecycle {} -> {} ({})",
            self.fqn,
            t.label,
            self.machine.state().label(),
            if success { "done" } else { "refused" }
        );
        success
    }

    /// Answers requests until the node is dropped; `finalized` is called
    /// once the node reaches `finalized`.
    pub async fn serve(mut self, mut callback: LifecycleCallback, finalized: impl FnOnce()) {
        let mut finalized = Some(finalized);
        let fqn = self.fqn.clone();
        let warn = |what: &str, e: &dyn std::fmt::Display| log::warn!("{fqn}: {what}: {e}");
        loop {
            if self.machine.state() == State::Finalized {
                if let Some(f) = finalized.take() {
                    f();
                }
            }
            // Requests are taken one at a time: a transition runs to its end
            // before the next request is read.
            let request = {
                let mut change = self.change_state.requests();
                let mut get = self.get_state.requests();
                let mut states = self.get_available_states.requests();
                let mut transitions = self.get_available_transitions.requests();
                let mut graph = self.get_transition_graph.requests();
                futures::select! {
                    r = change.select_next_some() => Request::Change(r),
                    r = get.select_next_some() => Request::Get(r),
                    r = states.select_next_some() => Request::States(r),
                    r = transitions.select_next_some() => Request::Transitions(r),
                    r = graph.select_next_some() => Request::Graph(r),
                    complete => return,
                }
            };
            match request {
                Request::Change(Ok((id, req))) => {
                    let t = &req.transition;
                    let success = match self.machine.find(t.id, &t.label) {
                        Some(found) => self.run(found, &mut callback),
                        None => {
                            log::warn!(
                                "{}: no lifecycle transition {} ({}) from {}",
                                self.fqn,
                                t.id,
                                t.label,
                                self.machine.state().label()
                            );
                            false
                        }
                    };
                    reply(
                        &self.change_state,
                        id,
                        ChangeStateResponse { success },
                        &fqn,
                        "change_state",
                    )
                    .await;
                }
                Request::Get(Ok((id, _))) => {
                    let r = GetStateResponse {
                        current_state: self.machine.state().msg(),
                    };
                    reply(&self.get_state, id, r, &fqn, "get_state").await;
                }
                Request::States(Ok((id, _))) => {
                    let r = GetAvailableStatesResponse {
                        available_states: State::ALL.iter().map(|s| s.msg()).collect(),
                    };
                    reply(
                        &self.get_available_states,
                        id,
                        r,
                        &fqn,
                        "get_available_states",
                    )
                    .await;
                }
                Request::Transitions(Ok((id, _))) => {
                    let r = GetAvailableTransitionsResponse {
                        available_transitions: self
                            .machine
                            .available()
                            .iter()
                            .map(Transition::description)
                            .collect(),
                    };
                    reply(
                        &self.get_available_transitions,
                        id,
                        r,
                        &fqn,
                        "get_available_transitions",
                    )
                    .await;
                }
                Request::Graph(Ok((id, _))) => {
                    let r = GetAvailableTransitionsResponse {
                        available_transitions: GRAPH.iter().map(Transition::description).collect(),
                    };
                    reply(
                        &self.get_transition_graph,
                        id,
                        r,
                        &fqn,
                        "get_transition_graph",
                    )
                    .await;
                }
                Request::Change(Err(e))
                | Request::Get(Err(e))
                | Request::States(Err(e))
                | Request::Transitions(Err(e))
                | Request::Graph(Err(e)) => warn("lifecycle request", &e),
            }
        }
    }
}

type Received<T> = crate::middleware::Request<T>;

enum Request {
    Change(Received<ChangeStateRequest>),
    Get(Received<EmptyRequest>),
    States(Received<EmptyRequest>),
    Transitions(Received<EmptyRequest>),
    Graph(Received<EmptyRequest>),
}
