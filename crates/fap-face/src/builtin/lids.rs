//! The eyelids: four sheets in front of the eyeballs, their free edges hugging the eyeball
//! and their outer rows lying on the skin, and the eye sockets carved in the skin behind
//! them ([`socket_limit`]).

use fap_format::FapId;
use fap_format::fdp::InfluenceType;

use super::head::surface_z;
use super::paint::TextureId;
use super::part::{Part, Piece};
use super::points::{Influence, Point};
use super::{EYE_RADIUS, IRIS_RADIUS, UPPER_LID_COVER};
use crate::smoothstep::smoothstep;

/// Half the width of the eye opening (the lid sheets' corners), about the eye centre.
pub(super) const LID_HALF_WIDTH: f32 = 13.0;
/// Radius of the cylinder (about the eye's vertical axis) the lids' free edges lie on.
const LID_RADIUS: f32 = 13.2;
/// How far the upper lid sheet reaches above its free edge (it stays below the brow):
/// more than the recipes open the lid (fear and surprise, 450 IRISD, 4.3 units), so that a
/// lid opened wide retracts into the sheet instead of folding over a short one whose far
/// row stays, and a blink (1150 IRISD, 11 units) spreads over it. Taller (9 units), the
/// sheet folds still less but covers skin the brows move, and shows as a box around each
/// eye in surprise; at 3.2 a wide-open lid folded it.
const UPPER_LID_HEIGHT: f32 = 5.5;
/// How far above its free edge the upper lid folds from the eyeball into the skin.
const LID_FOLD_HEIGHT: f32 = 4.5;
/// The rows of a lid sheet between its free edge and its far row (the far band has two
/// more).
const LID_ROWS: usize = 9;
/// How far the lower lid sheet reaches below its free edge.
const LOWER_LID_HEIGHT: f32 = 7.0;
/// How far the lids' outer rows stand in front of the skin they blend into.
pub(super) const LID_LIFT: f32 = 0.3;
/// How far the skin under the lids and behind the opening lies behind them.
const SOCKET_CLEARANCE: f32 = 2.0;
/// The row (0 the free edge, 1 the far row) from which a lid lies on the skin, `LID_LIFT`
/// in front of it: from there out the skin under it needs no carving, so the skin the
/// viewer sees around the lids keeps its shape and its shading.
pub(super) const LID_MEETS_SKIN: f32 = 0.6;
/// The row up to which the skin under a lid stays behind the eyeball as well (what shows
/// between the free edge and the eyeball, from the side).
const SOCKET_EDGE: f32 = 0.3;

/// A lid's free edge and how its rows spread: at `dx` from the eye centre, row `flat`
/// (0 the free edge, 1 the far row) lies `edge + span * flat` above (below, for the lower
/// lid) the eye centre. The free edges are arcs that meet at the eye's corners (an almond
/// opening, not a slot); the rows above (below) follow them, flattening away from the edge.
pub(super) fn lid_rows(dx: f32, up: bool) -> (f32, f32) {
    let arc = (1.0 - (dx / LID_HALF_WIDTH).powi(2)).max(0.0).sqrt();
    let (edge, height) = if up {
        (IRIS_RADIUS - UPPER_LID_COVER, UPPER_LID_HEIGHT)
    } else {
        (IRIS_RADIUS, LOWER_LID_HEIGHT)
    };
    (edge * arc, edge * (1.0 - arc) + height)
}

