//! What `fap-convert` does, as a plan built from its arguments: read one stream, edit it,
//! write it in another form.

use std::io::Write;
use std::ops::RangeInclusive;
use std::path::Path;

use clap::ValueEnum;
use fap_format::fap::{self, Dialect, Frame, ReadOptions, Stream, ValueFormat, WriteOptions};
use fap_format::{FrameSink, SinkError, StreamFormat};

/// The output form.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Target {
    /// Xface 1.0 .fap that Xface, Greta and VREng all load (68-entry masks, LF).
    Xface,
    /// Xface's own sample layout (CRLF, trailing spaces), frames as they are.
    XfaceExact,
    /// The older Xface / Crystal TTVS form (FAP 1/2 as one number).
    XfaceOld,
    /// Greta (69-entry masks).
    Greta,
    /// VREng.
    Vreng,
    /// JSON (lossless; the shape is documented in the README).
    Json,
    /// CSV, one row per frame.
    Csv,
    /// The binary MPEG-4 FBA stream (`.fba`), quantised by `--quant`.
    Fba,
    /// Live Link Face's CSV: ARKit's 52 weights and the head and eye rotations
    /// (`docs/rigs.md`).
    ArkitCsv,
    /// ARKit weights per frame as JSON, keyed by Apple's names.
    ArkitJson,
    /// TalkingHead's `speakAudio` lists: Oculus visemes and words with their times.
    TalkingheadJson,
    /// Rhubarb Lip Sync's mouth cues A-H and X.
    RhubarbJson,
    /// VRM 1.0 expression weights per frame.
    VrmJson,
}

impl Target {
    /// The target implied by an output file name, if its extension names one of the forms
    /// written by extension alone ([`StreamFormat::from_path`]): `.fap` (as Xface 1.0),
    /// `.json`, `.csv` or `.fba`.
    pub fn from_extension(path: &Path) -> Option<Target> {
        match StreamFormat::from_path(path)? {
            StreamFormat::Fap => Some(Target::Xface),
            StreamFormat::Json => Some(Target::Json),
            StreamFormat::Csv => Some(Target::Csv),
            StreamFormat::Fba => Some(Target::Fba),
            _ => None,
        }
    }

    /// The stream form this target writes.
    pub fn format(self) -> StreamFormat {
        match self {
            Target::Xface
            | Target::XfaceExact
            | Target::XfaceOld
            | Target::Greta
            | Target::Vreng => StreamFormat::Fap,
            Target::Json => StreamFormat::Json,
            Target::Csv => StreamFormat::Csv,
            Target::Fba => StreamFormat::Fba,
            Target::ArkitCsv => StreamFormat::ArkitCsv,
            Target::ArkitJson => StreamFormat::ArkitJson,
            Target::TalkingheadJson => StreamFormat::TalkingHeadJson,
            Target::RhubarbJson => StreamFormat::RhubarbJson,
            Target::VrmJson => StreamFormat::VrmJson,
        }
    }

    /// The extension of a file in this form: `json`, `csv`, `fba` or `fap`.
    pub fn extension(self) -> &'static str {
        self.format().extension()
    }

    /// The .fap dialect written, for .fap targets.
    pub fn dialect(self) -> Option<Dialect> {
        match self {
            Target::Xface | Target::XfaceExact => Some(Dialect::Xface),
            Target::XfaceOld => Some(Dialect::XfaceOld),
            Target::Greta => Some(Dialect::Greta),
            Target::Vreng => Some(Dialect::Vreng),
            _ => None,
        }
    }
}

/// How values are written to .fap targets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ValuesArg {
    /// Integers if every value is whole, else exact.
    Auto,
    /// Rounded to integers.
    Int,
    /// The shortest decimals that read back as the same values.
    Exact,
}

/// Which fill-in rules `--fill` uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum FillArg {
    /// The standard decoder's: by mask, inner/outer both ways, left/right too.
    Standard,
    /// Xface 1.0's `adjustFAPs`: by value, inner/outer only.
    Xface,
}

