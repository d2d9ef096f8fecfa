//! FAP values to model units and back (Xface's `scaleFAPs` / `unscaleFAPs`).

use super::frame::Frame;
use crate::tables::faps::FapId;
use crate::tables::fapu::Fapu;

/// Which unit table to scale by.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum UnitTable {
    /// ISO/IEC 14496-2 units. Default.
    #[default]
    Standard,
    /// Xface 1.0's, which scales FAP 19 by MNS instead of IRISD. Use it only to reproduce
    /// what Xface 1.0 shows.
    Xface,
}

/// The factor that turns a value of `fap` into model units (radians for angles): the unit
/// of its FAPU. 0 for FAP 1 and 2.
pub fn factor(fap: FapId, fapu: &Fapu, table: UnitTable) -> f32 {
    let info = fap.info();
    let unit = match table {
        UnitTable::Standard => info.unit,
        UnitTable::Xface => info.xface_unit(),
    };
    unit.map_or(0.0, |u| fapu.unit(u))
}

/// The frame's low-level values in model units, in all 68 slots (absent FAPs and FAP 1/2
/// are 0).
pub fn to_model_units(frame: &Frame, fapu: &Fapu, table: UnitTable) -> [f32; FapId::COUNT] {
    let mut out = [0.0; FapId::COUNT];
    for (fap, v) in frame.low_level() {
        out[fap.index()] = v * factor(fap, fapu, table);
    }
    out
}

/// The inverse of [`to_model_units`]: model-unit displacements back to FAP values, for the
/// FAPs in `present`. A FAP whose unit is 0 on this face is left out.
pub fn from_model_units(
    number: u32,
    values: &[f32; FapId::COUNT],
    present: impl IntoIterator<Item = FapId>,
    fapu: &Fapu,
    table: UnitTable,
) -> Frame {
    let mut frame = Frame::new(number);
    for fap in present {
        if fap.is_high_level() {
            continue;
        }
        let f = factor(fap, fapu, table);
        if f != 0.0 && f.is_finite() {
            frame.put(fap, values[fap.index()] / f);
        }
    }
    frame
}

/// Re-expresses a frame for another face: each value is multiplied by the ratio of the
/// units, so that the same model-unit motion on `from` becomes the same relative motion on
/// `to`. With the standard units the ratio is 1 for everything; this matters when the unit
/// tables differ (e.g. reproducing Xface's FAP 19).
pub fn convert_units(frame: &Frame, from: (&Fapu, UnitTable), to: (&Fapu, UnitTable)) -> Frame {
    let mut out = frame.clone();
    for (fap, v) in frame.low_level() {
        let a = factor(fap, from.0, from.1);
        let b = factor(fap, to.0, to.1);
        if a != 0.0 && b != 0.0 {
            out.put(fap, v * a / b);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const ALICE: Fapu = Fapu {
        irisd0: 16.0,
        es0: 69.0,
        ens0: 51.0,
        mns0: 30.0,
        mw0: 50.0,
    };

    fn id(n: u8) -> FapId {
        FapId::new(n).expect("valid")
    }

    #[test]
    fn scales_by_the_fapu_of_each_fap() {
        let mut f = Frame::new(0);
        f.put(id(3), 1024.0);
        f.put(id(19), 1024.0);
        f.put(id(48), 100_000.0);
        let s = to_model_units(&f, &ALICE, UnitTable::Standard);
        assert_eq!(s[2], 30.0);
        assert_eq!(s[18], 16.0);
        assert!((s[47] - 1.0).abs() < 1e-6, "100000 AU = 1 rad");
        let x = to_model_units(&f, &ALICE, UnitTable::Xface);
        assert_eq!(x[18], 30.0, "Xface scales FAP 19 by MNS");
        let back = from_model_units(
            0,
            &s,
            f.low_level().map(|(i, _)| i),
            &ALICE,
            UnitTable::Standard,
        );
        assert_eq!(back.get(id(3)), Some(1024.0));
        assert_eq!(back.get(id(19)), Some(1024.0));
    }

    #[test]
    fn unit_conversion_between_tables() {
        let mut f = Frame::new(0);
        f.put(id(19), 100.0);
        f.put(id(3), 100.0);
        let g = convert_units(
            &f,
            (&ALICE, UnitTable::Standard),
            (&ALICE, UnitTable::Xface),
        );
        assert_eq!(g.get(id(3)), Some(100.0));
        let want = 100.0 * 16.0 / 30.0;
        assert!((g.get(id(19)).unwrap_or(0.0) - want).abs() < 1e-4);
    }
}
