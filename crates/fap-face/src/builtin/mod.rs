//! The built-in face, made by code at run time: a head (a skull, jaw and neck of adult
//! proportions with nose, brows, eye sockets, cheekbones, lips and chin shaped on, hair
//! with volume, the neck widening into the shoulders), ears, eyeballs with iris and pupil,
//! four eyelid sheets, upper and lower teeth, tongue and a dark mouth cavity; colours per
//! region come from textures painted by code. Every feature point a FAP moves (except the
//! pupils, which it does not have) is placed by construction, with its zone of influence,
//! and the FAPU are measured on it. See `docs/builtin-face.md`.
//!
//! Units are millimetres: the head is about 240 units from chin to crown (330 with the neck
//! and shoulders), y up, the gaze along +z,
//! the face's left at +x.
//!
//! The face is built as data, one module a part, each giving its meshes (`part::Piece`)
//! and its feature points (`points::Point`): `head` (the skin) and `hair`, `points` (the skin's
//! feature points), `ears`, `eyes` and `lids`, `mouth` and `teeth`; `paint` paints the
//! textures.
//! This module puts them together: meshes renumbered as an OBJ reader would, FAPU
//! measured on the points, and the `.fdp` [`Document`] built from the definition.

mod ears;
mod eyes;
mod hair;
mod head;
mod lids;
mod mouth;
mod paint;
mod part;
mod points;
mod teeth;

use fap_format::fdp::{Document, Fdp, FdpBuilder, PointSpec};

use crate::error::Error;
use crate::face::Face;
use crate::mesh::Mesh;
use crate::texture::Texture;
use part::Piece;
use points::Point;

/// Mouth line (the lips' contact), y.
pub const MOUTH_Y: f32 = -50.0;
/// Half the mouth width (inner corners), x.
pub const MOUTH_HALF_WIDTH: f32 = 22.0;
/// Eye centres (left, right).
pub const EYE_CENTRES: [[f32; 2]; 2] = [[30.0, 22.0], [-30.0, 22.0]];
/// Eyeball radius.
pub const EYE_RADIUS: f32 = 12.0;
/// The iris radius; the lower lid rests tangent to it.
pub const IRIS_RADIUS: f32 = 5.5;
/// How much of the iris the upper lid covers at rest (a relaxed eye; a lid at the top of
/// the iris, with white above it, is a stare).
pub const UPPER_LID_COVER: f32 = 1.2;

/// The first comment of the built-in face's `.fdp` (in XFaceEd's layout, which says who
/// made the file in that comment).
const TITLE: &str =
    "The fap-face built-in face, made by code (docs/builtin-face.md), in XFaceEd's layout";

/// The parts of the built-in face, before they become a [`Face`].
pub struct BuiltinParts {
    /// The face definition (Xface's format, naming `builtin.obj`).
    pub document: Document,
    /// The text of `document`, as an export writes it.
    pub fdp: String,
    /// The meshes, in the order of the `.fdp`'s Rest entity.
    pub meshes: Vec<Mesh>,
    /// Their textures (`skin.png`, `eye.png`, `lid_upper.png`, `lid_lower.png`, `teeth.png`),
    /// by mesh.
    pub textures: Vec<Option<Texture>>,
}

/// An error in the face's construction (tested never to happen): an index error rather
/// than a panic.
fn defect(message: String) -> Error {
    Error::Invalid {
        pos: fap_format::Pos::default(),
        message: format!("built-in face, {message}"),
    }
}