/// Everything a conversion needs, already validated.
#[derive(Clone, Debug)]
pub struct Plan {
    /// The input dialect (`None` detects it).
    pub dialect: Option<Dialect>,
    /// The output form.
    pub target: Target,
    /// Input frames to keep.
    pub frames: Option<RangeInclusive<u32>>,
    /// A new frame rate.
    pub fps: Option<fap_format::FrameRate>,
    /// Fill in missing symmetric FAPs.
    pub fill: Option<FillArg>,
    /// Value formatting for .fap targets.
    pub values: ValuesArg,
    /// Leave FAP 1/2 out.
    pub drop_high_level: bool,
    /// Keep `#` comments in .fap output.
    pub comments: bool,
    /// Re-express values for another face: `(from, to)` FAPU.
    pub retarget: Option<(fap_format::Fapu, fap_format::Fapu)>,
    /// The header name to write instead of the input's.
    pub name: Option<String>,
    /// For `.fba` output: `fap_quant`, the intra period and interpolation (the FAPs are
    /// set by `drop_high_level`).
    pub fba: fap_format::fba::EncodeOptions,
}

/// What the conversion did, for notes on standard error.
#[derive(Debug, Default)]
pub struct Report {
    /// Frames written.
    pub frames: usize,
    /// Empty frames inserted to close gaps between frame numbers.
    pub gap_frames: usize,
    /// Gaps longer than [`MAX_GAP_FILL`] frames, closed up instead of filled.
    pub closed_gaps: usize,
    /// Values filled in by `--fill`.
    pub filled: usize,
    /// Values were not all whole numbers and were written exactly (auto mode).
    pub wrote_fractions: bool,
    /// The header name had white space the target cannot hold: `(old, new)`.
    pub renamed: Option<(String, String)>,
    /// For `.fba` output: the frame rate the stream carries.
    pub fba_fps: Option<f64>,
}

/// A header name the .fap forms other than Greta can hold: each white-space character of
/// `name` replaced by `_`. `None` if `name` has none.
pub(crate) fn name_without_spaces(name: &str) -> Option<String> {
    name.contains(char::is_whitespace).then(|| {
        name.chars()
            .map(|c| if c.is_whitespace() { '_' } else { c })
            .collect()
    })
}

/// The most frames an `.fba` input may decode to (as the text reader's limit).
pub(crate) const MAX_FBA_FRAMES: usize = 10_000_000;

/// The largest gap between frame numbers that normalisation fills with empty frames.
pub const MAX_GAP_FILL: u32 = 100_000;

/// An `.fba` decoding error, displayed as ` bit N (byte M): …` so that it reads well after
/// the input's name and a colon.
#[derive(Debug)]
pub struct FbaInputError(pub fap_format::fba::DecodeError);

impl std::fmt::Display for FbaInputError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, " {}", self.0)
    }
}

impl std::error::Error for FbaInputError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&self.0)
    }
}

impl FbaInputError {
    /// True if the input could not be read (not invalid content).
    pub fn is_io(&self) -> bool {
        matches!(self.0, fap_format::fba::DecodeError::Io(_))
    }
}

/// The form of an input named `path` that starts with `bytes`: `.fba` if its name ends in
/// `.fba` (an `.fba` stream is told by its name as well as by its start code), otherwise
/// as [`StreamFormat::from_bytes`] tells it (`None` for an `.fdp` document).
pub fn input_format(path: &Path, bytes: &[u8]) -> Option<StreamFormat> {
    if StreamFormat::from_path(path) == Some(StreamFormat::Fba) {
        return Some(StreamFormat::Fba);
    }
    StreamFormat::from_bytes(bytes)
}

/// Reads the input by its form ([`input_format`]): an `.fba` stream, a rig recording,
/// JSON, or .fap, strict.
///
/// # Errors
/// The input is not a valid stream; the message starts with `line:col:` (or ` bit N` for
/// `.fba`).
pub fn read_input_at(
    path: &Path,
    bytes: &[u8],
    dialect: Option<Dialect>,
) -> anyhow::Result<Stream> {
    match input_format(path, bytes) {
        Some(StreamFormat::Fba) => fap_format::fba::decode_all(bytes, "fba", MAX_FBA_FRAMES)
            .map_err(|e| anyhow::Error::new(FbaInputError(e))),
        // A face capture (Live Link Face CSV or arkit-json); its notes are fap-convert's.
        Some(StreamFormat::ArkitCsv | StreamFormat::ArkitJson) => {
            crate::rig_in::read_stream(bytes).map(|(stream, _)| stream)
        }
        Some(StreamFormat::Json | StreamFormat::JsonLines) => Ok(fap::json::from_reader(bytes)?),
        _ => Ok(fap::read_with(bytes, ReadOptions::default().dialect(dialect))?.stream),
    }
}

