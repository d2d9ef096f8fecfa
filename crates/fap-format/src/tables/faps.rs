//! The 68 facial animation parameters.
//!
//! ISO/IEC 14496-2 (Visual), Annex C, the FAP table: number, name, unit, uni- or bidirectional
//! motion, direction of positive motion, group, feature point, and quantisation step. The ISO
//! text could not be read for this project; every value here is cross-checked against the public
//! implementations listed in `docs/tables.md` (the same values, restated as data).
//!
//! The default intra/predicted ranges (`i_max`, `p_max`) are the codec defaults used when a
//! binary FBA stream does not send its own ranges. They are in quantiser steps with
//! `fap_quant = 1` and are not limits on FAP values.

use std::fmt;
use std::num::NonZeroU8;

use super::fapu::FapuKind;
use super::feature_points::FeaturePointId;

/// A FAP number, 1 to 68.
///
/// FAP 1 (viseme) and FAP 2 (expression) are the high-level parameters; 3 to 68 are the
/// low-level ones. In Xface's 68-slot vectors the slot index is `number - 1`.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(try_from = "u8", into = "u8"))]
pub struct FapId(NonZeroU8);

impl FapId {
    /// The number of FAPs in MPEG-4 (66 low-level plus 2 high-level).
    pub const COUNT: usize = 68;
    /// FAP 1, the viseme.
    pub const VISEME: FapId = FapId::from_index(0);
    /// FAP 2, the expression.
    pub const EXPRESSION: FapId = FapId::from_index(1);
    /// FAP 3, `open_jaw`.
    pub const OPEN_JAW: FapId = FapId::from_index(2);
    /// FAP 4, `lower_t_midlip`.
    pub const LOWER_T_MIDLIP: FapId = FapId::from_index(3);
    /// FAP 5, `raise_b_midlip`.
    pub const RAISE_B_MIDLIP: FapId = FapId::from_index(4);
    /// FAP 6, `stretch_l_cornerlip`.
    pub const STRETCH_L_CORNERLIP: FapId = FapId::from_index(5);
    /// FAP 7, `stretch_r_cornerlip`.
    pub const STRETCH_R_CORNERLIP: FapId = FapId::from_index(6);
    /// FAP 8, `lower_t_lip_lm`.
    pub const LOWER_T_LIP_LM: FapId = FapId::from_index(7);
    /// FAP 9, `lower_t_lip_rm`.
    pub const LOWER_T_LIP_RM: FapId = FapId::from_index(8);
    /// FAP 10, `raise_b_lip_lm`.
    pub const RAISE_B_LIP_LM: FapId = FapId::from_index(9);
    /// FAP 11, `raise_b_lip_rm`.
    pub const RAISE_B_LIP_RM: FapId = FapId::from_index(10);
    /// FAP 12, `raise_l_cornerlip`.
    pub const RAISE_L_CORNERLIP: FapId = FapId::from_index(11);
    /// FAP 13, `raise_r_cornerlip`.
    pub const RAISE_R_CORNERLIP: FapId = FapId::from_index(12);
    /// FAP 14, `thrust_jaw`.
    pub const THRUST_JAW: FapId = FapId::from_index(13);
    /// FAP 15, `shift_jaw`.
    pub const SHIFT_JAW: FapId = FapId::from_index(14);
    /// FAP 16, `push_b_lip`.
    pub const PUSH_B_LIP: FapId = FapId::from_index(15);
    /// FAP 17, `push_t_lip`.
    pub const PUSH_T_LIP: FapId = FapId::from_index(16);
    /// FAP 18, `depress_chin`.
    pub const DEPRESS_CHIN: FapId = FapId::from_index(17);
    /// FAP 19, `close_t_l_eyelid`.
    pub const CLOSE_T_L_EYELID: FapId = FapId::from_index(18);
    /// FAP 20, `close_t_r_eyelid`.
    pub const CLOSE_T_R_EYELID: FapId = FapId::from_index(19);
    /// FAP 21, `close_b_l_eyelid`.
    pub const CLOSE_B_L_EYELID: FapId = FapId::from_index(20);
    /// FAP 22, `close_b_r_eyelid`.
    pub const CLOSE_B_R_EYELID: FapId = FapId::from_index(21);
    /// FAP 23, `yaw_l_eyeball`.
    pub const YAW_L_EYEBALL: FapId = FapId::from_index(22);
    /// FAP 24, `yaw_r_eyeball`.
    pub const YAW_R_EYEBALL: FapId = FapId::from_index(23);
    /// FAP 25, `pitch_l_eyeball`.
    pub const PITCH_L_EYEBALL: FapId = FapId::from_index(24);
    /// FAP 26, `pitch_r_eyeball`.
    pub const PITCH_R_EYEBALL: FapId = FapId::from_index(25);
    /// FAP 27, `thrust_l_eyeball`.
    pub const THRUST_L_EYEBALL: FapId = FapId::from_index(26);
    /// FAP 28, `thrust_r_eyeball`.
    pub const THRUST_R_EYEBALL: FapId = FapId::from_index(27);
    /// FAP 29, `dilate_l_pupil`.
    pub const DILATE_L_PUPIL: FapId = FapId::from_index(28);
    /// FAP 30, `dilate_r_pupil`.
    pub const DILATE_R_PUPIL: FapId = FapId::from_index(29);
    /// FAP 31, `raise_l_i_eyebrow`.
    pub const RAISE_L_I_EYEBROW: FapId = FapId::from_index(30);
    /// FAP 32, `raise_r_i_eyebrow`.
    pub const RAISE_R_I_EYEBROW: FapId = FapId::from_index(31);
    /// FAP 33, `raise_l_m_eyebrow`.
    pub const RAISE_L_M_EYEBROW: FapId = FapId::from_index(32);
    /// FAP 34, `raise_r_m_eyebrow`.
    pub const RAISE_R_M_EYEBROW: FapId = FapId::from_index(33);
    /// FAP 35, `raise_l_o_eyebrow`.
    pub const RAISE_L_O_EYEBROW: FapId = FapId::from_index(34);
    /// FAP 36, `raise_r_o_eyebrow`.
    pub const RAISE_R_O_EYEBROW: FapId = FapId::from_index(35);
    /// FAP 37, `squeeze_l_eyebrow`.
    pub const SQUEEZE_L_EYEBROW: FapId = FapId::from_index(36);
    /// FAP 38, `squeeze_r_eyebrow`.
    pub const SQUEEZE_R_EYEBROW: FapId = FapId::from_index(37);
    /// FAP 39, `puff_l_cheek`.
    pub const PUFF_L_CHEEK: FapId = FapId::from_index(38);
    /// FAP 40, `puff_r_cheek`.
    pub const PUFF_R_CHEEK: FapId = FapId::from_index(39);
    /// FAP 41, `lift_l_cheek`.
    pub const LIFT_L_CHEEK: FapId = FapId::from_index(40);
    /// FAP 42, `lift_r_cheek`.
    pub const LIFT_R_CHEEK: FapId = FapId::from_index(41);
    /// FAP 43, `shift_tongue_tip`.
    pub const SHIFT_TONGUE_TIP: FapId = FapId::from_index(42);
    /// FAP 44, `raise_tongue_tip`.
    pub const RAISE_TONGUE_TIP: FapId = FapId::from_index(43);
    /// FAP 45, `thrust_tongue_tip`.
    pub const THRUST_TONGUE_TIP: FapId = FapId::from_index(44);
    /// FAP 46, `raise_tongue`.
    pub const RAISE_TONGUE: FapId = FapId::from_index(45);
    /// FAP 47, `tongue_roll`.
    pub const TONGUE_ROLL: FapId = FapId::from_index(46);
    /// FAP 48, `head_pitch`.
    pub const HEAD_PITCH: FapId = FapId::from_index(47);
    /// FAP 49, `head_yaw`.
    pub const HEAD_YAW: FapId = FapId::from_index(48);
    /// FAP 50, `head_roll`.
    pub const HEAD_ROLL: FapId = FapId::from_index(49);
    /// FAP 51, `lower_t_midlip_o`.
    pub const LOWER_T_MIDLIP_O: FapId = FapId::from_index(50);
    /// FAP 52, `raise_b_midlip_o`.
    pub const RAISE_B_MIDLIP_O: FapId = FapId::from_index(51);
    /// FAP 53, `stretch_l_cornerlip_o`.
    pub const STRETCH_L_CORNERLIP_O: FapId = FapId::from_index(52);
    /// FAP 54, `stretch_r_cornerlip_o`.
    pub const STRETCH_R_CORNERLIP_O: FapId = FapId::from_index(53);
    /// FAP 55, `lower_t_lip_lm_o`.
    pub const LOWER_T_LIP_LM_O: FapId = FapId::from_index(54);
    /// FAP 56, `lower_t_lip_rm_o`.
    pub const LOWER_T_LIP_RM_O: FapId = FapId::from_index(55);
    /// FAP 57, `raise_b_lip_lm_o`.
    pub const RAISE_B_LIP_LM_O: FapId = FapId::from_index(56);
    /// FAP 58, `raise_b_lip_rm_o`.
    pub const RAISE_B_LIP_RM_O: FapId = FapId::from_index(57);
    /// FAP 59, `raise_l_cornerlip_o`.
    pub const RAISE_L_CORNERLIP_O: FapId = FapId::from_index(58);
    /// FAP 60, `raise_r_cornerlip_o`.
    pub const RAISE_R_CORNERLIP_O: FapId = FapId::from_index(59);
    /// FAP 61, `stretch_l_nose`.
    pub const STRETCH_L_NOSE: FapId = FapId::from_index(60);
    /// FAP 62, `stretch_r_nose`.
    pub const STRETCH_R_NOSE: FapId = FapId::from_index(61);
    /// FAP 63, `raise_nose`.
    pub const RAISE_NOSE: FapId = FapId::from_index(62);
    /// FAP 64, `bend_nose`.
    pub const BEND_NOSE: FapId = FapId::from_index(63);
    /// FAP 65, `raise_l_ear`.
    pub const RAISE_L_EAR: FapId = FapId::from_index(64);
    /// FAP 66, `raise_r_ear`.
    pub const RAISE_R_EAR: FapId = FapId::from_index(65);
    /// FAP 67, `pull_l_ear`.
    pub const PULL_L_EAR: FapId = FapId::from_index(66);
    /// FAP 68, `pull_r_ear`.
    pub const PULL_R_EAR: FapId = FapId::from_index(67);

