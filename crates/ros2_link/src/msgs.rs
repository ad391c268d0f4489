//! The ROS 2 messages the link speaks, CDR both ways: `geometry_msgs/Twist`
//! (`cmd_vel`), `sensor_msgs/LaserScan` and `Range` (the CSs),
//! `nav_msgs/Odometry` (the pose for `goal`) and `std_msgs/Bool` (a
//! bumper). Field order and types are those of `msg/` (the definitions the
//! type hashes are computed from).

use crate::cdr::{CdrError, Reader, Writer};

/// A message with a fixed definition.
pub trait Message: Sized {
    /// Its ROS 2 type name, `package/msg/Name`.
    const TYPE: &'static str;
    /// Write the fields.
    fn write(&self, w: &mut Writer);
    /// Read the fields.
    fn read(r: &mut Reader) -> Result<Self, CdrError>;
    /// The CDR bytes, header first.
    fn encode(&self) -> Vec<u8> {
        let mut w = Writer::new();
        self.write(&mut w);
        w.finish()
    }
    /// From CDR bytes: the header, every field, nothing after.
    fn decode(bytes: &[u8]) -> Result<Self, CdrError> {
        let mut r = Reader::new(bytes)?;
        let m = Self::read(&mut r)?;
        r.finish()?;
        Ok(m)
    }
}

/// `builtin_interfaces/msg/Time`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Time {
    /// Seconds.
    pub sec: i32,
    /// Nanoseconds within the second.
    pub nanosec: u32,
}

impl Time {
    /// From nanoseconds since the epoch.
    pub fn from_nanos(ns: i64) -> Self {
        Self {
            sec: ns.div_euclid(1_000_000_000) as i32,
            nanosec: ns.rem_euclid(1_000_000_000) as u32,
        }
    }
}

/// `std_msgs/msg/Header`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Header {
    /// Stamp.
    pub stamp: Time,
    /// Coordinate frame.
    pub frame_id: String,
}

fn write_header(w: &mut Writer, h: &Header) {
    w.i32(h.stamp.sec);
    w.u32(h.stamp.nanosec);
    w.string(&h.frame_id);
}

fn read_header(r: &mut Reader) -> Result<Header, CdrError> {
    Ok(Header {
        stamp: Time {
            sec: r.i32("header.stamp.sec")?,
            nanosec: r.u32("header.stamp.nanosec")?,
        },
        frame_id: r.string("header.frame_id")?,
    })
}

/// `geometry_msgs/msg/Twist`: linear (m/s) and angular (rad/s) x, y, z.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Twist {
    /// Linear velocity.
    pub linear: [f64; 3],
    /// Angular velocity.
    pub angular: [f64; 3],
}

impl Twist {
    /// A ground robot's command: forward speed and turn rate.
    pub fn planar(v: f64, omega: f64) -> Self {
        Self {
            linear: [v, 0.0, 0.0],
            angular: [0.0, 0.0, omega],
        }
    }
}

fn write_twist(w: &mut Writer, t: &Twist) {
    for v in t.linear.iter().chain(&t.angular) {
        w.f64(*v);
    }
}

fn read_twist(r: &mut Reader) -> Result<Twist, CdrError> {
    let mut t = Twist::default();
    for v in t.linear.iter_mut() {
        *v = r.f64("twist.linear")?;
    }
    for v in t.angular.iter_mut() {
        *v = r.f64("twist.angular")?;
    }
    Ok(t)
}

impl Message for Twist {
    const TYPE: &'static str = "geometry_msgs/msg/Twist";
    fn write(&self, w: &mut Writer) {
        write_twist(w, self);
    }
    fn read(r: &mut Reader) -> Result<Self, CdrError> {
        read_twist(r)
    }
}

