//! The head from a validated document: the default scene's node hierarchy walked, each
//! triangle primitive read into a world-space [`Mesh`] with its morph targets.

use std::collections::BTreeMap;

use glam::{Mat3, Mat4, Vec3};
use gltf::mesh::Mode;

use super::accessor::{self, Buffers};
use super::error::{GlbError, Kind};
use super::names::Shape;
use super::vrm::Binds;
use super::{GlbOptions, Head, Source, Target};
use crate::mesh::Mesh;
use crate::texture::Texture;

/// Which eye a node's name says it is (0 left, 1 right): a name with `eye` (not a brow,
/// lash or lid) and `left`/`right`, or ending in `l`/`r` after a separator (`eye_L`,
/// `Eye.R`).
pub(crate) fn eye_side(name: &str) -> Option<usize> {
    let lower = name.to_ascii_lowercase();
    if !lower.contains("eye")
        || ["brow", "lash", "lid", "shadow"]
            .iter()
            .any(|w| lower.contains(w))
    {
        return None;
    }
    if lower.contains("left") {
        return Some(0);
    }
    if lower.contains("right") {
        return Some(1);
    }
    let mut parts = lower.rsplit(['_', '.', ' ', '-']);
    match (parts.next(), parts.next()) {
        (Some("l"), Some(_)) => Some(0),
        (Some("r"), Some(_)) => Some(1),
        _ => None,
    }
}

/// What the walk gathers.
struct Gather<'o> {
    opts: &'o GlbOptions,
    budget: usize,
    head: Head,
    images: BTreeMap<usize, Option<Texture>>,
    head_node: Option<[f32; 3]>,
    eye_nodes: [Option<[f32; 3]>; 2],
    any_target: bool,
}

