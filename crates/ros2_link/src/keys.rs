//! Where ROS 2 topics live on zenoh, and what rmw_zenoh sends beside them.
//!
//! - rmw_zenoh: `<domain>/<topic>/<pkg>::msg::dds_::<Name>_/<type hash>`,
//!   each sample with an attachment (sequence number, source timestamp,
//!   publisher GID), and liveliness tokens under `@ros2_lv` for the graph
//!   (`ros2 node list`, `ros2 topic list`); an entity's GID is the XXH3-128
//!   of its token's key.
//! - zenoh-bridge-ros2dds: the topic name (the bridge's namespace in front),
//!   the same CDR, no attachment.

use crate::type_hash::Distro;

/// How topics map to keys.
#[derive(Debug, Clone, PartialEq)]
pub enum Mapping {
    /// rmw_zenoh's keys, tokens and attachments.
    RmwZenoh {
        /// `ROS_DOMAIN_ID`.
        domain: u32,
        /// The distribution (type hashes, Range's layout).
        distro: Distro,
    },
    /// zenoh-bridge-ros2dds: the topic name under the bridge's namespace.
    Bridge {
        /// The bridge's `namespace` (empty: none).
        namespace: String,
        /// The distribution (Range's layout).
        distro: Distro,
    },
}

impl Mapping {
    /// The distribution.
    pub fn distro(&self) -> Distro {
        match self {
            Self::RmwZenoh { distro, .. } | Self::Bridge { distro, .. } => *distro,
        }
    }

    /// The key of `topic` carrying `ty` (`package/msg/Name`).
    pub fn topic_key(&self, topic: &str, ty: &str) -> Result<String, String> {
        let name = check_topic(topic)?;
        Ok(match self {
            Self::RmwZenoh { domain, distro } => {
                format!(
                    "{domain}/{name}/{}/{}",
                    dds_type(ty)?,
                    distro.type_hash(ty)?
                )
            }
            Self::Bridge { namespace, .. } => match namespace.trim_matches('/') {
                "" => name.to_string(),
                ns => format!("{ns}/{name}"),
            },
        })
    }

    /// The key a subscription to `topic` listens on: rmw_zenoh's with any
    /// type hash (a robot of another distribution is still heard), or the
    /// bridge's.
    pub fn subscription_key(&self, topic: &str, ty: &str) -> Result<String, String> {
        match self {
            Self::RmwZenoh { domain, .. } => Ok(format!(
                "{domain}/{}/{}/*",
                check_topic(topic)?,
                dds_type(ty)?
            )),
            Self::Bridge { .. } => self.topic_key(topic, ty),
        }
    }

    /// Whether samples carry (and need) rmw_zenoh's attachment.
    pub fn attachments(&self) -> bool {
        matches!(self, Self::RmwZenoh { .. })
    }
}

/// A topic name without its leading slash, refused if zenoh cannot key it.
pub fn check_topic(topic: &str) -> Result<&str, String> {
    let t = topic.trim_start_matches('/').trim_end_matches('/');
    let bad =
        t.is_empty() || t.split('/').any(str::is_empty) || t.contains(['*', '$', '?', '#', ' ']);
    if bad {
        return Err(format!("{topic:?}: not a ROS 2 topic name"));
    }
    Ok(t)
}

/// The DDS form of a type name: `geometry_msgs/msg/Twist` to
/// `geometry_msgs::msg::dds_::Twist_`.
pub fn dds_type(ty: &str) -> Result<String, String> {
    match ty.split('/').collect::<Vec<_>>()[..] {
        [pkg, kind, name] if !pkg.is_empty() && !name.is_empty() => {
            Ok(format!("{pkg}::{kind}::dds_::{name}_"))
        }
        _ => Err(format!("{ty:?}: a type is package/msg/Name")),
    }
}

/// rmw_zenoh's name mangling in tokens: `/` becomes `%`.
pub fn mangle(name: &str) -> String {
    name.replace('/', "%")
}