/// `sensor_msgs/msg/LaserScan`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LaserScan {
    /// Stamp and frame.
    pub header: Header,
    /// First ray's angle, rad (0 ahead, counter-clockwise).
    pub angle_min: f32,
    /// Last ray's angle, rad.
    pub angle_max: f32,
    /// Between rays, rad.
    pub angle_increment: f32,
    /// Between measurements, s.
    pub time_increment: f32,
    /// Between scans, s.
    pub scan_time: f32,
    /// Nearest valid range, m.
    pub range_min: f32,
    /// Farthest valid range, m.
    pub range_max: f32,
    /// Ranges, m (outside [range_min, range_max]: no return).
    pub ranges: Vec<f32>,
    /// Intensities (empty, or one per range).
    pub intensities: Vec<f32>,
}

impl Message for LaserScan {
    const TYPE: &'static str = "sensor_msgs/msg/LaserScan";
    fn write(&self, w: &mut Writer) {
        write_header(w, &self.header);
        for v in [
            self.angle_min,
            self.angle_max,
            self.angle_increment,
            self.time_increment,
            self.scan_time,
            self.range_min,
            self.range_max,
        ] {
            w.f32(v);
        }
        w.f32_seq(&self.ranges);
        w.f32_seq(&self.intensities);
    }
    fn read(r: &mut Reader) -> Result<Self, CdrError> {
        let header = read_header(r)?;
        let mut f = [0f32; 7];
        for v in f.iter_mut() {
            *v = r.f32("LaserScan angles and limits")?;
        }
        let ranges = r.f32_seq("ranges")?;
        let intensities = r.f32_seq("intensities")?;
        let [
            angle_min,
            angle_max,
            angle_increment,
            time_increment,
            scan_time,
            range_min,
            range_max,
        ] = f;
        if ![angle_min, angle_max, angle_increment]
            .iter()
            .all(|v| v.is_finite())
        {
            return Err(CdrError::Inconsistent(format!(
                "LaserScan angles not finite: min {angle_min}, max {angle_max}, increment {angle_increment}"
            )));
        }
        if ranges.len() > 1 && angle_increment == 0.0 {
            return Err(CdrError::Inconsistent(format!(
                "LaserScan of {} rays with angle_increment 0",
                ranges.len()
            )));
        }
        if !intensities.is_empty() && intensities.len() != ranges.len() {
            return Err(CdrError::Inconsistent(format!(
                "LaserScan with {} ranges and {} intensities",
                ranges.len(),
                intensities.len()
            )));
        }
        Ok(Self {
            header,
            angle_min,
            angle_max,
            angle_increment,
            time_increment,
            scan_time,
            range_min,
            range_max,
            ranges,
            intensities,
        })
    }
}

/// `sensor_msgs/msg/Range`; `variance` exists from Iron on (Humble: `None`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Range {
    /// Stamp and frame.
    pub header: Header,
    /// 0 ultrasound, 1 infrared.
    pub radiation_type: u8,
    /// Cone width, rad.
    pub field_of_view: f32,
    /// Nearest valid range, m.
    pub min_range: f32,
    /// Farthest valid range, m.
    pub max_range: f32,
    /// The range, m.
    pub range: f32,
    /// Its variance, m^2 (Iron and later).
    pub variance: Option<f32>,
}

impl Range {
    /// CDR bytes (with `variance` when it is `Some`).
    pub fn encode(&self) -> Vec<u8> {
        let mut w = Writer::new();
        write_header(&mut w, &self.header);
        w.u8(self.radiation_type);
        for v in [
            self.field_of_view,
            self.min_range,
            self.max_range,
            self.range,
        ] {
            w.f32(v);
        }
        if let Some(v) = self.variance {
            w.f32(v);
        }
        w.finish()
    }

    /// From CDR bytes, in the distribution's definition.
    pub fn decode(bytes: &[u8], with_variance: bool) -> Result<Self, CdrError> {
        let mut r = Reader::new(bytes)?;
        let header = read_header(&mut r)?;
        let radiation_type = r.u8("radiation_type")?;
        let mut f = [0f32; 4];
        for v in f.iter_mut() {
            *v = r.f32("Range fields")?;
        }
        let variance = if with_variance {
            Some(r.f32("variance")?)
        } else {
            None
        };
        r.finish()?;
        let [field_of_view, min_range, max_range, range] = f;
        Ok(Self {
            header,
            radiation_type,
            field_of_view,
            min_range,
            max_range,
            range,
            variance,
        })
    }
}