/// The lid's depth at `dx` from the centre of the eye at `eye`, on row `flat`, height `y`:
/// the free edge hugs the eyeball (on a cylinder about it), and the rows blend into the
/// skin, so that the lids read as folds of it, never behind it from row
/// [`LID_MEETS_SKIN`] out. (Toward the nose the head stands in front of the eyeball, so
/// there the lid rises to the skin in a crease.)
pub(super) fn lid_z(eye: [f32; 3], dx: f32, flat: f32, y: f32) -> f32 {
    let flat = fold_row(dx, flat, y > eye[1]);
    let hug = eye[2] + (LID_RADIUS * LID_RADIUS - dx * dx).max(0.0).sqrt();
    let skin = surface_z(eye[0] + dx, y) + LID_LIFT;
    // Toward the far row and toward the corners, the lid meets the skin it lies on.
    let k = smoothstep(0.0, 1.0, flat).max(lid_side(dx));
    let fold = hug + (skin - hug) * k;
    // Where the fold would pass behind the skin, it comes up to it by row
    // `LID_MEETS_SKIN` (it never moves back, toward the eyeball).
    let floor = skin - 20.0 * (1.0 - smoothstep(SOCKET_EDGE, LID_MEETS_SKIN, flat));
    fold.max(floor)
}

/// Row `flat` of a lid sheet at `dx` (0 the free edge, 1 the far row) as a row of the
/// lid's fold from the eyeball into the skin: the fold spans [`LID_FOLD_HEIGHT`] from the
/// free edge (the whole lower sheet), and the upper sheet lies on the skin above it, so
/// that its height only adds skin for the lid to retract into.
fn fold_row(dx: f32, flat: f32, up: bool) -> f32 {
    let (_, span) = lid_rows(dx, up);
    let fold = if up { LID_FOLD_HEIGHT } else { span };
    (flat * span / fold).min(1.0)
}

/// How far toward an eye's corner `dx` is, 0 in the middle part of the opening, 1 at the
/// corner: there the lids lie on the skin too.
fn lid_side(dx: f32) -> f32 {
    smoothstep(0.55, 1.0, dx.abs() / LID_HALF_WIDTH)
}

/// The depth the skin at (x, y) must stay behind, if (x, y) is inside the lid sheets'
/// outline of either eye: [`SOCKET_CLEARANCE`] behind the eyeball in the opening, behind
/// the lids and the eyeball near the free edges, and behind the lids alone farther out,
/// with a clearance that goes to 0 where the lids lie on the skin.
pub(super) fn socket_limit(eyes: &[[f32; 3]; 2], x: f32, y: f32) -> Option<f32> {
    eyes.iter().find_map(|&eye| {
        let (dx, dy) = (x - eye[0], y - eye[1]);
        if dx.abs() > LID_HALF_WIDTH {
            return None;
        }
        // The eyeball's front is a dome (behind its middle past its outline), so skin
        // triangles between points behind it stay behind it.
        let r2 = EYE_RADIUS * EYE_RADIUS - dx * dx - dy * dy;
        let dome = eye[2] + r2.max(0.0).sqrt();
        let (up_edge, up_span) = lid_rows(dx, true);
        let (low_edge, low_span) = lid_rows(dx, false);
        let flat = if dy >= up_edge {
            (dy - up_edge) / up_span
        } else if dy <= -low_edge {
            (-dy - low_edge) / low_span
        } else {
            return Some(dome - SOCKET_CLEARANCE);
        };
        if flat > 1.0 {
            return None;
        }
        let lid = lid_z(eye, dx, flat, y);
        let flat = fold_row(dx, flat, dy > 0.0);
        let front = if flat < SOCKET_EDGE {
            lid.min(dome)
        } else {
            lid
        };
        let on_skin = smoothstep(SOCKET_EDGE, LID_MEETS_SKIN, flat.max(lid_side(dx)));
        Some(front - SOCKET_CLEARANCE * (1.0 - on_skin))
    })
}

/// How far each lid sheet reaches past the eye's corners, lying on the skin.
pub(super) const LID_SIDE_BAND: f32 = 3.5;
/// How far each lid sheet reaches past its far row, lying on the skin (upper, lower lid):
/// the lower band covers skin rows next to the carved socket; the upper one is short, so
/// that the sheet ends below the brows (which move).
pub(super) const LID_FAR_BAND: [f32; 2] = [0.3, 2.5];

