//! Lossless conversions between [`ParamValue`] and
//! [`ros2_client::ParameterValue`] (functions, not `From`: neither type is
//! this crate's).

pub use adaptive_los_params::{ParamValue, ParamValueError};

use ros2_client::ParameterValue as P;

/// A value as ros2-client carries it.
pub fn to_ros(v: ParamValue) -> P {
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

/// A value ros2-client delivered.
pub fn from_ros(v: P) -> ParamValue {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn converts_to_and_from_ros2_client() {
        let values = vec![
            ParamValue::NotSet,
            ParamValue::Bool(true),
            ParamValue::Integer(-3),
            ParamValue::Double(0.25),
            ParamValue::String("x".into()),
            ParamValue::ByteArray(vec![1, 2]),
            ParamValue::BoolArray(vec![false]),
            ParamValue::IntegerArray(vec![4, 5]),
            ParamValue::DoubleArray(vec![1.5]),
            ParamValue::StringArray(vec!["a".into()]),
        ];
        for (code, v) in values.into_iter().enumerate() {
            let r = to_ros(v.clone());
            assert_eq!(P::to_parameter_type_raw(&r), code as u8);
            assert_eq!(v.type_code(), code as u8);
            assert_eq!(from_ros(r), v);
        }
    }
}
