//! RIHS01 type hashes (REP 2011), computed from the `.msg` definitions in
//! `msg/` the way rosidl does: the type and every type it refers to as
//! field lists (name, type id, capacities, nested type), in rosidl's JSON
//! form, SHA-256. Distributions differ: `sensor_msgs/Range` gained
//! `variance` in Iron, and Humble's rmw_zenoh writes `TypeHashNotSupported`.

use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// A ROS 2 distribution (what changes the hashes and Range's layout).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Distro {
    /// Humble Hawksbill: no type hashes in keys; Range without variance.
    Humble,
    /// Iron Irwini.
    Iron,
    /// Jazzy Jalisco (the default: the LTS rmw_zenoh is released for).
    #[default]
    Jazzy,
    /// Kilted Kaiju.
    Kilted,
    /// Rolling.
    Rolling,
}

impl std::str::FromStr for Distro {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Ok(match s {
            "humble" => Self::Humble,
            "iron" => Self::Iron,
            "jazzy" => Self::Jazzy,
            "kilted" => Self::Kilted,
            "rolling" => Self::Rolling,
            _ => return Err(format!("{s:?}: humble, iron, jazzy, kilted or rolling")),
        })
    }
}

impl Distro {
    /// Whether `sensor_msgs/Range` has `variance` (Iron and later).
    pub fn range_has_variance(self) -> bool {
        self != Self::Humble
    }

    /// The hash part of a key or token: `RIHS01_<hex>`, or Humble's placeholder.
    pub fn type_hash(self, ty: &str) -> Result<String, String> {
        if self == Self::Humble {
            return Ok("TypeHashNotSupported".into());
        }
        rihs01(ty, &|t| definition(t, self))
    }
}

/// The `.msg` text of `ty` (`package/msg/Name`) in `distro`.
pub fn definition(ty: &str, distro: Distro) -> Option<&'static str> {
    Some(match ty {
        "builtin_interfaces/msg/Time" => include_str!("../msg/builtin_interfaces/msg/Time.msg"),
        "std_msgs/msg/Header" => include_str!("../msg/std_msgs/msg/Header.msg"),
        "std_msgs/msg/Bool" => include_str!("../msg/std_msgs/msg/Bool.msg"),
        "geometry_msgs/msg/Vector3" => include_str!("../msg/geometry_msgs/msg/Vector3.msg"),
        "geometry_msgs/msg/Point" => include_str!("../msg/geometry_msgs/msg/Point.msg"),
        "geometry_msgs/msg/Quaternion" => include_str!("../msg/geometry_msgs/msg/Quaternion.msg"),
        "geometry_msgs/msg/Twist" => include_str!("../msg/geometry_msgs/msg/Twist.msg"),
        "geometry_msgs/msg/Pose" => include_str!("../msg/geometry_msgs/msg/Pose.msg"),
        "geometry_msgs/msg/PoseWithCovariance" => {
            include_str!("../msg/geometry_msgs/msg/PoseWithCovariance.msg")
        }
        "geometry_msgs/msg/TwistWithCovariance" => {
            include_str!("../msg/geometry_msgs/msg/TwistWithCovariance.msg")
        }
        "nav_msgs/msg/Odometry" => include_str!("../msg/nav_msgs/msg/Odometry.msg"),
        "sensor_msgs/msg/LaserScan" => include_str!("../msg/sensor_msgs/msg/LaserScan.msg"),
        "sensor_msgs/msg/Range" if distro == Distro::Humble => {
            include_str!("../msg/humble/sensor_msgs/msg/Range.msg")
        }
        "sensor_msgs/msg/Range" => include_str!("../msg/sensor_msgs/msg/Range.msg"),
        _ => return None,
    })
}

/// A field's type as the type description writes it.
#[derive(Debug, Clone, PartialEq)]
struct FieldType {
    type_id: u32,
    capacity: u64,
    string_capacity: u64,
    nested: String,
}