/// Builds the head.
pub(crate) fn head(
    doc: &gltf::Document,
    buffers: &Buffers,
    binds: &Binds,
    opts: GlbOptions,
) -> Result<Head, GlbError> {
    let mut g = Gather {
        opts: &opts,
        budget: opts.max_elements,
        head: Head {
            meshes: Vec::new(),
            textures: Vec::new(),
            targets: Vec::new(),
            eyes: [Vec::new(), Vec::new()],
            eye_pivots: [None, None],
            head_pivot: [0.0; 3],
            sources: Vec::new(),
            head_node: None,
            eye_nodes: [Vec::new(), Vec::new()],
            warnings: Vec::new(),
        },
        images: BTreeMap::new(),
        head_node: None,
        eye_nodes: [None, None],
        any_target: false,
    };
    let roots: Vec<gltf::Node> = match doc.default_scene().or_else(|| doc.scenes().next()) {
        Some(scene) => scene.nodes().collect(),
        None => {
            // No scene: every node that is no one's child.
            let mut child = vec![false; doc.nodes().len()];
            for n in doc.nodes() {
                for c in n.children() {
                    child[c.index()] = true;
                }
            }
            doc.nodes().filter(|n| !child[n.index()]).collect()
        }
    };
    let mut visited = vec![false; doc.nodes().len()];
    let mut stack: Vec<(gltf::Node, Mat4, usize, Option<usize>)> = roots
        .into_iter()
        .rev()
        .map(|n| (n, Mat4::IDENTITY, 1, None))
        .collect();
    while let Some((node, parent, depth, eye)) = stack.pop() {
        if std::mem::replace(&mut visited[node.index()], true) {
            // glTF forbids a node with two parents or a cycle; each is drawn once.
            continue;
        }
        let path = format!("nodes[{}]", node.index());
        if depth > opts.limits.max_depth {
            return Err(GlbError::at(
                Kind::Limit,
                path,
                format!(
                    "the node hierarchy is deeper than {} (limit max_depth)",
                    opts.limits.max_depth
                ),
            ));
        }
        let local = Mat4::from_cols_array_2d(&node.transform().matrix());
        if !local.is_finite() {
            return Err(GlbError::at(
                Kind::NonFinite,
                path,
                "the node's transform is not finite".to_owned(),
            ));
        }
        let world = parent * local;
        let name = node.name().unwrap_or("");
        let origin = world.transform_point3(Vec3::ZERO).to_array();
        if let Some(side) = eye_side(name) {
            g.eye_nodes[side].get_or_insert(origin);
            if eye.is_none() {
                g.head.eye_nodes[side].push(node.index());
            }
        }
        let eye = eye.or_else(|| eye_side(name));
        if name.eq_ignore_ascii_case("head") && g.head_node.is_none() {
            g.head_node = Some(origin);
            g.head.head_node = Some(node.index());
        }
        if let Some(mesh) = node.mesh() {
            // A skinned mesh's own node transform does not apply (glTF §3.7.3.3); without
            // evaluating the skin, the mesh is drawn in its bind pose.
            let placed = if node.skin().is_some() {
                g.head.warnings.push(format!(
                    "{path}: the mesh is skinned; it is drawn in its bind pose"
                ));
                Mat4::IDENTITY
            } else {
                world
            };
            read_mesh(&mut g, buffers, binds, &mesh, &node, placed, eye)?;
        }
        for c in node.children().collect::<Vec<_>>().into_iter().rev() {
            stack.push((c, world, depth + 1, eye));
        }
    }
    if !g.any_target {
        return Err(GlbError::new(
            Kind::NoTargets,
            "the head has no morph targets: there is nothing a FAP stream could move (a GLB head needs targets named for ARKit shapes, Oculus visemes or VRM expressions)".to_owned(),
        ));
    }
    if g.head
        .targets
        .iter()
        .flatten()
        .all(|t| t.drivers.is_empty())
    {
        let names: Vec<&str> = g
            .head
            .targets
            .iter()
            .flatten()
            .filter_map(|t| t.name.as_deref())
            .take(5)
            .collect();
        return Err(GlbError::new(
            Kind::NoTargets,
            format!(
                "no morph target is named for an ARKit shape, an Oculus viseme or a VRM expression (the names are in mesh.extras.targetNames{}): nothing could drive the head",
                if names.is_empty() {
                    ", and there are none".to_owned()
                } else {
                    format!("; the first are {}", names.join(", "))
                }
            ),
        ));
    }
    let bounds = g
        .head
        .meshes
        .iter()
        .filter_map(Mesh::bounds)
        .reduce(|(a, b), (c, d)| {
            (
                Vec3::from(a).min(Vec3::from(c)).to_array(),
                Vec3::from(b).max(Vec3::from(d)).to_array(),
            )
        });
    let Some((lo, hi)) = bounds else {
        return Err(GlbError::new(
            Kind::Invalid,
            "the default scene has no triangles to draw".to_owned(),
        ));
    };
    let inside = |p: [f32; 3]| (0..3).all(|k| p[k] >= lo[k] && p[k] <= hi[k]);
    g.head.head_pivot = g.head_node.filter(|p| inside(*p)).unwrap_or([
        (lo[0] + hi[0]) / 2.0,
        lo[1],
        (lo[2] + hi[2]) / 2.0,
    ]);
    for side in 0..2 {
        let eye_bounds = g.head.eyes[side]
            .iter()
            .filter_map(|&m| g.head.meshes[m].bounds())
            .reduce(|(a, b), (c, d)| {
                (
                    Vec3::from(a).min(Vec3::from(c)).to_array(),
                    Vec3::from(b).max(Vec3::from(d)).to_array(),
                )
            });
        g.head.eye_pivots[side] = eye_bounds.map(|(a, b)| {
            let within = |p: [f32; 3]| (0..3).all(|k| p[k] >= a[k] && p[k] <= b[k]);
            g.eye_nodes[side]
                .filter(|p| within(*p))
                .unwrap_or_else(|| Vec3::from(a).midpoint(Vec3::from(b)).to_array())
        });
    }
    Ok(g.head)
}

/// The target names of a mesh: `mesh.extras.targetNames`, else the first primitive's.
fn target_names(mesh: &gltf::Mesh) -> Vec<Option<String>> {
    let parse = |extras: &gltf::json::Extras| -> Option<Vec<Option<String>>> {
        let raw = extras.as_ref()?;
        let v: gltf::json::Value = gltf::json::deserialize::from_str(raw.get()).ok()?;
        let names = v.get("targetNames")?.as_array()?;
        Some(
            names
                .iter()
                .map(|n| n.as_str().map(str::to_owned))
                .collect(),
        )
    };
    parse(mesh.extras())
        .or_else(|| mesh.primitives().find_map(|p| parse(p.extras())))
        .unwrap_or_default()
}

