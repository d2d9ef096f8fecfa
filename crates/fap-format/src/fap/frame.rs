//! One frame of a FAP stream.

use crate::tables::faps::FapId;

/// Which of the 68 FAPs a frame holds: one bit per FAP, bit `index` for `FapId::index`.
#[derive(Clone, Copy, Default, PartialEq, Eq, Hash)]
pub struct FapMask(u128);

impl FapMask {
    /// No FAP.
    pub const EMPTY: FapMask = FapMask(0);

    /// All 68 FAPs.
    pub const ALL: FapMask = FapMask((1u128 << FapId::COUNT) - 1);

    /// The mask with these bits (bit `index` for `FapId::index`); bits above 67 are dropped.
    pub(crate) const fn from_bits(bits: u128) -> FapMask {
        FapMask(bits & ((1u128 << FapId::COUNT) - 1))
    }

    /// True if `fap` is in the mask.
    pub const fn contains(self, fap: FapId) -> bool {
        self.0 & (1u128 << fap.index()) != 0
    }

    /// Adds `fap`.
    pub fn insert(&mut self, fap: FapId) {
        self.0 |= 1u128 << fap.index();
    }

    /// Removes `fap`.
    pub fn remove(&mut self, fap: FapId) {
        self.0 &= !(1u128 << fap.index());
    }

    /// The number of FAPs in the mask.
    pub const fn len(self) -> usize {
        self.0.count_ones() as usize
    }

    /// The FAPs in both masks.
    pub const fn intersection(self, other: FapMask) -> FapMask {
        FapMask(self.0 & other.0)
    }

    /// The FAPs in either mask.
    pub const fn union(self, other: FapMask) -> FapMask {
        FapMask(self.0 | other.0)
    }

    /// True when no FAP is in the mask.
    pub const fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// The FAPs in the mask, in ascending order.
    pub fn iter(self) -> impl Iterator<Item = FapId> {
        let mut bits = self.0;
        std::iter::from_fn(move || {
            if bits == 0 {
                return None;
            }
            let index = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            // The mask only ever holds bits 0..68.
            FapId::new(index as u8 + 1)
        })
    }
}

impl std::fmt::Debug for FapMask {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_set()
            .entries(self.iter().map(|id| id.number()))
            .finish()
    }
}

/// The compound fields of FAP 1 (Xface 1.0 writes them as four tokens).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct VisemeFields {
    /// `viseme_select1`, 0 to 14 (see [`crate::tables::visemes`]).
    pub select1: u8,
    /// `viseme_select2`, 0 to 14.
    pub select2: u8,
    /// `viseme_blend`, 0 to 63: shape = v1·blend/63 + v2·(1 − blend/63).
    pub blend: u8,
    /// `viseme_def`, the definition flag.
    pub def: bool,
}

impl VisemeFields {
    /// From the four fields in file order: select1, select2, blend, def (non-zero = set).
    pub const fn from_fields(f: [u8; 4]) -> VisemeFields {
        VisemeFields {
            select1: f[0],
            select2: f[1],
            blend: f[2],
            def: f[3] != 0,
        }
    }

    /// The four fields in file order.
    pub const fn fields(self) -> [u8; 4] {
        [self.select1, self.select2, self.blend, self.def as u8]
    }
}

/// The compound fields of FAP 2 (Xface 1.0 writes them as six tokens).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct ExpressionFields {
    /// `expression_select1`, 0 to 6 (see [`crate::tables::expressions`]).
    pub select1: u8,
    /// `expression_intensity1`, 0 to 63.
    pub intensity1: u8,
    /// `expression_select2`, 0 to 6.
    pub select2: u8,
    /// `expression_intensity2`, 0 to 63.
    pub intensity2: u8,
    /// `init_face`.
    pub init_face: bool,
    /// `expression_def`, the definition flag.
    pub def: bool,
}

