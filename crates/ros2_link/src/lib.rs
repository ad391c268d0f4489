//! # ros2-link
//!
//! ROS 2 robots driven by the operant controller over zenoh, with no ROS
//! installed: [`cdr`] and [`msgs`] (Twist, LaserScan, Range, Odometry,
//! Bool), [`type_hash`] (RIHS01 from the `.msg` definitions in `msg/`),
//! [`keys`] (rmw_zenoh's and zenoh-bridge-ros2dds' key mappings, tokens,
//! attachments), [`mapping`] (scans to CSs, wheels to Twists), [`robot`]
//! (the link's `Robot` over a [`robot::Wire`]), [`net`] (a ROS 2 node on a
//! zenoh session) and [`simulate`] (a ROS 2 robot for tests).
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod cdr;
pub mod keys;
pub mod mapping;
pub mod msgs;
pub mod net;
pub mod robot;
pub mod simulate;
pub mod type_hash;
