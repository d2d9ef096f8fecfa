//! Writing a FAP stream in a rig form, a frame at a time: [`RigWriter`].

use std::borrow::Cow;
use std::io::{self, Write};

use super::cues::{Cue, CueBuilder};
use super::json::{self as rig_json, ArkitJsonWriter, VrmJsonWriter};
use super::live_link::LiveLinkWriter;
use super::{ArkitMap, ArkitReader, Emotions, OculusViseme, RhubarbShape, VisemeTable, VrmFrame};
use crate::fap::Frame;
use crate::{FrameRate, StreamFormat};

/// The expression layer of a frame, as a face model reads it: what the VRM form writes as
/// emotions, and what the mouth forms take off a frame before they read its viseme.
///
/// Without one, a [`RigWriter`] reads each frame's mouth as it is and writes no emotion.
/// `fap_blend::emotion::ExpressionReader` is one, for a `fap_blend` model.
pub trait ExpressionLayer {
    /// The intensities of the six expressions (joy, sadness, anger, fear, disgust,
    /// surprise) `frame` shows.
    fn emotions(&self, frame: &Frame) -> Emotions;

    /// `frame` without its expression layer: the speech, from which the visemes are read.
    fn speech_part(&self, frame: &Frame) -> Frame;
}

/// Cue lists known before the frames (a generator's own visemes and syllables), which the
/// cue forms (`talkinghead-json`, `rhubarb-json`) write instead of reading each frame's
/// mouth.
pub trait CueTrack {
    /// The Oculus visemes from 0 to `duration_s` seconds.
    fn oculus(&self, duration_s: f64) -> Vec<Cue<OculusViseme>>;

    /// The Rhubarb mouth shapes from 0 to `duration_s` seconds.
    fn rhubarb(&self, duration_s: f64) -> Vec<Cue<RhubarbShape>>;

    /// The words (TalkingHead shows them as subtitles).
    fn words(&self) -> Vec<Cue<String>>;
}

/// The output of each rig form.
enum Form<W: Write> {
    Csv(LiveLinkWriter<W>),
    ArkitJson(ArkitJsonWriter<W>),
    Vrm(VrmJsonWriter<W>),
    Oculus(W, CueBuilder<OculusViseme>),
    Rhubarb(W, CueBuilder<RhubarbShape>),
}

/// Writes frames in a rig form ([`StreamFormat::is_rig`]), a frame at a time: frame `n` is
/// at `n / fps` seconds. The per-frame forms write each frame as it comes; the cue forms
/// hold one cue per change of mouth shape until [`RigWriter::finish`].
///
/// ```
/// use fap_format::{FapId, FrameRate, StreamFormat, fap::Frame, rig::RigWriter};
///
/// let fps = FrameRate::new(25.0)?;
/// let mut w = RigWriter::new(StreamFormat::ArkitCsv, Vec::new(), fps)?.expect("a rig form");
/// let mut frame = Frame::new(0);
/// frame.set(FapId::OPEN_JAW, 512.0).expect("a low-level FAP");
/// w.write_frame(&frame)?;
/// let csv = String::from_utf8(w.finish()?).expect("UTF-8");
/// assert!(csv.starts_with("Timecode,BlendShapeCount,"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct RigWriter<W: Write> {
    form: Form<W>,
    reader: ArkitReader<'static>,
    expressions: Option<Box<dyn ExpressionLayer + Send>>,
    fps: FrameRate,
    frames: u64,
    track: Option<Box<dyn CueTrack + Send>>,
    sound_file: String,
}

