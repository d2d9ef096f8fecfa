//! The expression layer of a frame: how much of each of the six expressions it shows.
//!
//! In the layered mode the face FAPs that no viseme moves (brows, cheeks, nose, lip
//! corners) carry the expression layer alone: a blend of the expressions' targets with
//! shares that sum to at most 1. Reading them back is a non-negative least-squares fit of
//! those FAPs to the six targets ([`fap_format::rig::Recipes`]), which gives each
//! expression's share times its intensity: exact for the generator's own streams (up to the
//! rounding of values to whole units), an estimate for any other stream. Lids are left out
//! (blinks move them), and so are the mouth FAPs that visemes move.

use fap_format::FapId;
use fap_format::fap::Frame;
use fap_format::rig::{Emotions, RecipeError, RecipeRow, Recipes};

use crate::model::Model;

/// FAPs the fit reads: those the model's expressions move and no viseme does, without the
/// lids.
fn readable(model: &Model, fap: FapId) -> bool {
    let lids = (19..=22).contains(&fap.number());
    let moved_by_visemes = model
        .visemes
        .iter()
        .any(|(_, c)| c.targets.iter().any(|t| t.fap == fap));
    !lids && !moved_by_visemes
}

/// Reads the six expressions' intensities from frames.
#[derive(Debug)]
pub struct ExpressionReader {
    recipes: Recipes,
    /// The expressions' targets, `(FAP index, value)` each.
    targets: Vec<Vec<(usize, f32)>>,
}

impl ExpressionReader {
    /// A reader for the expressions of `model`.
    ///
    /// # Errors
    /// Two of the model's expressions cannot be told apart by the FAPs the fit reads.
    pub fn new(model: &Model) -> Result<ExpressionReader, RecipeError> {
        let mut rows = Vec::new();
        for (shape, e) in model.expressions.iter().enumerate() {
            for t in &e.targets {
                if t.target == 0.0 || t.fap.is_high_level() {
                    continue;
                }
                rows.push(RecipeRow {
                    step: 1,
                    shape,
                    fap: t.fap,
                    value: t.target as f32,
                    primary: readable(model, t.fap),
                    cap: None,
                });
            }
        }
        let targets = model
            .expressions
            .iter()
            .map(|e| {
                e.targets
                    .iter()
                    .filter(|t| !t.fap.is_high_level() && t.target != 0.0)
                    .map(|t| (t.fap.index(), t.target as f32))
                    .collect()
            })
            .collect();
        Ok(ExpressionReader {
            recipes: Recipes::from_rows(6, &rows)?,
            targets,
        })
    }

    /// The intensities (joy, sadness, anger, fear, disgust, surprise) the frame shows.
    pub fn read(&self, frame: &Frame) -> Emotions {
        let mut values = [0.0f32; FapId::COUNT];
        for (fap, v) in frame.low_level() {
            values[fap.index()] = v;
        }
        let mut w = [0.0f32; 6];
        self.recipes.solve(&mut values, &mut w);
        w
    }
}

impl ExpressionReader {
    /// The frame without its expression layer: each expression's targets times its read
    /// intensity taken off every FAP the frame holds. What is left of the mouth is the
    /// speech, which `fap_format::rig::VisemeTable::nearest` then reads better.
    pub fn speech_part(&self, frame: &Frame) -> Frame {
        let emotions = self.read(frame);
        let mut out = frame.clone();
        for (targets, w) in self.targets.iter().zip(emotions) {
            if w == 0.0 {
                continue;
            }
            for &(f, v) in targets {
                let fap = FapId::from_index(f);
                if let Some(x) = out.get(fap) {
                    // Low-level by construction: the targets hold no FAP 1 or 2.
                    let _ = out.set(fap, x - w * v);
                }
            }
        }
        out
    }
}

/// What a rig writer reads as the expression layer: [`ExpressionReader::read`] and
/// [`ExpressionReader::speech_part`].
impl fap_format::rig::ExpressionLayer for ExpressionReader {
    fn emotions(&self, frame: &Frame) -> Emotions {
        self.read(frame)
    }

    fn speech_part(&self, frame: &Frame) -> Frame {
        ExpressionReader::speech_part(self, frame)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_expression_target_reads_as_itself() {
        let model = Model::default_model();
        let reader = ExpressionReader::new(&model).expect("the default model's expressions differ");
        for (i, e) in model.expressions.iter().enumerate() {
            for k in [0.4f32, 1.0] {
                let mut f = Frame::new(0);
                for t in &e.targets {
                    f.set(t.fap, (t.target as f32 * k).round())
                        .expect("low level");
                }
                let w = reader.read(&f);
                for (j, x) in w.iter().enumerate() {
                    let want = if i == j { k } else { 0.0 };
                    assert!((x - want).abs() < 0.03, "expression {i} at {k}: {w:?}");
                }
            }
        }
        assert_eq!(reader.read(&Frame::new(0)), [0.0; 6]);
    }

    #[test]
    fn as_a_rig_writers_expression_layer_it_reads_and_strips_the_expressions() {
        let model = Model::default_model();
        let reader = ExpressionReader::new(&model).expect("the default model's expressions differ");
        let joy = &model.expressions[0];
        let mut f = Frame::new(3);
        for t in &joy.targets {
            f.set(t.fap, t.target as f32).expect("low level");
        }
        f.set(fap_format::FapId::OPEN_JAW, 200.0)
            .expect("low level");
        let layer: &dyn fap_format::rig::ExpressionLayer = &reader;
        let emotions = layer.emotions(&f);
        assert_eq!(emotions, reader.read(&f));
        assert!(emotions[0] > 0.9, "{emotions:?}");
        let speech = layer.speech_part(&f);
        assert_eq!(speech, reader.speech_part(&f));
        assert_eq!(speech.number, 3);
        assert_ne!(speech, f, "the expression is taken off");
    }
}
