//! ROS 2 parameter values, independent of the middleware.
//!
//! [`ParamValue`] mirrors `rcl_interfaces/msg/ParameterValue` (the ROS
//! layer converts it losslessly to and from `ros2_client::ParameterValue`,
//! and tests that there).
//! It can be parsed from YAML the way `rcl` parses `-p name:=value`
//! command-line overrides and `--params-file` entries.

use std::fmt;

use serde_yaml_ng::Value as Yaml;

/// Why a YAML value could not become a [`ParamValue`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ParamValueError {
    /// The text is not valid YAML.
    #[error("invalid YAML value {text:?}: {reason}")]
    Yaml {
        /// The text that failed to parse.
        text: String,
        /// Parser message.
        reason: String,
    },
    /// A YAML `null` / empty value has no parameter type.
    #[error("a null/empty value cannot be a parameter value")]
    Null,
    /// An empty sequence `[]` has no element type, so no parameter type.
    #[error("an empty array has no element type and cannot be a parameter value")]
    EmptyArray,
    /// Array elements of different (non-numeric) types.
    #[error("array elements must all have the same type (found {first} and {other})")]
    MixedArray {
        /// Type of the first element.
        first: &'static str,
        /// Type of an offending element.
        other: &'static str,
    },
    /// Nested sequences, maps inside arrays, tagged values, and the like.
    #[error("unsupported parameter value: {0}")]
    Unsupported(String),
}

/// A ROS 2 parameter value (`rcl_interfaces/msg/ParameterValue`).
#[derive(Debug, Clone, PartialEq, Default)]
pub enum ParamValue {
    /// `PARAMETER_NOT_SET`: no value (deletes a parameter when set).
    #[default]
    NotSet,
    /// `PARAMETER_BOOL`.
    Bool(bool),
    /// `PARAMETER_INTEGER`.
    Integer(i64),
    /// `PARAMETER_DOUBLE`.
    Double(f64),
    /// `PARAMETER_STRING`.
    String(String),
    /// `PARAMETER_BYTE_ARRAY`.
    ByteArray(Vec<u8>),
    /// `PARAMETER_BOOL_ARRAY`.
    BoolArray(Vec<bool>),
    /// `PARAMETER_INTEGER_ARRAY`.
    IntegerArray(Vec<i64>),
    /// `PARAMETER_DOUBLE_ARRAY`.
    DoubleArray(Vec<f64>),
    /// `PARAMETER_STRING_ARRAY`.
    StringArray(Vec<String>),
}

