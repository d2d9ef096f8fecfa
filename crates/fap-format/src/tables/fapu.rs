//! Facial animation parameter units (FAPU).
//!
//! ISO/IEC 14496-2 (Visual), Annex C, the FAPU table. Five distances are measured on the
//! neutral face and divided by 1024; the angle unit AU is fixed at 1e-5 rad.

use std::fmt;

use super::feature_points::FeaturePointId;

/// The unit a FAP value is expressed in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FapuKind {
    /// Iris diameter: IRISD0 / 1024.
    Irisd,
    /// Eye separation: ES0 / 1024.
    Es,
    /// Eye-nose separation: ENS0 / 1024.
    Ens,
    /// Mouth-nose separation: MNS0 / 1024.
    Mns,
    /// Mouth width: MW0 / 1024.
    Mw,
    /// Angle unit: 1e-5 rad.
    Au,
}

impl FapuKind {
    /// All six units.
    pub const ALL: [FapuKind; 6] = [
        FapuKind::Irisd,
        FapuKind::Es,
        FapuKind::Ens,
        FapuKind::Mns,
        FapuKind::Mw,
        FapuKind::Au,
    ];

    /// The standard's abbreviation (`IRISD`, `ES`, `ENS`, `MNS`, `MW`, `AU`).
    pub const fn abbreviation(self) -> &'static str {
        match self {
            FapuKind::Irisd => "IRISD",
            FapuKind::Es => "ES",
            FapuKind::Ens => "ENS",
            FapuKind::Mns => "MNS",
            FapuKind::Mw => "MW",
            FapuKind::Au => "AU",
        }
    }
}

impl fmt::Display for FapuKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.abbreviation())
    }
}

/// The angle unit: 1e-5 radians.
pub const ANGLE_UNIT_RAD: f32 = 1e-5;

/// The divisor that turns a neutral-face distance into its unit.
pub const DISTANCE_DIVISOR: f32 = 1024.0;

/// The five neutral-face distances of one face model, in model units.
///
/// Xface's `.fdp` stores them as the attributes `ES0 IRISD0 ENS0 MNS0 MW0` of `<fapu>`.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Fapu {
    /// Iris diameter (distance between upper and lower eyelid), IRISD0.
    pub irisd0: f32,
    /// Eye separation (between pupil centres), ES0.
    pub es0: f32,
    /// Eye-nose separation, ENS0.
    pub ens0: f32,
    /// Mouth-nose separation, MNS0.
    pub mns0: f32,
    /// Mouth width, MW0.
    pub mw0: f32,
}

/// Why FAPU could not be derived from feature-point positions.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FapuError {
    /// A point the definition needs has no position.
    #[error("feature point {0} is needed to compute the FAPU but has no position")]
    MissingPoint(FeaturePointId),
    /// A distance came out zero, negative or not finite.
    #[error("{unit}0 measures {value} from the feature points; it must be a positive distance")]
    NotPositive {
        /// The unit whose distance is wrong.
        unit: FapuKind,
        /// What was measured.
        value: f32,
    },
}

impl Fapu {
    /// The size of one unit of `kind` in model units (radians for AU).
    pub fn unit(&self, kind: FapuKind) -> f32 {
        match kind {
            FapuKind::Irisd => self.irisd0 / DISTANCE_DIVISOR,
            FapuKind::Es => self.es0 / DISTANCE_DIVISOR,
            FapuKind::Ens => self.ens0 / DISTANCE_DIVISOR,
            FapuKind::Mns => self.mns0 / DISTANCE_DIVISOR,
            FapuKind::Mw => self.mw0 / DISTANCE_DIVISOR,
            FapuKind::Au => ANGLE_UNIT_RAD,
        }
    }

    /// The neutral-face distance behind `kind` (`None` for AU, which is not a distance).
    pub fn distance(&self, kind: FapuKind) -> Option<f32> {
        match kind {
            FapuKind::Irisd => Some(self.irisd0),
            FapuKind::Es => Some(self.es0),
            FapuKind::Ens => Some(self.ens0),
            FapuKind::Mns => Some(self.mns0),
            FapuKind::Mw => Some(self.mw0),
            FapuKind::Au => None,
        }
    }