    /// The FAP with this number, or `None` outside 1..=68.
    pub const fn new(number: u8) -> Option<FapId> {
        if number >= 1 && number as usize <= Self::COUNT {
            match NonZeroU8::new(number) {
                Some(n) => Some(FapId(n)),
                None => None,
            }
        } else {
            None
        }
    }

    /// The FAP whose 0-based slot (Xface's "idx") is `index`.
    ///
    /// # Panics
    /// If `index` is 68 or more. Use [`FapId::new`] for numbers that come from input.
    pub const fn from_index(index: usize) -> FapId {
        assert!(index < Self::COUNT, "FAP slot index out of range");
        match NonZeroU8::new(index as u8 + 1) {
            Some(n) => FapId(n),
            None => unreachable!(),
        }
    }

    /// The FAP number, 1 to 68.
    pub const fn number(self) -> u8 {
        self.0.get()
    }

    /// The 0-based slot, 0 to 67.
    pub const fn index(self) -> usize {
        self.0.get() as usize - 1
    }

    /// True for FAP 1 and FAP 2.
    pub const fn is_high_level(self) -> bool {
        self.0.get() <= 2
    }

    /// All 68 FAPs in order.
    pub fn all() -> impl DoubleEndedIterator<Item = FapId> + ExactSizeIterator {
        (0..Self::COUNT).map(FapId::from_index)
    }

