//! The MPEG-4 facial animation tables (ISO/IEC 14496-2, Annex C), as data.
//!
//! These tables are the only place in the workspace that holds the standard's numbers:
//! [`faps`] (68 FAPs), [`feature_points`] (84 points), [`fapu`] (units), [`visemes`] (FAP 1),
//! [`expressions`] (FAP 2) and [`groups`] (groups and interpolation pairs).

pub mod expressions;
pub mod faps;
pub mod fapu;
pub mod feature_points;
pub mod groups;
pub mod visemes;