impl ParamValue {
    /// The ROS name of this value's type, e.g. `"double"` or `"string_array"`.
    pub fn type_name(&self) -> &'static str {
        match self {
            ParamValue::NotSet => "not_set",
            ParamValue::Bool(_) => "bool",
            ParamValue::Integer(_) => "integer",
            ParamValue::Double(_) => "double",
            ParamValue::String(_) => "string",
            ParamValue::ByteArray(_) => "byte_array",
            ParamValue::BoolArray(_) => "bool_array",
            ParamValue::IntegerArray(_) => "integer_array",
            ParamValue::DoubleArray(_) => "double_array",
            ParamValue::StringArray(_) => "string_array",
        }
    }

    /// `rcl_interfaces/msg/ParameterType` code (0 = not set … 9 = string array).
    pub fn type_code(&self) -> u8 {
        match self {
            ParamValue::NotSet => 0,
            ParamValue::Bool(_) => 1,
            ParamValue::Integer(_) => 2,
            ParamValue::Double(_) => 3,
            ParamValue::String(_) => 4,
            ParamValue::ByteArray(_) => 5,
            ParamValue::BoolArray(_) => 6,
            ParamValue::IntegerArray(_) => 7,
            ParamValue::DoubleArray(_) => 8,
            ParamValue::StringArray(_) => 9,
        }
    }

    /// `true` when both values have the same parameter type.
    pub fn same_type(&self, other: &ParamValue) -> bool {
        self.type_code() == other.type_code()
    }

    /// The value as a bool, if it is one.
    pub fn as_bool(&self) -> Option<bool> {
        match self {
            ParamValue::Bool(b) => Some(*b),
            _ => None,
        }
    }

    /// The value as an integer, if it is one.
    pub fn as_i64(&self) -> Option<i64> {
        match self {
            ParamValue::Integer(i) => Some(*i),
            _ => None,
        }
    }

    /// The value as a double; integers are widened (`5` reads as `5.0`).
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            ParamValue::Double(d) => Some(*d),
            ParamValue::Integer(i) => Some(*i as f64),
            _ => None,
        }
    }

    /// The value as a string slice, if it is a string.
    pub fn as_str(&self) -> Option<&str> {
        match self {
            ParamValue::String(s) => Some(s),
            _ => None,
        }
    }

    /// The value as a double array; integer arrays are widened.
    pub fn as_f64_array(&self) -> Option<Vec<f64>> {
        match self {
            ParamValue::DoubleArray(v) => Some(v.clone()),
            ParamValue::IntegerArray(v) => Some(v.iter().map(|i| *i as f64).collect()),
            _ => None,
        }
    }

    /// Convert `self` to the type of `template` where ROS users would expect
    /// it to work: an integer where a double is expected (`-p gain:=2` for a
    /// double parameter) and an integer array where a double array is
    /// expected. Any other type difference is returned unchanged, so the
    /// caller can reject it.
    pub fn coerce_like(self, template: &ParamValue) -> ParamValue {
        match (template, self) {
            (ParamValue::Double(_), ParamValue::Integer(i)) => ParamValue::Double(i as f64),
            (ParamValue::DoubleArray(_), ParamValue::IntegerArray(v)) => {
                ParamValue::DoubleArray(v.into_iter().map(|i| i as f64).collect())
            }
            (_, value) => value,
        }
    }

    /// Parse a command-line value (`-p name:=VALUE`) as YAML, like `rcl`:
    /// `true`, `42`, `4.2`, `abc`, `"42"` (a string), `[1.0, 2.0]`.
    ///
    /// An empty text is the empty string (ROS does the same).
    pub fn parse_yaml(text: &str) -> Result<ParamValue, ParamValueError> {
        if text.trim().is_empty() {
            return Ok(ParamValue::String(String::new()));
        }
        let yaml: Yaml = serde_yaml_ng::from_str(text).map_err(|e| ParamValueError::Yaml {
            text: text.to_string(),
            reason: e.to_string(),
        })?;
        ParamValue::from_yaml(&yaml)
    }

    /// Convert a YAML scalar or sequence of scalars.
    ///
    /// Sequences must be homogeneous; a mix of integers and doubles becomes a
    /// double array. Maps are not values (a params file flattens them into
    /// dotted names before calling this).
    pub fn from_yaml(yaml: &Yaml) -> Result<ParamValue, ParamValueError> {
        match yaml {
            Yaml::Null => Err(ParamValueError::Null),
            Yaml::Bool(b) => Ok(ParamValue::Bool(*b)),
            Yaml::Number(n) => Ok(number_value(n)),
            Yaml::String(s) => Ok(ParamValue::String(s.clone())),
            Yaml::Sequence(items) => array_value(items),
            Yaml::Mapping(_) => Err(ParamValueError::Unsupported(
                "a map is not a parameter value".to_string(),
            )),
            Yaml::Tagged(t) => Err(ParamValueError::Unsupported(format!(
                "tagged YAML value {}",
                t.tag
            ))),
        }
    }
}

fn number_value(n: &serde_yaml_ng::Number) -> ParamValue {
    if let Some(i) = n.as_i64() {
        ParamValue::Integer(i)
    } else {
        // u64 beyond i64 or a float: as a double, like rcl.
        ParamValue::Double(n.as_f64().unwrap_or(f64::NAN))
    }
}

fn scalar_kind(y: &Yaml) -> &'static str {
    match y {
        Yaml::Null => "null",
        Yaml::Bool(_) => "bool",
        Yaml::Number(n) if n.as_i64().is_some() => "integer",
        Yaml::Number(_) => "double",
        Yaml::String(_) => "string",
        Yaml::Sequence(_) => "array",
        Yaml::Mapping(_) => "map",
        Yaml::Tagged(_) => "tagged",
    }
}