    /// The low-level FAPs 3 to 68 in order.
    pub fn low_level() -> impl DoubleEndedIterator<Item = FapId> + ExactSizeIterator {
        (2..Self::COUNT).map(FapId::from_index)
    }

    /// This FAP's row of the table.
    pub fn info(self) -> &'static FapInfo {
        &FAPS[self.index()]
    }

    /// The standard (ISO/IEC 14496-2) name, e.g. `open_jaw`.
    pub fn name(self) -> &'static str {
        self.info().name
    }

    /// Looks a FAP up by its ISO/IEC 14496-2 name (`open_jaw`), case-sensitively.
    pub fn from_name(name: &str) -> Option<FapId> {
        FAPS.iter().find(|f| f.name == name).map(|f| f.id)
    }

    /// Looks a FAP up by its BIFS (ISO/IEC 14496-1 FAP node) field name.
    ///
    /// BIFS spells FAPs 6, 7, 10, 11, 53 and 54 differently; for the others it uses the
    /// standard name. Note that the BIFS name of FAP 53 is the standard name of FAP 6.
    pub fn from_bifs_name(name: &str) -> Option<FapId> {
        FAPS.iter()
            .find(|f| f.bifs_name.unwrap_or(f.name) == name)
            .map(|f| f.id)
    }
}

impl fmt::Debug for FapId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "FAP{}", self.number())
    }
}

impl fmt::Display for FapId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.number())
    }
}

impl TryFrom<u8> for FapId {
    type Error = String;
    fn try_from(n: u8) -> Result<Self, Self::Error> {
        FapId::new(n).ok_or_else(|| format!("FAP number {n} is outside 1..=68"))
    }
}

impl From<FapId> for u8 {
    fn from(id: FapId) -> u8 {
        id.number()
    }
}

/// Whether a FAP moves in one direction only or both ways from neutral.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Directionality {
    /// Only positive values are meaningful (e.g. `open_jaw`).
    Unidirectional,
    /// Positive and negative values move in opposite directions.
    Bidirectional,
}

/// The direction of motion for a positive FAP value, in the face's own frame.
///
/// Left and right are the face's own sides. The axes follow the neutral face of the standard:
/// +x towards the face's left, +y up, +z forward (out of the face).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Direction {
    /// +y.
    Up,
    /// −y.
    Down,
    /// +x (the face's left).
    Left,
    /// −x (the face's right).
    Right,
    /// +z.
    Forward,
    /// The pupil grows (FAP 29, 30).
    Growing,
    /// The sides of the tongue roll up (FAP 47).
    ConcaveUpward,
}