impl ExpressionFields {
    /// From the six fields in file order: select1, intensity1, select2, intensity2,
    /// init_face, def (non-zero = set).
    pub const fn from_fields(f: [u8; 6]) -> ExpressionFields {
        ExpressionFields {
            select1: f[0],
            intensity1: f[1],
            select2: f[2],
            intensity2: f[3],
            init_face: f[4] != 0,
            def: f[5] != 0,
        }
    }

    /// The six fields in file order.
    pub const fn fields(self) -> [u8; 6] {
        [
            self.select1,
            self.intensity1,
            self.select2,
            self.intensity2,
            self.init_face as u8,
            self.def as u8,
        ]
    }
}

/// FAP 1 as a file holds it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Fap1 {
    /// The four compound fields (Xface 1.0 dialect).
    Viseme(VisemeFields),
    /// One number (the older Xface/Crystal and Greta dialects; Greta uses it as a private
    /// lip/face blend coefficient ×1000, not as a viseme number).
    Single(f32),
}

/// FAP 2 as a file holds it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Fap2 {
    /// The six compound fields (Xface 1.0 dialect).
    Expression(ExpressionFields),
    /// One number (the older Xface/Crystal and Greta dialects).
    Single(f32),
}

/// FAP 1 or FAP 2 given to [`Frame::set`], which takes the low-level FAPs 3 to 68.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("FAP {0} is high-level: set it through Frame::viseme or Frame::expression")]
pub struct HighLevelFap(pub FapId);

/// One frame: its number, the low-level FAPs 3 to 68 it holds, and FAP 1 and 2 if present.
///
/// Values are in FAP units (FAPU), as written in the file. A FAP that is not present has no
/// value: [`Frame::get`] returns `None` (Xface reads it as 0).
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// The frame number written in the file (Xface's ROW).
    pub number: u32,
    mask: FapMask,
    values: [f32; FapId::COUNT],
    /// FAP 1, if present.
    pub viseme: Option<Fap1>,
    /// FAP 2, if present.
    pub expression: Option<Fap2>,
    /// `#` comment lines just before this frame, without the `#`.
    pub comments: Vec<String>,
}

impl Default for Frame {
    fn default() -> Self {
        Frame::new(0)
    }
}

impl Frame {
    /// An empty frame (no FAP present) with this number.
    pub fn new(number: u32) -> Frame {
        Frame {
            number,
            mask: FapMask::EMPTY,
            values: [0.0; FapId::COUNT],
            viseme: None,
            expression: None,
            comments: Vec::new(),
        }
    }

    /// A frame with this number holding the low-level FAPs of `mask`, each with its slot
    /// of `values` (slot = `FapId::index`; the other slots are ignored), as [`Frame::set`]
    /// for each would make it.
    ///
    /// # Errors
    /// `mask` holds FAP 1 or FAP 2.
    pub fn with_values(
        number: u32,
        mask: FapMask,
        values: &[f32; FapId::COUNT],
    ) -> Result<Frame, HighLevelFap> {
        if let Some(high) = [FapId::VISEME, FapId::EXPRESSION]
            .into_iter()
            .find(|f| mask.contains(*f))
        {
            return Err(HighLevelFap(high));
        }
        let mut frame = Frame::new(number);
        frame.mask = mask;
        // The mask's bits, a 64-bit half at a time.
        for (half, base) in [(mask.0 as u64, 0), ((mask.0 >> 64) as u64, 64)] {
            let mut bits = half;
            while bits != 0 {
                let i = base + bits.trailing_zeros() as usize;
                bits &= bits - 1;
                if let (Some(slot), Some(v)) = (frame.values.get_mut(i), values.get(i)) {
                    *slot = *v;
                }
            }
        }
        Ok(frame)
    }