/// rmw_zenoh's default QoS (reliable, volatile, keep-last 10), as a token
/// writes it: fields equal to its defaults left empty.
pub const QOS_DEFAULT: &str = "::,10:,:,:,,";
/// ROS 2's sensor-data QoS (best effort, keep-last 5).
pub const QOS_SENSOR_DATA: &str = "2::,5:,:,:,,";

/// A node's identity in the graph.
#[derive(Debug, Clone, PartialEq)]
pub struct Node {
    /// `ROS_DOMAIN_ID`.
    pub domain: u32,
    /// The zenoh session id, as zenoh prints it.
    pub zid: String,
    /// The node's id within the session.
    pub id: u64,
    /// Namespace (`/` for none).
    pub namespace: String,
    /// Name.
    pub name: String,
}

/// What a token announces.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kind {
    /// A publisher (`MP`).
    Publisher,
    /// A subscription (`MS`).
    Subscription,
}

impl Node {
    fn prefix(&self, id: u64, kind: &str) -> String {
        format!(
            "@ros2_lv/{}/{}/{}/{id}/{kind}/%/{}/{}",
            self.domain,
            self.zid,
            self.id,
            mangle(&self.namespace),
            mangle(&self.name)
        )
    }

    /// The node's token (`NN`).
    pub fn token(&self) -> String {
        self.prefix(self.id, "NN")
    }

    /// A publisher's or subscription's token.
    pub fn endpoint_token(
        &self,
        id: u64,
        kind: Kind,
        topic: &str,
        ty: &str,
        hash: &str,
        qos: &str,
    ) -> Result<String, String> {
        let k = match kind {
            Kind::Publisher => "MP",
            Kind::Subscription => "MS",
        };
        let name = format!("/{}", check_topic(topic)?);
        Ok(format!(
            "{}/{}/{}/{hash}/{qos}",
            self.prefix(id, k),
            mangle(&name),
            dds_type(ty)?
        ))
    }
}

/// An entity's GID as rmw_zenoh derives it: XXH3-128 of its token's key,
/// the low 64 bits then the high 64 bits, little-endian.
pub fn gid(token: &str) -> [u8; 16] {
    let h = xxhash_rust::xxh3::xxh3_128(token.as_bytes());
    let mut g = [0u8; 16];
    g[..8].copy_from_slice(&(h as u64).to_le_bytes());
    g[8..].copy_from_slice(&((h >> 64) as u64).to_le_bytes());
    g
}

/// rmw_zenoh's attachment: sequence number, source timestamp (ns), GID.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Attachment {
    /// Per publisher, from 1.
    pub sequence: i64,
    /// Source timestamp, ns since the epoch.
    pub timestamp_ns: i64,
    /// The publisher's GID.
    pub gid: [u8; 16],
}

/// Its length on the wire.
pub const ATTACHMENT_LEN: usize = 8 + 8 + 1 + 16;

impl Attachment {
    /// 8 bytes sequence (int64 LE), 8 bytes timestamp (int64 LE), the GID's
    /// length (one byte, 16), the GID.
    pub fn encode(&self) -> [u8; ATTACHMENT_LEN] {
        let mut b = [0u8; ATTACHMENT_LEN];
        b[..8].copy_from_slice(&self.sequence.to_le_bytes());
        b[8..16].copy_from_slice(&self.timestamp_ns.to_le_bytes());
        b[16] = 16;
        b[17..].copy_from_slice(&self.gid);
        b
    }

