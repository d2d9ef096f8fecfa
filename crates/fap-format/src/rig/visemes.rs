//! Mouth shapes of other rigs: the 15 Oculus (Meta) visemes, Rhubarb Lip Sync's mouth
//! shapes A-H and X, and VRM's five vowels, each tied to the paper's 20 visemes by
//! `data/rig/visemes.tsv`, which also gives each viseme's prototype mouth so that a frame
//! of any stream can be read as the nearest one.

use std::sync::OnceLock;

use super::recipe::RecipeError;
use crate::fap::Frame;
use crate::tables::faps::FapId;

macro_rules! named {
    ($(#[$doc:meta])* $ty:ident { $($variant:ident => $name:literal, $what:literal;)* }) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum $ty {
            $(#[doc = $what] $variant,)*
        }

        impl $ty {
            /// All of them, in the order their rig lists them.
            pub const ALL: &'static [$ty] = &[$($ty::$variant,)*];

            /// The name the rig uses.
            pub const fn name(self) -> &'static str {
                match self {
                    $($ty::$variant => $name,)*
                }
            }

            /// The one named `name` (exactly as the rig spells it).
            pub fn from_name(name: &str) -> Option<$ty> {
                Self::ALL.iter().copied().find(|v| v.name() == name)
            }

            /// The place in [`Self::ALL`].
            pub const fn index(self) -> usize {
                self as usize
            }
        }
    };
}

named! {
    /// One of the 15 Oculus (Meta) Lipsync visemes, as TalkingHead and Ready Player Me
    /// avatars name their morph targets (`viseme_` + [`OculusViseme::name`]).
    OculusViseme {
        Sil => "sil", "Silence.";
        Pp => "PP", "p, b, m.";
        Ff => "FF", "f, v.";
        Th => "TH", "th (Mandarin has none).";
        Dd => "DD", "t, d.";
        Kk => "kk", "k, g.";
        Ch => "CH", "tS, dZ, S.";
        Ss => "SS", "s, z.";
        Nn => "nn", "n, l.";
        Rr => "RR", "r.";
        Aa => "aa", "A:.";
        E => "E", "e.";
        I => "I", "ih.";
        O => "O", "oh.";
        U => "U", "ou.";
    }
}

impl OculusViseme {
    /// The number of visemes.
    pub const COUNT: usize = 15;

    /// The morph-target name avatars use: `viseme_aa`.
    pub const fn target_name(self) -> &'static str {
        match self {
            OculusViseme::Sil => "viseme_sil",
            OculusViseme::Pp => "viseme_PP",
            OculusViseme::Ff => "viseme_FF",
            OculusViseme::Th => "viseme_TH",
            OculusViseme::Dd => "viseme_DD",
            OculusViseme::Kk => "viseme_kk",
            OculusViseme::Ch => "viseme_CH",
            OculusViseme::Ss => "viseme_SS",
            OculusViseme::Nn => "viseme_nn",
            OculusViseme::Rr => "viseme_RR",
            OculusViseme::Aa => "viseme_aa",
            OculusViseme::E => "viseme_E",
            OculusViseme::I => "viseme_I",
            OculusViseme::O => "viseme_O",
            OculusViseme::U => "viseme_U",
        }
    }
}

named! {
    /// One of Rhubarb Lip Sync's mouth shapes: the six basic ones A-F, the extended G, H and
    /// X (idle).
    RhubarbShape {
        A => "A", "Closed mouth (p, b, m).";
        B => "B", "Slightly open, teeth together (most consonants, ee).";
        C => "C", "Open (eh, ae).";
        D => "D", "Wide open (aa).";
        E => "E", "Slightly rounded (ao, er).";
        F => "F", "Puckered (uw, ow, w).";
        G => "G", "Upper teeth on the lower lip (f, v).";
        H => "H", "Tongue raised behind the teeth (long l).";
        X => "X", "Idle, at rest.";
    }
}