/// The parts of the built-in face.
///
/// # Errors
/// None in practice (the construction is tested); a defect in it would show as an index
/// error here rather than a panic.
pub fn parts() -> Result<BuiltinParts, Error> {
    let centres = [eyes::eye_centre(0), eyes::eye_centre(1)];
    let skin = head::skin(|x, y| lids::socket_limit(&centres, x, y));
    let (mut points, lip_front) = points::skin_points(&skin);
    let mut pieces = vec![Piece {
        name: "skin",
        part: skin.part,
        texture: Some(paint::TextureId::Skin),
        diffuse: [1.0, 1.0, 1.0],
    }];
    for (more_pieces, more_points) in [eyes::eyes(&centres), ears::ears(), mouth::mouth(lip_front)]
    {
        pieces.extend(more_pieces);
        points.extend(more_points);
    }

    // Meshes renumbered as an OBJ reader would, and the maps to remap the points.
    let textures = paint::Textures::paint();
    let mut meshes = Vec::with_capacity(pieces.len());
    let mut mesh_textures = Vec::with_capacity(pieces.len());
    let mut maps = Vec::with_capacity(pieces.len());
    for piece in pieces {
        let (name, texture) = (piece.name, piece.texture);
        let (mesh, map) = piece
            .into_mesh()
            .map_err(|e| defect(format!("mesh {name}: {e}")))?;
        mesh_textures.push(texture.map(|t| textures.get(t).clone()));
        meshes.push(mesh);
        maps.push((name, map));
    }
    let remap = |mesh: &str, v: u32| -> u32 {
        maps.iter()
            .find(|(n, _)| *n == mesh)
            .and_then(|(_, m)| m.get(v as usize).copied())
            .unwrap_or(u32::MAX)
    };
    let fdp = definition(&points, &meshes, remap);
    let document = Document::from_fdp(&fdp, TITLE).map_err(|e| defect(e.to_string()))?;
    Ok(BuiltinParts {
        fdp: document.source().to_owned(),
        document,
        meshes,
        textures: mesh_textures,
    })
}

/// The face definition: FAPU measured on the points, the placement, the mesh file, the
/// eyes' bindings with their pivots, and the points (vertices in `meshes`' numbering, by
/// `remap` from the pieces').
fn definition(points: &[Point], meshes: &[Mesh], remap: impl Fn(&str, u32) -> u32) -> Fdp {
    let pos = |name: &str| -> [f32; 3] {
        points
            .iter()
            .find(|p| p.name == name)
            .and_then(|p| {
                let m = meshes.iter().find(|m| m.name() == p.mesh)?;
                m.positions().get(remap(p.mesh, p.vertex) as usize).copied()
            })
            .unwrap_or([0.0; 3])
    };
    let es0 = pos("3.5")[0] - pos("3.6")[0];
    let irisd0 = pos("3.1")[1] - pos("3.3")[1];
    let ens0 = pos("3.5")[1] - pos("9.15")[1];
    let mns0 = pos("9.15")[1] - pos("2.2")[1];
    let mw0 = pos("8.3")[0] - pos("8.4")[0];

    let mut builder = FdpBuilder::new()
        .fapu(&fap_format::Fapu {
            irisd0,
            es0,
            ens0,
            mns0,
            mw0,
        })
        .translation([0.0, 0.0, -600.0])
        .rest_mesh("builtin.obj", "obj");
    for (item, pupil, submesh) in [
        ("LeftEye", "3.5", "eyeball_left"),
        ("RightEye", "3.6", "eyeball_right"),
    ] {
        let c = pos(pupil);
        builder = builder.bind(item, submesh, Some([c[0], c[1], c[2] - EYE_RADIUS]));
    }
    for point in points {
        let mut zone: Vec<u32> = point.zone.iter().map(|&v| remap(point.mesh, v)).collect();
        zone.sort_unstable();
        zone.dedup();
        let influences: Vec<_> = point
            .influences
            .iter()
            .map(|i| (i.fap, i.kind, i.weight))
            .collect();
        builder = builder.point(&PointSpec {
            name: point.name,
            mesh: point.mesh,
            vertex: remap(point.mesh, point.vertex),
            zone: &zone,
            influences: &influences,
        });
    }
    builder.build()
}

/// The built-in face, ready to deform and render.
///
/// # Errors
/// As [`parts`].
pub fn face() -> Result<Face, Error> {
    let parts = parts()?;
    Face::from_parts(parts.document, parts.meshes, parts.textures, Vec::new())
}
