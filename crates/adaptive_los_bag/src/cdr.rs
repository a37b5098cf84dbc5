//! The message types of the recordings as plain serde structs, field for
//! field in the order of their `.msg` definitions (which is the CDR layout),
//! and their serialized form as DDS and rosbag2 carry it: a 4-byte
//! encapsulation header (representation identifier, options), then the
//! CDR body, aligned from the end of that header. `cdr-encoding` does the
//! body; this module only adds and reads the header.

use byteorder::{BigEndian, LittleEndian};
use serde::{de::DeserializeOwned, Deserialize, Serialize};

use crate::BagError;

/// builtin_interfaces/msg/Time.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Time {
    /// Seconds.
    pub sec: i32,
    /// Nanoseconds, [0, 1e9).
    pub nanosec: u32,
}

impl Time {
    /// The stamp of `t_s` seconds, rounded to the nanosecond (as the live
    /// nodes stamp their messages).
    pub fn from_secs(t_s: f64) -> Self {
        let nanos = (t_s * 1e9).round();
        let nanos = if nanos.is_nan() {
            0
        } else {
            nanos.clamp(i64::MIN as f64, i64::MAX as f64) as i64
        };
        let sec = nanos.div_euclid(1_000_000_000);
        Self {
            sec: sec.clamp(i64::from(i32::MIN), i64::from(i32::MAX)) as i32,
            nanosec: nanos.rem_euclid(1_000_000_000) as u32,
        }
    }

    /// Seconds.
    pub fn as_secs(self) -> f64 {
        f64::from(self.sec) + 1e-9 * f64::from(self.nanosec)
    }
}

/// std_msgs/msg/Header.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// Stamp.
    pub stamp: Time,
    /// The frame the data is in (REP 103 / 105 by name).
    pub frame_id: String,
}

impl Header {
    /// A header stamped `t_s` in `frame_id`.
    pub fn new(t_s: f64, frame_id: &str) -> Self {
        Self {
            stamp: Time::from_secs(t_s),
            frame_id: frame_id.to_string(),
        }
    }
}

/// geometry_msgs/msg/Vector3.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Vector3 {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}

/// geometry_msgs/msg/Point (the same layout as a vector).
pub type Point = Vector3;

/// geometry_msgs/msg/Quaternion.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Quaternion {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
    /// w.
    pub w: f64,
}

impl Default for Quaternion {
    /// The identity, as the `.msg` file's defaults say (w = 1).
    fn default() -> Self {
        Self {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        }
    }
}

/// geometry_msgs/msg/Pose.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// Position.
    pub position: Point,
    /// Orientation.
    pub orientation: Quaternion,
}

/// geometry_msgs/msg/PoseStamped.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PoseStamped {
    /// Stamp and frame.
    pub header: Header,
    /// Pose.
    pub pose: Pose,
}

/// geometry_msgs/msg/PointStamped.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PointStamped {
    /// Stamp and frame.
    pub header: Header,
    /// Point.
    pub point: Point,
}

/// geometry_msgs/msg/Vector3Stamped.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Vector3Stamped {
    /// Stamp and frame.
    pub header: Header,
    /// Vector.
    pub vector: Vector3,
}

/// geometry_msgs/msg/Twist.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Twist {
    /// Linear velocity, m/s.
    pub linear: Vector3,
    /// Angular velocity, rad/s.
    pub angular: Vector3,
}

/// geometry_msgs/msg/TwistStamped.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TwistStamped {
    /// Stamp and body frame.
    pub header: Header,
    /// Twist.
    pub twist: Twist,
}

/// std_msgs/msg/Float64.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Float64 {
    /// The value.
    pub data: f64,
}

/// nav_msgs/msg/Path.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Path {
    /// Stamp and the frame of poses that name none.
    pub header: Header,
    /// The poses to follow.
    pub poses: Vec<PoseStamped>,
}

/// Representation identifiers of the encapsulation header (DDS-XTypes
/// 7.6.3.1.2): plain CDR, big- and little-endian. The only ones ROS 2's
/// RMWs send for these types.
const CDR_BE: [u8; 2] = [0x00, 0x00];
const CDR_LE: [u8; 2] = [0x00, 0x01];