impl Direction {
    /// The unit vector of this direction, or `None` for [`Direction::Growing`] and
    /// [`Direction::ConcaveUpward`], which are not translations.
    ///
    /// For rotation FAPs (eyeball and head) it is the direction in which the gaze or the top
    /// of the head moves.
    pub const fn unit_vector(self) -> Option<[f32; 3]> {
        match self {
            Direction::Up => Some([0.0, 1.0, 0.0]),
            Direction::Down => Some([0.0, -1.0, 0.0]),
            Direction::Left => Some([1.0, 0.0, 0.0]),
            Direction::Right => Some([-1.0, 0.0, 0.0]),
            Direction::Forward => Some([0.0, 0.0, 1.0]),
            Direction::Growing | Direction::ConcaveUpward => None,
        }
    }

    /// The word used in the standard's table (`down`, `concave upward`, ...).
    pub const fn label(self) -> &'static str {
        match self {
            Direction::Up => "up",
            Direction::Down => "down",
            Direction::Left => "left",
            Direction::Right => "right",
            Direction::Forward => "forward",
            Direction::Growing => "growing",
            Direction::ConcaveUpward => "concave upward",
        }
    }
}

/// What a FAP does to the face.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MotionKind {
    /// Selects and blends visemes or expressions (FAP 1, 2).
    HighLevel,
    /// Translates a feature point.
    Translation,
    /// Rotates about a pivot (eyeballs FAP 23-26, head FAP 48-50), in angle units.
    Rotation,
    /// Scales (pupil dilation FAP 29, 30).
    Scale,
    /// Curls (tongue roll FAP 47).
    Curl,
}

/// One row of the FAP table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FapInfo {
    /// The FAP number.
    pub id: FapId,
    /// The ISO/IEC 14496-2 name.
    pub name: &'static str,
    /// The BIFS FAP-node field name where it differs from `name`.
    pub bifs_name: Option<&'static str>,
    /// What the FAP moves (our paraphrase of the standard's description).
    pub description: &'static str,
    /// The unit of the value; `None` for FAP 1 and 2.
    pub unit: Option<FapuKind>,
    /// Uni- or bidirectional; `None` for FAP 1 and 2.
    pub directionality: Option<Directionality>,
    /// The direction of positive motion; `None` for FAP 1 and 2.
    pub direction: Option<Direction>,
    /// What kind of motion the value drives.
    pub motion: MotionKind,
    /// The FAP group, 1 to 10 (see [`super::groups`]).
    pub group: u8,
    /// The feature points the FAP moves (two for `tongue_roll`, none for FAP 1 and 2).
    pub feature_points: &'static [FeaturePointId],
    /// The quantiser step size (QP) of the binary FBA codec; the step is `QP * fap_quant`.
    pub quant_step: u16,
    /// Default intra-frame range of the quantised value (±), codec default.
    pub i_max: u16,
    /// Default predicted-frame range of the quantised value (±), codec default.
    pub p_max: u16,
    /// The displacement direction Xface 1.0 uses when deforming a mesh. Not always a unit
    /// vector: FAP 19/20 `(0, -1, 0.5)`, FAP 29/30 `(1, 1, 1)`, FAP 47 `(0, 1, 1)`.
    pub xface_direction: [f32; 3],
}

impl FapInfo {
    /// The direction of positive motion as a unit vector, where it is a direction at all.
    pub fn unit_vector(&self) -> Option<[f32; 3]> {
        self.direction.and_then(Direction::unit_vector)
    }

    /// The unit Xface 1.0 scales this FAP by. It equals [`FapInfo::unit`] except for FAP 19
    /// (`close_t_l_eyelid`), which Xface 1.0 scales by MNS instead of IRISD (a bug that
    /// Crystal TTVS fixed).
    pub fn xface_unit(&self) -> Option<FapuKind> {
        if self.id.number() == 19 {
            Some(FapuKind::Mns)
        } else {
            self.unit
        }
    }
}

use Direction::{ConcaveUpward as Cu, Down, Forward as Fwd, Growing, Left, Right, Up};
use Directionality::{Bidirectional as B, Unidirectional as U};
use FapuKind::{Au, Ens, Es, Irisd, Mns, Mw};
use MotionKind::{Curl, Rotation as Rot, Scale, Translation as Tr};

const fn fp(group: u8, index: u8) -> FeaturePointId {
    FeaturePointId::from_parts(group, index)
}

