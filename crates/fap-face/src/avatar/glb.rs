//! Writing an avatar (and a bake) as one binary glTF 2.0 file, with `gltf::json`'s types.

use std::borrow::Cow;
use std::collections::HashMap;

use gltf::json::accessor::{ComponentType, GenericComponentType, IndexComponentType, Type};
use gltf::json::animation::{Channel, Interpolation, Property, Sampler, Target as AnimTarget};
use gltf::json::buffer::{Target as BufferTarget, View};
use gltf::json::extras::RawValue;
use gltf::json::material::{AlphaCutoff, AlphaMode, PbrBaseColorFactor, StrengthFactor};
use gltf::json::mesh::{Mode, MorphTarget, Primitive, Semantic};
use gltf::json::validation::{Checked, USize64};
use gltf::json::{self, Index, Root, Value};

use super::{Avatar, Bake, Error, Role};
use crate::export;
use crate::mesh::Mesh;
use crate::texture::ALPHA_CUTOFF;

/// The binary chunk being built, and its views.
struct Bin {
    data: Vec<u8>,
}

impl Bin {
    /// Appends `bytes` as a new buffer view (4-byte aligned).
    fn view(&mut self, root: &mut Root, bytes: &[u8], target: Option<BufferTarget>) -> Index<View> {
        while !self.data.len().is_multiple_of(4) {
            self.data.push(0);
        }
        let offset = self.data.len();
        self.data.extend_from_slice(bytes);
        root.push(View {
            buffer: Index::new(0),
            byte_length: USize64::from(bytes.len()),
            byte_offset: Some(USize64::from(offset)),
            byte_stride: None,
            name: None,
            target: target.map(Checked::Valid),
            extensions: None,
            extras: None,
        })
    }
}

fn f32_bytes(values: impl IntoIterator<Item = f32>) -> Vec<u8> {
    values.into_iter().flat_map(f32::to_le_bytes).collect()
}

/// Exact JSON numbers for 32-bit floats (each f32 is a double exactly).
fn numbers(v: &[f32]) -> Value {
    Value::Array(v.iter().map(|&x| Value::from(f64::from(x))).collect())
}

fn bounds3(points: impl IntoIterator<Item = [f32; 3]>) -> (Value, Value) {
    let mut lo = [f32::INFINITY; 3];
    let mut hi = [f32::NEG_INFINITY; 3];
    for p in points {
        for i in 0..3 {
            lo[i] = lo[i].min(p[i]);
            hi[i] = hi[i].max(p[i]);
        }
    }
    (numbers(&lo), numbers(&hi))
}

fn accessor(
    view: Option<Index<View>>,
    count: usize,
    component: ComponentType,
    type_: Type,
    bounds: Option<(Value, Value)>,
) -> json::Accessor {
    let (min, max) = match bounds {
        Some((lo, hi)) => (Some(lo), Some(hi)),
        None => (None, None),
    };
    json::Accessor {
        buffer_view: view,
        byte_offset: None,
        count: USize64::from(count),
        component_type: Checked::Valid(GenericComponentType(component)),
        extensions: None,
        extras: None,
        type_: Checked::Valid(type_),
        min,
        max,
        name: None,
        normalized: false,
        sparse: None,
    }
}

fn raw(value: &Value) -> Result<Box<RawValue>, Error> {
    Ok(RawValue::from_string(value.to_string())?)
}

/// A mesh as glTF vertices: the mesh's own vertices first, in order, then a copy of a
/// vertex for each further texture coordinate one of its corners has.
struct Layout {
    /// The mesh vertex each glTF vertex is.
    source: Vec<u32>,
    /// Texture coordinates, when the mesh is textured.
    uv: Option<Vec<[f32; 2]>>,
    indices: Vec<u32>,
}