/// The lid sheets' texture coordinates: `s` across (0 at the left eye's inner side), `t`
/// from the free edge (0) to the end of the far band (1); returns (dx, distance from the
/// free edge).
pub(super) fn lid_texel_place(s: f32, t: f32, up: bool) -> (f32, f32) {
    let dx = (LID_HALF_WIDTH + LID_SIDE_BAND) * (2.0 * s - 1.0);
    let (_, span) = lid_rows(dx, up);
    (dx, t * (span + LID_FAR_BAND[usize::from(!up)]))
}

/// A lid sheet in front of an eyeball: `up` for the upper lid. Row 0 is the free edge.
/// The texture is the left eye's; `mirror` flips it for the right eye. Returns the lid's
/// zone of influence (the sheet without its bands).
fn sheet(part: &mut Part, eye: [f32; 3], up: bool, mirror: bool) -> Vec<u32> {
    let half = LID_HALF_WIDTH + LID_SIDE_BAND;
    // Columns: 11 across the opening, two more on each side over the side band.
    let mut columns: Vec<f32> = (0..11)
        .map(|i| LID_HALF_WIDTH * (i as f32 / 5.0 - 1.0))
        .collect();
    for side in [-1.0f32, 1.0] {
        columns.extend([side * (LID_HALF_WIDTH + 0.5 * LID_SIDE_BAND), side * half]);
    }
    columns.sort_by(f32::total_cmp);
    let band = LID_FAR_BAND[usize::from(!up)];
    let first = part.len();
    let (nx, ny) = (columns.len(), LID_ROWS + 3);
    for j in 0..ny {
        for &dx in &columns {
            let (edge, span) = lid_rows(dx, up);
            // Rows 0..=LID_ROWS spread over the lid, the last two over the far band.
            let (flat, from_edge) = if j <= LID_ROWS {
                let f = j as f32 / LID_ROWS as f32;
                (f, span * f)
            } else {
                (1.0, span + band * (j - LID_ROWS) as f32 / 2.0)
            };
            let dy = edge + from_edge;
            let y = eye[1] + if up { dy } else { -dy };
            let s = (dx + half) / (2.0 * half);
            let t = from_edge / (span + band);
            let uv = [if mirror { 1.0 - s } else { s }, t];
            part.vertex([eye[0] + dx, y, lid_z(eye, dx, flat, y)], uv);
        }
    }
    let at = |j: usize, i: usize| first + (j * nx + i) as u32;
    for j in 0..ny - 1 {
        for i in 0..nx - 1 {
            if up {
                part.quad(at(j, i), at(j, i + 1), at(j + 1, i + 1), at(j + 1, i));
            } else {
                part.quad(at(j, i), at(j + 1, i), at(j + 1, i + 1), at(j, i + 1));
            }
        }
    }
    // The zone: the lid itself; the bands stay on the skin while the lid moves.
    (0..=LID_ROWS)
        .flat_map(|j| {
            columns
                .iter()
                .enumerate()
                .filter(|(_, dx)| dx.abs() <= LID_HALF_WIDTH)
                .map(move |(i, _)| at(j, i))
        })
        .collect()
}

