//! Lossless conversions between [`ParamValue`] and
//! [`ros2_client::ParameterValue`].

pub use crate::param::{ParamValue, ParamValueError};

impl From<ParamValue> for ros2_client::ParameterValue {
    fn from(v: ParamValue) -> Self {
        use ros2_client::ParameterValue as P;
        match v {
            ParamValue::NotSet => P::NotSet,
            ParamValue::Bool(b) => P::Boolean(b),
            ParamValue::Integer(i) => P::Integer(i),
            ParamValue::Double(d) => P::Double(d),
            ParamValue::String(s) => P::String(s),
            ParamValue::ByteArray(a) => P::ByteArray(a),
            ParamValue::BoolArray(a) => P::BooleanArray(a),
            ParamValue::IntegerArray(a) => P::IntegerArray(a),
            ParamValue::DoubleArray(a) => P::DoubleArray(a),
            ParamValue::StringArray(a) => P::StringArray(a),
        }
    }
}

impl From<ros2_client::ParameterValue> for ParamValue {
    fn from(v: ros2_client::ParameterValue) -> Self {
        use ros2_client::ParameterValue as P;
        match v {
            P::NotSet => ParamValue::NotSet,
            P::Boolean(b) => ParamValue::Bool(b),
            P::Integer(i) => ParamValue::Integer(i),
            P::Double(d) => ParamValue::Double(d),
            P::String(s) => ParamValue::String(s),
            P::ByteArray(a) => ParamValue::ByteArray(a),
            P::BooleanArray(a) => ParamValue::BoolArray(a),
            P::IntegerArray(a) => ParamValue::IntegerArray(a),
            P::DoubleArray(a) => ParamValue::DoubleArray(a),
            P::StringArray(a) => ParamValue::StringArray(a),
        }
    }
}

impl From<&ros2_client::ParameterValue> for ParamValue {
    fn from(v: &ros2_client::ParameterValue) -> Self {
        ParamValue::from(v.clone())
    }
}