impl Plan {
    /// Applies the edits (frames, fps, fill, renumbering) to `stream`.
    ///
    /// # Errors
    /// `--fps` cannot resample this stream (its own rate is not a usable number, or the
    /// result would have more than [`fap::resample::MAX_FRAMES`] frames).
    pub fn edit(&self, stream: &mut Stream) -> anyhow::Result<Report> {
        let mut report = Report::default();
        self.edit_header(&mut stream.header, &mut report);
        if let Some(range) = &self.frames {
            let mut numbers = NumberSpan::default();
            stream.frames.iter().for_each(|f| numbers.add(f.number));
            fap::edit::select(stream, range.clone());
            if stream.frames.is_empty() {
                numbers.check_selection(Some(range))?;
            }
        }
        if let Some(fps) = self.fps
            && !stream.frames.is_empty()
        {
            *stream = fap::resample::resample(stream, fps)
                .map_err(|e| anyhow::anyhow!("--fps {fps}: {e}"))?;
        }
        for frame in &mut stream.frames {
            self.edit_frame(frame, &mut report);
        }
        if self.normalizes() {
            // Renumbered in place; the empty frames of the gaps are only made as they are
            // written (see `Plan::write`), so a gap costs no memory.
            stream.frames.sort_by_key(|f| f.number);
            let mut renumber = Renumber::default();
            for f in &mut stream.frames {
                if let Some((_, n)) = renumber.number(f.number) {
                    f.number = n;
                }
            }
            report.gap_frames = renumber.inserted;
            report.closed_gaps = renumber.closed_gaps;
            report.frames = renumber.next as usize;
            stream.header.declared_frames = u64::from(renumber.next);
        } else {
            report.frames = stream.frames.len();
        }
        Ok(report)
    }

    /// The header part of [`Plan::edit`]: the name.
    pub fn edit_header(&self, header: &mut fap::Header, report: &mut Report) {
        if let Some(name) = &self.name {
            header.name.clone_from(name);
        } else if self.target.dialect().is_some_and(|d| d != Dialect::Greta)
            && let Some(new) = name_without_spaces(&header.name)
        {
            let old = std::mem::replace(&mut header.name, new.clone());
            report.renamed = Some((old, new));
        }
    }

    /// The per-frame part of [`Plan::edit`] after selection and resampling: new FAPU,
    /// then filling.
    pub fn edit_frame(&self, frame: &mut Frame, report: &mut Report) {
        if let Some((from, to)) = &self.retarget {
            let table = fap::scale::UnitTable::Standard;
            *frame = fap::scale::convert_units(frame, (from, table), (to, table));
        }
        if let Some(rules) = self.fill {
            report.filled += match rules {
                FillArg::Standard => {
                    fap::fill::inner_outer(frame, fap::fill::FillRules::Standard)
                        + fap::fill::left_right(frame)
                }
                FillArg::Xface => fap::fill::inner_outer(frame, fap::fill::FillRules::Xface),
            };
        }
    }

    /// Whether the frames are renumbered from 0 with gaps filled ([`fap::edit::normalize`]):
    /// always, but for the forms that keep the input as it is when nothing is cut or
    /// resampled.
    pub fn normalizes(&self) -> bool {
        !(matches!(
            self.target,
            Target::XfaceExact | Target::Json | Target::Csv | Target::Fba
        ) || self.target.format().is_rig())
            || self.frames.is_some()
            || self.fps.is_some()
    }

    /// Whether the edits can be made a frame at a time (no resampling).
    pub fn is_per_frame(&self) -> bool {
        self.fps.is_none()
    }

    /// The value format for .fap output, given whether every value is whole.
    fn value_format(&self, integral: bool, report: &mut Report) -> ValueFormat {
        match self.values {
            ValuesArg::Int => ValueFormat::Integer,
            ValuesArg::Exact => ValueFormat::Shortest,
            ValuesArg::Auto if integral => ValueFormat::Integer,
            ValuesArg::Auto => {
                if self.target.dialect().is_some() {
                    report.wrote_fractions = true;
                }
                ValueFormat::Shortest
            }
        }
    }

