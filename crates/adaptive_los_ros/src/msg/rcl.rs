//! `rcl_interfaces` and `service_msgs`: ros2-client's structs, described
//! here for their type hashes, and the service types of the parameter and
//! lifecycle services.

use ros2_client::parameters::raw;
use ros2_client::rcl_interfaces::ListParametersResult;

use super::{LifecycleState, LifecycleTransition, RosMessage, TransitionDescription};
use crate::type_description::ServiceType;

/// `rcl_interfaces/msg/Log`, as `/rosout` carries it.
pub type RosoutLog = ros2_client::Log;

impl RosMessage for RosoutLog {
    const PACKAGE: &'static str = "rcl_interfaces";
    const NAME: &'static str = "Log";
}

described!(RosoutLog, "rcl_interfaces/msg/Log", [
    stamp: nested::<super::Time>(), level: UINT8, name: STRING, msg: STRING,
    file: STRING, function: STRING, line: UINT32,
]);
described!(raw::ParameterEvent, "rcl_interfaces/msg/ParameterEvent", [
    stamp: nested::<super::Time>(), node: STRING,
    new_parameters: nested::<raw::Parameter>().sequence(),
    changed_parameters: nested::<raw::Parameter>().sequence(),
    deleted_parameters: nested::<raw::Parameter>().sequence(),
]);
described!(raw::Parameter, "rcl_interfaces/msg/Parameter", [
    name: STRING, value: nested::<raw::ParameterValue>(),
]);
described!(raw::ParameterValue, "rcl_interfaces/msg/ParameterValue", [
    type: UINT8, bool_value: BOOLEAN, integer_value: INT64, double_value: FLOAT64,
    string_value: STRING, byte_array_value: base(BYTE).sequence(),
    bool_array_value: base(BOOLEAN).sequence(), integer_array_value: base(INT64).sequence(),
    double_array_value: base(FLOAT64).sequence(), string_array_value: base(STRING).sequence(),
]);
described!(raw::ParameterDescriptor, "rcl_interfaces/msg/ParameterDescriptor", [
    name: STRING, type: UINT8, description: STRING, additional_constraints: STRING,
    read_only: BOOLEAN, dynamic_typing: BOOLEAN,
    floating_point_range: nested::<raw::FloatingPointRange>().bounded_sequence(1),
    integer_range: nested::<raw::IntegerRange>().bounded_sequence(1),
]);
described!(raw::FloatingPointRange, "rcl_interfaces/msg/FloatingPointRange", [
    from_value: FLOAT64, to_value: FLOAT64, step: FLOAT64,
]);
// ros2-client has `step: i64`; the wire is the same 8 bytes.
described!(raw::IntegerRange, "rcl_interfaces/msg/IntegerRange", [
    from_value: INT64, to_value: INT64, step: UINT64,
]);
described!(raw::SetParametersResult, "rcl_interfaces/msg/SetParametersResult", [
    successful: BOOLEAN, reason: STRING,
]);
described!(ListParametersResult, "rcl_interfaces/msg/ListParametersResult", [
    names: base(STRING).sequence(), prefixes: base(STRING).sequence(),
]);

/// A service type, its request and response as [`fields!`](crate::fields).
macro_rules! service {
    ($(#[$doc:meta])* $const:ident, $pkg:literal, $name:literal, [$($req:tt)*], [$($resp:tt)*]) => {
        $(#[$doc])*
        pub const $const: ServiceType = ServiceType {
            package: $pkg,
            name: $name,
            request: {
                #[allow(unused_imports)]
                fn f() -> Vec<crate::type_description::Field> {
                    use crate::type_description::{base, nested, type_id::*};
                    crate::fields![$($req)*]
                }
                f
            },
            response: {
                #[allow(unused_imports)]
                fn f() -> Vec<crate::type_description::Field> {
                    use crate::type_description::{base, nested, type_id::*};
                    crate::fields![$($resp)*]
                }
                f
            },
        };
    };
}

/// The service types the nodes serve.
pub mod srv {
    use super::*;

    service!(
        /// `rcl_interfaces/srv/GetParameters`.
        GET_PARAMETERS, "rcl_interfaces", "GetParameters",
        [names: base(STRING).sequence()],
        [values: nested::<raw::ParameterValue>().sequence()]
    );
    service!(
        /// `rcl_interfaces/srv/SetParameters`.
        SET_PARAMETERS, "rcl_interfaces", "SetParameters",
        [parameters: nested::<raw::Parameter>().sequence()],
        [results: nested::<raw::SetParametersResult>().sequence()]
    );
    service!(
        /// `rcl_interfaces/srv/SetParametersAtomically`.
        SET_PARAMETERS_ATOMICALLY, "rcl_interfaces", "SetParametersAtomically",
        [parameters: nested::<raw::Parameter>().sequence()],
        [result: nested::<raw::SetParametersResult>()]
    );
    service!(
        /// `rcl_interfaces/srv/ListParameters`.
        LIST_PARAMETERS, "rcl_interfaces", "ListParameters",
        [prefixes: base(STRING).sequence(), depth: UINT64],
        [result: nested::<ListParametersResult>()]
    );
    service!(
        /// `rcl_interfaces/srv/DescribeParameters`.
        DESCRIBE_PARAMETERS, "rcl_interfaces", "DescribeParameters",
        [names: base(STRING).sequence()],
        [descriptors: nested::<raw::ParameterDescriptor>().sequence()]
    );
    service!(
        /// `rcl_interfaces/srv/GetParameterTypes`.
        GET_PARAMETER_TYPES, "rcl_interfaces", "GetParameterTypes",
        [names: base(STRING).sequence()],
        [types: base(UINT8).sequence()]
    );
    service!(
        /// `lifecycle_msgs/srv/ChangeState`.
        CHANGE_STATE, "lifecycle_msgs", "ChangeState",
        [transition: nested::<LifecycleTransition>()],
        [success: BOOLEAN]
    );
    service!(
        /// `lifecycle_msgs/srv/GetState`.
        GET_STATE, "lifecycle_msgs", "GetState",
        [structure_needs_at_least_one_member: UINT8],
        [current_state: nested::<LifecycleState>()]
    );
    service!(
        /// `lifecycle_msgs/srv/GetAvailableStates`.
        GET_AVAILABLE_STATES, "lifecycle_msgs", "GetAvailableStates",
        [structure_needs_at_least_one_member: UINT8],
        [available_states: nested::<LifecycleState>().sequence()]
    );
    service!(
        /// `lifecycle_msgs/srv/GetAvailableTransitions` (also the type of
        /// `get_transition_graph`).
        GET_AVAILABLE_TRANSITIONS, "lifecycle_msgs", "GetAvailableTransitions",
        [structure_needs_at_least_one_member: UINT8],
        [available_transitions: nested::<TransitionDescription>().sequence()]
    );

    /// Every service type the nodes serve.
    pub const ALL: [&ServiceType; 10] = [
        &GET_PARAMETERS,
        &SET_PARAMETERS,
        &SET_PARAMETERS_ATOMICALLY,
        &LIST_PARAMETERS,
        &DESCRIBE_PARAMETERS,
        &GET_PARAMETER_TYPES,
        &CHANGE_STATE,
        &GET_STATE,
        &GET_AVAILABLE_STATES,
        &GET_AVAILABLE_TRANSITIONS,
    ];
}
