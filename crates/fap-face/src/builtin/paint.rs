//! The face's textures, painted by code: the skin (hair, brows, lips, nostrils, blush on
//! the head's surface), the eye (sclera, iris, pupil) and the two lid textures (the skin
//! they lie on, with the lash line).

use super::hair;
use super::head::{
    Angle, Level, brow_half_width, brow_line_y, front_at, gauss, phi, skin_heights, skin_y,
};
use super::lids::{LID_HALF_WIDTH, lid_rows, lid_texel_place};
use super::teeth::TEETH_PER_ROW;
use super::{EYE_CENTRES, EYE_RADIUS, IRIS_RADIUS, MOUTH_HALF_WIDTH, MOUTH_Y};
use crate::smoothstep::smoothstep;
use crate::texture::Texture;

/// The face's textures, each named by the file the export writes it to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum TextureId {
    /// The head's skin.
    Skin,
    /// An eyeball (both share it).
    Eye,
    /// An upper lid (the right eye's lid takes it mirrored).
    LidUpper,
    /// A lower lid.
    LidLower,
    /// The teeth (both rows share it): enamel, the gaps between teeth, the gums.
    Teeth,
}

impl TextureId {
    /// The file the export writes the texture to, and the meshes name.
    pub(super) fn file_name(self) -> &'static str {
        match self {
            TextureId::Skin => "skin.png",
            TextureId::Eye => "eye.png",
            TextureId::LidUpper => "lid_upper.png",
            TextureId::LidLower => "lid_lower.png",
            TextureId::Teeth => "teeth.png",
        }
    }
}

/// The five textures, painted.
pub(super) struct Textures {
    skin: Texture,
    eye: Texture,
    lid_upper: Texture,
    lid_lower: Texture,
    teeth: Texture,
}

impl Textures {
    /// Paints them all.
    pub(super) fn paint() -> Textures {
        let (y_top, y_bot) = skin_heights();
        Textures {
            skin: skin(y_top, y_bot),
            eye: eye(),
            lid_upper: lid(true, [45, 30, 28], 0.6, 1.6),
            lid_lower: lid(false, [170, 120, 105], 0.3, 0.9),
            teeth: teeth(),
        }
    }

    /// The texture `id`.
    pub(super) fn get(&self, id: TextureId) -> &Texture {
        match id {
            TextureId::Skin => &self.skin,
            TextureId::Eye => &self.eye,
            TextureId::LidUpper => &self.lid_upper,
            TextureId::LidLower => &self.lid_lower,
            TextureId::Teeth => &self.teeth,
        }
    }
}

/// The skin texture's size.
const SKIN_WIDTH: u32 = 512;
const SKIN_HEIGHT: u32 = 512;

fn rgb(r: u8, g: u8, b: u8) -> [u8; 4] {
    [r, g, b, 255]
}

/// The skin texture, from the head's top (`y_top`, v = 0) to the neck's cut (`y_bot`),
/// painted row by row: each row's profiles ([`Level`]) and each column's angle once.
fn skin(y_top: f32, y_bot: f32) -> Texture {
    let columns: Vec<SkinColumn> = (0..SKIN_WIDTH)
        .map(|px| SkinColumn::at((px as f32 + 0.5) / SKIN_WIDTH as f32))
        .collect();
    paint_rows(
        SKIN_WIDTH,
        SKIN_HEIGHT,
        |t| {
            let y = skin_y(t, y_top, y_bot);
            (Level::at(y), SkinRow::at(y))
        },
        |(level, row), px, _| skin_colour(&columns[px], level, row),
    )
}

/// What the skin's colour depends on about one column of the texture.
struct SkinColumn {
    /// Its column parameter u.
    u: f32,
    angle: Angle,
    /// One texel around the head, as a change of the angle's cosine.
    step: f32,
}

impl SkinColumn {
    fn at(u: f32) -> SkinColumn {
        let angle = Angle::at(u);
        let step = angle.s.abs() * (phi(u + 1.0 / SKIN_WIDTH as f32) - angle.a).abs();
        SkinColumn { u, angle, step }
    }
}

