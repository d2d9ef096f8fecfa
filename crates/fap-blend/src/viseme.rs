//! The 20 visemes of Mandarin in the paper's Table 1: 8 for the initials, 11 for the finals,
//! and silence.

use std::fmt;

/// A viseme of the paper's Table 1.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Viseme {
    /// Initials b, p, m (lips closed).
    B,
    /// Initial f (lower lip to upper teeth).
    F,
    /// Initials d, t, n.
    D,
    /// Initial l.
    L,
    /// Initials g, k, h.
    G,
    /// Initials j, q, x.
    J,
    /// Initials zh, ch, sh, r.
    Zh,
    /// Initials z, c, s.
    Z,
    /// Finals a, ang.
    A,
    /// Finals ai, an.
    Ai,
    /// Final ao.
    Ao,
    /// Final o.
    O,
    /// Final ou.
    Ou,
    /// Finals e, eng.
    E,
    /// Finals ei, en.
    Ei,
    /// Final er.
    Er,
    /// Final i (also the apical "-i" after z, c, s, zh, ch, sh, r).
    I,
    /// Final u.
    U,
    /// Final ü (written v or yu).
    V,
    /// Silence.
    Sil,
}

impl Viseme {
    /// All 20, initials first, then finals, then silence.
    pub const ALL: [Viseme; 20] = [
        Viseme::B,
        Viseme::F,
        Viseme::D,
        Viseme::L,
        Viseme::G,
        Viseme::J,
        Viseme::Zh,
        Viseme::Z,
        Viseme::A,
        Viseme::Ai,
        Viseme::Ao,
        Viseme::O,
        Viseme::Ou,
        Viseme::E,
        Viseme::Ei,
        Viseme::Er,
        Viseme::I,
        Viseme::U,
        Viseme::V,
        Viseme::Sil,
    ];

    /// The label used in traces and model files (`b`, `zh`, `ai`, `v`, `sil`).
    pub const fn label(self) -> &'static str {
        match self {
            Viseme::B => "b",
            Viseme::F => "f",
            Viseme::D => "d",
            Viseme::L => "l",
            Viseme::G => "g",
            Viseme::J => "j",
            Viseme::Zh => "zh",
            Viseme::Z => "z",
            Viseme::A => "a",
            Viseme::Ai => "ai",
            Viseme::Ao => "ao",
            Viseme::O => "o",
            Viseme::Ou => "ou",
            Viseme::E => "e",
            Viseme::Ei => "ei",
            Viseme::Er => "er",
            Viseme::I => "i",
            Viseme::U => "u",
            Viseme::V => "v",
            Viseme::Sil => "sil",
        }
    }

    /// The viseme with this label.
    pub fn from_label(label: &str) -> Option<Viseme> {
        Viseme::ALL.into_iter().find(|v| v.label() == label)
    }

    /// True for the eight consonant (initial) visemes.
    pub const fn is_initial(self) -> bool {
        matches!(
            self,
            Viseme::B
                | Viseme::F
                | Viseme::D
                | Viseme::L
                | Viseme::G
                | Viseme::J
                | Viseme::Zh
                | Viseme::Z
        )
    }

    /// The members of this viseme in Table 1 (initials or finals; "SIL" for silence).
    pub const fn members(self) -> &'static [&'static str] {
        match self {
            Viseme::B => &["b", "p", "m"],
            Viseme::F => &["f"],
            Viseme::D => &["d", "t", "n"],
            Viseme::L => &["l"],
            Viseme::G => &["g", "k", "h"],
            Viseme::J => &["j", "q", "x"],
            Viseme::Zh => &["zh", "ch", "sh", "r"],
            Viseme::Z => &["z", "c", "s"],
            Viseme::A => &["a", "ang"],
            Viseme::Ai => &["ai", "an"],
            Viseme::Ao => &["ao"],
            Viseme::O => &["o"],
            Viseme::Ou => &["ou"],
            Viseme::E => &["e", "eng"],
            Viseme::Ei => &["ei", "en"],
            Viseme::Er => &["er"],
            Viseme::I => &["i"],
            Viseme::U => &["u"],
            Viseme::V => &["ü"],
            Viseme::Sil => &["SIL"],
        }
    }
}

impl fmt::Display for Viseme {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.label())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn twenty_visemes_covering_21_initials_and_the_listed_finals() {
        assert_eq!(Viseme::ALL.len(), 20);
        let initials: usize = Viseme::ALL
            .iter()
            .filter(|v| v.is_initial())
            .map(|v| v.members().len())
            .sum();
        assert_eq!(initials, 21, "Mandarin has 21 initials");
        assert_eq!(Viseme::ALL.iter().filter(|v| v.is_initial()).count(), 8);
        for v in Viseme::ALL {
            assert_eq!(Viseme::from_label(v.label()), Some(v));
        }
    }
}