named! {
    /// One of VRM 1.0's five vowel expressions.
    VrmVowel {
        Aa => "aa", "a.";
        Ih => "ih", "i.";
        Ou => "ou", "u.";
        Ee => "ee", "e.";
        Oh => "oh", "o.";
    }
}

/// The mouth features of a prototype, in FAPU: jaw (FAP 3), upper lip (mean of 4, 8, 9),
/// lower lip (mean of 5, 10, 11), corners (mean of 6, 7), lower and upper lip protrusion
/// (16, 17).
pub type MouthFeatures = [f32; 6];

/// The features of a frame (absent FAPs count as 0).
pub fn mouth_features(frame: &Frame) -> MouthFeatures {
    let v = |n: u8| FapId::new(n).map_or(0.0, |f| frame.value_or_zero(f));
    [
        v(3),
        (v(4) + v(8) + v(9)) / 3.0,
        (v(5) + v(10) + v(11)) / 3.0,
        (v(6) + v(7)) / 2.0,
        v(16),
        v(17),
    ]
}

/// A frame (numbered `number`) with the mouth `features`: FAP 3 the jaw; 4, 8 and 9 each the
/// upper lip; 5, 10 and 11 the lower lip; 6 and 7 the corners; 16 and 17 the protrusions.
/// Its [`mouth_features`] are `features`; the other FAPs are absent (the outer lip follows
/// the inner by the standard's fill).
pub fn mouth_frame(features: &MouthFeatures, number: u32) -> Frame {
    let [jaw, upper, lower, stretch, push_b, push_t] = *features;
    let mut frame = Frame::new(number);
    for (faps, v) in [
        (&[3u8][..], jaw),
        (&[4, 8, 9], upper),
        (&[5, 10, 11], lower),
        (&[6, 7], stretch),
        (&[16], push_b),
        (&[17], push_t),
    ] {
        for fap in faps.iter().filter_map(|&n| FapId::new(n)) {
            // Low-level FAPs only: `set` cannot fail here.
            let _ = frame.set(fap, v);
        }
    }
    frame
}

/// One of the paper's visemes as the other rigs' shapes.
#[derive(Clone, Debug, PartialEq)]
pub struct VisemeRow {
    /// The paper viseme's label (`b`, `zh`, `ai`, `sil`; fap-blend's `Viseme::label`).
    pub viseme: String,
    /// Its Oculus viseme.
    pub oculus: OculusViseme,
    /// Its Rhubarb shape.
    pub rhubarb: RhubarbShape,
    /// Its VRM vowel, if it is a vowel VRM has.
    pub vrm: Option<VrmVowel>,
    /// Its prototype mouth.
    pub prototype: MouthFeatures,
}

/// The table of `data/rig/visemes.tsv`.
#[derive(Clone, Debug)]
pub struct VisemeTable {
    rows: Vec<VisemeRow>,
}

/// The table the crate ships.
pub const VISEME_TABLE: &str = include_str!("../../data/rig/visemes.tsv");

/// The width of the soft weights of [`VisemeTable::oculus_weights`], FAPU: a frame this far
/// (in the features' Euclidean distance) from a prototype weighs e^-½ of one on it.
pub const SOFT_WIDTH: f32 = 60.0;