/// `nav_msgs/msg/Odometry` (the covariances kept as given).
#[derive(Debug, Clone, PartialEq)]
pub struct Odometry {
    /// Stamp and the pose's frame.
    pub header: Header,
    /// The twist's frame.
    pub child_frame_id: String,
    /// Position x, y, z, m.
    pub position: [f64; 3],
    /// Orientation quaternion x, y, z, w.
    pub orientation: [f64; 4],
    /// Pose covariance, row-major 6x6.
    pub pose_covariance: [f64; 36],
    /// Velocity in the child frame.
    pub twist: Twist,
    /// Twist covariance, row-major 6x6.
    pub twist_covariance: [f64; 36],
}

impl Default for Odometry {
    fn default() -> Self {
        Self {
            header: Header::default(),
            child_frame_id: String::new(),
            position: [0.0; 3],
            orientation: [0.0, 0.0, 0.0, 1.0],
            pose_covariance: [0.0; 36],
            twist: Twist::default(),
            twist_covariance: [0.0; 36],
        }
    }
}

impl Odometry {
    /// Heading (yaw) of the orientation, rad counter-clockwise.
    pub fn yaw(&self) -> f64 {
        let [x, y, z, w] = self.orientation;
        (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z))
    }

    /// The orientation of a planar heading.
    pub fn from_yaw(theta: f64) -> [f64; 4] {
        let (s, c) = (0.5 * theta).sin_cos();
        [0.0, 0.0, s, c]
    }
}

impl Message for Odometry {
    const TYPE: &'static str = "nav_msgs/msg/Odometry";
    fn write(&self, w: &mut Writer) {
        write_header(w, &self.header);
        w.string(&self.child_frame_id);
        for v in self
            .position
            .iter()
            .chain(&self.orientation)
            .chain(&self.pose_covariance)
        {
            w.f64(*v);
        }
        write_twist(w, &self.twist);
        for v in &self.twist_covariance {
            w.f64(*v);
        }
    }
    fn read(r: &mut Reader) -> Result<Self, CdrError> {
        let mut o = Odometry {
            header: read_header(r)?,
            child_frame_id: r.string("child_frame_id")?,
            ..Odometry::default()
        };
        for v in o.position.iter_mut() {
            *v = r.f64("pose.position")?;
        }
        for v in o.orientation.iter_mut() {
            *v = r.f64("pose.orientation")?;
        }
        for v in o.pose_covariance.iter_mut() {
            *v = r.f64("pose.covariance")?;
        }
        o.twist = read_twist(r)?;
        for v in o.twist_covariance.iter_mut() {
            *v = r.f64("twist.covariance")?;
        }
        Ok(o)
    }
}

/// `std_msgs/msg/Bool`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Bool {
    /// The value.
    pub data: bool,
}

