//! Still poses: the frame the generator gives while an expression is held and one viseme is
//! at its target time, with the lids at a blink's closure, for checking what a face does at
//! each combination ([`Pose::grid`] lists them all).
//!
//! A pose is two segments on their plateaus, as in a stream: the expression's (or the
//! neutral face's) segment in the face layer, at full dominance, and the viseme's at its
//! target time, where its dominance is its magnitude α, in the speech layer. A real stream
//! adds the tails of the neighbouring visemes; a pose has none, so it is the viseme's own
//! peak. The two are combined by the blend's rule ([`crate::blend::Sums::value`]: in
//! layered mode the face value is added to the speech value, and a b/p/m closes the lips
//! under any expression), the blink is added after ([`crate::model::Blink::additions`]) and
//! the values are rounded, all as the generator does.
//!
//! ```
//! use fap_blend::{BlendMode, model::Model, pose::Pose, viseme::Viseme};
//! use fap_format::{FapId, tables::expressions::ExpressionId};
//!
//! let pose = Pose::new(ExpressionId::Joy, Viseme::A);
//! let smile_a = pose.frame(Model::builtin(), BlendMode::Layered, 0);
//! assert!(smile_a.get(FapId::OPEN_JAW).is_some_and(|jaw| jaw > 0.0));
//! ```

use std::fmt;

use fap_format::FapId;
use fap_format::fap::Frame;
use fap_format::tables::expressions::ExpressionId;

use crate::batch::round_clamped;
use crate::blend::{BlendMode, Sums};
use crate::dominance::FapTarget;
use crate::generate::SegmentKind;
use crate::model::Model;
use crate::viseme::Viseme;

/// An expression held with a viseme at its target time and the lids at a blink's closure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// The expression held (or the neutral face).
    pub expression: ExpressionId,
    /// Its intensity, 0 to 1, as `<expression intensity>` gives it (the neutral face has
    /// none: its targets are taken as they are).
    pub intensity: f64,
    /// The viseme at its target time ([`Viseme::Sil`]: the silence between words).
    pub viseme: Viseme,
    /// The blink's closure, 0 (open) to 1 (closed).
    pub blink: f64,
}

impl Pose {
    /// `expression` at intensity 1 with `viseme` at its target time, the lids open.
    pub fn new(expression: ExpressionId, viseme: Viseme) -> Pose {
        Pose {
            expression,
            intensity: 1.0,
            viseme,
            blink: 0.0,
        }
    }

    /// The same pose with a blink at `closure` (1: the lids fully closed).
    #[must_use]
    pub fn with_blink(self, closure: f64) -> Pose {
        Pose {
            blink: closure,
            ..self
        }
    }

    /// Every expression (neutral first, then the six in `expression_select` order) at
    /// intensity 1 with every viseme (in [`Viseme::ALL`] order), the lids open; then each
    /// expression in silence with a blink fully closed. 7 × 20 + 7 poses.
    pub fn grid() -> Vec<Pose> {
        let speaking = ExpressionId::ALL
            .into_iter()
            .flat_map(|e| Viseme::ALL.into_iter().map(move |v| Pose::new(e, v)));
        let blinking = ExpressionId::ALL
            .into_iter()
            .map(|e| Pose::new(e, Viseme::Sil).with_blink(1.0));
        speaking.chain(blinking).collect()
    }

    /// The frame numbered `number` that the generator gives for this pose with `model` in
    /// `mode` (see the module's docs). It carries every FAP the model's categories define
    /// and the four lid FAPs, as the generator's frames with blinks on do.
    pub fn frame(&self, model: &Model, mode: BlendMode, number: u32) -> Frame {
        let mut sums = [Sums::default(); FapId::COUNT];
        let mut defined = [false; FapId::COUNT];
        let mut add = |targets: &[FapTarget], speech: bool, bpm: bool| {
            let layer = mode.layer(speech);
            for t in targets {
                let alpha = t.dominance.alpha;
                sums[t.fap.index()].add(layer, bpm, alpha, t.target, alpha);
            }
        };
        let (kind, label) = match self.viseme {
            Viseme::Sil => (SegmentKind::Silence, "right"),
            v => (SegmentKind::Viseme, v.label()),
        };
        add(
            &model.viseme(self.viseme).targets,
            true,
            kind.closes_lips(label),
        );
        let face = model.expression(self.expression);
        match self.expression {
            ExpressionId::Neutral => add(&face.targets, false, false),
            _ => add(&face.scaled(self.intensity), false, false),
        }
        for (_, category) in model.categories() {
            for t in &category.targets {
                defined[t.fap.index()] = true;
            }
        }
        let mut values: Vec<(FapId, f64)> = (0..FapId::COUNT)
            .map(FapId::from_index)
            .map(|f| (f, sums[f.index()].value(mode, f)))
            .collect();
        for (fap, v) in model.blink.additions(self.blink) {
            defined[fap.index()] = true;
            // As the generator: an addition of 0 is none (it would turn a −0 into 0).
            if v != 0.0 {
                values[fap.index()].1 += v;
            }
        }
        let mut frame = Frame::new(number);
        for (fap, v) in values {
            if defined[fap.index()] && !fap.is_high_level() {
                // Low level by the test above.
                let _ = frame.set(fap, round_clamped(v));
            }
        }
        frame
    }
}