/// rosidl's field type ids (type_description_interfaces/FieldType).
fn primitive_id(t: &str) -> Option<u32> {
    Some(match t {
        "int8" => 2,
        "uint8" => 3,
        "int16" => 4,
        "uint16" => 5,
        "int32" => 6,
        "uint32" => 7,
        "int64" => 8,
        "uint64" => 9,
        "float32" => 10,
        "float64" => 11,
        "char" => 13,
        "bool" => 15,
        "byte" => 16,
        "string" => 17,
        "wstring" => 18,
        _ => return None,
    })
}

/// One field line's type (`float64[36]`, `Vector3`, `string<=8`, `int32[<=4]`).
fn parse_type(t: &str, package: &str) -> Result<FieldType, String> {
    let bad = |m: &str| format!("{t:?}: {m}");
    let (base, (increment, capacity)) = match t.split_once('[') {
        None => (t, (0, 0)),
        Some((b, rest)) => {
            let inner = rest.strip_suffix(']').ok_or_else(|| bad("no ]"))?;
            let n = |s: &str| s.parse::<u64>().map_err(|_| bad("a bad array size"));
            (
                b,
                if inner.is_empty() {
                    (144, 0)
                } else if let Some(m) = inner.strip_prefix("<=") {
                    (96, n(m)?)
                } else {
                    (48, n(inner)?)
                },
            )
        }
    };
    let (base, string_capacity) = match base.split_once("<=") {
        Some((b, n)) => (b, n.parse::<u64>().map_err(|_| bad("a bad string bound"))?),
        None => (base, 0),
    };
    let (type_id, nested) = match primitive_id(base) {
        Some(17) if string_capacity > 0 => (21, String::new()),
        Some(18) if string_capacity > 0 => (22, String::new()),
        Some(id) => (id, String::new()),
        None => {
            let full = match base.split_once('/') {
                Some((p, n)) => format!("{p}/msg/{n}"),
                None => format!("{package}/msg/{base}"),
            };
            (1, full)
        }
    };
    Ok(FieldType {
        type_id: type_id + increment,
        capacity,
        string_capacity,
        nested,
    })
}

/// The fields of a `.msg` text (constants, comments and defaults dropped).
fn fields(ty: &str, text: &str) -> Result<Vec<(String, FieldType)>, String> {
    let package = ty.split('/').next().unwrap_or_default();
    let mut out = Vec::new();
    for line in text.lines() {
        let line = line.split('#').next().unwrap_or_default().trim();
        let mut words = line.split_whitespace();
        let (Some(t), Some(name)) = (words.next(), words.next()) else {
            continue;
        };
        if name.contains('=') || words.next().is_some_and(|w| w.starts_with('=')) {
            continue; // a constant
        }
        out.push((name.to_string(), parse_type(t, package)?));
    }
    if out.is_empty() {
        // rosidl gives an empty message one placeholder member.
        out.push((
            "structure_needs_at_least_one_member".into(),
            parse_type("uint8", package)?,
        ));
    }
    Ok(out)
}

fn describe(ty: &str, fields: &[(String, FieldType)], out: &mut String) {
    let _ = write!(out, "{{\"type_name\": {}, \"fields\": [", json_str(ty));
    for (i, (name, f)) in fields.iter().enumerate() {
        if i > 0 {
            out.push_str(", ");
        }
        let _ = write!(
            out,
            "{{\"name\": {}, \"type\": {{\"type_id\": {}, \"capacity\": {}, \"string_capacity\": {}, \"nested_type_name\": {}}}}}",
            json_str(name),
            f.type_id,
            f.capacity,
            f.string_capacity,
            json_str(&f.nested)
        );
    }
    out.push_str("]}");
}

fn json_str(s: &str) -> String {
    let mut o = String::with_capacity(s.len() + 2);
    o.push('"');
    for c in s.chars() {
        match c {
            '"' => o.push_str("\\\""),
            '\\' => o.push_str("\\\\"),
            c => o.push(c),
        }
    }
    o.push('"');
    o
}