    /// Derives the FAPU from neutral-face feature-point positions `[x, y, z]`, by the
    /// standard's definitions (+x the face's left, +y up):
    ///
    /// - IRISD0 = 3.1.y − 3.3.y (left upper minus lower eyelid)
    /// - ES0 = 3.5.x − 3.6.x (left minus right pupil)
    /// - ENS0 = 3.5.y − 9.15.y (pupil to the nose-lip junction)
    /// - MNS0 = 9.15.y − 2.2.y (nose-lip junction to the inner upper lip)
    /// - MW0 = 8.3.x − 8.4.x (outer lip corners)
    ///
    /// # Errors
    /// [`FapuError::MissingPoint`] when `position` has no entry for a point the formulas
    /// use, and [`FapuError::NotPositive`] when a distance is not a positive number.
    pub fn from_feature_points(
        mut position: impl FnMut(FeaturePointId) -> Option<[f32; 3]>,
    ) -> Result<Fapu, FapuError> {
        let mut at = |g, i| {
            let id = FeaturePointId::from_parts(g, i);
            position(id).ok_or(FapuError::MissingPoint(id))
        };
        let upper_lid = at(3, 1)?;
        let lower_lid = at(3, 3)?;
        let left_pupil = at(3, 5)?;
        let right_pupil = at(3, 6)?;
        let nose = at(9, 15)?;
        let upper_lip = at(2, 2)?;
        let left_corner = at(8, 3)?;
        let right_corner = at(8, 4)?;
        let fapu = Fapu {
            irisd0: upper_lid[1] - lower_lid[1],
            es0: left_pupil[0] - right_pupil[0],
            ens0: left_pupil[1] - nose[1],
            mns0: nose[1] - upper_lip[1],
            mw0: left_corner[0] - right_corner[0],
        };
        for kind in [
            FapuKind::Irisd,
            FapuKind::Es,
            FapuKind::Ens,
            FapuKind::Mns,
            FapuKind::Mw,
        ] {
            let value = fapu.distance(kind).unwrap_or(0.0);
            if !(value.is_finite() && value > 0.0) {
                return Err(FapuError::NotPositive { unit: kind, value });
            }
        }
        Ok(fapu)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(id: FeaturePointId) -> Option<[f32; 3]> {
        let s = id.to_string();
        Some(match s.as_str() {
            "3.1" => [3.0, 10.0, 0.0],
            "3.3" => [3.0, 8.4, 0.0],
            "3.5" => [3.45, 9.2, 0.0],
            "3.6" => [-3.45, 9.2, 0.0],
            "9.15" => [0.0, 4.1, 0.0],
            "2.2" => [0.0, 1.1, 0.0],
            "8.3" => [2.5, 0.9, 0.0],
            "8.4" => [-2.5, 0.9, 0.0],
            _ => return None,
        })
    }

    #[test]
    fn derives_the_five_distances() {
        let f = Fapu::from_feature_points(point).expect("all points present");
        assert!((f.irisd0 - 1.6).abs() < 1e-5);
        assert!((f.es0 - 6.9).abs() < 1e-5);
        assert!((f.ens0 - 5.1).abs() < 1e-5);
        assert!((f.mns0 - 3.0).abs() < 1e-5);
        assert!((f.mw0 - 5.0).abs() < 1e-5);
        assert!((f.unit(FapuKind::Mns) - 3.0 / 1024.0).abs() < 1e-9);
        assert_eq!(f.unit(FapuKind::Au), 1e-5);
    }

    #[test]
    fn reports_missing_and_degenerate_points() {
        let missing = Fapu::from_feature_points(|id| {
            if id.to_string() == "9.15" {
                None
            } else {
                point(id)
            }
        });
        assert_eq!(
            missing,
            Err(FapuError::MissingPoint(FeaturePointId::from_parts(9, 15)))
        );
        let flipped = Fapu::from_feature_points(|id| {
            let mut p = point(id)?;
            if id.to_string() == "8.3" {
                p[0] = -3.0;
            }
            Some(p)
        });
        assert!(matches!(
            flipped,
            Err(FapuError::NotPositive {
                unit: FapuKind::Mw,
                ..
            })
        ));
    }
}
