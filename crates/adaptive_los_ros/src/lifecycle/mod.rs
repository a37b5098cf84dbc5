//! The managed-node lifecycle of ROS 2 (design.ros2.org, "Managed nodes"),
//! with `rcl_lifecycle`'s default state machine: its states, ids, labels
//! and transitions, and the order of the transition events. Pure: the
//! node's callbacks come in as a function, the events go out as values;
//! [`services`] serves it over `lifecycle_msgs`.

pub mod services;

pub use services::{LifecycleCallback, LifecycleServices};

use super::msg::{LifecycleState, LifecycleTransition, TransitionDescription};

/// A state of the machine, with its `lifecycle_msgs/msg/State` id.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    /// `PRIMARY_STATE_UNKNOWN` (0): registered by rcl, never a node's state.
    Unknown,
    /// `PRIMARY_STATE_UNCONFIGURED` (1): created, not configured.
    Unconfigured,
    /// `PRIMARY_STATE_INACTIVE` (2): configured, not running.
    Inactive,
    /// `PRIMARY_STATE_ACTIVE` (3): running.
    Active,
    /// `PRIMARY_STATE_FINALIZED` (4): shut down.
    Finalized,
    /// `TRANSITION_STATE_CONFIGURING` (10).
    Configuring,
    /// `TRANSITION_STATE_CLEANINGUP` (11).
    CleaningUp,
    /// `TRANSITION_STATE_SHUTTINGDOWN` (12).
    ShuttingDown,
    /// `TRANSITION_STATE_ACTIVATING` (13).
    Activating,
    /// `TRANSITION_STATE_DEACTIVATING` (14).
    Deactivating,
    /// `TRANSITION_STATE_ERRORPROCESSING` (15).
    ErrorProcessing,
}

impl State {
    /// Every state, primary ones first, as `get_available_states` lists them.
    pub const ALL: [State; 11] = [
        State::Unknown,
        State::Unconfigured,
        State::Inactive,
        State::Active,
        State::Finalized,
        State::Configuring,
        State::CleaningUp,
        State::ShuttingDown,
        State::Activating,
        State::Deactivating,
        State::ErrorProcessing,
    ];

    /// The `lifecycle_msgs/msg/State` id.
    pub fn id(self) -> u8 {
        match self {
            State::Unknown => 0,
            State::Unconfigured => 1,
            State::Inactive => 2,
            State::Active => 3,
            State::Finalized => 4,
            State::Configuring => 10,
            State::CleaningUp => 11,
            State::ShuttingDown => 12,
            State::Activating => 13,
            State::Deactivating => 14,
            State::ErrorProcessing => 15,
        }
    }

    /// The label `rcl_lifecycle` gives it.
    pub fn label(self) -> &'static str {
        match self {
            State::Unknown => "unknown",
            State::Unconfigured => "unconfigured",
            State::Inactive => "inactive",
            State::Active => "active",
            State::Finalized => "finalized",
            State::Configuring => "configuring",
            State::CleaningUp => "cleaningup",
            State::ShuttingDown => "shuttingdown",
            State::Activating => "activating",
            State::Deactivating => "deactivating",
            State::ErrorProcessing => "errorprocessing",
        }
    }

    /// As a message.
    pub fn msg(self) -> LifecycleState {
        LifecycleState {
            id: self.id(),
            label: self.label().to_string(),
        }
    }
}

/// Which of the node's callbacks a transition runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Callback {
    /// `on_configure`.
    Configure,
    /// `on_cleanup`.
    Cleanup,
    /// `on_activate`.
    Activate,
    /// `on_deactivate`.
    Deactivate,
    /// `on_shutdown`.
    Shutdown,
    /// `on_error`.
    Error,
}

/// What a callback returned (`rclcpp`'s `CallbackReturn`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Done: go to the transition's goal.
    Success,
    /// Refused: go back where the transition started.
    Failure,
    /// Broke: go to error processing.
    Error,
}

/// One transition of the graph.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Transition {
    /// `lifecycle_msgs/msg/Transition` id.
    pub id: u8,
    /// Its label.
    pub label: &'static str,
    /// Where it starts.
    pub start: State,
    /// Where it leads.
    pub goal: State,
}

impl Transition {
    const fn new(id: u8, label: &'static str, start: State, goal: State) -> Transition {
        Transition {
            id,
            label,
            start,
            goal,
        }
    }