#[allow(clippy::too_many_arguments)]
fn read_mesh(
    g: &mut Gather,
    buffers: &Buffers,
    binds: &Binds,
    mesh: &gltf::Mesh,
    node: &gltf::Node,
    world: Mat4,
    eye: Option<usize>,
) -> Result<(), GlbError> {
    let names = target_names(mesh);
    let mpath = format!("meshes[{}]", mesh.index());
    let counts: Vec<usize> = mesh.primitives().map(|p| p.morph_targets().len()).collect();
    if let Some(k) = counts.iter().position(|&c| c != counts[0]) {
        return Err(GlbError::at(
            Kind::TargetCount,
            &mpath,
            format!(
                "primitive 0 has {} morph targets but primitive {k} has {}: every primitive of a mesh must have the same targets",
                counts[0], counts[k]
            ),
        ));
    }
    let linear = Mat3::from_mat4(world);
    let flip = linear.determinant() < 0.0;
    let base = node
        .name()
        .or(mesh.name())
        .map_or_else(|| format!("node{}", node.index()), str::to_owned);
    for prim in mesh.primitives() {
        let path = format!("{mpath}.primitives[{}]", prim.index());
        let mode = prim.mode();
        if !matches!(
            mode,
            Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
        ) {
            g.head
                .warnings
                .push(format!("{path}: {mode:?} primitives are not drawn"));
            continue;
        }
        let Some(pos) = prim.get(&gltf::Semantic::Positions) else {
            return Err(GlbError::at(
                Kind::Invalid,
                &path,
                "the primitive has no POSITION attribute".to_owned(),
            ));
        };
        let ppath = format!("accessors[{}]", pos.index());
        accessor::spend(&mut g.budget, pos.count(), &ppath)?;
        let local = accessor::positions(&pos, buffers, &ppath, g.opts.limits.max_vertices)?;
        let n = local.len();
        let corners = match prim.indices() {
            Some(acc) => {
                let ipath = format!("accessors[{}]", acc.index());
                // A strip or fan makes three corners of each index.
                let kept = match mode {
                    Mode::Triangles => acc.count(),
                    _ => acc.count().saturating_mul(3),
                };
                accessor::spend(&mut g.budget, kept, &ipath)?;
                accessor::indices(&acc, buffers, &ipath, n)?
            }
            // In range: n is at most max_vertices, far below u32::MAX.
            None => (0..n as u32).collect(),
        };
        let triangles = triangulate(&corners, mode, flip);
        let mut targets = Vec::new();
        for (k, t) in prim.morph_targets().enumerate() {
            g.any_target = true;
            let d = match t.positions() {
                Some(acc) => {
                    let tpath = format!("accessors[{}]", acc.index());
                    accessor::displacements(&acc, buffers, &tpath, n, &mut g.budget)?
                }
                None => accessor::Displacements::default(),
            };
            let name = names.get(k).cloned().flatten();
            let mut drivers: Vec<(Shape, f32)> = name
                .as_deref()
                .and_then(Shape::from_target_name)
                .map(|s| vec![(s, 1.0)])
                .unwrap_or_default();
            if let Some(b) = binds.get(&(mesh.index(), k)) {
                for &(s, w) in b {
                    if !drivers.iter().any(|d| d.0 == s) {
                        drivers.push((s, w));
                    }
                }
            }
            let mut deltas = d.deltas;
            for v in &mut deltas {
                *v = (linear * Vec3::from(*v)).to_array();
            }
            if let Some(i) = deltas.iter().position(|d| !within_reach(d)) {
                return Err(GlbError::at(
                    Kind::NonFinite,
                    &path,
                    format!(
                        "morph target {k} moves a vertex by {:?} once its node's transform is applied: displacements must be finite and within ±{MAX_COORDINATE:e}",
                        deltas[i]
                    ),
                ));
            }
            targets.push(Target {
                name,
                drivers,
                indices: d.indices,
                deltas,
            });
        }
        let positions: Vec<[f32; 3]> = local
            .iter()
            .map(|p| world.transform_point3(Vec3::from(*p)).to_array())
            .collect();
        if let Some(i) = positions.iter().position(|p| !within_reach(p)) {
            return Err(GlbError::at(
                Kind::NonFinite,
                &ppath,
                format!(
                    "vertex {i} is at {:?} once its node's transform is applied: positions must be finite and within ±{MAX_COORDINATE:e}",
                    positions[i]
                ),
            ));
        }
        let (texture, uv) = material(g, buffers, &prim, &path, n);
        let tex_triangles = if uv.is_empty() {
            Vec::new()
        } else {
            triangles.clone()
        };
        let name = if mesh.primitives().len() > 1 {
            format!("{base}#{}", prim.index())
        } else {
            base.clone()
        };
        let mut m = Mesh::new(name, positions, triangles, uv, tex_triangles)
            .map_err(|e| GlbError::at(Kind::Invalid, &path, e.to_string()))?;
        let factor = prim.material().pbr_metallic_roughness().base_color_factor();
        if factor[..3].iter().all(|c| c.is_finite()) {
            m.diffuse = [factor[0], factor[1], factor[2]].map(|c| c.clamp(0.0, 1.0));
        }
        if texture.is_some() {
            m.texture = texture_name(&prim);
        }
        if let Some(side) = eye {
            g.head.eyes[side].push(g.head.meshes.len());
        }
        g.head.meshes.push(m);
        g.head.sources.push(Source {
            node: node.index(),
            mesh: mesh.index(),
            primitive: prim.index(),
        });
        g.head.textures.push(texture);
        g.head.targets.push(targets);
    }
    Ok(())
}