#[allow(clippy::too_many_arguments)]
const fn row(
    number: u8,
    name: &'static str,
    description: &'static str,
    unit: FapuKind,
    directionality: Directionality,
    direction: Direction,
    motion: MotionKind,
    group: u8,
    feature_points: &'static [FeaturePointId],
    quant_step: u16,
    i_max: u16,
    p_max: u16,
    xface_direction: [f32; 3],
) -> FapInfo {
    FapInfo {
        id: FapId::from_index(number as usize - 1),
        name,
        bifs_name: None,
        description,
        unit: Some(unit),
        directionality: Some(directionality),
        direction: Some(direction),
        motion,
        group,
        feature_points,
        quant_step,
        i_max,
        p_max,
        xface_direction,
    }
}

const fn bifs(mut info: FapInfo, bifs_name: &'static str) -> FapInfo {
    info.bifs_name = Some(bifs_name);
    info
}

const fn high_level(number: u8, name: &'static str, description: &'static str) -> FapInfo {
    FapInfo {
        id: FapId::from_index(number as usize - 1),
        name,
        bifs_name: None,
        description,
        unit: None,
        directionality: None,
        direction: None,
        motion: MotionKind::HighLevel,
        group: 1,
        feature_points: &[],
        quant_step: 1,
        i_max: 0,
        p_max: 0,
        xface_direction: [0.0, 0.0, 0.0],
    }
}

const X: [f32; 3] = [1.0, 0.0, 0.0];
const NX: [f32; 3] = [-1.0, 0.0, 0.0];
const Y: [f32; 3] = [0.0, 1.0, 0.0];
const NY: [f32; 3] = [0.0, -1.0, 0.0];
const Z: [f32; 3] = [0.0, 0.0, 1.0];