    /// The values of the low-level FAPs present, in ascending order.
    #[inline]
    pub(crate) fn low_level_values(&self) -> impl Iterator<Item = f32> + '_ {
        let mut bits = self.mask.0;
        std::iter::from_fn(move || {
            if bits == 0 {
                return None;
            }
            let index = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            self.values.get(index).copied()
        })
    }

    /// The value of a low-level FAP, or `None` if it is absent. FAP 1 and 2 always give
    /// `None` here; see [`Frame::viseme`] and [`Frame::expression`].
    pub fn get(&self, fap: FapId) -> Option<f32> {
        self.mask.contains(fap).then(|| self.values[fap.index()])
    }

    /// The value of a low-level FAP, 0 when absent (what Xface's reader stores).
    pub fn value_or_zero(&self, fap: FapId) -> f32 {
        self.values[fap.index()]
    }

    /// Sets the low-level FAPs of `mask` (which holds no FAP 1/2) to `values`, in order.
    #[inline]
    pub(crate) fn set_all(&mut self, mask: FapMask, values: &[i32]) {
        self.mask = mask;
        for (fap, v) in mask.iter().zip(values) {
            // |v| < 10^9: the conversion rounds exactly like parsing the digits.
            self.values[fap.index()] = *v as f32;
        }
    }

    /// Sets a low-level FAP and marks it present.
    ///
    /// # Errors
    /// `fap` is FAP 1 or FAP 2, which are not numbers: set [`Frame::viseme`] or
    /// [`Frame::expression`] instead. The frame is then unchanged.
    #[inline]
    pub fn set(&mut self, fap: FapId, value: f32) -> Result<(), HighLevelFap> {
        if fap.is_high_level() {
            return Err(HighLevelFap(fap));
        }
        self.values[fap.index()] = value;
        self.mask.insert(fap);
        Ok(())
    }

    /// [`Frame::set`] for callers in this crate whose `fap` is low-level by construction
    /// (a slot of 3 to 68, a low-level mask's member).
    #[inline]
    pub(crate) fn put(&mut self, fap: FapId, value: f32) {
        debug_assert!(!fap.is_high_level(), "{fap:?} is not low-level");
        if !fap.is_high_level() {
            self.values[fap.index()] = value;
            self.mask.insert(fap);
        }
    }

    /// Marks the low-level FAPs of `mask` present and sets the values given by slot
    /// (`FapId::index`), for callers in this crate that give a value to every slot of `mask`
    /// and no other.
    #[inline]
    pub(crate) fn put_slots(
        &mut self,
        mask: FapMask,
        values: impl IntoIterator<Item = (usize, f32)>,
    ) {
        for (slot, v) in values {
            self.values[slot] = v;
        }
        self.mask = self.mask.union(mask);
    }

    /// Removes a low-level FAP (its value becomes absent).
    pub fn remove(&mut self, fap: FapId) {
        self.values[fap.index()] = 0.0;
        self.mask.remove(fap);
    }

    /// Removes every FAP, keeping the number.
    pub fn clear(&mut self) {
        self.mask = FapMask::EMPTY;
        self.values = [0.0; FapId::COUNT];
        self.viseme = None;
        self.expression = None;
        self.comments.clear();
    }

    /// The low-level FAPs present (never FAP 1 or 2).
    pub fn low_level_mask(&self) -> FapMask {
        self.mask
    }

    /// True if `fap` is present; for FAP 1 and 2 this means `viseme`/`expression` is set.
    pub fn contains(&self, fap: FapId) -> bool {
        match fap.number() {
            1 => self.viseme.is_some(),
            2 => self.expression.is_some(),
            _ => self.mask.contains(fap),
        }
    }

    /// The full 68-FAP mask of this frame, FAP 1 and 2 included.
    pub fn mask(&self) -> FapMask {
        let mut mask = self.mask;
        if self.viseme.is_some() {
            mask.insert(FapId::VISEME);
        }
        if self.expression.is_some() {
            mask.insert(FapId::EXPRESSION);
        }
        mask
    }

    /// The present low-level FAPs with their values, in FAP order.
    pub fn low_level(&self) -> impl Iterator<Item = (FapId, f32)> + '_ {
        self.mask.iter().map(|id| (id, self.values[id.index()]))
    }

    /// The first low-level FAP of the frame whose value is not finite.
    pub(crate) fn first_non_finite(&self) -> Option<FapId> {
        // Every slot at once first (no early exit, so it vectorises); absent slots only
        // ever hold what was set before, so this is almost always the answer.
        if self.values.iter().fold(true, |ok, v| ok & v.is_finite()) {
            return None;
        }
        self.low_level()
            .find(|(_, v)| !v.is_finite())
            .map(|(f, _)| f)
    }

    /// All 68 slots as Xface's reader stores them before scaling: absent FAPs are 0, and
    /// slots 0 and 1 hold 1.0 when FAP 1 / FAP 2 are present.
    pub fn xface_slots(&self) -> [f32; FapId::COUNT] {
        let mut slots = self.values;
        slots[0] = if self.viseme.is_some() { 1.0 } else { 0.0 };
        slots[1] = if self.expression.is_some() { 1.0 } else { 0.0 };
        slots
    }

    /// True when every low-level value is a whole number.
    pub fn is_integral(&self) -> bool {
        let single = |v: f32| v.fract() == 0.0;
        self.low_level().all(|(_, v)| single(v))
            && !matches!(self.viseme, Some(Fap1::Single(v)) if !single(v))
            && !matches!(self.expression, Some(Fap2::Single(v)) if !single(v))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn id(n: u8) -> FapId {
        FapId::new(n).expect("valid FAP")
    }

    #[test]
    fn a_frame_made_from_slots_is_the_frame_set_one_by_one() {
        let values: [f32; FapId::COUNT] = std::array::from_fn(|i| i as f32 * 1.5 - 7.0);
        let mut mask = FapMask::EMPTY;
        let mut want = Frame::new(9);
        for n in [3, 4, 19, 63, 64, 65, 68] {
            mask.insert(id(n));
            want.set(id(n), values[id(n).index()]).expect("low-level");
        }
        let got = Frame::with_values(9, mask, &values).expect("low-level");
        assert_eq!(got, want, "the slots outside the mask are ignored");
        assert_eq!(got.low_level_values().count(), 7);
        mask.insert(id(2));
        assert_eq!(
            Frame::with_values(9, mask, &values),
            Err(HighLevelFap(FapId::EXPRESSION))
        );
    }

    #[test]
    fn mask_iterates_in_order() {
        let mut m = FapMask::EMPTY;
        for n in [68, 3, 1, 40] {
            m.insert(id(n));
        }
        assert_eq!(
            m.iter().map(FapId::number).collect::<Vec<_>>(),
            [1, 3, 40, 68]
        );
        assert_eq!(m.len(), 4);
        m.remove(id(40));
        assert!(!m.contains(id(40)) && m.contains(id(68)));
    }

    #[test]
    fn set_get_remove() {
        let mut f = Frame::new(7);
        assert_eq!(f.get(id(3)), None);
        f.put(id(3), 120.0);
        f.put(id(68), -1.5);
        assert_eq!(f.get(id(3)), Some(120.0));
        assert_eq!(f.low_level().count(), 2);
        assert!(!f.is_integral());
        f.remove(id(68));
        assert!(f.is_integral());
        assert_eq!(f.value_or_zero(id(68)), 0.0);
        f.viseme = Some(Fap1::Viseme(VisemeFields {
            select1: 1,
            ..VisemeFields::default()
        }));
        assert!(f.contains(FapId::VISEME) && f.mask().contains(FapId::VISEME));
        assert_eq!(f.xface_slots()[0], 1.0);
    }

    #[test]
    fn high_level_cannot_be_set_as_a_number() {
        let mut f = Frame::new(0);
        assert_eq!(f.set(FapId::VISEME, 1.0), Err(HighLevelFap(FapId::VISEME)));
        assert_eq!(
            f.set(FapId::EXPRESSION, 1.0),
            Err(HighLevelFap(FapId::EXPRESSION))
        );
        assert_eq!(f, Frame::new(0));
    }
}