impl VisemeTable {
    /// The shipped table, parsed once.
    pub fn standard() -> &'static VisemeTable {
        static TABLE: OnceLock<VisemeTable> = OnceLock::new();
        TABLE.get_or_init(|| {
            // The shipped table is checked by the tests; it cannot fail to load.
            VisemeTable::parse(VISEME_TABLE).unwrap_or_else(|e| panic!("data/rig/visemes.tsv: {e}"))
        })
    }

    /// Parses a table in the shape of `data/rig/visemes.tsv`.
    ///
    /// # Errors
    /// A malformed row, an unknown shape name, or no row at all.
    pub fn parse(text: &str) -> Result<VisemeTable, RecipeError> {
        let mut rows = Vec::new();
        let header = [
            "viseme", "oculus", "rhubarb", "vrm", "jaw", "upper", "lower", "stretch", "push_b",
            "push_t", "source",
        ];
        for (line, cols) in super::recipe::data_rows(text, &header)? {
            let err = |message: String| RecipeError { line, message };
            let [viseme, oculus, rhubarb, vrm, features @ .., source] = &cols[..] else {
                return Err(err("expected 11 tab-separated columns".into()));
            };
            if features.len() != 6 {
                return Err(err(format!(
                    "expected 11 tab-separated columns, found {}",
                    cols.len()
                )));
            }
            if source.trim().is_empty() {
                return Err(err("every row needs a source".into()));
            }
            let mut prototype = [0.0f32; 6];
            for (slot, text) in prototype.iter_mut().zip(features) {
                *slot = text
                    .parse::<f32>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| err(format!("`{text}` is not a number")))?;
            }
            rows.push(VisemeRow {
                viseme: (*viseme).to_owned(),
                oculus: OculusViseme::from_name(oculus)
                    .ok_or_else(|| err(format!("`{oculus}` is not an Oculus viseme")))?,
                rhubarb: RhubarbShape::from_name(rhubarb)
                    .ok_or_else(|| err(format!("`{rhubarb}` is not a Rhubarb shape")))?,
                vrm: match *vrm {
                    "-" => None,
                    v => Some(
                        VrmVowel::from_name(v)
                            .ok_or_else(|| err(format!("`{v}` is not a VRM vowel")))?,
                    ),
                },
                prototype,
            });
        }
        if rows.is_empty() {
            return Err(RecipeError {
                line: 1,
                message: "the table has no rows".into(),
            });
        }
        Ok(VisemeTable { rows })
    }

    /// The rows.
    pub fn rows(&self) -> &[VisemeRow] {
        &self.rows
    }

    /// The row of the paper viseme labelled `label`.
    pub fn by_label(&self, label: &str) -> Option<&VisemeRow> {
        self.rows.iter().find(|r| r.viseme == label)
    }

    /// The first row of Oculus viseme `v` (the paper viseme the table lists first for it),
    /// or `None` for one that no row has (`TH`: Mandarin has no such viseme).
    pub fn first_of(&self, v: OculusViseme) -> Option<&VisemeRow> {
        self.rows.iter().find(|r| r.oculus == v)
    }

    /// The row whose prototype is nearest to the frame's mouth.
    pub fn nearest(&self, frame: &Frame) -> &VisemeRow {
        let f = mouth_features(frame);
        let mut best = &self.rows[0];
        let mut best_d = f32::INFINITY;
        for r in &self.rows {
            let d = distance2(&f, &r.prototype);
            if d < best_d {
                best_d = d;
                best = r;
            }
        }
        best
    }

    /// Soft Oculus weights of a frame, summing to 1: each viseme weighs
    /// exp(−d²/2w²) for the distance d to its nearest prototype and w = [`SOFT_WIDTH`].
    /// `TH`, which no Mandarin viseme is, is always 0.
    pub fn oculus_weights(&self, frame: &Frame) -> [f32; OculusViseme::COUNT] {
        let f = mouth_features(frame);
        let mut nearest = [f32::INFINITY; OculusViseme::COUNT];
        for r in &self.rows {
            let d = distance2(&f, &r.prototype);
            let slot = &mut nearest[r.oculus.index()];
            *slot = slot.min(d);
        }
        let closest = nearest.iter().copied().fold(f32::INFINITY, f32::min);
        let mut w = [0.0f32; OculusViseme::COUNT];
        let two_w2 = 2.0 * SOFT_WIDTH * SOFT_WIDTH;
        for (slot, d) in w.iter_mut().zip(nearest) {
            if d.is_finite() {
                // Relative to the closest, so that far frames do not underflow to all 0.
                *slot = (-(d - closest) / two_w2).exp();
            }
        }
        let sum: f32 = w.iter().sum();
        if sum > 0.0 && sum.is_finite() {
            for x in &mut w {
                *x /= sum;
            }
        } else {
            w = [0.0; OculusViseme::COUNT];
            w[OculusViseme::Sil.index()] = 1.0;
        }
        w
    }
}