/// `RIHS01_` and the SHA-256 of `ty`'s type description, its definitions
/// (and those it refers to) from `def`.
pub fn rihs01(ty: &str, def: &dyn Fn(&str) -> Option<&'static str>) -> Result<String, String> {
    let mut seen: BTreeMap<String, Vec<(String, FieldType)>> = BTreeMap::new();
    let mut todo = vec![ty.to_string()];
    while let Some(t) = todo.pop() {
        if seen.contains_key(&t) {
            continue;
        }
        let text = def(&t).ok_or_else(|| format!("no definition of {t}"))?;
        let f = fields(&t, text)?;
        todo.extend(
            f.iter()
                .map(|(_, f)| f.nested.clone())
                .filter(|n| !n.is_empty()),
        );
        seen.insert(t, f);
    }
    let mut json = String::from("{\"type_description\": ");
    describe(ty, &seen[ty], &mut json);
    json.push_str(", \"referenced_type_descriptions\": [");
    let mut first = true;
    for (t, f) in seen.iter().filter(|(t, _)| *t != ty) {
        if !first {
            json.push_str(", ");
        }
        first = false;
        describe(t, f, &mut json);
    }
    json.push_str("]}");
    let digest = Sha256::digest(json.as_bytes());
    let mut hex = String::from("RIHS01_");
    for b in digest.iter() {
        let _ = write!(hex, "{b:02x}");
    }
    Ok(hex)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn twist_and_laser_scan_hashes_are_the_published_ones() {
        // The values rmw_zenoh puts in its keys (and rosbags' hash_rihs01 gives).
        for d in [Distro::Iron, Distro::Jazzy, Distro::Kilted] {
            assert_eq!(
                d.type_hash("geometry_msgs/msg/Twist").unwrap(),
                "RIHS01_9c45bf16fe0983d80e3cfe750d6835843d265a9a6c46bd2e609fcddde6fb8d2a"
            );
            assert_eq!(
                d.type_hash("sensor_msgs/msg/LaserScan").unwrap(),
                "RIHS01_64c191398013af96509d518dac71d5164f9382553fce5c1f8cca5be7924bd828"
            );
        }
        assert_eq!(
            Distro::Humble.type_hash("geometry_msgs/msg/Twist").unwrap(),
            "TypeHashNotSupported"
        );
    }

    #[test]
    fn range_differs_between_humble_and_later_definitions() {
        let humble = rihs01("sensor_msgs/msg/Range", &|t| definition(t, Distro::Humble)).unwrap();
        let jazzy = Distro::Jazzy.type_hash("sensor_msgs/msg/Range").unwrap();
        assert_ne!(humble, jazzy);
        assert!(jazzy.starts_with("RIHS01_") && jazzy.len() == 7 + 64);
    }

    #[test]
    fn field_types_follow_rosidl() {
        let t = |s| parse_type(s, "geometry_msgs").unwrap();
        assert_eq!(t("float64[36]").type_id, 59);
        assert_eq!(t("float64[36]").capacity, 36);
        assert_eq!(t("float32[]").type_id, 154);
        assert_eq!(t("int32[<=4]").type_id, 102);
        assert_eq!(t("string<=8").type_id, 21);
        assert_eq!(t("string<=8").string_capacity, 8);
        assert_eq!(t("Vector3").nested, "geometry_msgs/msg/Vector3");
        assert_eq!(t("std_msgs/Header").nested, "std_msgs/msg/Header");
        assert!(parse_type("float64[x]", "p").is_err());
        let f = fields(
            "sensor_msgs/msg/Range",
            definition("sensor_msgs/msg/Range", Distro::Jazzy).unwrap(),
        )
        .unwrap();
        assert_eq!(f.len(), 7, "constants are not fields: {f:?}");
        assert!(rihs01("no/msg/Such", &|_| None).is_err());
    }
}
