//! Whole-stream edits: selecting frames and renumbering.

use std::ops::RangeInclusive;

use super::frame::Frame;
use super::stream::Stream;

/// Keeps the frames whose numbers are in `range`, in their order.
pub fn select(stream: &mut Stream, range: RangeInclusive<u32>) {
    stream.frames.retain(|f| range.contains(&f.number));
    stream.header.declared_frames = stream.frames.len() as u64;
}

/// Puts a stream in the form every reader loads the same way: frames sorted by number and
/// renumbered from 0 (the first frame becomes frame 0), gaps between frame numbers filled
/// with empty frames (no FAP present: the neutral face, which is what Xface plays for a
/// missing frame), and the declared count set to the result.
///
/// Returns how many empty frames were inserted. Gaps are bounded by `max_gap`: a larger
/// one is left closed (its frames are not inserted) and counted as 0, so a stray frame
/// number cannot make the stream huge.
pub fn normalize(stream: &mut Stream, max_gap: u32) -> usize {
    stream.frames.sort_by_key(|f| f.number);
    let Some(first) = stream.frames.first().map(|f| f.number) else {
        stream.header.declared_frames = 0;
        return 0;
    };
    let mut out: Vec<Frame> = Vec::with_capacity(stream.frames.len());
    let mut inserted = 0;
    let mut prev: Option<u32> = None;
    let mut next = 0u32;
    for mut frame in std::mem::take(&mut stream.frames) {
        let rel = frame.number - first;
        if let Some(p) = prev {
            let gap = rel.saturating_sub(p).saturating_sub(1);
            if gap > 0 && gap <= max_gap {
                for _ in 0..gap {
                    out.push(Frame::new(next));
                    next += 1;
                    inserted += 1;
                }
            }
        }
        prev = Some(rel);
        frame.number = next;
        next += 1;
        out.push(frame);
    }
    stream.frames = out;
    stream.header.declared_frames = stream.frames.len() as u64;
    inserted
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fap::Header;
    use crate::tables::faps::FapId;

    fn stream(numbers: &[u32]) -> Stream {
        let jaw = FapId::OPEN_JAW;
        let frames = numbers
            .iter()
            .map(|&n| {
                let mut f = Frame::new(n);
                f.put(jaw, n as f32);
                f
            })
            .collect();
        Stream {
            header: Header::new("s", 25.0, 99),
            frames,
            trailing_comments: vec![],
        }
    }

    #[test]
    fn normalize_sorts_shifts_and_fills() {
        let mut s = stream(&[3, 1, 2, 6]);
        assert_eq!(normalize(&mut s, 100), 2);
        let numbers: Vec<u32> = s.frames.iter().map(|f| f.number).collect();
        assert_eq!(numbers, [0, 1, 2, 3, 4, 5]);
        let jaw = FapId::OPEN_JAW;
        let values: Vec<Option<f32>> = s.frames.iter().map(|f| f.get(jaw)).collect();
        assert_eq!(
            values,
            [Some(1.0), Some(2.0), Some(3.0), None, None, Some(6.0)]
        );
        assert_eq!(s.header.declared_frames, 6);
    }

    #[test]
    fn huge_gaps_are_not_filled() {
        let mut s = stream(&[0, 1_000_000]);
        assert_eq!(normalize(&mut s, 1000), 0);
        assert_eq!(s.frames.len(), 2);
    }

    #[test]
    fn select_is_inclusive() {
        let mut s = stream(&[0, 1, 2, 3, 4]);
        select(&mut s, 1..=3);
        assert_eq!(
            s.frames.iter().map(|f| f.number).collect::<Vec<_>>(),
            [1, 2, 3]
        );
        assert_eq!(s.header.declared_frames, 3);
    }
}