/// The glTF vertices and triangles of `mesh`. Triangles with a repeated corner draw nothing
/// and are left out, and so are the vertices only they use (the built-in face's far
/// anchors, which would otherwise stretch every player's bounds and framing far below the
/// head). The vertices some triangle draws keep their order; a vertex whose corners give it
/// two texture coordinates gets a copy for each further one, after them.
fn layout(mesh: &Mesh, textured: bool) -> Layout {
    let n = mesh.vertex_count();
    let drawn = |t: &[u32; 3]| t[0] != t[1] && t[1] != t[2] && t[0] != t[2];
    let mut kept: Vec<Option<u32>> = vec![None; n];
    let mut source: Vec<u32> = Vec::with_capacity(n);
    for t in mesh.triangles().iter().filter(|t| drawn(t)) {
        for &v in t {
            let slot = &mut kept[v as usize];
            if slot.is_none() {
                *slot = Some(v);
            }
        }
    }
    for (v, slot) in kept.iter_mut().enumerate() {
        if slot.is_some() {
            *slot = Some(source.len() as u32);
            source.push(v as u32);
        }
    }
    let glb = |v: u32| kept[v as usize].unwrap_or(0);
    if !textured {
        return Layout {
            indices: mesh
                .triangles()
                .iter()
                .filter(|t| drawn(t))
                .flatten()
                .map(|&v| glb(v))
                .collect(),
            source,
            uv: None,
        };
    }
    let texcoords = mesh.texcoords();
    let mut first: Vec<Option<u32>> = vec![None; n];
    let mut copies: HashMap<(u32, u32), u32> = HashMap::new();
    let mut indices = Vec::with_capacity(mesh.triangles().len() * 3);
    for (tri, uvs) in mesh.triangles().iter().zip(mesh.tex_triangles()) {
        if !drawn(tri) {
            continue;
        }
        for (&v, &t) in tri.iter().zip(uvs) {
            let index = match first[v as usize] {
                None => {
                    first[v as usize] = Some(t);
                    glb(v)
                }
                Some(t0) if t0 == t || texcoords[t0 as usize] == texcoords[t as usize] => glb(v),
                Some(_) => *copies.entry((v, t)).or_insert_with(|| {
                    source.push(v);
                    (source.len() - 1) as u32
                }),
            };
            indices.push(index);
        }
    }
    let kept_count = source.len() - copies.len();
    let mut uv: Vec<[f32; 2]> = source[..kept_count]
        .iter()
        .map(|&v| first[v as usize].map_or([0.0, 0.0], |t| texcoords[t as usize]))
        .collect();
    let mut extra: Vec<(u32, u32)> = copies.into_iter().map(|((_, t), i)| (i, t)).collect();
    extra.sort_unstable();
    uv.extend(extra.iter().map(|&(_, t)| texcoords[t as usize]));
    Layout {
        source,
        uv: Some(uv),
        indices,
    }
}

