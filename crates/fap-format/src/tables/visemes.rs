//! The visemes of FAP 1 (`viseme_select`).
//!
//! ISO/IEC 14496-2 (Visual), Annex C, the viseme table: value 0 is "none" and 1 to 14 are the
//! fourteen visemes, each with its phonemes and example words. The order is confirmed by
//! Xface's viseme-to-keyframe mapping, whose keyframe alias is given as `xface_alias`.

/// One row of the viseme table.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct VisemeInfo {
    /// The `viseme_select` value, 0 to 14.
    pub value: u8,
    /// The conventional short name (`PP`, `FF`, ... ; `none` for 0).
    pub name: &'static str,
    /// The phonemes it stands for (SAMPA-like).
    pub phonemes: &'static [&'static str],
    /// English example words.
    pub examples: &'static [&'static str],
    /// The keyframe alias Xface 1.0 morphs to for this value.
    pub xface_alias: &'static str,
}

/// The largest `viseme_select` value.
pub const MAX_VISEME: u8 = 14;

/// The largest `viseme_blend` value (63 = pure viseme 1).
pub const MAX_VISEME_BLEND: u8 = 63;

const fn v(
    value: u8,
    name: &'static str,
    phonemes: &'static [&'static str],
    examples: &'static [&'static str],
    xface_alias: &'static str,
) -> VisemeInfo {
    VisemeInfo {
        value,
        name,
        phonemes,
        examples,
        xface_alias,
    }
}

/// The viseme table, indexed by `viseme_select`. ISO/IEC 14496-2 Annex C.
#[rustfmt::skip]
pub static VISEMES: [VisemeInfo; 15] = [
    v(0, "none", &[], &[], "Rest"),
    v(1, "PP", &["p", "b", "m"], &["put", "bed", "mill"], "b"),
    v(2, "FF", &["f", "v"], &["far", "voice"], "f"),
    v(3, "TH", &["T", "D"], &["think", "that"], "th"),
    v(4, "DD", &["t", "d"], &["tip", "doll"], "d"),
    v(5, "kk", &["k", "g"], &["call", "gas"], "k"),
    v(6, "CH", &["tS", "dZ", "S"], &["chair", "join", "she"], "ch"),
    v(7, "SS", &["s", "z"], &["sir", "zeal"], "d"),
    v(8, "nn", &["n", "l"], &["lot", "not"], "n"),
    v(9, "RR", &["r"], &["red"], "r"),
    v(10, "aa", &["A:"], &["car"], "aah"),
    v(11, "E", &["e"], &["bed"], "eh"),
    v(12, "I", &["I"], &["tip"], "i"),
    v(13, "O", &["O"], &["top"], "oh"),
    v(14, "U", &["U"], &["book"], "q"),
];

/// Looks a viseme up by its `viseme_select` value.
pub fn viseme(value: u8) -> Option<&'static VisemeInfo> {
    VISEMES.get(usize::from(value))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fourteen_visemes_plus_none() {
        assert_eq!(VISEMES.len(), 1 + 14);
        for (i, row) in VISEMES.iter().enumerate() {
            assert_eq!(usize::from(row.value), i);
            assert_eq!(row.phonemes.is_empty(), i == 0);
        }
        assert_eq!(viseme(MAX_VISEME).map(|v| v.name), Some("U"));
        assert_eq!(viseme(MAX_VISEME + 1), None);
    }
}
