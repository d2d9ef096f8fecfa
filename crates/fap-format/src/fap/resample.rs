//! Changing a stream's frame rate.

use super::frame::Frame;
use super::stream::Stream;
use crate::FrameRate;

/// The most frames [`resample`] produces (the reader's default `max_frames`).
pub const MAX_FRAMES: u64 = 10_000_000;

/// Resamples `stream` to `fps` frames per second.
///
/// Frame `n` of the input is shown at time `(n − first) / input fps`, where `first` is the
/// lowest frame number; the output has `round(duration × fps)` frames (at least one),
/// numbered from 0, frame `k` at `k / fps`.
/// Each low-level FAP present in both input frames around that time is interpolated
/// linearly; a FAP present in only one of them takes the value of the nearer frame if that
/// frame has it, and is absent otherwise. FAP 1 and FAP 2 come from the nearer frame
/// (they are selections, not quantities). Comments are not carried over.
///
/// The stream's own rate may be any positive rate (a `.fap` header may hold one out of
/// [`FrameRate`]'s range, and resampling is how it is brought into range).
///
/// # Errors
/// The stream has no frames, its own rate is not a positive finite number, or the result
/// would have more than [`MAX_FRAMES`] frames.
pub fn resample(stream: &Stream, fps: FrameRate) -> Result<Stream, ResampleError> {
    let in_fps = stream.header.fps;
    if !(in_fps.is_finite() && in_fps > 0.0) {
        return Err(ResampleError::StreamRate(in_fps));
    }
    let mut frames: Vec<&Frame> = stream.frames.iter().collect();
    frames.sort_by_key(|f| f.number);
    let (Some(first), Some(last)) = (frames.first(), frames.last()) else {
        return Err(ResampleError::NoFrames);
    };
    let first = f64::from(first.number);
    let last = f64::from(last.number);
    let fps = fps.get();
    let duration_s = (last - first + 1.0) / in_fps;
    let count = (duration_s * fps).round().max(1.0);
    if !count.is_finite() || count > MAX_FRAMES as f64 {
        return Err(ResampleError::TooManyFrames {
            frames: stream.frames.len(),
            fps: in_fps,
        });
    }
    let count = count as u64;
    let mut out = Vec::new();
    for k in 0..count {
        let Ok(k32) = u32::try_from(k) else { break };
        let s = first + (k as f64 / fps) * in_fps; // position in input frame numbers
        let hi = frames.partition_point(|f| f64::from(f.number) < s);
        let (a, b) = match (
            hi.checked_sub(1).map(|i| frames[i]),
            frames.get(hi).copied(),
        ) {
            (Some(a), Some(b)) => (a, b),
            (Some(a), None) => (a, a),
            (None, Some(b)) => (b, b),
            (None, None) => return Err(ResampleError::NoFrames),
        };
        let span = f64::from(b.number) - f64::from(a.number);
        let w = if span > 0.0 {
            ((s - f64::from(a.number)) / span).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let nearest = if w <= 0.5 { a } else { b };
        let mut frame = Frame::new(k32);
        for (fap, v) in nearest.low_level() {
            let value = match (a.get(fap), b.get(fap)) {
                (Some(va), Some(vb)) => {
                    (f64::from(va) + (f64::from(vb) - f64::from(va)) * w) as f32
                }
                _ => v,
            };
            frame.put(fap, value);
        }
        frame.viseme = nearest.viseme;
        frame.expression = nearest.expression;
        out.push(frame);
    }
    let mut header = stream.header.clone();
    header.fps = fps;
    header.declared_frames = out.len() as u64;
    Ok(Stream {
        header,
        frames: out,
        trailing_comments: Vec::new(),
    })
}

/// Why [`resample`] cannot resample a stream.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ResampleError {
    /// The stream has no frames to resample.
    #[error("the stream has no frames")]
    NoFrames,
    /// The stream's own rate is not a positive finite number.
    #[error("the stream's own frame rate {0} is not a positive number")]
    StreamRate(f64),
    /// The result would have more than [`MAX_FRAMES`] frames.
    #[error("{frames} frames at {fps} fps would become more than {MAX_FRAMES} frames")]
    TooManyFrames {
        /// The stream's frames.
        frames: usize,
        /// The stream's own rate.
        fps: f64,
    },
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fap::Header;
    use crate::tables::faps::FapId;

    fn rate(fps: f64) -> FrameRate {
        FrameRate::new(fps).expect("in range")
    }

    fn ramp(n: u32, fps: f64) -> Stream {
        let jaw = FapId::OPEN_JAW;
        let frames = (0..n)
            .map(|i| {
                let mut f = Frame::new(i);
                f.put(jaw, (i * 10) as f32);
                f
            })
            .collect();
        Stream {
            header: Header::new("ramp", fps, u64::from(n)),
            frames,
            trailing_comments: vec![],
        }
    }

    #[test]
    fn doubling_the_rate_interpolates_between_frames() {
        let out = resample(&ramp(5, 25.0), rate(50.0)).expect("valid");
        assert_eq!(out.frames.len(), 10);
        assert_eq!(out.header.declared_frames, 10);
        let jaw = FapId::OPEN_JAW;
        let values: Vec<f32> = out.frames.iter().filter_map(|f| f.get(jaw)).collect();
        assert_eq!(
            values,
            [0.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0, 40.0]
        );
    }

    #[test]
    fn a_stream_that_does_not_start_at_frame_zero_starts_at_its_first_frame() {
        let mut s = ramp(6, 25.0);
        s.frames.drain(..2); // frames 2..=5, values 20..=50
        let out = resample(&s, rate(50.0)).expect("valid");
        let jaw = FapId::OPEN_JAW;
        let values: Vec<f32> = out.frames.iter().filter_map(|f| f.get(jaw)).collect();
        assert_eq!(values, [20.0, 25.0, 30.0, 35.0, 40.0, 45.0, 50.0, 50.0]);
    }

    #[test]
    fn halving_the_rate_keeps_every_other_frame() {
        let out = resample(&ramp(10, 50.0), rate(25.0)).expect("valid");
        let jaw = FapId::OPEN_JAW;
        let values: Vec<f32> = out.frames.iter().filter_map(|f| f.get(jaw)).collect();
        assert_eq!(values, [0.0, 20.0, 40.0, 60.0, 80.0]);
    }

    #[test]
    fn what_cannot_be_resampled_says_why() {
        assert_eq!(
            resample(&ramp(20, 0.001), rate(1000.0)).map(|_| ()),
            Err(ResampleError::TooManyFrames {
                frames: 20,
                fps: 0.001
            }),
            "no unbounded output"
        );
        for bad in [0.0, -25.0, f64::NAN, f64::INFINITY] {
            assert_eq!(
                resample(&ramp(3, bad), rate(25.0))
                    .map(|_| ())
                    .map_err(|e| e.to_string()),
                Err(format!(
                    "the stream's own frame rate {bad} is not a positive number"
                )),
            );
        }
        let tiny = resample(&ramp(3, 1e-300), rate(25.0)).map(|_| ());
        assert!(
            matches!(tiny, Err(ResampleError::TooManyFrames { .. })),
            "{tiny:?}"
        );
        assert_eq!(
            resample(&ramp(0, 25.0), rate(50.0)).map(|_| ()),
            Err(ResampleError::NoFrames)
        );
        assert_eq!(
            ResampleError::TooManyFrames {
                frames: 2,
                fps: 0.000004
            }
            .to_string(),
            "2 frames at 0.000004 fps would become more than 10000000 frames"
        );
    }
}
