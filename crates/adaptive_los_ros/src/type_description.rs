//! REP-2016 type descriptions and type hashes (`RIHS01_…`) of the messages
//! and services the nodes use.
//!
//! rmw_zenoh puts a type's hash in every key expression and liveliness
//! token, and a C++ peer matches only the exact hash: a reader of
//! `geometry_msgs/msg/PointStamped` never hears a writer that names another
//! one. ros2-client 0.12.1 knows the hashes of a few types only, so each
//! type here carries its description (the `.msg` fields, in order, with
//! their `type_description_interfaces/msg/FieldType`), and the hash is
//! computed from it as `rosidl_generator_type_description` computes it:
//! SHA-256 of the description and every type it references, as JSON with
//! rosidl's separators, default values left out, the referenced types
//! sorted by name. `tests/python/test_type_hashes.py` checks every one
//! against the hash the ROS wheels install (`share/<pkg>/msg/<Type>.json`).
//!
//! A message type is [`Described`]; a service is a [`ServiceType`], whose
//! description holds the request, the response and the `_Event` rosidl
//! generates for it (`service_msgs/msg/ServiceEventInfo` and the two,
//! bounded to one).

use std::collections::BTreeMap;
use std::fmt::Write as _;

use sha2::{Digest, Sha256};

/// `type_description_interfaces/msg/FieldType` ids of the base types.
/// Arrays, bounded and unbounded sequences of a base id `b` are `b + 48`,
/// `b + 96` and `b + 144`.
pub mod type_id {
    /// A nested (named) type.
    pub const NESTED: u8 = 1;
    /// `int8`.
    pub const INT8: u8 = 2;
    /// `uint8`.
    pub const UINT8: u8 = 3;
    /// `int16`.
    pub const INT16: u8 = 4;
    /// `uint16`.
    pub const UINT16: u8 = 5;
    /// `int32`.
    pub const INT32: u8 = 6;
    /// `uint32`.
    pub const UINT32: u8 = 7;
    /// `int64`.
    pub const INT64: u8 = 8;
    /// `uint64`.
    pub const UINT64: u8 = 9;
    /// `float32`.
    pub const FLOAT32: u8 = 10;
    /// `float64`.
    pub const FLOAT64: u8 = 11;
    /// `bool`.
    pub const BOOLEAN: u8 = 15;
    /// `byte`.
    pub const BYTE: u8 = 16;
    /// `string`.
    pub const STRING: u8 = 17;
    /// Added to a base id: a fixed-size array `T[N]`.
    pub const ARRAY: u8 = 48;
    /// Added to a base id: a bounded sequence `T[<=N]`.
    pub const BOUNDED_SEQUENCE: u8 = 96;
    /// Added to a base id: a sequence `T[]`.
    pub const SEQUENCE: u8 = 144;
}

/// A type that has a REP-2016 description: a message, or a part of one.
pub trait Described {
    /// `package/msg/Name`.
    const TYPE_NAME: &'static str;
    /// Its fields, in `.msg` order (constants are not part of it).
    fn fields() -> Vec<Field>;
}

/// The description of one type, without the types it references.
#[derive(Debug, Clone, PartialEq)]
pub struct Individual {
    /// `package/msg/Name` (`package/srv/Name_Request` for a service's part).
    pub type_name: String,
    /// Its fields, in order.
    pub fields: Vec<Field>,
}

impl Individual {
    fn of<T: Described>() -> Individual {
        Individual {
            type_name: T::TYPE_NAME.to_string(),
            fields: T::fields(),
        }
    }
}

/// One field: its name and type.
#[derive(Debug, Clone, PartialEq)]
pub struct Field {
    /// As in the `.msg` file.
    pub name: &'static str,
    /// Its `FieldType`.
    pub ty: FieldType,
}