    /// A writer for the target, for a stream whose frames are all whole numbers or not.
    ///
    /// # Errors
    /// Writing the header fails.
    pub fn sink<'w, W: Write + ?Sized>(
        &self,
        out: &'w mut W,
        header: &fap::Header,
        integral: bool,
        report: &mut Report,
    ) -> anyhow::Result<FrameSink<&'w mut W>> {
        if self.target == Target::Fba {
            let mut faps = fap_format::fap::FapMask::ALL;
            if self.drop_high_level {
                faps.remove(fap_format::FapId::VISEME);
                faps.remove(fap_format::FapId::EXPRESSION);
            }
            let sink = FrameSink::fba(out, header.fps, &self.fba.faps(faps))?;
            if let FrameSink::Fba(e) = &sink {
                report.fba_fps = Some(e.fps());
            }
            return Ok(sink);
        }
        let opts = fap_write_options(self.target)
            .values(self.value_format(integral, report))
            .comments(self.comments)
            .drop_high_level(self.drop_high_level);
        start_sink(self.target, out, header, opts)
    }

    /// Writes `stream` in the target form.
    ///
    /// # Errors
    /// The stream cannot be written in this form (e.g. FAP 1/2 in a form the dialect does
    /// not have), or writing fails.
    pub fn write(
        &self,
        stream: &Stream,
        out: &mut impl Write,
        report: &mut Report,
    ) -> anyhow::Result<()> {
        let mut sink = self.sink(out, &stream.header, stream.is_integral(), report)?;
        self.for_each_written(stream, &mut |f| sink.write_frame(f))?;
        sink.finish(&stream.trailing_comments)?;
        Ok(())
    }

    /// Gives `each` the frames of `stream` (after [`Plan::edit`]) as they are written: when
    /// the plan renumbers, with an empty frame made for every number a gap left out.
    fn for_each_written<E>(
        &self,
        stream: &Stream,
        each: &mut impl FnMut(&Frame) -> Result<(), E>,
    ) -> Result<(), E> {
        if !self.normalizes() {
            return stream.frames.iter().try_for_each(each);
        }
        let mut next = 0u32;
        let mut empty = Frame::new(0);
        for f in &stream.frames {
            for n in next..f.number {
                empty.number = n;
                each(&empty)?;
            }
            each(f)?;
            next = f.number.saturating_add(1);
        }
        Ok(())
    }
}

/// The frame numbers a stream holds (their smallest and largest), to say why a `--frames`
/// range chose nothing.
#[derive(Clone, Copy, Debug, Default)]
pub struct NumberSpan {
    span: Option<(u32, u32)>,
}

impl NumberSpan {
    /// Counts frame number `n`.
    pub fn add(&mut self, n: u32) {
        self.span = Some(match self.span {
            Some((a, b)) => (a.min(n), b.max(n)),
            None => (n, n),
        });
    }

    /// Refuses a `--frames` range that chose no frame of a stream that has some (a range
    /// that chose nothing from an empty stream writes the empty stream).
    ///
    /// # Errors
    /// A message naming the range and the frame numbers the stream has.
    pub fn check_selection(
        &self,
        range: Option<&std::ops::RangeInclusive<u32>>,
    ) -> anyhow::Result<()> {
        match (range, self.span) {
            (Some(r), Some((a, b))) => anyhow::bail!(
                "--frames {}..{} chooses no frame: the stream's frames are numbered {a} to {b}",
                r.start(),
                r.end()
            ),
            _ => Ok(()),
        }
    }
}

/// The renumbering of [`fap::edit::normalize`], a frame at a time, for frames that come
/// in order: renumbered from 0, gaps of up to [`MAX_GAP_FILL`] frames filled with empty
/// frames. The empty frames are not made here but numbered ([`Renumbered::gap`]), so
/// that a gap costs no memory: the caller writes them one at a time.
#[derive(Debug, Default)]
pub struct Renumber {
    first: Option<u32>,
    prev: Option<u32>,
    next: u32,
    /// Empty frames inserted.
    pub inserted: usize,
    /// Gaps longer than [`MAX_GAP_FILL`] frames, closed up (not filled).
    pub closed_gaps: usize,
}

/// One frame renumbered by [`Renumber::push`].
#[derive(Debug)]
pub struct Renumbered {
    /// The numbers of the empty frames that go before it (often none).
    pub gap: std::ops::Range<u32>,
    /// The frame, with its new number.
    pub frame: Frame,
}

impl Renumbered {
    /// How many frames this makes: the gap's and the frame.
    pub fn len(&self) -> usize {
        self.gap.len() + 1
    }

    /// Never empty (there is always the frame); for symmetry with [`Renumbered::len`].
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Gives `each` the gap's empty frames, then the frame, in order, stopping at the
    /// first error.
    ///
    /// # Errors
    /// The first error `each` returned.
    pub fn for_each<E>(&self, each: &mut impl FnMut(&Frame) -> Result<(), E>) -> Result<(), E> {
        let mut empty = Frame::new(0);
        for n in self.gap.clone() {
            empty.number = n;
            each(&empty)?;
        }
        each(&self.frame)
    }
}

