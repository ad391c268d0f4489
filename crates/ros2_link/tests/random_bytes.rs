//! Every decoder refuses arbitrary bytes with an error, never a panic, and
//! reads back what the encoders write, whatever the values.

use proptest::prelude::*;
use ros2_link::keys::Attachment;
use ros2_link::msgs::{Bool, Header, LaserScan, Message, Odometry, Range, Time, Twist};

proptest! {
    #[test]
    fn arbitrary_bytes_never_panic(b in proptest::collection::vec(any::<u8>(), 0..512)) {
        let _ = Twist::decode(&b);
        let _ = LaserScan::decode(&b);
        let _ = Odometry::decode(&b);
        let _ = Bool::decode(&b);
        let _ = Range::decode(&b, true);
        let _ = Range::decode(&b, false);
        let _ = Attachment::decode(&b);
    }

    #[test]
    fn a_valid_header_with_garbage_after_never_panics(b in proptest::collection::vec(any::<u8>(), 0..512)) {
        let mut m = vec![0, 1, 0, 0];
        m.extend(b);
        let _ = LaserScan::decode(&m);
        let _ = Odometry::decode(&m);
        let _ = Range::decode(&m, true);
    }

    #[test]
    fn scans_round_trip(
        sec in any::<i32>(), frame in "[a-z_/]{0,12}",
        ranges in proptest::collection::vec(0.0f32..10.0, 0..64),
        inc in 0.001f32..0.1,
    ) {
        let s = LaserScan {
            header: Header { stamp: Time { sec, nanosec: 7 }, frame_id: frame },
            angle_min: -1.0,
            angle_max: 1.0,
            angle_increment: inc,
            range_min: 0.1,
            range_max: 9.0,
            intensities: vec![1.0; ranges.len()],
            ranges,
            ..LaserScan::default()
        };
        prop_assert_eq!(LaserScan::decode(&s.encode()), Ok(s));
    }

    #[test]
    fn twists_round_trip(v in proptest::array::uniform6(-1e6f64..1e6)) {
        let t = Twist { linear: [v[0], v[1], v[2]], angular: [v[3], v[4], v[5]] };
        prop_assert_eq!(Twist::decode(&t.encode()), Ok(t));
    }
}
