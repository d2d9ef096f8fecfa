//! VRML97 meshes as 3ds Max and XFaceEd write them: `Transform`/`Shape`/`IndexedFaceSet`
//! with coordinates, texture coordinates, `ImageTexture` and `Material`.
//!
//! What is read, and how:
//! - Grouping nodes (`Transform`, `Group`, `Anchor`, `Billboard`, `Collision`, `Switch`'s
//!   chosen child, `LOD`'s first level) are walked; `Transform` translation, rotation,
//!   scale and center are composed down the hierarchy and baked into the vertex positions
//!   (`scaleOrientation` is ignored, with a warning when it is not the identity).
//! - Each `Shape` whose geometry is an `IndexedFaceSet` becomes one [`Mesh`], named by the
//!   face set's `DEF` name, or `FILE_N` (N counting unnamed face sets from 0) as Xface names
//!   them. Other geometry is skipped with a warning.
//! - Polygons are fan-triangulated; polygons of fewer than 3 vertices are skipped (counted
//!   in a warning); `ccw FALSE` flips the winding. Normals are recomputed.
//! - Unlike Xface's keyword scanner, this follows the standard's grammar: commas are
//!   optional, any white space separates, comments are skipped, `DEF`/`USE` work.

use fap_format::{Diagnostic, Severity};
use glam::{DAffine3, DVec3};
use std::rc::Rc;

use super::vrml_syntax::{Node, Parser, Positions, Value, tokenize};
use crate::error::Error;
use crate::limits::MeshLimits;
use crate::mesh::Mesh;

/// The meshes of a VRML97 file and what reading it noticed.
#[derive(Debug)]
pub struct VrmlScene {
    /// The meshes in file order.
    pub meshes: Vec<Mesh>,
    /// Warnings (skipped geometry and polygons, ignored fields).
    pub warnings: Vec<Diagnostic>,
}

/// Rotation by `angle` radians about `axis` (VRML's `rotation` field); the identity for a
/// zero, or not finite, axis.
fn rotation(axis: [f64; 3], angle: f64) -> DAffine3 {
    match DVec3::from(axis).try_normalize() {
        Some(axis) if angle != 0.0 => DAffine3::from_axis_angle(axis, angle),
        _ => DAffine3::IDENTITY,
    }
}

struct Builder<'p> {
    pos: &'p Positions<'p>,
    file_name: String,
    limits: MeshLimits,
    meshes: Vec<Mesh>,
    warnings: Vec<Diagnostic>,
    unnamed: usize,
}

fn numbers(v: Option<&Value>) -> Option<(&[f64], &[usize])> {
    match v {
        Some(Value::Numbers(n, o)) => Some((n, o)),
        _ => None,
    }
}

fn vec3(node: &Node, field: &str, default: [f64; 3]) -> [f64; 3] {
    match numbers(node.field(field)) {
        Some((n, _)) if n.len() >= 3 => [n[0], n[1], n[2]],
        _ => default,
    }
}

fn child<'n>(node: &'n Node, field: &str) -> Option<&'n Node> {
    match node.field(field) {
        Some(Value::Node(Some(n))) => Some(n),
        _ => None,
    }
}

