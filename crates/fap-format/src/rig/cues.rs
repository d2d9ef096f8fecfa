//! Cue lists: a value held over a span of time, as Rhubarb's `mouthCues` and TalkingHead's
//! viseme and word lists give mouth shapes and words.

/// A value held from `start` to `end`, seconds.
#[derive(Clone, Debug, PartialEq)]
pub struct Cue<T> {
    /// The start, seconds.
    pub start: f64,
    /// The end, seconds.
    pub end: f64,
    /// The value.
    pub value: T,
}

/// Builds a contiguous cue list from values that each start where the one before ends,
/// merging runs of the same value.
#[derive(Clone, Debug)]
pub struct CueBuilder<T> {
    cues: Vec<Cue<T>>,
}

impl<T> Default for CueBuilder<T> {
    fn default() -> Self {
        CueBuilder { cues: Vec::new() }
    }
}

impl<T: PartialEq> CueBuilder<T> {
    /// An empty list.
    pub fn new() -> CueBuilder<T> {
        CueBuilder::default()
    }

    /// `value` holds from `start` on (until the next value's start, or the end). A start
    /// before the last one's is moved up to it.
    pub fn push(&mut self, start: f64, value: T) {
        if let Some(last) = self.cues.last_mut() {
            let start = start.max(last.start);
            last.end = start;
            if last.value == value {
                return;
            }
            if last.end <= last.start {
                // The last value held for no time: this one takes its place.
                last.value = value;
                return;
            }
            self.cues.push(Cue {
                start,
                end: start,
                value,
            });
        } else {
            self.cues.push(Cue {
                start,
                end: start,
                value,
            });
        }
    }

    /// The list, the last cue ending at `end` (or where it starts, if that is later).
    pub fn finish(mut self, end: f64) -> Vec<Cue<T>> {
        if let Some(last) = self.cues.last_mut() {
            last.end = end.max(last.start);
        }
        self.cues
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_merge_and_cues_touch() {
        let mut b = CueBuilder::new();
        for (t, v) in [
            (0.0, 'X'),
            (0.04, 'X'),
            (0.08, 'A'),
            (0.12, 'D'),
            (0.12, 'C'),
            (0.2, 'C'),
        ] {
            b.push(t, v);
        }
        let cues = b.finish(0.3);
        let got: Vec<(f64, f64, char)> = cues.iter().map(|c| (c.start, c.end, c.value)).collect();
        assert_eq!(
            got,
            vec![(0.0, 0.08, 'X'), (0.08, 0.12, 'A'), (0.12, 0.3, 'C')]
        );
    }
}