/// Writes the GLB.
pub(super) fn write(avatar: &Avatar, bake: Option<&Bake<'_>>) -> Result<Vec<u8>, Error> {
    if let Some(b) = bake {
        if !std::ptr::eq(b.avatar(), avatar) {
            return Err(Error::ForeignBake);
        }
        if b.is_empty() {
            return Err(Error::NoFrames);
        }
    }
    let mut root = Root::default();
    root.asset.generator = Some(format!("fap-face {}", env!("CARGO_PKG_VERSION")));
    let mut bin = Bin { data: Vec::new() };

    let sampler = root.push(json::texture::Sampler {
        mag_filter: Some(Checked::Valid(json::texture::MagFilter::Linear)),
        min_filter: Some(Checked::Valid(json::texture::MinFilter::Linear)),
        ..Default::default()
    });
    // One image per texture name.
    let mut by_name: HashMap<&str, Index<json::Texture>> = HashMap::new();
    let head_pivot = avatar.deformer.head_pivot();
    let eyes = avatar.deformer.eyes();
    let target_names = Value::Array(
        avatar
            .targets()
            .iter()
            .map(|t| Value::from(t.name.as_str()))
            .collect(),
    );
    let mesh_extras = raw(&Value::Object(
        std::iter::once(("targetNames".to_owned(), target_names)).collect(),
    ))?;

    let mut head_children: Vec<Index<json::Node>> = Vec::new();
    let mut eye_nodes: [Option<Index<json::Node>>; 2] = [None, None];
    let mut mesh_nodes: Vec<Index<json::Node>> = Vec::new();

    for (k, mesh) in avatar.meshes.iter().enumerate() {
        // A mesh draws something when one of its triangles has three distinct corners.
        if !mesh
            .triangles()
            .iter()
            .any(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2])
        {
            continue;
        }
        let texture = avatar.textures.get(k).and_then(Option::as_ref);
        let textured = texture.is_some()
            && !mesh.texcoords().is_empty()
            && mesh.tex_triangles().len() == mesh.triangles().len();
        let role = avatar.roles[k];
        let origin = match role {
            Role::Head => head_pivot,
            Role::Eye(e) => eyes[e].map_or(head_pivot, |(_, c)| c),
        };

        // The material.
        let mut material = json::Material {
            name: Some(format!("mat_{}", mesh.name())),
            ..Default::default()
        };
        material.pbr_metallic_roughness.metallic_factor = StrengthFactor(0.0);
        material.pbr_metallic_roughness.roughness_factor = StrengthFactor(1.0);
        match (texture, textured) {
            (Some(t), true) => {
                let name = mesh.texture.as_deref().unwrap_or("texture");
                let index = match by_name.get(name) {
                    Some(&i) => i,
                    None => {
                        let png = export::png(t).map_err(|source| Error::Texture {
                            name: name.to_owned(),
                            source,
                        })?;
                        let view = bin.view(&mut root, &png, None);
                        let image = root.push(json::Image {
                            buffer_view: Some(view),
                            mime_type: Some(json::image::MimeType("image/png".to_owned())),
                            name: Some(name.to_owned()),
                            uri: None,
                            extensions: None,
                            extras: None,
                        });
                        let i = root.push(json::Texture {
                            name: Some(name.to_owned()),
                            sampler: Some(sampler),
                            source: image,
                            extensions: None,
                            extras: None,
                        });
                        by_name.insert(name, i);
                        i
                    }
                };
                material.pbr_metallic_roughness.base_color_texture = Some(json::texture::Info {
                    index,
                    tex_coord: 0,
                    extensions: None,
                    extras: None,
                });
                if t.has_holes() {
                    material.alpha_mode = Checked::Valid(AlphaMode::Mask);
                    material.alpha_cutoff = Some(AlphaCutoff(f32::from(ALPHA_CUTOFF) / 255.0));
                }
            }
            _ => {
                // fap-view draws a mesh's colour as it is, as a display (sRGB) value; a
                // glTF colour factor is linear, so a player shows the same colour.
                let d = mesh.diffuse.map(srgb_to_linear);
                material.pbr_metallic_roughness.base_color_factor =
                    PbrBaseColorFactor([d[0], d[1], d[2], 1.0]);
            }
        }
        let material = root.push(material);

        // The vertices.
        let lay = layout(mesh, textured);
        let count = lay.source.len();
        let positions: Vec<[f32; 3]> = lay
            .source
            .iter()
            .map(|&v| {
                let p = mesh.positions()[v as usize];
                [p[0] - origin[0], p[1] - origin[1], p[2] - origin[2]]
            })
            .collect();
        let bounds = bounds3(positions.iter().copied());
        let view = bin.view(
            &mut root,
            &f32_bytes(positions.iter().flatten().copied()),
            Some(BufferTarget::ArrayBuffer),
        );
        let position = root.push(accessor(
            Some(view),
            count,
            ComponentType::F32,
            Type::Vec3,
            Some(bounds),
        ));
        let normals = lay.source.iter().flat_map(|&v| mesh.normals()[v as usize]);
        let view = bin.view(
            &mut root,
            &f32_bytes(normals),
            Some(BufferTarget::ArrayBuffer),
        );
        let normal = root.push(accessor(
            Some(view),
            count,
            ComponentType::F32,
            Type::Vec3,
            None,
        ));
        let mut attributes = std::collections::BTreeMap::new();
        attributes.insert(Checked::Valid(Semantic::Positions), position);
        attributes.insert(Checked::Valid(Semantic::Normals), normal);
        if let Some(uv) = &lay.uv {
            let view = bin.view(
                &mut root,
                &f32_bytes(uv.iter().flatten().copied()),
                Some(BufferTarget::ArrayBuffer),
            );
            let a = root.push(accessor(
                Some(view),
                count,
                ComponentType::F32,
                Type::Vec2,
                None,
            ));
            attributes.insert(Checked::Valid(Semantic::TexCoords(0)), a);
        }
        // Index 65535 is a primitive restart in u16: wider indices from there.
        let (index_bytes, index_type) = if count < usize::from(u16::MAX) {
            let b: Vec<u8> = lay
                .indices
                .iter()
                .flat_map(|&i| (i as u16).to_le_bytes())
                .collect();
            (b, ComponentType::U16)
        } else {
            let b: Vec<u8> = lay.indices.iter().flat_map(|&i| i.to_le_bytes()).collect();
            (b, ComponentType::U32)
        };
        let view = bin.view(
            &mut root,
            &index_bytes,
            Some(BufferTarget::ElementArrayBuffer),
        );
        let indices = root.push(accessor(
            Some(view),
            lay.indices.len(),
            index_type,
            Type::Scalar,
            None,
        ));

        // The morph targets.
        let targets = morph_targets(avatar, k, &lay, &mut root, &mut bin);
        let gltf_mesh = root.push(json::Mesh {
            extensions: None,
            extras: Some(mesh_extras.clone()),
            name: Some(mesh.name().to_owned()),
            primitives: vec![Primitive {
                attributes,
                extensions: None,
                extras: None,
                indices: Some(indices),
                material: Some(material),
                mode: Checked::Valid(Mode::Triangles),
                targets: Some(targets),
            }],
            weights: None,
        });
        let node = match role {
            Role::Eye(e) => {
                let c = eyes[e].map_or(head_pivot, |(_, c)| c);
                let node = root.push(json::Node {
                    name: Some(["LeftEye", "RightEye"][e].to_owned()),
                    mesh: Some(gltf_mesh),
                    translation: Some([
                        c[0] - head_pivot[0],
                        c[1] - head_pivot[1],
                        c[2] - head_pivot[2],
                    ]),
                    ..Default::default()
                });
                eye_nodes[e] = Some(node);
                node
            }
            Role::Head => root.push(json::Node {
                name: Some(mesh.name().to_owned()),
                mesh: Some(gltf_mesh),
                ..Default::default()
            }),
        };
        head_children.push(node);
        mesh_nodes.push(node);
    }
    if mesh_nodes.is_empty() {
        return Err(Error::NoMeshes);
    }
    let head = root.push(json::Node {
        name: Some("head".to_owned()),
        translation: Some(head_pivot),
        children: Some(head_children),
        ..Default::default()
    });
    let scene = root.push(json::Scene {
        extensions: None,
        extras: None,
        name: Some("avatar".to_owned()),
        nodes: vec![head],
    });
    root.scene = Some(scene);
    if let Some(b) = bake {
        animation(b, &mut root, &mut bin, head, &eye_nodes, &mesh_nodes);
    }

    root.push(json::Buffer {
        byte_length: USize64::from(bin.data.len()),
        name: None,
        uri: None,
        extensions: None,
        extras: None,
    });
    container(json::serialize::to_vec(&root)?, bin.data)
}