/// The two lids of eye `k` (0 left, 1 right) centred at `eye`, upper then lower, each
/// with its feature point (3.1 to 3.4) on the middle of its free edge.
pub(super) fn lids(eye: [f32; 3], k: usize) -> (Vec<Piece>, Vec<Point>) {
    let mut pieces = Vec::new();
    let mut points = Vec::new();
    for up in [true, false] {
        let mut part = Part::default();
        let zone = sheet(&mut part, eye, up, k == 1);
        let edge = part.nearest([
            eye[0],
            eye[1]
                + if up {
                    IRIS_RADIUS - UPPER_LID_COVER
                } else {
                    -IRIS_RADIUS
                },
            eye[2] + LID_RADIUS,
        ]);
        let (name, fap, mesh) = match (up, k) {
            (true, 0) => ("3.1", FapId::CLOSE_T_L_EYELID, "lid_upper_left"),
            (true, _) => ("3.2", FapId::CLOSE_T_R_EYELID, "lid_upper_right"),
            (false, 0) => ("3.3", FapId::CLOSE_B_L_EYELID, "lid_lower_left"),
            (false, _) => ("3.4", FapId::CLOSE_B_R_EYELID, "lid_lower_right"),
        };
        points.push(Point {
            name,
            mesh,
            vertex: edge,
            zone,
            // Two thirds flat across (WaveY), the rest falling off toward the
            // corners (Sph): a blink then brings each column of the free edge down
            // about as far as the opening there asks, instead of the middle's amount
            // everywhere, which slid the lid 2 units past the lower one toward the
            // corners and sheared it against the fixed side bands (a rectangle around
            // each closed eye). The WaveY part reaches as far as the sheet's far row,
            // so it stays high at the corners' edge; with less of the falloff the
            // corners close too far, with more they stay open.
            influences: vec![
                Influence::new(fap, InfluenceType::WaveY, 0.32),
                Influence::new(fap, InfluenceType::Sph, 0.18),
            ],
        });
        pieces.push(Piece {
            name: mesh,
            part,
            texture: Some(if up {
                TextureId::LidUpper
            } else {
                TextureId::LidLower
            }),
            diffuse: [1.0, 1.0, 1.0],
        });
    }
    (pieces, points)
}
#[cfg(test)]
mod tests {
    use super::*;
    use crate::builtin::EYE_CENTRES;
    use crate::builtin::eyes::eye_centre;
    use crate::builtin::head::{brow_half_width, brow_line_y};

    /// From row `LID_MEETS_SKIN` out, and past the sheets, the lids lie on the skin and the
    /// skin is not carved: the skin around the sheets keeps its shape and its shading.
    #[test]
    fn the_lids_lie_on_uncarved_skin_toward_their_outline() {
        let eyes = [eye_centre(0), eye_centre(1)];
        for (k, eye) in eyes.iter().enumerate() {
            for up in [true, false] {
                for i in -26..=26 {
                    let dx = LID_HALF_WIDTH * i as f32 / 26.0;
                    let (edge, span) = lid_rows(dx, up);
                    for j in 0..=20 {
                        let flat = LID_MEETS_SKIN + (1.0 - LID_MEETS_SKIN) * j as f32 / 20.0;
                        let dy = edge + span * flat;
                        let y = eye[1] + if up { dy } else { -dy };
                        let x = eye[0] + dx;
                        let head = surface_z(x, y);
                        let lid = lid_z(*eye, dx, flat, y);
                        assert!(
                            lid >= head + LID_LIFT - 1e-3,
                            "eye {k}, up {up}, dx {dx}, row {flat}: lid {lid}, skin {head}"
                        );
                        if let Some(limit) = socket_limit(&eyes, x, y) {
                            assert!(limit >= head, "carved at dx {dx}, row {flat}");
                        }
                    }
                }
            }
        }
    }

    /// The upper lid sheets, bands included, end below the brows.
    #[test]
    fn the_upper_lids_end_below_the_brows() {
        for [ex, ey] in EYE_CENTRES {
            for i in -20..=20 {
                let dx = (LID_HALF_WIDTH + LID_SIDE_BAND) * i as f32 / 20.0;
                let (edge, span) = lid_rows(dx, true);
                let top = ey + edge + span + LID_FAR_BAND[0];
                let ax = (ex + dx).abs();
                let brow_y = brow_line_y(ax);
                let brow_bottom = brow_y - brow_half_width(ax) - 0.5;
                assert!(
                    top < brow_bottom,
                    "at x {}: sheet top {top}, brow {brow_bottom}",
                    ex + dx
                );
            }
        }
    }
}