/// The name a primitive's texture is known by (an OBJ export names its PNG after it): the
/// image's own name when it is a plain word, else `image<N>`.
fn texture_name(prim: &gltf::Primitive) -> Option<String> {
    let info = prim
        .material()
        .pbr_metallic_roughness()
        .base_color_texture()?;
    let image = info.texture().source();
    let plain = |n: &&str| {
        !n.is_empty()
            && n.len() <= 64
            && n.chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    };
    Some(match image.name().filter(plain) {
        Some(n) => format!("{n}.png"),
        None => format!("image{}.png", image.index()),
    })
}

/// The largest coordinate a head's vertex or a morph target's displacement may have, in
/// any unit (a billion millimetres is a thousand kilometres). Bounded so, the sum of every
/// target at full weight stays far inside `f32`, and a posed head is finite.
pub(crate) const MAX_COORDINATE: f32 = 1e9;

/// True if every coordinate of `p` is finite and within [`MAX_COORDINATE`].
fn within_reach(p: &[f32; 3]) -> bool {
    p.iter().all(|v| v.is_finite() && v.abs() <= MAX_COORDINATE)
}

/// Triangles of a list, strip or fan (`corners` are checked indices); a flipped transform
/// reverses the winding so that the front stays counter-clockwise.
fn triangulate(corners: &[u32], mode: Mode, flip: bool) -> Vec<[u32; 3]> {
    let mut out: Vec<[u32; 3]> = match mode {
        Mode::TriangleStrip => corners
            .windows(3)
            .enumerate()
            .map(|(i, w)| {
                if i % 2 == 0 {
                    [w[0], w[1], w[2]]
                } else {
                    [w[1], w[0], w[2]]
                }
            })
            .collect(),
        Mode::TriangleFan => match corners.split_first() {
            Some((&c, rest)) => rest.windows(2).map(|w| [c, w[0], w[1]]).collect(),
            None => Vec::new(),
        },
        _ => corners
            .chunks_exact(3)
            .map(|t| [t[0], t[1], t[2]])
            .collect(),
    };
    if flip {
        for t in &mut out {
            t.swap(1, 2);
        }
    }
    out
}