/// The colour of the skin at the surface point of column `column` on `level`, whose
/// tints' factors are `skin_row`.
fn skin_colour(column: &SkinColumn, level: &Level, skin_row: &SkinRow) -> [u8; 4] {
    let y = skin_row.y;
    let p = level.point(&column.angle);
    let (x, z) = (p[0], p[2]);
    let ax = x.abs();
    let front = column.angle.c;
    let hair = hair::cover(front, ax, y, column.step);
    if hair >= 1.0 {
        return to_rgb(hair::colour(column.u, y));
    }
    // Brows: a soft-edged band, thick at the inner end and tapering outward, its colour
    // broken by hair strokes slanting out and up.
    let dy = y - brow_line_y(ax);
    let half = brow_half_width(ax);
    let brow = if front > 0.5 {
        smoothstep(half + 0.5, half - 0.4, dy.abs())
            * smoothstep(11.0, 13.5, ax)
            * smoothstep(48.0, 44.5, ax)
            * (0.92 + 0.08 * (ax * 2.2 - dy * 1.4 + 2.0 * (ax * 0.61).sin()).sin())
    } else {
        0.0
    };
    // Lips: upper 5 and lower 6 units thick in the middle, thinning to the corners, with a
    // dark line where they meet.
    let lw = MOUTH_HALF_WIDTH + 1.0;
    if front > 0.5 && ax < lw {
        let k = (1.0 - (ax / lw).powi(2)).max(0.0).sqrt();
        let dy = y - MOUTH_Y;
        if dy.abs() < 1.2 {
            return rgb(120, 62, 62);
        }
        if (dy >= 0.0 && dy < 1.0 + 4.0 * k) || (dy < 0.0 && -dy < 1.0 + 5.0 * k) {
            return rgb(214, 146, 138);
        }
    }
    // Nostrils: shadows that fade into the skin, darkest in the middle.
    let skin = bare_skin(x, z, front, skin_row);
    let k = if front > 0.8 {
        // An oval on each side of the nose's base, with a short soft edge.
        let e = ((ax - 5.8) / 2.7).powi(2) + ((y + 26.3) / 1.4).powi(2);
        0.85 * smoothstep(1.3, 0.6, e)
    } else {
        0.0
    };
    let nostril = [74.0, 42.0, 40.0];
    let hair_colour = if hair > 0.0 {
        hair::colour(column.u, y)
    } else {
        [0.0; 3]
    };
    let brow_colour = [58.0, 40.0, 32.0];
    let c = |i: usize| {
        let bare = f32::from(skin[i]) + (nostril[i] - f32::from(skin[i])) * k;
        let haired = bare + (hair_colour[i] - bare) * hair;
        (haired + (brow_colour[i] - haired) * brow) as u8
    };
    rgb(c(0), c(1), c(2))
}

fn to_rgb(c: [f32; 3]) -> [u8; 4] {
    let c = |i: usize| c[i].clamp(0.0, 255.0) as u8;
    rgb(c(0), c(1), c(2))
}

/// The factors of the skin's tints ([`bare_skin`]) that depend on the height alone,
/// computed once a row.
struct SkinRow {
    y: f32,
    cheeks: f32,
    nose: f32,
    forehead: f32,
    under_eyes: f32,
    beard: f32,
    ears: f32,
}

impl SkinRow {
    fn at(y: f32) -> SkinRow {
        SkinRow {
            y,
            cheeks: gauss(y + 10.0, 13.0),
            nose: gauss(y + 16.0, 6.0),
            forehead: smoothstep(48.0, 75.0, y),
            under_eyes: gauss(y - 11.0, 3.5),
            beard: smoothstep(-55.0, -75.0, y) * smoothstep(-115.0, -95.0, y),
            ears: gauss(y - 2.0, 25.0),
        }
    }
}

/// The skin's own colour (no hair, brows, lips or nostrils) at (x, y, z) with y the height
/// of `row` and `front` the cosine of the angle from the front: a base tone warmer on the
/// cheeks, the nose's tip and the ears' height, a little lighter and yellower on the
/// forehead, darker under the eyes and greyer where a beard would grow (the jaw and chin,
/// not the nape), with a faint low mottle, and darker toward the back (where the light
/// falls less).
fn bare_skin(x: f32, z: f32, front: f32, row: &SkinRow) -> [u8; 4] {
    let y = row.y;
    let ax = x.abs();
    let base = [228.0, 184.0, 158.0];
    let f = front.max(0.0);
    // Each tint: a target colour and how much of it.
    let tints = [
        (
            [222.0, 132.0, 122.0],
            0.2 * gauss(ax - 40.0, 15.0) * row.cheeks * f,
        ),
        ([220.0, 130.0, 120.0], 0.22 * gauss(x, 6.0) * row.nose * f),
        ([236.0, 200.0, 168.0], 0.35 * row.forehead * f),
        (
            [170.0, 128.0, 122.0],
            0.22 * gauss(ax - 30.0, 8.0) * row.under_eyes * f,
        ),
        (
            [184.0, 156.0, 146.0],
            0.22 * row.beard * smoothstep(-0.2, 0.4, front),
        ),
        (
            [214.0, 150.0, 136.0],
            0.25 * row.ears * smoothstep(0.35, 0.0, front.abs()),
        ),
    ];
    let mut c = base;
    for (target, k) in tints {
        for i in 0..3 {
            c[i] += (target[i] - c[i]) * k;
        }
    }
    let mottle = 1.0 + 0.012 * ((x * 0.061 + y * 0.043).sin() * (y * 0.052 - z * 0.037).cos());
    let shade = mottle * (1.0 - 0.08 * smoothstep(0.0, -1.0, z / 90.0));
    let c = |i: usize| (c[i] * shade).clamp(0.0, 255.0) as u8;
    rgb(c(0), c(1), c(2))
}

/// A texture `width` × `height` whose texel at (s, t) (texel centres, 0 to 1) is
/// `f(s, t)`.
fn paint(width: u32, height: u32, f: impl Fn(f32, f32) -> [u8; 4] + Sync) -> Texture {
    paint_rows(width, height, |t| t, |&t, _, s| f(s, t))
}