impl<W: Write> RigWriter<W> {
    /// Starts writing frames at `fps` in `format`; `None` if `format` is not a rig form.
    ///
    /// # Errors
    /// The start of the output cannot be written.
    pub fn new(format: StreamFormat, out: W, fps: FrameRate) -> io::Result<Option<RigWriter<W>>> {
        let form = match format {
            StreamFormat::ArkitCsv => Form::Csv(LiveLinkWriter::new(out)?),
            StreamFormat::ArkitJson => Form::ArkitJson(ArkitJsonWriter::new(out, fps)?),
            StreamFormat::VrmJson => Form::Vrm(VrmJsonWriter::new(out, fps)?),
            StreamFormat::TalkingHeadJson => Form::Oculus(out, CueBuilder::new()),
            StreamFormat::RhubarbJson => Form::Rhubarb(out, CueBuilder::new()),
            _ => return Ok(None),
        };
        Ok(Some(RigWriter {
            form,
            reader: ArkitMap::standard().reader(),
            expressions: None,
            fps,
            frames: 0,
            track: None,
            sound_file: String::new(),
        }))
    }

    /// Reads each frame's expression layer by `layer` (the VRM form's emotions, and the
    /// mouth without them for the visemes). Default: none, the mouth as it is.
    pub fn set_expressions(&mut self, layer: Box<dyn ExpressionLayer + Send>) {
        self.expressions = Some(layer);
    }

    /// Takes the cue forms' visemes and words from `track` instead of reading each frame's
    /// mouth. Default: read from the frames.
    pub fn set_track(&mut self, track: Box<dyn CueTrack + Send>) {
        self.track = Some(track);
    }

    /// Names the audio the cues go with (Rhubarb's `metadata.soundFile`). Default: empty.
    pub fn set_sound_file(&mut self, name: &str) {
        name.clone_into(&mut self.sound_file);
    }

    /// Writes one frame.
    ///
    /// # Errors
    /// Writing fails.
    pub fn write_frame(&mut self, frame: &Frame) -> io::Result<()> {
        let t = f64::from(frame.number) / self.fps.get();
        self.frames = self.frames.max(u64::from(frame.number) + 1);
        let table = VisemeTable::standard();
        let layer = self.expressions.as_deref();
        let reads_cues = self.track.is_none();
        match &mut self.form {
            Form::Csv(w) => w.write_row(t, &self.reader.read(frame)),
            Form::ArkitJson(w) => w.write_frame(frame.number, t, &self.reader.read(frame)),
            Form::Vrm(w) => {
                let emotions = layer.map_or([0.0; 6], |l| l.emotions(frame));
                let vrm = VrmFrame::new(
                    &table.oculus_weights(&speech_part(layer, frame)),
                    &self.reader.read(frame),
                    &emotions,
                );
                w.write_frame(frame.number, t, &vrm)
            }
            Form::Oculus(_, cues) => {
                if reads_cues {
                    cues.push(t, table.nearest(&speech_part(layer, frame)).oculus);
                }
                Ok(())
            }
            Form::Rhubarb(_, cues) => {
                if reads_cues {
                    cues.push(t, table.nearest(&speech_part(layer, frame)).rhubarb);
                }
                Ok(())
            }
        }
    }

    /// Ends the output (the cue forms write their lists, over the frames' duration) and
    /// gives it back.
    ///
    /// # Errors
    /// Writing fails.
    pub fn finish(self) -> io::Result<W> {
        let duration = self.frames as f64 / self.fps.get();
        match self.form {
            Form::Csv(w) => w.finish(),
            Form::ArkitJson(w) => w.finish(),
            Form::Vrm(w) => w.finish(),
            Form::Oculus(out, cues) => {
                let (visemes, words) = match &self.track {
                    Some(t) => (t.oculus(duration), t.words()),
                    None => (cues.finish(duration), Vec::new()),
                };
                rig_json::write_talkinghead(out, &visemes, &words)
            }
            Form::Rhubarb(out, cues) => {
                let cues = match &self.track {
                    Some(t) => t.rhubarb(duration),
                    None => cues.finish(duration),
                };
                rig_json::write_rhubarb(out, &cues, duration, &self.sound_file)
            }
        }
    }
}

/// `frame`'s speech part: without its expression layer, if there is one.
fn speech_part<'f>(
    layer: Option<&(dyn ExpressionLayer + Send)>,
    frame: &'f Frame,
) -> Cow<'f, Frame> {
    match layer {
        Some(layer) => Cow::Owned(layer.speech_part(frame)),
        None => Cow::Borrowed(frame),
    }
}