/// A GLB file of `json` and the binary chunk `bin` (each padded to 4 bytes by the writer).
///
/// # Errors
/// [`Error::TooLarge`] when the file would pass 4 GiB, the most a GLB header can count.
pub(crate) fn container(json: Vec<u8>, bin: Vec<u8>) -> Result<Vec<u8>, Error> {
    let total = 12 + 8 + json.len().next_multiple_of(4) + 8 + bin.len().next_multiple_of(4);
    let length = u32::try_from(total).map_err(|_| Error::TooLarge {
        bytes: total as u64,
    })?;
    let glb = gltf::binary::Glb {
        header: gltf::binary::Header {
            magic: *b"glTF",
            version: 2,
            length,
        },
        json: Cow::Owned(json),
        bin: Some(Cow::Owned(bin)),
    };
    Ok(glb.to_vec()?)
}

/// The morph targets of mesh `k`, each dense or sparse, whichever is smaller; targets that
/// move nothing share one sparse accessor of a single zero.
fn morph_targets(
    avatar: &Avatar,
    k: usize,
    lay: &Layout,
    root: &mut Root,
    bin: &mut Bin,
) -> Vec<MorphTarget> {
    let count = lay.source.len();
    let n = avatar.meshes[k].vertex_count();
    // Sparse indices: u16 where they fit.
    let wide = count > usize::from(u16::MAX) + 1;
    let (index_size, index_type) = if wide {
        (4, ComponentType::U32)
    } else {
        (2, ComponentType::U16)
    };
    let index_bytes = |indices: &[u32]| -> Vec<u8> {
        if wide {
            indices.iter().flat_map(|i| i.to_le_bytes()).collect()
        } else {
            indices
                .iter()
                .flat_map(|&i| (i as u16).to_le_bytes())
                .collect()
        }
    };
    let sparse = |root: &mut Root, bin: &mut Bin, indices: &[u32], values: &[[f32; 3]]| {
        let iv = bin.view(root, &index_bytes(indices), None);
        let vv = bin.view(root, &f32_bytes(values.iter().flatten().copied()), None);
        // The full list's bounds: the zeros of the unmoved vertices count.
        let zeros = (indices.len() < count).then_some([0.0f32; 3]);
        let mut a = accessor(
            None,
            count,
            ComponentType::F32,
            Type::Vec3,
            Some(bounds3(values.iter().copied().chain(zeros))),
        );
        a.sparse = Some(json::accessor::sparse::Sparse {
            count: USize64::from(indices.len()),
            indices: json::accessor::sparse::Indices {
                buffer_view: iv,
                byte_offset: USize64(0),
                component_type: Checked::Valid(IndexComponentType(index_type)),
                extensions: None,
                extras: None,
            },
            values: json::accessor::sparse::Values {
                buffer_view: vv,
                byte_offset: USize64(0),
                extensions: None,
                extras: None,
            },
            extensions: None,
            extras: None,
        });
        root.push(a)
    };
    let mut zero: Option<Index<json::Accessor>> = None;
    let mut by_vertex = vec![[0.0f32; 3]; n];
    let mut dense = vec![[0.0f32; 3]; count];
    // One target's changes on this mesh as an accessor: sparse or dense, whichever is
    // smaller, or the shared zero.
    let mut changes = |root: &mut Root, bin: &mut Bin, moves: &[(u32, [f32; 3])]| {
        if moves.is_empty() {
            return *zero.get_or_insert_with(|| sparse(root, bin, &[0], &[[0.0; 3]]));
        }
        for &(v, d) in moves {
            by_vertex[v as usize] = d;
        }
        for (j, &v) in lay.source.iter().enumerate() {
            dense[j] = by_vertex[v as usize];
        }
        for &(v, _) in moves {
            by_vertex[v as usize] = [0.0; 3];
        }
        let moved: Vec<u32> = (0..count as u32)
            .filter(|&j| dense[j as usize] != [0.0; 3])
            .collect();
        let sparse_size = moved.len() * (index_size + 12);
        let a = if sparse_size < count * 12 {
            let values: Vec<[f32; 3]> = moved.iter().map(|&j| dense[j as usize]).collect();
            sparse(root, bin, &moved, &values)
        } else {
            let view = bin.view(
                root,
                &f32_bytes(dense.iter().flatten().copied()),
                Some(BufferTarget::ArrayBuffer),
            );
            root.push(accessor(
                Some(view),
                count,
                ComponentType::F32,
                Type::Vec3,
                Some(bounds3(dense.iter().copied())),
            ))
        };
        for &j in &moved {
            dense[j as usize] = [0.0; 3];
        }
        a
    };
    avatar
        .targets
        .moves
        .iter()
        .zip(&avatar.targets.normals)
        .map(|(moves, normals)| MorphTarget {
            positions: Some(changes(root, bin, &moves[k])),
            normals: Some(changes(root, bin, &normals[k])),
            tangents: None,
        })
        .collect()
}