/// A `type_description_interfaces/msg/FieldType`, with a way to describe
/// the nested type it names.
#[derive(Debug, Clone)]
pub struct FieldType {
    /// A [`type_id`] (base id plus the array or sequence offset).
    pub type_id: u8,
    /// An array's length or a bounded sequence's bound, else 0.
    pub capacity: u64,
    /// A bounded string's bound, else 0.
    pub string_capacity: u64,
    /// The nested type's name, else empty.
    pub nested_type_name: String,
    /// Describes the nested type, when it is a [`Described`] type (the
    /// parts of a service are added by their [`ServiceType`]).
    nested: Option<fn() -> Individual>,
}

impl PartialEq for FieldType {
    fn eq(&self, other: &FieldType) -> bool {
        (
            self.type_id,
            self.capacity,
            self.string_capacity,
            &self.nested_type_name,
        ) == (
            other.type_id,
            other.capacity,
            other.string_capacity,
            &other.nested_type_name,
        )
    }
}

impl FieldType {
    /// A base type ([`type_id`]).
    pub const fn base(type_id: u8) -> FieldType {
        FieldType {
            type_id,
            capacity: 0,
            string_capacity: 0,
            nested_type_name: String::new(),
            nested: None,
        }
    }

    /// The message type `T`.
    pub fn nested<T: Described>() -> FieldType {
        FieldType {
            nested_type_name: T::TYPE_NAME.to_string(),
            nested: Some(Individual::of::<T>),
            ..FieldType::base(type_id::NESTED)
        }
    }

    /// `T[length]`.
    pub fn array(self, length: u64) -> FieldType {
        FieldType {
            type_id: self.type_id + type_id::ARRAY,
            capacity: length,
            ..self
        }
    }

    /// `T[]`.
    pub fn sequence(self) -> FieldType {
        FieldType {
            type_id: self.type_id + type_id::SEQUENCE,
            ..self
        }
    }

    /// `T[<=bound]`.
    pub fn bounded_sequence(self, bound: u64) -> FieldType {
        FieldType {
            type_id: self.type_id + type_id::BOUNDED_SEQUENCE,
            capacity: bound,
            ..self
        }
    }
}

/// A base type ([`type_id`]), for [`fields!`].
pub const fn base(type_id: u8) -> FieldType {
    FieldType::base(type_id)
}

/// The message type `T`, for [`fields!`].
pub fn nested<T: Described>() -> FieldType {
    FieldType::nested::<T>()
}

/// Fields from `name: type` pairs; a bare [`type_id`] constant is a base type.
#[macro_export]
macro_rules! fields {
    ($($name:ident : $ty:expr),* $(,)?) => {
        vec![$($crate::type_description::Field {
            name: stringify!($name),
            ty: $crate::type_description::IntoFieldType::into_field_type($ty),
        }),*]
    };
}

/// A [`type_id`] constant or a [`FieldType`], for [`fields!`].
pub trait IntoFieldType {
    /// As a field type.
    fn into_field_type(self) -> FieldType;
}

impl IntoFieldType for u8 {
    fn into_field_type(self) -> FieldType {
        FieldType::base(self)
    }
}

impl IntoFieldType for FieldType {
    fn into_field_type(self) -> FieldType {
        self
    }
}

/// A `type_description_interfaces/msg/TypeDescription`: a type and every
/// type it references, directly or not.
#[derive(Debug, Clone, PartialEq)]
pub struct TypeDescription {
    /// The type itself.
    pub type_description: Individual,
    /// What it references, by name (so sorted as the hash wants them).
    pub referenced: BTreeMap<String, Individual>,
}

impl TypeDescription {
    /// The description of message type `T`.
    pub fn of<T: Described>() -> TypeDescription {
        TypeDescription::with_parts(Individual::of::<T>(), Vec::new())
    }

