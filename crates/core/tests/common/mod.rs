//! Frame builders shared by the integration tests.
#![allow(dead_code)]

use operant_core::SensorFrame;

/// Khepera frame: IR readings (0..1023) and light readings (0..500, lower = brighter).
pub fn khepera(prox: [f64; 8], light: [f64; 8], collision: bool, target_angle: f64) -> SensorFrame {
    SensorFrame {
        proximity: prox.to_vec(),
        light: light.to_vec(),
        collision,
        target_angle,
    }
}

pub const DARK: [f64; 8] = [500.0; 8];
pub const CLEAR: [f64; 8] = [0.0; 8];
/// An obstacle at the robot's right (sensors 4 and 5: -45 and -90 degrees).
pub const RIGHT: [f64; 8] = [0.0, 0.0, 0.0, 100.0, 700.0, 900.0, 0.0, 0.0];
/// An obstacle at the robot's left (sensors 0 and 1: +90 and +45 degrees).
pub const LEFT: [f64; 8] = [900.0, 700.0, 100.0, 0.0, 0.0, 0.0, 0.0, 0.0];
/// A light at the robot's left.
pub const LIGHT_LEFT: [f64; 8] = [60.0, 100.0, 400.0, 500.0, 500.0, 500.0, 500.0, 500.0];

/// A small deterministic generator for test inputs.
pub struct Xorshift(pub u64);

impl Xorshift {
    pub fn next_f64(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A plausible Khepera frame: obstacles approaching on random sides, lights.
    pub fn khepera_frame(&mut self, t: usize) -> SensorFrame {
        let side = (t / 30) % 8;
        let near = (t % 30) as f64 / 30.0;
        let mut prox = [0.0; 8];
        for (i, p) in prox.iter_mut().enumerate() {
            *p = if i == side {
                1023.0 * near
            } else {
                30.0 * self.next_f64()
            };
        }
        let mut light = [0.0; 8];
        for l in &mut light {
            *l = 500.0 - 450.0 * self.next_f64() * self.next_f64();
        }
        khepera(prox, light, t % 30 == 29, 0.6 * (self.next_f64() - 0.5))
    }
}