/// The base-colour texture of a primitive and its texture coordinates (empty when the
/// primitive has none, or when the texture cannot be read: a warning says why).
fn material(
    g: &mut Gather,
    buffers: &Buffers,
    prim: &gltf::Primitive,
    path: &str,
    vertices: usize,
) -> (Option<Texture>, Vec<[f32; 2]>) {
    if !g.opts.textures {
        return (None, Vec::new());
    }
    let Some(info) = prim
        .material()
        .pbr_metallic_roughness()
        .base_color_texture()
    else {
        return (None, Vec::new());
    };
    let image = info.texture().source();
    let set = info.tex_coord();
    let Some(acc) = prim.get(&gltf::Semantic::TexCoords(set)) else {
        g.head.warnings.push(format!(
            "{path}: drawn untextured: no TEXCOORD_{set} for its texture"
        ));
        return (None, Vec::new());
    };
    let texture = match g.images.get(&image.index()) {
        Some(t) => t.clone(),
        None => {
            let decoded = decode(buffers, &image, g.opts);
            let t = match decoded {
                Ok(t) => Some(t),
                Err(e) => {
                    g.head
                        .warnings
                        .push(format!("images[{}]: drawn untextured: {e}", image.index()));
                    None
                }
            };
            g.images.insert(image.index(), t.clone());
            t
        }
    };
    let Some(texture) = texture else {
        return (None, Vec::new());
    };
    match accessor::texcoords(
        &acc,
        buffers,
        &format!("accessors[{}]", acc.index()),
        vertices,
    ) {
        Ok(uv) if !uv.is_empty() => (Some(texture), uv),
        Ok(_) => (None, Vec::new()),
        Err(e) => {
            g.head.warnings.push(format!("drawn untextured: {e}"));
            (None, Vec::new())
        }
    }
}

/// Decodes an image of the document (a buffer view or a `data:` URI).
fn decode(buffers: &Buffers, image: &gltf::Image, opts: &GlbOptions) -> Result<Texture, String> {
    let owned;
    let bytes: &[u8] = match image.source() {
        gltf::image::Source::View { view, .. } => buffers.view(&view).map_err(|e| e.to_string())?,
        gltf::image::Source::Uri { uri, .. } => match super::container::data_uri(uri) {
            Some(b) => {
                owned = b.map_err(|e| e.to_string())?;
                &owned
            }
            None => return Err(format!("the image is the external file {uri:?}")),
        },
    };
    decode_bytes(bytes, opts)
}

#[cfg(feature = "textures")]
fn decode_bytes(bytes: &[u8], opts: &GlbOptions) -> Result<Texture, String> {
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(opts.limits.max_texture_side);
    limits.max_image_height = Some(opts.limits.max_texture_side);
    let mut reader = image::ImageReader::new(std::io::Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| e.to_string())?;
    if reader.format().is_none() {
        return Err("the image is not PNG, TGA or BMP (JPEG is not decoded)".to_owned());
    }
    reader.limits(limits);
    let img = reader
        .decode()
        .map_err(|e| format!("cannot decode the image: {e}"))?;
    let rgba = img.to_rgba8();
    Ok(Texture::new(rgba.width(), rgba.height(), rgba.into_raw()))
}

#[cfg(not(feature = "textures"))]
fn decode_bytes(_bytes: &[u8], _opts: &GlbOptions) -> Result<Texture, String> {
    Err("texture support is not built in (the `textures` feature is off)".to_owned())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eye_names() {
        for (name, side) in [
            ("EyeLeft", Some(0)),
            ("eye_R", Some(1)),
            ("LeftEye", Some(0)),
            ("Eye.L", Some(0)),
            ("eyeball_right", Some(1)),
            ("EyebrowLeft", None),
            ("Eyelashes", None),
            ("Head", None),
            ("eye", None),
        ] {
            assert_eq!(eye_side(name), side, "{name}");
        }
    }

    #[test]
    fn strips_fans_and_flips() {
        assert_eq!(
            triangulate(&[0, 1, 2, 3], Mode::TriangleStrip, false),
            vec![[0, 1, 2], [2, 1, 3]]
        );
        assert_eq!(
            triangulate(&[0, 1, 2, 3], Mode::TriangleFan, false),
            vec![[0, 1, 2], [0, 2, 3]]
        );
        assert_eq!(
            triangulate(&[0, 1, 2, 3], Mode::Triangles, true),
            vec![[0, 2, 1]]
        );
    }
}
