//! Generation options.

use crate::blend::BlendMode;

/// Generation options.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct GenOptions {
    /// Frames per second (default 25), a [`fap_format::FrameRate`] ([`Generator::new`](super::Generator::new)
    /// checks it).
    pub fps: f64,
    /// Blending mode (default layered).
    pub mode: BlendMode,
    /// Seed of the blink and head-motion generator (default 1).
    pub seed: u64,
    /// Random blinks (default on).
    pub blinks: bool,
    /// Subtle head motion (default off).
    pub head_motion: bool,
    /// Keep everything the trace needs (default on). Off, the generator forgets each
    /// segment once no frame to come can reach it, and records no syllables and no
    /// additions, so that memory stays flat however long the input
    /// ([`Generator::into_trace`](super::Generator::into_trace) then has counts only).
    pub keep_trace: bool,
    /// Keep every syllable's span and visemes for rig cue lists (default off;
    /// [`Generator::placed_syllables`](super::Generator::placed_syllables)). Memory grows by about 100 bytes a syllable.
    pub keep_visemes: bool,
}

impl Default for GenOptions {
    fn default() -> Self {
        GenOptions {
            fps: 25.0,
            mode: BlendMode::Layered,
            seed: 1,
            blinks: true,
            head_motion: false,
            keep_trace: true,
            keep_visemes: false,
        }
    }
}

impl GenOptions {
    /// Sets the frame rate.
    pub fn fps(mut self, fps: f64) -> Self {
        self.fps = fps;
        self
    }
    /// Sets the mode.
    pub fn mode(mut self, mode: BlendMode) -> Self {
        self.mode = mode;
        self
    }
    /// Sets the seed.
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }
    /// Turns blinks on or off.
    pub fn blinks(mut self, on: bool) -> Self {
        self.blinks = on;
        self
    }
    /// Turns head motion on or off.
    pub fn head_motion(mut self, on: bool) -> Self {
        self.head_motion = on;
        self
    }
    /// Keeps what the trace needs, or forgets finished segments (see
    /// [`GenOptions::keep_trace`]).
    pub fn keep_trace(mut self, on: bool) -> Self {
        self.keep_trace = on;
        self
    }
    /// Keeps the placed syllables and visemes, or not (see [`GenOptions::keep_visemes`]).
    pub fn keep_visemes(mut self, on: bool) -> Self {
        self.keep_visemes = on;
        self
    }
}