/// `msg` as rosbag2 stores it: little-endian CDR (what ROS 2 sends on
/// x86 and ARM) behind its encapsulation header.
///
/// # Errors
/// The serializer fails (it cannot for these types).
pub fn encode<T: Serialize>(msg: &T) -> Result<Vec<u8>, BagError> {
    let body = cdr_encoding::to_vec::<T, LittleEndian>(msg)
        .map_err(|e| BagError::Cdr(format!("cannot encode: {e}")))?;
    let mut out = Vec::with_capacity(4 + body.len());
    out.extend_from_slice(&CDR_LE);
    out.extend_from_slice(&[0, 0]);
    out.extend_from_slice(&body);
    Ok(out)
}

/// A message from its serialized form, in either byte order as its
/// encapsulation header says.
///
/// # Errors
/// No header, a representation other than plain CDR (e.g. XCDR2, whose
/// alignment differs), or a body that is short or malformed for `T`.
pub fn decode<T: DeserializeOwned>(data: &[u8]) -> Result<T, BagError> {
    let (Some(id), Some(body)) = (data.get(..2), data.get(4..)) else {
        return Err(BagError::Cdr(format!(
            "{} bytes: too short for the encapsulation header",
            data.len()
        )));
    };
    let decoded = match [id[0], id[1]] {
        CDR_LE => cdr_encoding::from_bytes::<T, LittleEndian>(body),
        CDR_BE => cdr_encoding::from_bytes::<T, BigEndian>(body),
        other => {
            return Err(BagError::Cdr(format!(
                "representation 0x{:02x}{:02x} is not plain CDR (only 0x0000 and 0x0001 are read)",
                other[0], other[1]
            )))
        }
    };
    decoded
        .map(|(msg, _)| msg)
        .map_err(|e| BagError::Cdr(format!("cannot decode: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn float64_and_stamped_vectors_have_rclpys_bytes() {
        // What rclpy's serialize_message gives for Float64(data=1.5) and
        // Vector3Stamped(header(stamp 1 s 2 ns, frame "ned"), (1, 2, 3)).
        assert_eq!(
            encode(&Float64 { data: 1.5 }).unwrap(),
            [0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0xf8, 0x3f]
        );
        let v = Vector3Stamped {
            header: Header {
                stamp: Time { sec: 1, nanosec: 2 },
                frame_id: "ned".into(),
            },
            vector: Vector3 {
                x: 1.0,
                y: 2.0,
                z: 3.0,
            },
        };
        let bytes = encode(&v).unwrap();
        // sec, nanosec, length 4, "ned\0", then 8-aligned doubles (no pad:
        // the body is at 16 when x starts).
        assert_eq!(
            &bytes[4..20],
            &[1, 0, 0, 0, 2, 0, 0, 0, 4, 0, 0, 0, b'n', b'e', b'd', 0]
        );
        assert_eq!(bytes.len(), 4 + 16 + 24);
        assert_eq!(decode::<Vector3Stamped>(&bytes).unwrap(), v);
    }

    #[test]
    fn big_endian_is_read_too() {
        let mut be = vec![0, 0, 0, 0];
        be.extend_from_slice(&2.25f64.to_be_bytes());
        assert_eq!(decode::<Float64>(&be).unwrap().data, 2.25);
    }

    #[test]
    fn bad_input_is_an_error() {
        assert!(decode::<Float64>(&[0, 1]).is_err());
        assert!(decode::<Float64>(&[0, 1, 0, 0, 1, 2]).is_err());
        assert!(decode::<Float64>(&[0, 7, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]).is_err());
        // A string length far past the end.
        assert!(decode::<Vector3Stamped>(&[
            0, 1, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 255, 255, 255, 255
        ])
        .is_err());
        // A sequence length far past the end.
        let mut path = encode(&Path::default()).unwrap();
        let n = path.len();
        path[n - 4..].copy_from_slice(&u32::MAX.to_le_bytes());
        assert!(decode::<Path>(&path).is_err());
    }

    #[test]
    fn stamps_round_to_the_nanosecond() {
        assert_eq!(
            Time::from_secs(12.05),
            Time {
                sec: 12,
                nanosec: 50_000_000
            }
        );
        assert_eq!(
            Time::from_secs(-0.5),
            Time {
                sec: -1,
                nanosec: 500_000_000
            }
        );
        assert!((Time::from_secs(249.99).as_secs() - 249.99).abs() < 1e-9);
    }
}