fn distance2(a: &MouthFeatures, b: &MouthFeatures) -> f32 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_mouth_frame_has_its_features() {
        let table = VisemeTable::standard();
        for row in table.rows() {
            let back = mouth_features(&mouth_frame(&row.prototype, 0));
            for (a, b) in back.iter().zip(&row.prototype) {
                assert!((a - b).abs() < 1e-3, "{}: {back:?}", row.viseme);
            }
        }
        assert!(table.first_of(OculusViseme::Th).is_none());
        let aa = table.first_of(OculusViseme::Aa).expect("a row");
        assert_eq!(aa.viseme, "a");
    }

    #[test]
    fn the_table_covers_the_papers_twenty_visemes() {
        let t = VisemeTable::standard();
        assert_eq!(t.rows().len(), 20);
        assert_eq!(t.by_label("b").map(|r| r.oculus), Some(OculusViseme::Pp));
        assert_eq!(t.by_label("b").map(|r| r.rhubarb), Some(RhubarbShape::A));
        assert_eq!(t.by_label("sil").map(|r| r.rhubarb), Some(RhubarbShape::X));
        assert_eq!(t.by_label("u").and_then(|r| r.vrm), Some(VrmVowel::Ou));
        assert_eq!(OculusViseme::ALL.len(), OculusViseme::COUNT);
        for v in OculusViseme::ALL {
            assert_eq!(v.target_name(), format!("viseme_{}", v.name()));
        }
    }

    #[test]
    fn a_prototype_is_its_own_nearest_and_weighs_most() {
        let t = VisemeTable::standard();
        let mut f = Frame::new(0);
        let set =
            |f: &mut Frame, n: u8, v: f32| f.set(FapId::new(n).expect("FAP"), v).expect("low");
        for (n, v) in [
            (3, 620.0),
            (4, -60.0),
            (8, -60.0),
            (9, -60.0),
            (5, -40.0),
            (10, -40.0),
            (11, -40.0),
            (6, 40.0),
            (7, 40.0),
        ] {
            set(&mut f, n, v);
        }
        assert_eq!(t.nearest(&f).viseme, "a");
        let w = t.oculus_weights(&f);
        assert!((w.iter().sum::<f32>() - 1.0).abs() < 1e-5);
        assert!(w[OculusViseme::Aa.index()] > 0.9, "{w:?}");
        assert_eq!(w[OculusViseme::Th.index()], 0.0);
        assert_eq!(t.nearest(&Frame::new(0)).viseme, "sil");
    }

    #[test]
    fn malformed_tables_say_where() {
        let head =
            "viseme\toculus\trhubarb\tvrm\tjaw\tupper\tlower\tstretch\tpush_b\tpush_t\tsource\n";
        let row = |rest: &str| format!("b\t{rest}\n");
        for (body, want) in [
            (
                row("XX\tA\t-\t0\t0\t0\t0\t0\t0\ts"),
                "line 2: `XX` is not an Oculus viseme",
            ),
            (
                row("PP\tZ\t-\t0\t0\t0\t0\t0\t0\ts"),
                "line 2: `Z` is not a Rhubarb shape",
            ),
            (
                row("PP\tA\tuu\t0\t0\t0\t0\t0\t0\ts"),
                "line 2: `uu` is not a VRM vowel",
            ),
            (
                row("PP\tA\t-\t0\tx\t0\t0\t0\t0\ts"),
                "line 2: `x` is not a number",
            ),
            (
                row("PP\tA\t-\t0\t0\t0\t0\t0\t0\t "),
                "line 2: every row needs a source",
            ),
            (row("PP\tA\t-\t0"), "line 2: expected 11"),
            (String::new(), "no rows"),
        ] {
            let e = VisemeTable::parse(&format!("{head}{body}"))
                .expect_err(&body)
                .to_string();
            assert!(e.contains(want), "{e}");
        }
    }
}