impl Renumber {
    /// Renumbers `frame`, after the empty frames its gap needs; `None` when it comes before
    /// the frame before it (the stream must then be sorted whole).
    pub fn push(&mut self, mut frame: Frame) -> Option<Renumbered> {
        let (gap, number) = self.number(frame.number)?;
        frame.number = number;
        Some(Renumbered { gap, frame })
    }

    /// [`Renumber::push`] for a frame number alone: the numbers of the empty frames before
    /// it, and its new number.
    pub fn number(&mut self, number: u32) -> Option<(std::ops::Range<u32>, u32)> {
        let first = *self.first.get_or_insert(number);
        let rel = number.checked_sub(first)?;
        let mut gap = self.next..self.next;
        if let Some(p) = self.prev {
            if rel < p {
                return None;
            }
            let missing = rel.saturating_sub(p).saturating_sub(1);
            if missing > 0 && missing <= MAX_GAP_FILL {
                gap = self.next..self.next + missing;
                self.next += missing;
                self.inserted += missing as usize;
            } else if missing > MAX_GAP_FILL {
                self.closed_gaps += 1;
            }
        }
        self.prev = Some(rel);
        let number = self.next;
        self.next += 1;
        Some((gap, number))
    }
}

/// The .fap writer options for a target: its dialect, and the line layout of
/// `xface-exact` (CRLF, trailing spaces) and Greta (trailing spaces).
pub fn fap_write_options(target: Target) -> WriteOptions {
    match target {
        Target::XfaceExact => WriteOptions::xface_exact(),
        Target::Greta => WriteOptions::default()
            .dialect(Dialect::Greta)
            .trailing_space(true),
        other => WriteOptions::default().dialect(other.dialect().unwrap_or_default()),
    }
}

/// Starts writing a stream with `header` in `target` form ([`FrameSink::new`]); `opts`
/// apply to .fap targets. The rig forms read expressions by the built-in model's (see
/// [`fap_format::rig::RigWriter::set_expressions`] for another).
///
/// # Errors
/// The header cannot be written, or a rig form is asked for a stream whose rate is not a
/// [`fap_format::FrameRate`] (the rig forms time each frame by it).
pub fn start_sink<W: Write>(
    target: Target,
    out: W,
    header: &fap::Header,
    opts: WriteOptions,
) -> anyhow::Result<FrameSink<W>> {
    let mut sink = FrameSink::new(target.format(), out, header, opts).map_err(|e| match e {
        SinkError::RigRate(e) => {
            anyhow::anyhow!("{e} (a rig form's times need one; fap-convert --fps changes it)")
        }
        other => anyhow::Error::new(other),
    })?;
    if let FrameSink::Rig(rig) = &mut sink {
        let model = fap_blend::model::Model::builtin();
        rig.set_expressions(Box::new(fap_blend::emotion::ExpressionReader::new(model)?));
    }
    Ok(sink)
}

/// Rewrites an `.fdp` document: unchanged (byte for byte) or in the canonical layout.
///
/// # Errors
/// The text is not a loadable `.fdp` document.
pub fn convert_fdp(text: &str, canonical: bool) -> Result<String, fap_format::fdp::Error> {
    let doc = fap_format::fdp::Document::parse(text)?;
    Ok(if canonical {
        fap_format::fdp::write_canonical(doc.fdp())
    } else {
        doc.to_string()
    })
}

#[cfg(test)]
mod write_options_tests {
    use super::*;
    use fap_format::fap::LineEnding;

    #[test]
    fn each_fap_target_writes_its_dialect_with_its_line_layout() {
        assert_eq!(
            fap_write_options(Target::XfaceExact),
            WriteOptions::xface_exact()
        );
        assert_eq!(
            fap_write_options(Target::Greta),
            WriteOptions::default()
                .dialect(Dialect::Greta)
                .trailing_space(true)
        );
        for (target, dialect) in [
            (Target::Xface, Dialect::Xface),
            (Target::XfaceOld, Dialect::XfaceOld),
            (Target::Vreng, Dialect::Vreng),
        ] {
            assert_eq!(
                fap_write_options(target),
                WriteOptions::default().dialect(dialect)
            );
        }
        // The exact layout is CRLF with a space after every token.
        assert_eq!(
            WriteOptions::xface_exact(),
            WriteOptions::default()
                .line_ending(LineEnding::CrLf)
                .trailing_space(true)
        );
    }
}