impl Builder<'_> {
    fn warn(&mut self, offset: usize, code: &'static str, message: String) {
        self.warnings.push(Diagnostic {
            severity: Severity::Warning,
            pos: self.pos.pos(offset),
            code,
            message,
        });
    }

    fn walk(&mut self, nodes: &[Rc<Node>], xf: &DAffine3) -> Result<(), Error> {
        for n in nodes {
            self.node(n, xf)?;
        }
        Ok(())
    }

    fn children(&mut self, node: &Node, field: &str, xf: &DAffine3) -> Result<(), Error> {
        match node.field(field) {
            Some(Value::Nodes(list)) => self.walk(list, xf),
            Some(Value::Node(Some(n))) => self.node(n, xf),
            _ => Ok(()),
        }
    }

    fn node(&mut self, node: &Node, xf: &DAffine3) -> Result<(), Error> {
        match node.kind.as_str() {
            "Transform" => {
                let t = vec3(node, "translation", [0.0; 3]);
                let c = vec3(node, "center", [0.0; 3]);
                let s = vec3(node, "scale", [1.0; 3]);
                let r = match numbers(node.field("rotation")) {
                    Some((n, _)) if n.len() >= 4 => rotation([n[0], n[1], n[2]], n[3]),
                    _ => DAffine3::IDENTITY,
                };
                if let Some((n, o)) = numbers(node.field("scaleOrientation"))
                    && n.len() >= 4
                    && n[3] != 0.0
                    && s != [1.0; 3]
                {
                    self.warn(
                        o[0],
                        "scale-orientation-ignored",
                        "scaleOrientation is ignored".to_owned(),
                    );
                }
                let (t, c) = (DVec3::from(t), DVec3::from(c));
                // VRML97: T × C × R × S × −C (scaleOrientation aside).
                let local = DAffine3::from_translation(t + c)
                    * r
                    * DAffine3::from_scale(DVec3::from(s))
                    * DAffine3::from_translation(-c);
                self.children(node, "children", &(*xf * local))
            }
            "Group" | "Anchor" | "Billboard" | "Collision" => self.children(node, "children", xf),
            "Switch" => {
                let which = numbers(node.field("whichChoice"))
                    .and_then(|(n, _)| n.first().copied())
                    .unwrap_or(-1.0);
                if let (Some(Value::Nodes(list)), true) = (node.field("choice"), which >= 0.0)
                    && let Some(n) = list.get(which as usize)
                {
                    self.node(n, xf)?;
                }
                Ok(())
            }
            "LOD" => match node.field("level") {
                Some(Value::Nodes(list)) => list.first().map_or(Ok(()), |n| self.node(n, xf)),
                _ => Ok(()),
            },
            "Shape" => self.shape(node, xf),
            _ => Ok(()),
        }
    }

    fn shape(&mut self, shape: &Node, xf: &DAffine3) -> Result<(), Error> {
        let Some(geometry) = child(shape, "geometry") else {
            return Ok(());
        };
        if geometry.kind != "IndexedFaceSet" {
            self.warn(
                geometry.offset,
                "geometry-skipped",
                format!(
                    "{} geometry is skipped; only IndexedFaceSet is read",
                    geometry.kind
                ),
            );
            return Ok(());
        }
        let appearance = child(shape, "appearance");
        let material = appearance.and_then(|a| child(a, "material"));
        let texture = appearance.and_then(|a| child(a, "texture"));
        let name = match &geometry.def {
            Some(d) => d.clone(),
            None => {
                let n = format!("{}_{}", self.file_name, self.unnamed);
                self.unnamed += 1;
                n
            }
        };
        let mut mesh = self.face_set(geometry, &name, xf)?;
        if let Some(m) = material {
            let d = vec3(m, "diffuseColor", [0.8, 0.8, 0.8]);
            mesh.diffuse = [d[0] as f32, d[1] as f32, d[2] as f32];
        }
        if let Some(t) = texture
            && t.kind == "ImageTexture"
            && let Some(Value::Strings(urls)) = t.field("url")
        {
            mesh.texture = urls.first().cloned();
        }
        self.meshes.push(mesh);
        Ok(())
    }

    fn points<const N: usize>(
        &self,
        node: Option<&Node>,
        owner: &Node,
        what: &str,
    ) -> Result<Vec<[f64; N]>, Error> {
        let Some(node) = node else {
            return Ok(Vec::new());
        };
        let Some((n, o)) = numbers(node.field("point")) else {
            return Ok(Vec::new());
        };
        if n.len() % N != 0 {
            let at = o.last().copied().unwrap_or(node.offset);
            return Err(Error::Invalid {
                pos: self.pos.pos(at),
                message: format!(
                    "{what} has {} numbers, which is not a multiple of {N}",
                    n.len()
                ),
            });
        }
        if n.len() / N > self.limits.max_vertices {
            return Err(Error::Limit {
                pos: self.pos.pos(owner.offset),
                message: format!(
                    "more than {} {what} points in one mesh (limit max_vertices)",
                    self.limits.max_vertices
                ),
            });
        }
        Ok(n.chunks_exact(N)
            .map(|c| std::array::from_fn(|i| c[i]))
            .collect())
    }

    /// Splits an index list at -1 into polygons, checking every index against `count`.
    fn polygons(
        &self,
        field: &str,
        values: &[f64],
        offsets: &[usize],
        count: usize,
    ) -> Result<Vec<Vec<u32>>, Error> {
        let mut out = Vec::new();
        let mut poly = Vec::new();
        for (v, &at) in values.iter().zip(offsets) {
            if *v == -1.0 {
                out.push(std::mem::take(&mut poly));
                continue;
            }
            if v.fract() != 0.0 || *v < 0.0 || *v >= count as f64 {
                let message = if v.fract() != 0.0 || *v < -1.0 {
                    format!(
                        "{field} {v} is not an index (expected 0 to {} or -1)",
                        count.saturating_sub(1)
                    )
                } else {
                    format!("{field} {v} is past the end: there are {count} points")
                };
                return Err(Error::Invalid {
                    pos: self.pos.pos(at),
                    message,
                });
            }
            poly.push(*v as u32);
        }
        if !poly.is_empty() {
            out.push(poly);
        }
        Ok(out)
    }

    fn face_set(&mut self, ifs: &Node, name: &str, xf: &DAffine3) -> Result<Mesh, Error> {
        let coord = child(ifs, "coord");
        let tex = child(ifs, "texCoord");
        let points: Vec<[f64; 3]> = self.points(coord, ifs, "Coordinate")?;
        let uvs: Vec<[f64; 2]> = self.points(tex, ifs, "TextureCoordinate")?;
        let empty = (&[][..], &[][..]);
        let (ci, co) = numbers(ifs.field("coordIndex")).unwrap_or(empty);
        let polys = self.polygons("coordIndex", ci, co, points.len())?;
        let tex_polys = match numbers(ifs.field("texCoordIndex")) {
            Some((ti, to)) if !ti.is_empty() => {
                let tp = self.polygons("texCoordIndex", ti, to, uvs.len())?;
                let same = tp.len() == polys.len()
                    && tp.iter().zip(&polys).all(|(a, b)| a.len() == b.len());
                if !same {
                    return Err(Error::Invalid {
                        pos: self.pos.pos(to[0]),
                        message: "texCoordIndex does not have the same polygons as coordIndex"
                            .to_owned(),
                    });
                }
                Some(tp)
            }
            _ if !uvs.is_empty() => {
                // Without texCoordIndex the coordinate indices index the texture coordinates.
                if let Some(bad) = polys.iter().flatten().find(|&&i| i as usize >= uvs.len()) {
                    return Err(Error::Invalid {
                        pos: self.pos.pos(ifs.offset),
                        message: format!(
                            "texture coordinates are indexed by coordIndex, but index {bad} is past their end ({})",
                            uvs.len()
                        ),
                    });
                }
                Some(polys.clone())
            }
            _ => None,
        };
        let ccw = !matches!(ifs.field("ccw"), Some(Value::Bools(b)) if b.first() == Some(&false));
        let mut tris = Vec::new();
        let mut tex_tris = Vec::new();
        let mut skipped = 0;
        for (k, poly) in polys.iter().enumerate() {
            if poly.len() < 3 {
                skipped += 1;
                continue;
            }
            for j in 2..poly.len() {
                let (a, b) = if ccw { (j - 1, j) } else { (j, j - 1) };
                tris.push([poly[0], poly[a], poly[b]]);
                if let Some(tp) = &tex_polys {
                    let t = &tp[k];
                    tex_tris.push([t[0], t[a], t[b]]);
                }
            }
        }
        if skipped > 0 {
            self.warn(
                ifs.offset,
                "short-polygons",
                format!(
                    "{skipped} polygon(s) of `{name}` have fewer than 3 vertices and were skipped"
                ),
            );
        }
        let positions = points
            .iter()
            .map(|p| xf.transform_point3(DVec3::from(*p)).as_vec3().to_array())
            .collect();
        let texcoords = uvs.iter().map(|t| [t[0] as f32, t[1] as f32]).collect();
        Mesh::new(name, positions, tris, texcoords, tex_tris).map_err(|e| Error::Invalid {
            pos: self.pos.pos(ifs.offset),
            message: e.to_string(),
        })
    }
}

