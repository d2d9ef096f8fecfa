//! Random blinks from a seeded, platform-independent generator.

use crate::model::Model;

/// A small deterministic generator (SplitMix64), so that the same seed gives the same
/// blinks on every platform.
#[derive(Clone, Debug)]
pub(super) struct SplitMix(pub(super) u64);

impl SplitMix {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub(super) fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[derive(Clone, Debug)]
pub(super) struct Blinks {
    rng: SplitMix,
    /// Start times of the blinks generated so far.
    starts: Vec<f64>,
    next: f64,
}

impl Blinks {
    pub(super) fn new(seed: u64, model: &Model) -> Blinks {
        let mut rng = SplitMix(seed ^ 0xB11C_0000);
        let b = &model.blink;
        let next = 0.5 + rng.unit() * (b.interval_max_s - 0.5).max(0.0);
        Blinks {
            rng,
            starts: Vec::new(),
            next,
        }
    }

    /// Closure 0..1 at `t` (times only ever increase).
    pub(super) fn closure(&mut self, model: &Model, t: f64) -> f64 {
        let b = &model.blink;
        while self.next <= t {
            self.starts.push(self.next);
            self.next += b.interval_min_s + self.rng.unit() * (b.interval_max_s - b.interval_min_s);
        }
        let total = b.close_s + b.hold_s + b.open_s;
        let smooth = |x: f64| {
            let x = x.clamp(0.0, 1.0);
            x * x * (3.0 - 2.0 * x)
        };
        let mut c: f64 = 0.0;
        for &s in self.starts.iter().rev() {
            let dt = t - s;
            if dt > total {
                break;
            }
            let v = if dt < b.close_s {
                smooth(dt / b.close_s.max(1e-9))
            } else if dt < b.close_s + b.hold_s {
                1.0
            } else {
                1.0 - smooth((dt - b.close_s - b.hold_s) / b.open_s.max(1e-9))
            };
            c = c.max(v);
        }
        c
    }
}