    /// `top` and the closure of its nested types; `parts` are referenced
    /// types that are not [`Described`] (a service's request, response
    /// and event).
    fn with_parts(top: Individual, parts: Vec<Individual>) -> TypeDescription {
        let mut referenced = BTreeMap::new();
        let mut todo: Vec<Individual> = parts;
        let visit = |t: &Individual, todo: &mut Vec<Individual>| {
            for f in &t.fields {
                if let Some(describe) = f.ty.nested {
                    todo.push(describe());
                }
            }
        };
        visit(&top, &mut todo);
        while let Some(t) = todo.pop() {
            if !referenced.contains_key(&t.type_name) {
                visit(&t, &mut todo);
                referenced.insert(t.type_name.clone(), t);
            }
        }
        TypeDescription {
            type_description: top,
            referenced,
        }
    }

    /// The JSON rosidl hashes: `json.dumps(..., separators=(", ", ": "))`
    /// of the description without its default values.
    pub fn hashable_json(&self) -> String {
        let mut out = String::from("{\"type_description\": ");
        write_individual(&self.type_description, &mut out);
        out.push_str(", \"referenced_type_descriptions\": [");
        for (i, t) in self.referenced.values().enumerate() {
            if i > 0 {
                out.push_str(", ");
            }
            write_individual(t, &mut out);
        }
        out.push_str("]}");
        out
    }

    /// The REP-2016 type hash: `RIHS01_` and the SHA-256 of
    /// [`Self::hashable_json`] in lowercase hex.
    pub fn rihs01(&self) -> String {
        let digest = Sha256::digest(self.hashable_json().as_bytes());
        let mut s = String::with_capacity(71);
        s.push_str("RIHS01_");
        for b in digest {
            let _ = write!(s, "{b:02x}");
        }
        s
    }
}

fn write_individual(t: &Individual, out: &mut String) {
    out.push_str("{\"type_name\": ");
    write_json_string(&t.type_name, out);
    out.push_str(", \"fields\": [");
    for (i, f) in t.fields.iter().enumerate() {
        if i > 0 {
            out.push_str(", ");
        }
        out.push_str("{\"name\": ");
        write_json_string(f.name, out);
        let _ = write!(
            out,
            ", \"type\": {{\"type_id\": {}, \"capacity\": {}, \"string_capacity\": {}, \"nested_type_name\": ",
            f.ty.type_id, f.ty.capacity, f.ty.string_capacity
        );
        write_json_string(&f.ty.nested_type_name, out);
        out.push_str("}}");
    }
    out.push_str("]}");
}

/// A JSON string as Python's `json.dumps` writes it (`ensure_ascii`).
fn write_json_string(s: &str, out: &mut String) {
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            c if c.is_ascii() && !c.is_ascii_control() => out.push(c),
            c => {
                let mut units = [0u16; 2];
                for u in c.encode_utf16(&mut units) {
                    let _ = write!(out, "\\u{u:04x}");
                }
            }
        }
    }
    out.push('"');
}

/// A service type: its name and the fields of its request and response.
#[derive(Debug, Clone, Copy)]
pub struct ServiceType {
    /// ROS package, `lifecycle_msgs`.
    pub package: &'static str,
    /// Type name, `GetState`.
    pub name: &'static str,
    /// The request's fields (an empty request has rosidl's
    /// `uint8 structure_needs_at_least_one_member`).
    pub request: fn() -> Vec<Field>,
    /// The response's fields.
    pub response: fn() -> Vec<Field>,
}

impl ServiceType {
    /// `package/srv/Name`.
    pub fn ros_name(&self) -> String {
        format!("{}/srv/{}", self.package, self.name)
    }

    /// `package::srv::dds_::Name_`, the type in a Zenoh service key.
    pub fn dds_type_name(&self) -> String {
        format!("{}::srv::dds_::{}_", self.package, self.name)
    }