/// The expression's name and the viseme's label, then `blink` when the lids close:
/// `joy a`, `neutral sil blink`.
impl fmt::Display for Pose {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} {}", self.expression.name(), self.viseme)?;
        if self.blink > 0.0 {
            f.write_str(" blink")?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{GenOptions, generate, ssml};

    fn target(targets: &[FapTarget], fap: FapId) -> Option<f64> {
        targets.iter().find(|t| t.fap == fap).map(|t| t.target)
    }

    #[test]
    fn the_grid_is_every_expression_with_every_viseme_then_the_blinks() {
        let grid = Pose::grid();
        assert_eq!(grid.len(), 7 * 20 + 7);
        assert_eq!(grid[0], Pose::new(ExpressionId::Neutral, Viseme::B));
        assert_eq!(grid[20].to_string(), "joy b");
        assert_eq!(grid[7 * 20].to_string(), "neutral sil blink");
        assert!(grid[7 * 20..].iter().all(|p| p.blink == 1.0));
    }

    #[test]
    fn a_held_expression_is_the_generators_frame_in_silence() {
        // A pause only: the expression's segment and the left silence, both on their
        // plateaus at the middle frame (the left and right silences have the same targets).
        let model = Model::builtin();
        for e in &ExpressionId::ALL[1..] {
            let text = format!(
                "<speak><expression type=\"{}\"><break time=\"2s\"/></expression></speak>",
                e.name()
            );
            let script = ssml::parse(&text, Default::default()).expect("parses");
            let out =
                generate(&script, model, GenOptions::default().blinks(false)).expect("generates");
            let middle = &out.stream.frames[out.stream.frames.len() / 2];
            let pose = Pose::new(*e, Viseme::Sil).frame(model, BlendMode::Layered, middle.number);
            assert_eq!(&pose, middle, "{e:?}");
        }
    }

    #[test]
    fn the_layers_add_and_a_bpm_closes_the_lips_under_a_smile() {
        let model = Model::builtin();
        let joy = &model.expression(ExpressionId::Joy).targets;
        let a = &model.viseme(Viseme::A).targets;
        let frame = Pose::new(ExpressionId::Joy, Viseme::A).frame(model, BlendMode::Layered, 0);
        // The jaw: the viseme's opening plus the smile's (0 when joy has none).
        let jaw = FapId::OPEN_JAW;
        let want = target(a, jaw).expect("a opens the jaw") + target(joy, jaw).unwrap_or(0.0);
        assert_eq!(frame.get(jaw), Some(want.round() as f32));
        // A lip corner no viseme moves: the smile's alone.
        let corner = FapId::STRETCH_L_CORNERLIP;
        if target(a, corner).is_none()
            && let Some(smile) = target(joy, corner)
        {
            assert_eq!(frame.get(corner), Some(smile.round() as f32));
        }
        // b/p/m at its target: the closure FAPs are the viseme's, whatever the smile does.
        let b = &model.viseme(Viseme::B).targets;
        let closed = Pose::new(ExpressionId::Joy, Viseme::B).frame(model, BlendMode::Layered, 0);
        for fap in crate::blend::CLOSURE_FAPS {
            if let Some(v) = target(b, fap) {
                assert_eq!(closed.get(fap), Some(v.round() as f32), "{fap:?}");
            }
        }
    }

    #[test]
    fn a_blink_closes_the_lids_by_the_models_amplitudes() {
        let model = Model::builtin();
        let open = Pose::new(ExpressionId::Anger, Viseme::Sil);
        let shut = open.with_blink(1.0).frame(model, BlendMode::Layered, 0);
        let open = open.frame(model, BlendMode::Layered, 0);
        for (fap, v) in model.blink.additions(1.0) {
            let was = open.get(fap).expect("the lids are carried");
            assert_eq!(shut.get(fap), Some((f64::from(was) + v).round() as f32));
        }
        assert!(model.blink.upper > 1000.0, "closed covers the iris");
    }
}