/// Reads the meshes of a VRML97 file. `file_name` names unnamed face sets (`FILE_N`).
///
/// # Errors
/// A missing `#VRML V2.0` header (VRML 1.0 is refused), a syntax error, an index outside
/// its list, `PROTO`, or a limit — each with its line and column.
pub fn parse(text: &str, file_name: &str, limits: MeshLimits) -> Result<VrmlScene, Error> {
    let pos = Positions::new(text);
    if text.len() > limits.max_bytes {
        return Err(Error::Limit {
            pos: pos.pos(0),
            message: format!(
                "the file is larger than {} bytes (limit max_bytes)",
                limits.max_bytes
            ),
        });
    }
    let first_line = text.lines().next().unwrap_or("");
    let mut words = first_line.split_whitespace();
    match (words.next(), words.next()) {
        (Some("#VRML"), Some("V2.0")) => {}
        (Some("#VRML"), Some(v)) => {
            return Err(Error::Unsupported {
                pos: pos.pos(6),
                message: format!(
                    "VRML {} is not supported; expected a VRML97 (`#VRML V2.0 utf8`) file",
                    v.trim_start_matches('V')
                ),
            });
        }
        _ => {
            return Err(Error::Syntax {
                pos: pos.pos(0),
                message: "expected the header `#VRML V2.0 utf8` on the first line".to_owned(),
            });
        }
    }
    let toks = tokenize(text, &pos, limits.max_tokens)?;
    let nodes = Parser::new(
        &toks,
        &pos,
        text.len(),
        limits.max_depth,
        limits.max_tokens as u64,
    )
    .scene()?;
    let mut b = Builder {
        pos: &pos,
        file_name: file_name.to_owned(),
        limits,
        meshes: Vec::new(),
        warnings: Vec::new(),
        unnamed: 0,
    };
    b.walk(&nodes, &DAffine3::IDENTITY)?;
    Ok(VrmlScene {
        meshes: b.meshes,
        warnings: b.warnings,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const QUAD: &str = "#VRML V2.0 utf8\n\
        Transform { translation 10 0 0 children [\n\
          Shape { appearance Appearance { material Material { diffuseColor 1 0 0 } texture ImageTexture { url \"skin.tga\" } }\n\
            geometry DEF quad IndexedFaceSet {\n\
              coord Coordinate { point [ 0 0 0, 1 0 0, 1 1 0, 0 1 0 ] }\n\
              texCoord TextureCoordinate { point [ 0 0 1 0 1 1 0 1 ] }\n\
              coordIndex [ 0 1 2 3 -1 0 1 -1 ] texCoordIndex [ 0, 1, 2, 3, -1, 0, 1, -1 ] } }\n\
          Shape { geometry IndexedFaceSet { coord Coordinate { point [ 0 0 0 1 0 0 0 1 0 ] } coordIndex [ 0 1 2 ] } }\n\
        ] }\n";

    #[test]
    fn reads_transforms_names_textures_and_fans() {
        let scene = parse(QUAD, "face.wrl", MeshLimits::default()).expect("valid");
        assert_eq!(scene.meshes.len(), 2);
        let q = &scene.meshes[0];
        assert_eq!(q.name(), "quad");
        assert_eq!(q.triangles(), &[[0, 1, 2], [0, 2, 3]]);
        assert_eq!(q.tex_triangles(), &[[0, 1, 2], [0, 2, 3]]);
        assert_eq!(
            q.positions()[1],
            [11.0, 0.0, 0.0],
            "the transform is baked in"
        );
        assert_eq!(q.texture.as_deref(), Some("skin.tga"));
        assert_eq!(q.diffuse, [1.0, 0.0, 0.0]);
        assert_eq!(
            scene.meshes[1].name(),
            "face.wrl_0",
            "unnamed face sets are named like Xface does"
        );
        assert_eq!(scene.warnings.len(), 1, "{:?}", scene.warnings);
        assert_eq!(scene.warnings[0].code, "short-polygons");
    }

    #[test]
    fn bad_indices_are_errors_at_their_position() {
        let text = QUAD.replace("coordIndex [ 0 1 2 3 -1", "coordIndex [ 0 1 2 7 -1");
        let e = parse(&text, "f.wrl", MeshLimits::default()).expect_err("7 is past the end");
        assert_eq!(e.pos().map(|p| p.line), Some(7));
        assert!(
            e.to_string()
                .contains("coordIndex 7 is past the end: there are 4 points"),
            "{e}"
        );
        let e = parse("#VRML V1.0 ascii\n", "f.wrl", MeshLimits::default()).expect_err("VRML 1");
        assert!(e.to_string().contains("VRML 1.0 is not supported"), "{e}");
    }

    #[test]
    fn rotation_about_y() {
        let r = rotation([0.0, 1.0, 0.0], std::f64::consts::FRAC_PI_2);
        let p = r.transform_point3(DVec3::X);
        assert!((p.x).abs() < 1e-12 && (p.z + 1.0).abs() < 1e-12, "{p:?}");
        assert_eq!(rotation([0.0; 3], 1.0), DAffine3::IDENTITY);
        assert_eq!(rotation([f64::NAN, 0.0, 0.0], 1.0), DAffine3::IDENTITY);
    }
}
