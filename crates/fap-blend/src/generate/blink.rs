//! Random blinks from a seeded, platform-independent generator.

use std::collections::VecDeque;

use crate::model::{MIN_BLINK_INTERVAL_S, Model};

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
    /// Start times of the blinks that may still show, oldest first: those that ended before
    /// the last time asked are dropped (times only increase), so at most a few are held.
    starts: VecDeque<f64>,
    /// The start of the next blink.
    next: f64,
}

impl Blinks {
    pub(super) fn new(seed: u64, model: &Model) -> Blinks {
        let mut rng = SplitMix(seed ^ 0xB11C_0000);
        let b = &model.blink;
        let next = 0.5 + rng.unit() * (b.interval_max_s - 0.5).max(0.0);
        Blinks {
            rng,
            starts: VecDeque::new(),
            next,
        }
    }

    /// Closure 0..1 at `t` (times only ever increase).
    pub(super) fn closure(&mut self, model: &Model, t: f64) -> f64 {
        let b = &model.blink;
        let total = b.close_s + b.hold_s + b.open_s;
        while self.next <= t {
            self.starts.push_back(self.next);
            let step = b.interval_min_s + self.rng.unit() * (b.interval_max_s - b.interval_min_s);
            // A parsed model's interval is never below the floor; a model built in code
            // may be, and must not stall the schedule.
            self.next += step.max(MIN_BLINK_INTERVAL_S);
        }
        // A blink over at `t` is over at every later time: it can never show again.
        while self.starts.front().is_some_and(|&s| t - s > total) {
            self.starts.pop_front();
        }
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The schedule as first written: every start kept, all looked at.
    fn closure_keeping_every_start(model: &Model, seed: u64, times: &[f64]) -> Vec<f64> {
        let b = &model.blink;
        let mut rng = SplitMix(seed ^ 0xB11C_0000);
        let mut next = 0.5 + rng.unit() * (b.interval_max_s - 0.5).max(0.0);
        let mut starts = Vec::new();
        let total = b.close_s + b.hold_s + b.open_s;
        let smooth = |x: f64| {
            let x = x.clamp(0.0, 1.0);
            x * x * (3.0 - 2.0 * x)
        };
        times
            .iter()
            .map(|&t| {
                while next <= t {
                    starts.push(next);
                    next += b.interval_min_s + rng.unit() * (b.interval_max_s - b.interval_min_s);
                }
                let mut c: f64 = 0.0;
                for &s in starts.iter().rev() {
                    let dt = t - s;
                    if dt > total {
                        break;
                    }
                    c = c.max(if dt < b.close_s {
                        smooth(dt / b.close_s.max(1e-9))
                    } else if dt < b.close_s + b.hold_s {
                        1.0
                    } else {
                        1.0 - smooth((dt - b.close_s - b.hold_s) / b.open_s.max(1e-9))
                    });
                }
                c
            })
            .collect()
    }

    #[test]
    fn only_the_blinks_that_may_show_are_kept_and_the_closure_is_unchanged() {
        let mut fast = Model::default_model();
        // Blinks back to back: every interval is exactly one blink.
        let b = &mut fast.blink;
        b.interval_min_s = b.close_s + b.hold_s + b.open_s;
        b.interval_max_s = b.interval_min_s;
        for model in [Model::builtin(), &fast] {
            let times: Vec<f64> = (0..25 * 600).map(|n| f64::from(n) / 25.0).collect();
            let expected = closure_keeping_every_start(model, 7, &times);
            let mut blinks = Blinks::new(7, model);
            for (&t, &e) in times.iter().zip(&expected) {
                assert_eq!(blinks.closure(model, t).to_bits(), e.to_bits(), "at {t} s");
                assert!(
                    blinks.starts.len() <= 2,
                    "{} starts held",
                    blinks.starts.len()
                );
            }
        }
    }

    #[test]
    fn an_interval_below_the_floor_still_moves_the_schedule_on() {
        // Not a model a file can give (Model::parse refuses it), but one built in code.
        let mut m = Model::default_model();
        m.blink.interval_min_s = 1e-300;
        m.blink.interval_max_s = 1e-300;
        let mut blinks = Blinks::new(1, &m);
        let _ = blinks.closure(&m, 3600.0);
        assert!(blinks.next > 3600.0);
        assert!(
            blinks.starts.len() <= 4,
            "{} starts held",
            blinks.starts.len()
        );
    }
}