    /// The description rosidl generates: `request_message`,
    /// `response_message` and `event_message`.
    pub fn description(&self) -> TypeDescription {
        let name = self.ros_name();
        let part = |suffix: &str| format!("{name}_{suffix}");
        let nested_part = |suffix: &str| FieldType {
            nested_type_name: part(suffix),
            ..FieldType::base(type_id::NESTED)
        };
        let field = |name, ty| Field { name, ty };
        let top = Individual {
            type_name: name.clone(),
            fields: vec![
                field("request_message", nested_part("Request")),
                field("response_message", nested_part("Response")),
                field("event_message", nested_part("Event")),
            ],
        };
        let event = Individual {
            type_name: part("Event"),
            fields: vec![
                field("info", FieldType::nested::<ServiceEventInfo>()),
                field("request", nested_part("Request").bounded_sequence(1)),
                field("response", nested_part("Response").bounded_sequence(1)),
            ],
        };
        let request = Individual {
            type_name: part("Request"),
            fields: (self.request)(),
        };
        let response = Individual {
            type_name: part("Response"),
            fields: (self.response)(),
        };
        TypeDescription::with_parts(top, vec![request, response, event])
    }
}

/// `service_msgs/msg/ServiceEventInfo`, in every service's `_Event`.
pub struct ServiceEventInfo;

impl Described for ServiceEventInfo {
    const TYPE_NAME: &'static str = "service_msgs/msg/ServiceEventInfo";
    fn fields() -> Vec<Field> {
        use type_id::*;
        fields![
            event_type: UINT8,
            stamp: nested::<ros2_client::builtin_interfaces::Time>(),
            client_gid: base(UINT8).array(16),
            sequence_number: INT64,
        ]
    }
}

/// `builtin_interfaces/msg/Time` (ros2-client's struct), in
/// `ServiceEventInfo` and in every header.
impl Described for ros2_client::builtin_interfaces::Time {
    const TYPE_NAME: &'static str = "builtin_interfaces/msg/Time";
    fn fields() -> Vec<Field> {
        use type_id::*;
        fields![sec: INT32, nanosec: UINT32]
    }
}

#[cfg(test)]
mod tests {
    use super::type_id::*;
    use super::*;

    struct StdString;
    impl Described for StdString {
        const TYPE_NAME: &'static str = "std_msgs/msg/String";
        fn fields() -> Vec<Field> {
            fields![data: STRING]
        }
    }

    fn add_two_ints_request() -> Vec<Field> {
        fields![a: INT64, b: INT64]
    }
    fn add_two_ints_response() -> Vec<Field> {
        fields![sum: INT64]
    }

    /// The hashes REP 2016 and the ROS docs publish for these two types.
    #[test]
    fn published_hashes_of_a_message_and_a_service() {
        assert_eq!(
            TypeDescription::of::<StdString>().rihs01(),
            "RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18"
        );
        let add_two_ints = ServiceType {
            package: "example_interfaces",
            name: "AddTwoInts",
            request: add_two_ints_request,
            response: add_two_ints_response,
        };
        assert_eq!(
            add_two_ints.description().rihs01(),
            "RIHS01_e118de6bf5eeb66a2491b5bda11202e7b68f198d6f67922cf30364858239c81a"
        );
    }

    #[test]
    fn a_service_references_its_parts_the_event_info_and_time_sorted() {
        let d = ServiceType {
            package: "example_interfaces",
            name: "AddTwoInts",
            request: add_two_ints_request,
            response: add_two_ints_response,
        }
        .description();
        let names: Vec<&str> = d.referenced.keys().map(String::as_str).collect();
        assert_eq!(
            names,
            [
                "builtin_interfaces/msg/Time",
                "example_interfaces/srv/AddTwoInts_Event",
                "example_interfaces/srv/AddTwoInts_Request",
                "example_interfaces/srv/AddTwoInts_Response",
                "service_msgs/msg/ServiceEventInfo",
            ]
        );
        let event = &d.referenced["example_interfaces/srv/AddTwoInts_Event"];
        assert_eq!(event.fields[1].ty.type_id, NESTED + BOUNDED_SEQUENCE);
        assert_eq!(event.fields[1].ty.capacity, 1);
    }

    #[test]
    fn json_strings_escape_as_python_does() {
        let mut s = String::new();
        write_json_string("a\"b\\c\u{e9}\u{1f600}", &mut s);
        assert_eq!(s, "\"a\\\"b\\\\c\\u00e9\\ud83d\\ude00\"");
    }
}
