//! Writing a FAP stream as an avatar rig's animation (`--to arkit-csv` and the other rig
//! forms of `fap-convert` and `fap-gen`), and the rig members of `fap-gen --stream` lines.

use std::io::Write;

use fap_blend::cues::{PlacedSyllable, rig_row, viseme_cues, word_cues};
use fap_blend::emotion::ExpressionReader;
use fap_blend::model::Model;
use fap_format::FrameRate;
use fap_format::fap::Frame;
use fap_format::rig::cues::{Cue, CueBuilder};
use fap_format::rig::json::{self as rig_json, ArkitJsonWriter, VrmJsonWriter};
use fap_format::rig::live_link::LiveLinkWriter;
use fap_format::rig::{ArkitMap, OculusViseme, RhubarbShape, VisemeTable, VrmFrame};

/// A rig form.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RigForm {
    /// Live Link Face's CSV.
    ArkitCsv,
    /// Per-frame ARKit weights as JSON.
    ArkitJson,
    /// TalkingHead's viseme and word lists.
    TalkingHeadJson,
    /// Rhubarb Lip Sync's mouth cues.
    RhubarbJson,
    /// Per-frame VRM expression weights.
    VrmJson,
}

/// The cue lists of a generated stream: the generator's own visemes and syllables.
#[derive(Clone, Debug, Default)]
pub struct Track {
    /// The syllables as placed.
    pub placed: Vec<PlacedSyllable>,
}

enum Writer<W: Write> {
    Csv(LiveLinkWriter<W>),
    ArkitJson(ArkitJsonWriter<W>),
    Vrm(VrmJsonWriter<W>),
    Oculus(W, CueBuilder<OculusViseme>),
    Rhubarb(W, CueBuilder<RhubarbShape>),
}

/// Writes frames in a rig form, a frame at a time. The cue forms hold one cue per change of
/// mouth shape until [`RigSink::finish`].
pub struct RigSink<W: Write> {
    writer: Writer<W>,
    reader: fap_format::rig::ArkitReader<'static>,
    expressions: ExpressionReader,
    fps: FrameRate,
    frames: u64,
    track: Option<Track>,
    sound_file: String,
}

impl<W: Write> RigSink<W> {
    /// Starts writing frames at `fps`. The VRM form reads the expressions by `model`'s.
    ///
    /// # Errors
    /// The start cannot be written, or the model's expressions cannot be told apart.
    pub fn new(form: RigForm, out: W, fps: FrameRate, model: &Model) -> anyhow::Result<RigSink<W>> {
        let writer = match form {
            RigForm::ArkitCsv => Writer::Csv(LiveLinkWriter::new(out)?),
            RigForm::ArkitJson => Writer::ArkitJson(ArkitJsonWriter::new(out, fps)?),
            RigForm::VrmJson => Writer::Vrm(VrmJsonWriter::new(out, fps)?),
            RigForm::TalkingHeadJson => Writer::Oculus(out, CueBuilder::new()),
            RigForm::RhubarbJson => Writer::Rhubarb(out, CueBuilder::new()),
        };
        Ok(RigSink {
            writer,
            reader: ArkitMap::standard().reader(),
            expressions: ExpressionReader::new(model)?,
            fps,
            frames: 0,
            track: None,
            sound_file: String::new(),
        })
    }

    /// Takes the cue forms' visemes and words from the generator's track instead of
    /// reading each frame's mouth.
    pub fn set_track(&mut self, track: Track) {
        self.track = Some(track);
    }

    /// Names the audio the cues go with (Rhubarb's `metadata.soundFile`).
    pub fn set_sound_file(&mut self, name: &str) {
        name.clone_into(&mut self.sound_file);
    }

    /// Reads the expressions by `model`'s instead of the built-in model's.
    ///
    /// # Errors
    /// The model's expressions cannot be told apart.
    pub fn set_model(&mut self, model: &Model) -> anyhow::Result<()> {
        self.expressions = ExpressionReader::new(model)?;
        Ok(())
    }

    /// Writes one frame.
    ///
    /// # Errors
    /// I/O errors.
    pub fn write_frame(&mut self, frame: &Frame) -> anyhow::Result<()> {
        let t = f64::from(frame.number) / self.fps.get();
        self.frames = self.frames.max(u64::from(frame.number) + 1);
        let table = VisemeTable::standard();
        match &mut self.writer {
            Writer::Csv(w) => w.write_row(t, &self.reader.read(frame))?,
            Writer::ArkitJson(w) => w.write_frame(frame.number, t, &self.reader.read(frame))?,
            Writer::Vrm(w) => {
                let speech = self.expressions.speech_part(frame);
                let vrm = VrmFrame::new(
                    &table.oculus_weights(&speech),
                    &self.reader.read(frame),
                    &self.expressions.read(frame),
                );
                w.write_frame(frame.number, t, &vrm)?;
            }
            Writer::Oculus(_, cues) => {
                if self.track.is_none() {
                    let speech = self.expressions.speech_part(frame);
                    cues.push(t, table.nearest(&speech).oculus);
                }
            }
            Writer::Rhubarb(_, cues) => {
                if self.track.is_none() {
                    let speech = self.expressions.speech_part(frame);
                    cues.push(t, table.nearest(&speech).rhubarb);
                }
            }
        }
        Ok(())
    }