    /// As a message.
    pub fn msg(&self) -> LifecycleTransition {
        LifecycleTransition {
            id: self.id,
            label: self.label.to_string(),
        }
    }

    /// As a `lifecycle_msgs/msg/TransitionDescription`.
    pub fn description(&self) -> TransitionDescription {
        TransitionDescription {
            transition: self.msg(),
            start_state: self.start.msg(),
            goal_state: self.goal.msg(),
        }
    }
}

use State::*;

const SUCCESS: &str = "transition_success";
const FAILURE: &str = "transition_failure";
const ERROR: &str = "transition_error";

/// The default state machine of `rcl_lifecycle`: the transitions a client
/// triggers from a primary state (`configure` 1, `cleanup` 2, `activate` 3,
/// `deactivate` 4, `shutdown` 5/6/7) and those a callback's outcome takes
/// from a transition state (10-62).
pub const GRAPH: [Transition; 25] = [
    Transition::new(1, "configure", Unconfigured, Configuring),
    Transition::new(10, SUCCESS, Configuring, Inactive),
    Transition::new(11, FAILURE, Configuring, Unconfigured),
    Transition::new(12, ERROR, Configuring, ErrorProcessing),
    Transition::new(2, "cleanup", Inactive, CleaningUp),
    Transition::new(20, SUCCESS, CleaningUp, Unconfigured),
    Transition::new(21, FAILURE, CleaningUp, Inactive),
    Transition::new(22, ERROR, CleaningUp, ErrorProcessing),
    Transition::new(3, "activate", Inactive, Activating),
    Transition::new(30, SUCCESS, Activating, Active),
    Transition::new(31, FAILURE, Activating, Inactive),
    Transition::new(32, ERROR, Activating, ErrorProcessing),
    Transition::new(4, "deactivate", Active, Deactivating),
    Transition::new(40, SUCCESS, Deactivating, Inactive),
    Transition::new(41, FAILURE, Deactivating, Active),
    Transition::new(42, ERROR, Deactivating, ErrorProcessing),
    Transition::new(5, "shutdown", Unconfigured, ShuttingDown),
    Transition::new(6, "shutdown", Inactive, ShuttingDown),
    Transition::new(7, "shutdown", Active, ShuttingDown),
    Transition::new(50, SUCCESS, ShuttingDown, Finalized),
    Transition::new(51, FAILURE, ShuttingDown, Finalized),
    Transition::new(52, ERROR, ShuttingDown, ErrorProcessing),
    Transition::new(60, SUCCESS, ErrorProcessing, Unconfigured),
    Transition::new(61, FAILURE, ErrorProcessing, Finalized),
    Transition::new(62, ERROR, ErrorProcessing, Finalized),
];

/// The callback a transition state runs.
fn callback_of(state: State) -> Option<Callback> {
    Some(match state {
        Configuring => Callback::Configure,
        CleaningUp => Callback::Cleanup,
        Activating => Callback::Activate,
        Deactivating => Callback::Deactivate,
        ShuttingDown => Callback::Shutdown,
        ErrorProcessing => Callback::Error,
        _ => return None,
    })
}

/// The result transition out of `state` for `outcome`.
fn result_of(state: State, outcome: Outcome) -> Option<&'static Transition> {
    let label = match outcome {
        Outcome::Success => SUCCESS,
        Outcome::Failure => FAILURE,
        Outcome::Error => ERROR,
    };
    GRAPH.iter().find(|t| t.start == state && t.label == label)
}

/// The machine of one node.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StateMachine {
    state: State,
}

impl Default for StateMachine {
    fn default() -> Self {
        StateMachine {
            state: Unconfigured,
        }
    }
}

impl StateMachine {
    /// The state now.
    pub fn state(&self) -> State {
        self.state
    }

    /// Sets a primary state (`unconfigured`, `inactive`, `active`)
    /// directly, with no callback; other states are ignored.
    pub fn restore(&mut self, state: State) {
        if matches!(state, Unconfigured | Inactive | Active) {
            self.state = state;
        }
    }

    /// The transitions a client may trigger now (none from a transition
    /// state or from `finalized`).
    pub fn available(&self) -> Vec<Transition> {
        GRAPH
            .iter()
            .filter(|t| t.start == self.state && t.id < 10)
            .copied()
            .collect()
    }