/// The bake's animation: one weights channel per mesh node (all sharing the keyframes'
/// accessors), the head's rotation and the eyes'.
fn animation(
    bake: &Bake<'_>,
    root: &mut Root,
    bin: &mut Bin,
    head: Index<json::Node>,
    eyes: &[Option<Index<json::Node>>; 2],
    mesh_nodes: &[Index<json::Node>],
) {
    let frames = bake.times_s.len();
    let lo = bake.times_s.first().copied().unwrap_or(0.0);
    let hi = bake.times_s.last().copied().unwrap_or(0.0);
    let view = bin.view(root, &f32_bytes(bake.times_s.iter().copied()), None);
    let input = root.push(accessor(
        Some(view),
        frames,
        ComponentType::F32,
        Type::Scalar,
        Some((numbers(&[lo]), numbers(&[hi]))),
    ));
    let view = bin.view(root, &f32_bytes(bake.weights.iter().copied()), None);
    let weights = root.push(accessor(
        Some(view),
        bake.weights.len(),
        ComponentType::F32,
        Type::Scalar,
        None,
    ));
    let mut rotation = |turns: &[[f32; 4]]| {
        let view = bin.view(root, &f32_bytes(turns.iter().flatten().copied()), None);
        root.push(accessor(
            Some(view),
            frames,
            ComponentType::F32,
            Type::Vec4,
            None,
        ))
    };
    let head_turns = rotation(&bake.head);
    let eye_turns: Vec<Option<Index<json::Accessor>>> = eyes
        .iter()
        .zip(&bake.eyes)
        .map(|(node, turns)| node.map(|_| rotation(turns)))
        .collect();
    let mut samplers = Vec::new();
    let mut channels = Vec::new();
    let mut channel = |node: Index<json::Node>, path: Property, output: Index<json::Accessor>| {
        samplers.push(Sampler {
            extensions: None,
            extras: None,
            input,
            interpolation: Checked::Valid(Interpolation::Linear),
            output,
        });
        channels.push(Channel {
            sampler: Index::new((samplers.len() - 1) as u32),
            target: AnimTarget {
                extensions: None,
                extras: None,
                node,
                path: Checked::Valid(path),
            },
            extensions: None,
            extras: None,
        });
    };
    for &node in mesh_nodes {
        channel(node, Property::MorphTargetWeights, weights);
    }
    channel(head, Property::Rotation, head_turns);
    for (node, turns) in eyes.iter().zip(eye_turns) {
        if let (Some(node), Some(turns)) = (node, turns) {
            channel(*node, Property::Rotation, turns);
        }
    }
    root.push(json::Animation {
        extensions: None,
        extras: None,
        channels,
        name: Some("fap".to_owned()),
        samplers,
    });
}

/// The linear value of an sRGB component (IEC 61966-2-1), clamped to 0..1.
fn srgb_to_linear(c: f32) -> f32 {
    let c = c.clamp(0.0, 1.0);
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}