    /// Ends the output and gives it back.
    ///
    /// # Errors
    /// I/O errors.
    pub fn finish(self) -> anyhow::Result<W> {
        let duration = self.frames as f64 / self.fps.get();
        let track = self.track;
        let sound_file = self.sound_file;
        Ok(match self.writer {
            Writer::Csv(w) => w.finish()?,
            Writer::ArkitJson(w) => w.finish()?,
            Writer::Vrm(w) => w.finish()?,
            Writer::Oculus(out, cues) => {
                let (visemes, words) = match &track {
                    Some(t) => (
                        map_cues(&viseme_cues(&t.placed, duration), |r| r.oculus),
                        word_cues(&t.placed),
                    ),
                    None => (cues.finish(duration), Vec::new()),
                };
                rig_json::write_talkinghead(out, &visemes, &words)?
            }
            Writer::Rhubarb(out, cues) => {
                let cues = match &track {
                    Some(t) => map_cues(&viseme_cues(&t.placed, duration), |r| r.rhubarb),
                    None => cues.finish(duration),
                };
                rig_json::write_rhubarb(out, &cues, duration, &sound_file)?
            }
        })
    }
}

/// The paper-viseme cues as another rig's shapes, runs merged.
fn map_cues<T: PartialEq + Copy>(
    cues: &[Cue<fap_blend::viseme::Viseme>],
    shape: impl Fn(&fap_format::rig::VisemeRow) -> T,
) -> Vec<Cue<T>> {
    let mut b = CueBuilder::new();
    let mut end = 0.0;
    for c in cues {
        if let Some(row) = rig_row(c.value) {
            b.push(c.start, shape(row));
        }
        end = c.end;
    }
    b.finish(end)
}

/// Which rigs `fap-gen --stream --rig` adds to each jsonl frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RigChoice {
    /// `"arkit":{"weights":{…},"head":[…],"leftEye":[…],"rightEye":[…]}`.
    pub arkit: bool,
    /// `"oculus":{"viseme_sil":…,…}`.
    pub oculus: bool,
    /// `"vrm":{"aa":…,…}`.
    pub vrm: bool,
}

impl RigChoice {
    /// Parses `arkit,oculus,vrm` (any of them, comma-separated).
    ///
    /// # Errors
    /// A name that is not one of the three.
    pub fn parse(text: &str) -> Result<RigChoice, String> {
        let mut c = RigChoice::default();
        for name in text.split(',').map(str::trim) {
            match name {
                "arkit" => c.arkit = true,
                "oculus" => c.oculus = true,
                "vrm" => c.vrm = true,
                other => {
                    return Err(format!(
                        "`{}` is not a rig: give arkit, oculus or vrm, comma-separated",
                        other.escape_debug()
                    ));
                }
            }
        }
        Ok(c)
    }

    /// True if no rig is chosen.
    pub fn is_empty(self) -> bool {
        !(self.arkit || self.oculus || self.vrm)
    }

    /// The JSON members (each after a comma) for a frame's line; `reader` reads the
    /// expression layer (VRM's emotions, and the mouth without it for the visemes).
    pub fn members(self, frame: &Frame, reader: Option<&ExpressionReader>) -> String {
        let mut out = String::new();
        let map = ArkitMap::standard();
        let table = VisemeTable::standard();
        let rig = map.to_arkit(frame);
        let oculus = match reader {
            Some(r) => table.oculus_weights(&r.speech_part(frame)),
            None => table.oculus_weights(frame),
        };
        if self.arkit {
            out.push_str(",\"arkit\":{");
            rig_json::arkit_members(&mut out, &rig);
            out.push('}');
        }
        if self.oculus {
            out.push_str(",\"oculus\":");
            rig_json::oculus_weights(&mut out, &oculus);
        }
        if self.vrm {
            let emotions = reader.map_or([0.0; 6], |r| r.read(frame));
            out.push_str(",\"vrm\":");
            rig_json::vrm_weights(&mut out, &VrmFrame::new(&oculus, &rig, &emotions));
        }
        out
    }
}