fn array_value(items: &[Yaml]) -> Result<ParamValue, ParamValueError> {
    let Some(first) = items.first() else {
        return Err(ParamValueError::EmptyArray);
    };
    let first_kind = scalar_kind(first);
    let numeric = |k: &str| k == "integer" || k == "double";
    let mut any_double = false;
    for item in items {
        let kind = scalar_kind(item);
        match kind {
            "null" | "array" | "map" | "tagged" => {
                return Err(ParamValueError::Unsupported(format!(
                    "array element of type {kind}"
                )))
            }
            _ => {}
        }
        if kind == "double" {
            any_double = true;
        }
        if kind != first_kind && !(numeric(kind) && numeric(first_kind)) {
            return Err(ParamValueError::MixedArray {
                first: first_kind,
                other: kind,
            });
        }
    }
    Ok(match first_kind {
        "bool" => ParamValue::BoolArray(items.iter().filter_map(Yaml::as_bool).collect()),
        "string" => ParamValue::StringArray(
            items
                .iter()
                .filter_map(|y| y.as_str().map(str::to_string))
                .collect(),
        ),
        _ if any_double => ParamValue::DoubleArray(
            items
                .iter()
                .filter_map(|y| match y {
                    Yaml::Number(n) => n.as_f64(),
                    _ => None,
                })
                .collect(),
        ),
        _ => ParamValue::IntegerArray(items.iter().filter_map(Yaml::as_i64).collect()),
    })
}

impl fmt::Display for ParamValue {
    /// YAML-like text, as `ros2 param get` would print the value.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fn list<T: fmt::Display>(f: &mut fmt::Formatter<'_>, v: &[T]) -> fmt::Result {
            write!(f, "[")?;
            for (i, x) in v.iter().enumerate() {
                if i > 0 {
                    write!(f, ", ")?;
                }
                write!(f, "{x}")?;
            }
            write!(f, "]")
        }
        match self {
            ParamValue::NotSet => write!(f, "<not set>"),
            ParamValue::Bool(b) => write!(f, "{b}"),
            ParamValue::Integer(i) => write!(f, "{i}"),
            ParamValue::Double(d) => write!(f, "{d:?}"),
            ParamValue::String(s) => write!(f, "{s}"),
            ParamValue::ByteArray(v) => list(f, v),
            ParamValue::BoolArray(v) => list(f, v),
            ParamValue::IntegerArray(v) => list(f, v),
            ParamValue::DoubleArray(v) => {
                let v: Vec<String> = v.iter().map(|d| format!("{d:?}")).collect();
                list(f, &v)
            }
            ParamValue::StringArray(v) => list(f, v),
        }
    }
}