    /// From the wire; anything but 33 bytes with a GID length of 16 is refused.
    pub fn decode(b: &[u8]) -> Result<Self, String> {
        if b.len() != ATTACHMENT_LEN || b[16] != 16 {
            return Err(format!(
                "attachment of {} bytes (GID length {:?}): rmw_zenoh's is 33 with 16",
                b.len(),
                b.get(16)
            ));
        }
        let i = |r: std::ops::Range<usize>| {
            let mut a = [0u8; 8];
            a.copy_from_slice(&b[r]);
            i64::from_le_bytes(a)
        };
        let mut gid = [0u8; 16];
        gid.copy_from_slice(&b[17..]);
        Ok(Self {
            sequence: i(0..8),
            timestamp_ns: i(8..16),
            gid,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rmw_zenoh_and_bridge_keys() {
        let m = Mapping::RmwZenoh {
            domain: 0,
            distro: Distro::Jazzy,
        };
        assert_eq!(
            m.topic_key("/cmd_vel", "geometry_msgs/msg/Twist").unwrap(),
            "0/cmd_vel/geometry_msgs::msg::dds_::Twist_/RIHS01_9c45bf16fe0983d80e3cfe750d6835843d265a9a6c46bd2e609fcddde6fb8d2a"
        );
        let h = Mapping::RmwZenoh {
            domain: 7,
            distro: Distro::Humble,
        };
        assert_eq!(
            h.topic_key("robot1/scan", "sensor_msgs/msg/LaserScan")
                .unwrap(),
            "7/robot1/scan/sensor_msgs::msg::dds_::LaserScan_/TypeHashNotSupported"
        );
        let b = Mapping::Bridge {
            namespace: "/bot".into(),
            distro: Distro::Jazzy,
        };
        assert_eq!(
            b.topic_key("/cmd_vel", "geometry_msgs/msg/Twist").unwrap(),
            "bot/cmd_vel"
        );
        let b = Mapping::Bridge {
            namespace: String::new(),
            distro: Distro::Jazzy,
        };
        assert_eq!(
            b.topic_key("/scan", "sensor_msgs/msg/LaserScan").unwrap(),
            "scan"
        );
        for bad in ["", "/", "a//b", "a/*", "x y"] {
            assert!(m.topic_key(bad, "std_msgs/msg/Bool").is_err(), "{bad:?}");
        }
        assert!(dds_type("Twist").is_err());
    }

    #[test]
    fn an_attachment_written_out_by_hand() {
        let gid: [u8; 16] = core::array::from_fn(|i| 0xA0 + i as u8);
        let a = Attachment {
            sequence: 3,
            timestamp_ns: 1_700_000_000_123_456_789,
            gid,
        };
        let mut hand = vec![3, 0, 0, 0, 0, 0, 0, 0];
        // 1 700 000 000 123 456 789 = 0x17979CFE_3D85CD15 (little-endian below).
        hand.extend_from_slice(&[0x15, 0xCD, 0x85, 0x3D, 0xFE, 0x9C, 0x97, 0x17]);
        hand.push(0x10);
        hand.extend_from_slice(&gid);
        assert_eq!(a.encode().to_vec(), hand);
        assert_eq!(Attachment::decode(&hand), Ok(a));
        assert!(Attachment::decode(&hand[..32]).is_err());
        hand[16] = 8;
        assert!(Attachment::decode(&hand).is_err());
    }

    #[test]
    fn tokens_in_rmw_zenoh_form() {
        let n = Node {
            domain: 0,
            zid: "1234abcd".into(),
            id: 0,
            namespace: "/".into(),
            name: "operant".into(),
        };
        assert_eq!(n.token(), "@ros2_lv/0/1234abcd/0/0/NN/%/%/operant");
        let t = n
            .endpoint_token(
                1,
                Kind::Publisher,
                "/cmd_vel",
                "geometry_msgs/msg/Twist",
                "RIHS01_x",
                QOS_DEFAULT,
            )
            .unwrap();
        assert_eq!(
            t,
            "@ros2_lv/0/1234abcd/0/1/MP/%/%/operant/%cmd_vel/geometry_msgs::msg::dds_::Twist_/RIHS01_x/::,10:,:,:,,"
        );
        // XXH3-128 of the empty input (the reference value), low half first.
        let g = gid("");
        assert_eq!(u128::from_le_bytes(g), 0x99aa06d3014798d86001c324468d497f);
        // And of a node token (the value Python's xxhash gives).
        assert_eq!(
            u128::from_le_bytes(gid(&n.token())),
            0xd9eb1fb850cb690a29657895ce7007c0
        );
    }
}