    /// The transition a `change_state` request names, from the state now:
    /// by label when the label is not empty (as `rclcpp` does), else by id.
    pub fn find(&self, id: u8, label: &str) -> Option<Transition> {
        self.available().into_iter().find(|t| {
            if label.is_empty() {
                t.id == id
            } else {
                t.label == label
            }
        })
    }

    /// Runs `transition` (one of [`available`](Self::available)): the
    /// transition state's callback, then the result transition its outcome
    /// picks, and the error processing callback after an error. Returns
    /// every step as a transition event (in order) and whether the first
    /// callback succeeded, which is what `change_state` answers.
    pub fn run(
        &mut self,
        transition: Transition,
        mut callback: impl FnMut(Callback) -> Outcome,
    ) -> (Vec<Transition>, bool) {
        let mut events = vec![transition];
        self.state = transition.goal;
        let mut success = None;
        // A transition state runs its callback and leaves by its outcome;
        // error processing may lead on to another transition state's end.
        while let Some(cb) = callback_of(self.state) {
            let outcome = callback(cb);
            success.get_or_insert(outcome == Outcome::Success);
            let Some(next) = result_of(self.state, outcome) else {
                break;
            };
            events.push(*next);
            self.state = next.goal;
        }
        (events, success.unwrap_or(false))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn label_path(events: &[Transition]) -> Vec<(&'static str, &'static str)> {
        events.iter().map(|t| (t.label, t.goal.label())).collect()
    }

    #[test]
    fn configure_activate_deactivate_cleanup_shutdown_as_rcl() {
        let mut m = StateMachine::default();
        let ok = |_| Outcome::Success;
        let ids = |m: &StateMachine| m.available().iter().map(|t| t.id).collect::<Vec<_>>();
        assert_eq!(ids(&m), vec![1, 5]);
        let (ev, ok1) = m.run(m.find(1, "").unwrap(), ok);
        assert!(ok1);
        assert_eq!(
            label_path(&ev),
            vec![
                ("configure", "configuring"),
                ("transition_success", "inactive")
            ]
        );
        assert_eq!(ids(&m), vec![2, 3, 6]);
        m.run(m.find(0, "activate").unwrap(), ok);
        assert_eq!(m.state(), Active);
        assert_eq!(ids(&m), vec![4, 7]);
        m.run(m.find(4, "").unwrap(), ok);
        m.run(m.find(2, "").unwrap(), ok);
        assert_eq!(m.state(), Unconfigured);
        // `shutdown` by label from any primary state.
        let (ev, _) = m.run(m.find(0, "shutdown").unwrap(), ok);
        assert_eq!(ev.iter().map(|t| t.id).collect::<Vec<_>>(), vec![5, 50]);
        assert_eq!(m.state(), Finalized);
        assert!(m.available().is_empty());
        assert_eq!(m.find(1, ""), None);
    }

    #[test]
    fn failure_returns_and_error_goes_through_error_processing() {
        let mut m = StateMachine::default();
        let (ev, ok) = m.run(m.find(1, "").unwrap(), |_| Outcome::Failure);
        assert!(!ok);
        assert_eq!(m.state(), Unconfigured);
        assert_eq!(ev.last().map(|t| t.id), Some(11));
        let mut seen = Vec::new();
        let (ev, ok) = m.run(m.find(1, "").unwrap(), |cb| {
            seen.push(cb);
            if cb == Callback::Configure {
                Outcome::Error
            } else {
                Outcome::Success
            }
        });
        assert!(!ok);
        assert_eq!(seen, vec![Callback::Configure, Callback::Error]);
        assert_eq!(ev.iter().map(|t| t.id).collect::<Vec<_>>(), vec![1, 12, 60]);
        assert_eq!(m.state(), Unconfigured);
        // A transition that does not start here is not found.
        assert_eq!(m.find(3, ""), None);
        assert_eq!(m.find(0, "activate"), None);
    }

    #[test]
    fn every_state_and_transition_is_in_the_graph_once() {
        // Every state but `unknown`, which rcl registers and never enters.
        for s in State::ALL.into_iter().filter(|s| *s != Unknown) {
            assert!(GRAPH.iter().any(|t| t.start == s || t.goal == s), "{s:?}");
        }
        let mut ids: Vec<u8> = GRAPH.iter().map(|t| t.id).collect();
        ids.sort();
        ids.dedup();
        assert_eq!(ids.len(), GRAPH.len());
    }
}