/// The FAP table, indexed by slot (`FapId::index`). ISO/IEC 14496-2 Annex C.
#[rustfmt::skip]
pub static FAPS: [FapInfo; 68] = [
    high_level(1, "viseme", "high-level viseme blend (FAP 1)"),
    high_level(2, "expression", "high-level expression pair (FAP 2)"),
    row(3, "open_jaw", "jaw drop (does not itself open the lips)", Mns, U, Down, Tr, 2, &[fp(2, 1)], 4, 1080, 360, NY),
    row(4, "lower_t_midlip", "inner upper-lip middle, vertical", Mns, B, Down, Tr, 2, &[fp(2, 2)], 2, 600, 180, NY),
    row(5, "raise_b_midlip", "inner lower-lip middle, vertical", Mns, B, Up, Tr, 2, &[fp(2, 3)], 2, 1860, 600, Y),
    bifs(row(6, "stretch_l_cornerlip", "left inner lip corner, horizontal", Mw, B, Left, Tr, 2, &[fp(2, 4)], 2, 600, 180, X), "stretch_l_corner"),
    bifs(row(7, "stretch_r_cornerlip", "right inner lip corner, horizontal", Mw, B, Right, Tr, 2, &[fp(2, 5)], 2, 600, 180, NX), "stretch_r_corner"),
    row(8, "lower_t_lip_lm", "inner upper lip, left mid-point, vertical", Mns, B, Down, Tr, 2, &[fp(2, 6)], 2, 600, 180, NY),
    row(9, "lower_t_lip_rm", "inner upper lip, right mid-point, vertical", Mns, B, Down, Tr, 2, &[fp(2, 7)], 2, 600, 180, NY),
    bifs(row(10, "raise_b_lip_lm", "inner lower lip, left mid-point, vertical", Mns, B, Up, Tr, 2, &[fp(2, 8)], 2, 1860, 600, Y), "lower_b_lip_lm"),
    bifs(row(11, "raise_b_lip_rm", "inner lower lip, right mid-point, vertical", Mns, B, Up, Tr, 2, &[fp(2, 9)], 2, 1860, 600, Y), "lower_b_lip_rm"),
    row(12, "raise_l_cornerlip", "left inner lip corner, vertical", Mns, B, Up, Tr, 2, &[fp(2, 4)], 2, 600, 180, Y),
    row(13, "raise_r_cornerlip", "right inner lip corner, vertical", Mns, B, Up, Tr, 2, &[fp(2, 5)], 2, 600, 180, Y),
    row(14, "thrust_jaw", "jaw, front/back", Mns, U, Fwd, Tr, 2, &[fp(2, 1)], 1, 600, 180, Z),
    row(15, "shift_jaw", "jaw, sideways", Mw, B, Right, Tr, 2, &[fp(2, 1)], 1, 1080, 360, NX),
    row(16, "push_b_lip", "lower-lip middle, front/back", Mns, B, Fwd, Tr, 2, &[fp(2, 3)], 1, 1080, 360, Z),
    row(17, "push_t_lip", "upper-lip middle, front/back", Mns, B, Fwd, Tr, 2, &[fp(2, 2)], 1, 1080, 360, Z),
    row(18, "depress_chin", "chin pushed up and compressed", Mns, B, Up, Tr, 2, &[fp(2, 10)], 1, 420, 180, Y),
    row(19, "close_t_l_eyelid", "left upper eyelid, vertical", Irisd, B, Down, Tr, 3, &[fp(3, 1)], 1, 1080, 600, [0.0, -1.0, 0.5]),
    row(20, "close_t_r_eyelid", "right upper eyelid, vertical", Irisd, B, Down, Tr, 3, &[fp(3, 2)], 1, 1080, 600, [0.0, -1.0, 0.5]),
    row(21, "close_b_l_eyelid", "left lower eyelid, vertical", Irisd, B, Up, Tr, 3, &[fp(3, 3)], 1, 600, 240, Y),
    row(22, "close_b_r_eyelid", "right lower eyelid, vertical", Irisd, B, Up, Tr, 3, &[fp(3, 4)], 1, 600, 240, Y),
    row(23, "yaw_l_eyeball", "left eyeball, horizontal rotation", Au, B, Left, Rot, 3, &[fp(3, 5)], 128, 1200, 420, X),
    row(24, "yaw_r_eyeball", "right eyeball, horizontal rotation", Au, B, Left, Rot, 3, &[fp(3, 6)], 128, 1200, 420, X),
    row(25, "pitch_l_eyeball", "left eyeball, vertical rotation", Au, B, Down, Rot, 3, &[fp(3, 5)], 128, 900, 300, NY),
    row(26, "pitch_r_eyeball", "right eyeball, vertical rotation", Au, B, Down, Rot, 3, &[fp(3, 6)], 128, 900, 300, NY),
    row(27, "thrust_l_eyeball", "left eyeball, depth", Es, B, Fwd, Tr, 3, &[fp(3, 5)], 1, 600, 180, Z),
    row(28, "thrust_r_eyeball", "right eyeball, depth", Es, B, Fwd, Tr, 3, &[fp(3, 6)], 1, 600, 180, Z),
    row(29, "dilate_l_pupil", "left pupil size", Irisd, B, Growing, Scale, 3, &[fp(3, 5)], 1, 420, 120, [1.0, 1.0, 1.0]),
    row(30, "dilate_r_pupil", "right pupil size", Irisd, B, Growing, Scale, 3, &[fp(3, 6)], 1, 420, 120, [1.0, 1.0, 1.0]),
    row(31, "raise_l_i_eyebrow", "inner end of left brow, vertical", Ens, B, Up, Tr, 4, &[fp(4, 1)], 2, 900, 360, Y),
    row(32, "raise_r_i_eyebrow", "inner end of right brow, vertical", Ens, B, Up, Tr, 4, &[fp(4, 2)], 2, 900, 360, Y),
    row(33, "raise_l_m_eyebrow", "middle of left brow, vertical", Ens, B, Up, Tr, 4, &[fp(4, 3)], 2, 900, 360, Y),
    row(34, "raise_r_m_eyebrow", "middle of right brow, vertical", Ens, B, Up, Tr, 4, &[fp(4, 4)], 2, 900, 360, Y),
    row(35, "raise_l_o_eyebrow", "outer end of left brow, vertical", Ens, B, Up, Tr, 4, &[fp(4, 5)], 2, 900, 360, Y),
    row(36, "raise_r_o_eyebrow", "outer end of right brow, vertical", Ens, B, Up, Tr, 4, &[fp(4, 6)], 2, 900, 360, Y),
    row(37, "squeeze_l_eyebrow", "left brow, horizontal", Es, B, Right, Tr, 4, &[fp(4, 1)], 1, 900, 300, NX),
    row(38, "squeeze_r_eyebrow", "right brow, horizontal", Es, B, Left, Tr, 4, &[fp(4, 2)], 1, 900, 300, X),
    row(39, "puff_l_cheek", "left cheek, horizontal", Es, B, Left, Tr, 5, &[fp(5, 1)], 2, 900, 300, X),
    row(40, "puff_r_cheek", "right cheek, horizontal", Es, B, Right, Tr, 5, &[fp(5, 2)], 2, 900, 300, NX),
    row(41, "lift_l_cheek", "left cheek, vertical", Ens, U, Up, Tr, 5, &[fp(5, 3)], 2, 600, 180, Y),
    row(42, "lift_r_cheek", "right cheek, vertical", Ens, U, Up, Tr, 5, &[fp(5, 4)], 2, 600, 180, Y),
    row(43, "shift_tongue_tip", "tongue tip, sideways", Mw, B, Right, Tr, 6, &[fp(6, 1)], 1, 1080, 420, NX),
    row(44, "raise_tongue_tip", "tongue tip, vertical", Mns, B, Up, Tr, 6, &[fp(6, 1)], 1, 1080, 420, Y),
    row(45, "thrust_tongue_tip", "tongue tip, depth", Mw, B, Fwd, Tr, 6, &[fp(6, 1)], 1, 1080, 420, Z),
    row(46, "raise_tongue", "tongue body, vertical", Mns, B, Up, Tr, 6, &[fp(6, 2)], 1, 1080, 420, Y),
    row(47, "tongue_roll", "sides of the tongue roll up into a U", Au, U, Cu, Curl, 6, &[fp(6, 3), fp(6, 4)], 512, 1080, 420, [0.0, 1.0, 1.0]),
    row(48, "head_pitch", "head pitch about the top of the spine", Au, B, Down, Rot, 7, &[fp(7, 1)], 170, 1860, 600, NY),
    row(49, "head_yaw", "head yaw about the top of the spine", Au, B, Left, Rot, 7, &[fp(7, 1)], 170, 1860, 600, X),
    row(50, "head_roll", "head roll about the top of the spine", Au, B, Right, Rot, 7, &[fp(7, 1)], 170, 1860, 600, NX),
    row(51, "lower_t_midlip_o", "outer upper-lip middle, vertical", Mns, B, Down, Tr, 8, &[fp(8, 1)], 2, 600, 180, NY),
    row(52, "raise_b_midlip_o", "outer lower-lip middle, vertical", Mns, B, Up, Tr, 8, &[fp(8, 2)], 2, 1860, 600, Y),
    bifs(row(53, "stretch_l_cornerlip_o", "left outer lip corner, horizontal", Mw, B, Left, Tr, 8, &[fp(8, 3)], 2, 600, 180, X), "stretch_l_cornerlip"),
    bifs(row(54, "stretch_r_cornerlip_o", "right outer lip corner, horizontal", Mw, B, Right, Tr, 8, &[fp(8, 4)], 2, 600, 180, NX), "stretch_r_cornerlip"),
    row(55, "lower_t_lip_lm_o", "outer upper lip, left mid-point, vertical", Mns, B, Down, Tr, 8, &[fp(8, 5)], 2, 600, 180, NY),
    row(56, "lower_t_lip_rm_o", "outer upper lip, right mid-point, vertical", Mns, B, Down, Tr, 8, &[fp(8, 6)], 2, 600, 180, NY),
    row(57, "raise_b_lip_lm_o", "outer lower lip, left mid-point, vertical", Mns, B, Up, Tr, 8, &[fp(8, 7)], 2, 1860, 600, Y),
    row(58, "raise_b_lip_rm_o", "outer lower lip, right mid-point, vertical", Mns, B, Up, Tr, 8, &[fp(8, 8)], 2, 1860, 600, Y),
    row(59, "raise_l_cornerlip_o", "left outer lip corner, vertical", Mns, B, Up, Tr, 8, &[fp(8, 3)], 2, 600, 180, Y),
    row(60, "raise_r_cornerlip_o", "right outer lip corner, vertical", Mns, B, Up, Tr, 8, &[fp(8, 4)], 2, 600, 180, Y),
    row(61, "stretch_l_nose", "left side of nose, horizontal", Ens, B, Left, Tr, 9, &[fp(9, 1)], 1, 540, 120, X),
    row(62, "stretch_r_nose", "right side of nose, horizontal", Ens, B, Right, Tr, 9, &[fp(9, 2)], 1, 540, 120, NX),
    row(63, "raise_nose", "nose tip, vertical", Ens, B, Up, Tr, 9, &[fp(9, 3)], 1, 680, 180, Y),
    row(64, "bend_nose", "nose tip, sideways", Ens, B, Right, Tr, 9, &[fp(9, 3)], 1, 900, 180, NX),
    row(65, "raise_l_ear", "left ear, vertical", Ens, B, Up, Tr, 10, &[fp(10, 1)], 1, 900, 240, Y),
    row(66, "raise_r_ear", "right ear, vertical", Ens, B, Up, Tr, 10, &[fp(10, 2)], 1, 900, 240, Y),
    row(67, "pull_l_ear", "left ear, horizontal", Ens, B, Left, Tr, 10, &[fp(10, 3)], 1, 900, 300, X),
    row(68, "pull_r_ear", "right ear, horizontal", Ens, B, Right, Tr, 10, &[fp(10, 4)], 1, 900, 300, NX),
];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tables::feature_points::FEATURE_POINTS;

    #[test]
    fn table_is_indexed_by_slot() {
        assert_eq!(FAPS.len(), 68);
        for (i, info) in FAPS.iter().enumerate() {
            assert_eq!(info.id.index(), i, "row {i} has id {:?}", info.id);
        }
    }

    #[test]
    fn named_constants_are_their_rows() {
        for (id, name) in [
            (FapId::OPEN_JAW, "open_jaw"),
            (FapId::LOWER_T_MIDLIP, "lower_t_midlip"),
            (FapId::RAISE_L_CORNERLIP, "raise_l_cornerlip"),
            (FapId::CLOSE_T_L_EYELID, "close_t_l_eyelid"),
            (FapId::RAISE_L_I_EYEBROW, "raise_l_i_eyebrow"),
            (FapId::HEAD_PITCH, "head_pitch"),
            (FapId::RAISE_R_CORNERLIP_O, "raise_r_cornerlip_o"),
        ] {
            assert_eq!(id.name(), name);
            assert_eq!(FapId::from_name(name), Some(id));
        }
        assert_eq!(FapId::OPEN_JAW.number(), 3);
        assert_eq!(FapId::RAISE_R_CORNERLIP_O.number(), 60);
        assert_eq!(FapId::PULL_R_EAR.number(), 68);
    }

    #[test]
    fn names_are_unique_and_look_up_both_ways() {
        for info in &FAPS {
            assert_eq!(FapId::from_name(info.name), Some(info.id));
            let bifs = info.bifs_name.unwrap_or(info.name);
            assert_eq!(FapId::from_bifs_name(bifs), Some(info.id), "{bifs}");
        }
        assert_eq!(FapId::from_name("stretch_l_cornerlip"), FapId::new(6));
        assert_eq!(FapId::from_bifs_name("stretch_l_cornerlip"), FapId::new(53));
        assert_eq!(FapId::from_name("no_such_fap"), None);
    }

    #[test]
    fn every_feature_point_exists_and_is_in_the_fap_group() {
        for info in &FAPS[2..] {
            assert!(!info.feature_points.is_empty(), "{}", info.name);
            for fp in info.feature_points {
                assert!(
                    FEATURE_POINTS.iter().any(|p| p.id == *fp),
                    "{} names unknown feature point {fp}",
                    info.name
                );
            }
        }
    }

    #[test]
    fn group_boundaries_match_the_codec_mask_table() {
        // The FBA codec's mask index table {0,2,18,30,38,42,47,50,60,64,68}.
        let bounds = [0usize, 2, 18, 30, 38, 42, 47, 50, 60, 64, 68];
        for (g, w) in bounds.windows(2).enumerate() {
            for info in &FAPS[w[0]..w[1]] {
                assert_eq!(info.group as usize, g + 1, "{}", info.name);
            }
        }
    }

    #[test]
    fn unit_lists_match_xface_compact_form() {
        let expect = |unit: FapuKind, numbers: &[u8]| {
            for n in numbers {
                let id = FapId::new(*n).expect("valid");
                assert_eq!(id.info().unit, Some(unit), "FAP {n}");
            }
        };
        expect(
            Mns,
            &[
                3, 4, 5, 8, 9, 10, 11, 12, 13, 14, 16, 17, 18, 44, 46, 51, 52, 55, 56, 57, 58, 59,
                60,
            ],
        );
        expect(Mw, &[6, 7, 15, 43, 45, 53, 54]);
        expect(Irisd, &[19, 20, 21, 22, 29, 30]);
        expect(Au, &[23, 24, 25, 26, 47, 48, 49, 50]);
        expect(Es, &[27, 28, 37, 38, 39, 40]);
        expect(
            Ens,
            &[
                31, 32, 33, 34, 35, 36, 41, 42, 61, 62, 63, 64, 65, 66, 67, 68,
            ],
        );
        assert_eq!(
            FapId::new(19).map(|f| f.info().xface_unit()),
            Some(Some(Mns))
        );
        assert_eq!(
            FapId::new(20).map(|f| f.info().xface_unit()),
            Some(Some(Irisd))
        );
    }

    #[test]
    fn xface_directions_agree_with_the_standard_direction() {
        for info in &FAPS[2..] {
            if let Some(unit) = info.unit_vector() {
                let dot: f32 = unit
                    .iter()
                    .zip(info.xface_direction)
                    .map(|(a, b)| a * b)
                    .sum();
                assert!(
                    dot > 0.0,
                    "{}: {unit:?} vs {:?}",
                    info.name,
                    info.xface_direction
                );
            }
        }
    }

    #[test]
    fn unidirectional_faps_are_those_the_standard_lists() {
        let uni: Vec<u8> = FAPS
            .iter()
            .filter(|f| f.directionality == Some(Directionality::Unidirectional))
            .map(|f| f.id.number())
            .collect();
        assert_eq!(uni, [3, 14, 41, 42, 47]);
    }

    #[test]
    fn rotations_are_exactly_the_angle_unit_faps_except_tongue_roll() {
        for info in &FAPS[2..] {
            let is_rot = info.motion == Rot;
            let is_au = info.unit == Some(Au) && info.id.number() != 47;
            assert_eq!(is_rot, is_au, "{}", info.name);
        }
    }

    #[test]
    fn id_bounds() {
        assert_eq!(FapId::new(0), None);
        assert_eq!(FapId::new(69), None);
        assert_eq!(FapId::new(68).map(FapId::index), Some(67));
        assert!(FapId::VISEME.is_high_level() && FapId::EXPRESSION.is_high_level());
        assert_eq!(FapId::low_level().len(), 66);
    }
}