/// A texture painted row by row: `row(t)` once for each row, then `texel(row, column, s)`
/// for each of its texels (`column` the texel's index, `s` its centre).
fn paint_rows<R>(
    width: u32,
    height: u32,
    row: impl Fn(f32) -> R + Sync,
    texel: impl Fn(&R, usize, f32) -> [u8; 4] + Sync,
) -> Texture {
    let (w, h) = (width as usize, height as usize);
    let mut rgba = vec![0u8; w * h * 4];
    let fill = |first_row: usize, band: &mut [u8]| {
        for (k, line) in band.chunks_exact_mut(4 * w).enumerate() {
            let t = ((first_row + k) as f32 + 0.5) / height as f32;
            let r = row(t);
            for (px, out) in line.chunks_exact_mut(4).enumerate() {
                let s = (px as f32 + 0.5) / width as f32;
                out.copy_from_slice(&texel(&r, px, s));
            }
        }
    };
    // The skin (512×512, a few exponentials a texel) is painted in bands on every core:
    // it is the largest serial step of starting on the built-in face. Each texel is a
    // pure function of its position, so the picture does not depend on the split.
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    if w * h < 2_048 || threads < 2 || h < 2 {
        fill(0, &mut rgba);
    } else {
        let rows = h.div_ceil(threads.min(h));
        std::thread::scope(|scope| {
            for (b, band) in rgba.chunks_mut(rows * w * 4).enumerate() {
                let fill = &fill;
                scope.spawn(move || fill(b * rows, band));
            }
        });
    }
    Texture::new(width, height, rgba)
}

/// The eye: the pupil and the iris about the front pole (v = 0), the sclera beyond.
fn eye() -> Texture {
    paint(96, 64, |_, t| {
        let theta = t * std::f32::consts::PI;
        let iris = (IRIS_RADIUS / EYE_RADIUS).asin();
        if theta < iris * 0.42 {
            rgb(15, 12, 12)
        } else if theta < iris {
            let k = theta / iris;
            rgb(
                (55.0 + 35.0 * k) as u8,
                (38.0 + 24.0 * k) as u8,
                (28.0 + 12.0 * k) as u8,
            )
        } else {
            rgb(232, 228, 222)
        }
    })
}

/// The teeth: `s` across a row (`TEETH_PER_ROW` teeth), `t` from the biting edge (0) to
/// the gums (1). Enamel, a little greyer and bluer toward the thin biting edge and warmer
/// toward the root, a shadow in the gap between teeth, and the gums over the roots, their
/// line arched over each tooth.
fn teeth() -> Texture {
    paint(256, 64, |s, t| {
        let k = TEETH_PER_ROW as f32 * s;
        let within = (std::f32::consts::PI * k).sin().abs();
        let gum_line = 0.72 + 0.16 * (1.0 - within);
        let gum = smoothstep(gum_line - 0.03, gum_line + 0.03, t);
        let gap = smoothstep(0.22, 0.0, within) * 0.55;
        let edge = smoothstep(0.18, 0.0, t);
        let enamel = [
            243.0 - 18.0 * edge + 4.0 * t,
            238.0 - 12.0 * edge - 4.0 * t,
            226.0 + 4.0 * edge - 16.0 * t,
        ];
        let gap_colour = [150.0, 120.0, 110.0];
        let gums = [196.0, 108.0, 108.0];
        let c = |i: usize| {
            let tooth = enamel[i] + (gap_colour[i] - enamel[i]) * gap;
            (tooth + (gums[i] - tooth) * gum).clamp(0.0, 255.0) as u8
        };
        rgb(c(0), c(1), c(2))
    })
}

/// A lid (`up` for the upper one): the skin it lies on (so that it blends into it), with
/// the lash line along the free edge (row 0, the top of the image) in colour `edge`, full
/// up to `core` from the edge and fading out by `fade`: dark on the upper lid, a faint
/// shadow on the lower. Painted for the left eye; the right eye's lids take it mirrored.
fn lid(up: bool, edge: [u8; 3], core: f32, fade: f32) -> Texture {
    paint(64, 48, move |s, t| {
        let (dx, from_edge) = lid_texel_place(s, t, up);
        let (free_edge, _) = lid_rows(dx, up);
        let [ex, ey] = EYE_CENTRES[0];
        let y = ey + if up { 1.0 } else { -1.0 } * (free_edge + from_edge);
        let (u, p) = front_at(ex + dx, y);
        let skin = bare_skin(p[0], p[2], phi(u).cos(), &SkinRow::at(y));
        let k = smoothstep(fade, core, from_edge)
            * smoothstep(LID_HALF_WIDTH + 0.5, LID_HALF_WIDTH - 1.0, dx.abs());
        let c = |i: usize| {
            let (a, b) = (f32::from(skin[i]), f32::from(edge[i]));
            (a + (b - a) * k) as u8
        };
        rgb(c(0), c(1), c(2))
    })
}