impl Message for Bool {
    const TYPE: &'static str = "std_msgs/msg/Bool";
    fn write(&self, w: &mut Writer) {
        w.bool(self.data);
    }
    fn read(r: &mut Reader) -> Result<Self, CdrError> {
        Ok(Self {
            data: r.bool("data")?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Little-endian bytes of an f64, for the hand-written vectors.
    fn le(v: f64) -> [u8; 8] {
        v.to_le_bytes()
    }

    #[test]
    fn a_twist_is_52_bytes_written_out_by_hand() {
        // Header, then linear x y z and angular x y z, each float64 at an
        // offset (after the header) that is a multiple of 8.
        let mut hand = vec![0x00, 0x01, 0x00, 0x00];
        for v in [0.2, 0.0, 0.0, 0.0, 0.0, -1.5] {
            hand.extend_from_slice(&le(v));
        }
        assert_eq!(hand.len(), 52);
        // 0.2 = 0x3FC999999999999A, -1.5 = 0xBFF8000000000000.
        assert_eq!(
            &hand[4..12],
            &[0x9A, 0x99, 0x99, 0x99, 0x99, 0x99, 0xC9, 0x3F]
        );
        assert_eq!(&hand[44..52], &[0, 0, 0, 0, 0, 0, 0xF8, 0xBF]);
        let t = Twist::planar(0.2, -1.5);
        assert_eq!(t.encode(), hand);
        assert_eq!(Twist::decode(&hand), Ok(t));
        for n in 0..52 {
            assert!(Twist::decode(&hand[..n]).is_err(), "{n} bytes decoded");
        }
    }

    #[test]
    fn a_laser_scan_written_out_by_hand() {
        // stamp 3 s 500 ns; frame "laser"; 7 float32; 2 ranges; no intensities.
        let mut hand = vec![0x00, 0x01, 0x00, 0x00];
        hand.extend_from_slice(&[3, 0, 0, 0]); // sec (body offset 0)
        hand.extend_from_slice(&[0xF4, 0x01, 0, 0]); // nanosec 500
        hand.extend_from_slice(&[6, 0, 0, 0]); // frame_id length with the NUL
        hand.extend_from_slice(b"laser\0"); // body offsets 12..18
        hand.extend_from_slice(&[0, 0]); // pad to 20
        for v in [-1.5f32, 1.5, 3.0, 0.0, 0.1, 0.05, 4.0] {
            hand.extend_from_slice(&v.to_le_bytes());
        }
        hand.extend_from_slice(&[2, 0, 0, 0]);
        hand.extend_from_slice(&0.5f32.to_le_bytes());
        hand.extend_from_slice(&f32::INFINITY.to_le_bytes());
        hand.extend_from_slice(&[0, 0, 0, 0]);
        let s = LaserScan {
            header: Header {
                stamp: Time {
                    sec: 3,
                    nanosec: 500,
                },
                frame_id: "laser".into(),
            },
            angle_min: -1.5,
            angle_max: 1.5,
            angle_increment: 3.0,
            time_increment: 0.0,
            scan_time: 0.1,
            range_min: 0.05,
            range_max: 4.0,
            ranges: vec![0.5, f32::INFINITY],
            intensities: vec![],
        };
        assert_eq!(s.encode(), hand);
        assert_eq!(LaserScan::decode(&hand), Ok(s));
        for n in 0..hand.len() {
            assert!(LaserScan::decode(&hand[..n]).is_err(), "{n} bytes decoded");
        }
    }

    #[test]
    fn inconsistent_scans_are_refused() {
        let mut s = LaserScan {
            ranges: vec![1.0; 3],
            intensities: vec![1.0; 2],
            angle_increment: 0.1,
            ..LaserScan::default()
        };
        let e = LaserScan::decode(&s.encode()).unwrap_err();
        assert!(e.to_string().contains("3 ranges and 2 intensities"), "{e}");
        s.intensities.clear();
        s.angle_increment = 0.0;
        assert!(LaserScan::decode(&s.encode()).is_err());
        s.angle_increment = f32::NAN;
        assert!(LaserScan::decode(&s.encode()).is_err());
    }

    #[test]
    fn range_odometry_and_bool_round_trip() {
        let r = Range {
            range: 0.3,
            max_range: 4.0,
            variance: Some(0.01),
            ..Range::default()
        };
        assert_eq!(Range::decode(&r.encode(), true), Ok(r.clone()));
        let humble = Range {
            variance: None,
            ..r.clone()
        };
        assert_eq!(Range::decode(&humble.encode(), false), Ok(humble.clone()));
        // Iron's bytes read as Humble's leave the variance behind.
        assert_eq!(
            Range::decode(&r.encode(), false),
            Err(CdrError::Trailing(4))
        );
        assert!(Range::decode(&humble.encode(), true).is_err());
        let o = Odometry {
            position: [1.0, -2.0, 0.0],
            orientation: Odometry::from_yaw(0.5),
            twist: Twist::planar(0.1, 0.2),
            ..Odometry::default()
        };
        let back = Odometry::decode(&o.encode()).unwrap();
        assert_eq!(back, o);
        assert!((back.yaw() - 0.5).abs() < 1e-12);
        assert_eq!(Bool::decode(&[0, 1, 0, 0, 1]), Ok(Bool { data: true }));
        assert!(Bool::decode(&[0, 1, 0, 0, 7]).is_err());
    }
}