impl From<bool> for ParamValue {
    fn from(b: bool) -> Self {
        ParamValue::Bool(b)
    }
}
impl From<i64> for ParamValue {
    fn from(i: i64) -> Self {
        ParamValue::Integer(i)
    }
}
impl From<i32> for ParamValue {
    fn from(i: i32) -> Self {
        ParamValue::Integer(i64::from(i))
    }
}
impl From<f64> for ParamValue {
    fn from(d: f64) -> Self {
        ParamValue::Double(d)
    }
}
impl From<&str> for ParamValue {
    fn from(s: &str) -> Self {
        ParamValue::String(s.to_string())
    }
}
impl From<String> for ParamValue {
    fn from(s: String) -> Self {
        ParamValue::String(s)
    }
}
impl From<Vec<f64>> for ParamValue {
    fn from(v: Vec<f64>) -> Self {
        ParamValue::DoubleArray(v)
    }
}
impl From<Vec<i64>> for ParamValue {
    fn from(v: Vec<i64>) -> Self {
        ParamValue::IntegerArray(v)
    }
}
impl From<Vec<bool>> for ParamValue {
    fn from(v: Vec<bool>) -> Self {
        ParamValue::BoolArray(v)
    }
}
impl From<Vec<String>> for ParamValue {
    fn from(v: Vec<String>) -> Self {
        ParamValue::StringArray(v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(s: &str) -> ParamValue {
        ParamValue::parse_yaml(s).unwrap()
    }

    #[test]
    fn parses_scalars_like_rcl() {
        assert_eq!(p("true"), ParamValue::Bool(true));
        assert_eq!(p("False"), ParamValue::Bool(false));
        assert_eq!(p("42"), ParamValue::Integer(42));
        assert_eq!(p("-7"), ParamValue::Integer(-7));
        assert_eq!(p("4.5"), ParamValue::Double(4.5));
        assert_eq!(p("1e3"), ParamValue::Double(1000.0));
        assert_eq!(p("abc"), ParamValue::String("abc".into()));
        assert_eq!(p("'42'"), ParamValue::String("42".into()));
        assert_eq!(p("\"true\""), ParamValue::String("true".into()));
        assert_eq!(p("/ns/topic"), ParamValue::String("/ns/topic".into()));
        assert_eq!(p(""), ParamValue::String(String::new()));
        assert!(matches!(p(".inf"), ParamValue::Double(d) if d.is_infinite()));
    }

    #[test]
    fn parses_arrays() {
        assert_eq!(p("[1.0, 2.0]"), ParamValue::DoubleArray(vec![1.0, 2.0]));
        assert_eq!(p("[1, 2, 3]"), ParamValue::IntegerArray(vec![1, 2, 3]));
        assert_eq!(p("[1, 2.5]"), ParamValue::DoubleArray(vec![1.0, 2.5]));
        assert_eq!(p("[true, false]"), ParamValue::BoolArray(vec![true, false]));
        assert_eq!(
            p("[a, 'b c']"),
            ParamValue::StringArray(vec!["a".into(), "b c".into()])
        );
    }

    #[test]
    fn rejects_untyped_values() {
        assert_eq!(
            ParamValue::parse_yaml("[]"),
            Err(ParamValueError::EmptyArray)
        );
        assert_eq!(ParamValue::parse_yaml("~"), Err(ParamValueError::Null));
        assert!(matches!(
            ParamValue::parse_yaml("[1, a]"),
            Err(ParamValueError::MixedArray { .. })
        ));
        assert!(matches!(
            ParamValue::parse_yaml("[[1], [2]]"),
            Err(ParamValueError::Unsupported(_))
        ));
        assert!(matches!(
            ParamValue::parse_yaml("{a: 1}"),
            Err(ParamValueError::Unsupported(_))
        ));
        assert!(matches!(
            ParamValue::parse_yaml("[1, 2"),
            Err(ParamValueError::Yaml { .. })
        ));
    }

    #[test]
    fn accessors_and_coercion() {
        assert_eq!(ParamValue::Integer(3).as_f64(), Some(3.0));
        assert_eq!(ParamValue::Bool(true).as_f64(), None);
        assert_eq!(
            ParamValue::IntegerArray(vec![1, 2]).as_f64_array(),
            Some(vec![1.0, 2.0])
        );
        let d = ParamValue::Double(1.0);
        assert_eq!(
            ParamValue::Integer(2).coerce_like(&d),
            ParamValue::Double(2.0)
        );
        assert_eq!(
            ParamValue::String("x".into()).coerce_like(&d),
            ParamValue::String("x".into())
        );
        assert_eq!(
            ParamValue::IntegerArray(vec![1]).coerce_like(&ParamValue::DoubleArray(vec![])),
            ParamValue::DoubleArray(vec![1.0])
        );
        assert_eq!(
            ParamValue::Integer(2).coerce_like(&ParamValue::Integer(0)),
            ParamValue::Integer(2)
        );
    }

    #[test]
    fn display_is_yaml_like() {
        assert_eq!(ParamValue::Double(2.0).to_string(), "2.0");
        assert_eq!(
            ParamValue::DoubleArray(vec![1.0, 2.5]).to_string(),
            "[1.0, 2.5]"
        );
        assert_eq!(ParamValue::Bool(false).to_string(), "false");
    }
}
