//! Writes small GLB files for tests and benches: meshes with morph targets named in
//! `mesh.extras.targetNames`, a node hierarchy with TRS or matrix transforms, and an
//! optional embedded PNG. The JSON is written as text so that tests can break it on purpose
//! ([`Glb::json`] then [`Glb::to_bytes`]).
#![allow(dead_code)]

use std::fmt::Write as _;

/// One triangle primitive.
#[derive(Clone, Debug, Default)]
pub struct Prim {
    /// Vertex positions.
    pub positions: Vec<[f32; 3]>,
    /// Triangle indices (u32).
    pub indices: Vec<u32>,
    /// Dense morph-target displacements, one list per target.
    pub targets: Vec<Vec<[f32; 3]>>,
    /// Texture coordinates (and then the image is the file's PNG).
    pub uv: Option<Vec<[f32; 2]>>,
}

/// A mesh.
#[derive(Clone, Debug, Default)]
pub struct MeshSpec {
    /// Its primitives.
    pub prims: Vec<Prim>,
    /// `extras.targetNames`.
    pub target_names: Vec<String>,
}

/// How a node is placed.
#[derive(Clone, Debug)]
pub enum Place {
    /// translation, rotation (x, y, z, w), scale.
    Trs([f32; 3], [f32; 4], [f32; 3]),
    /// A column-major matrix.
    Matrix([f32; 16]),
}

/// A node.
#[derive(Clone, Debug)]
pub struct NodeSpec {
    /// Its name.
    pub name: String,
    /// Its mesh.
    pub mesh: Option<usize>,
    /// Its children.
    pub children: Vec<usize>,
    /// Its transform.
    pub place: Place,
}

impl NodeSpec {
    /// A node with no transform.
    pub fn new(name: &str) -> NodeSpec {
        NodeSpec {
            name: name.to_owned(),
            mesh: None,
            children: Vec::new(),
            place: Place::Trs([0.0; 3], [0.0, 0.0, 0.0, 1.0], [1.0; 3]),
        }
    }
}

/// A GLB in the making: its JSON text and BIN bytes.
pub struct Glb {
    /// The JSON chunk's text.
    pub json: String,
    /// The BIN chunk.
    pub bin: Vec<u8>,
}

fn floats(out: &mut Vec<u8>, v: impl IntoIterator<Item = f32>) {
    for x in v {
        out.extend_from_slice(&x.to_le_bytes());
    }
}

fn list<T: std::fmt::Debug>(v: &[T]) -> String {
    v.iter()
        .map(|x| format!("{x:?}"))
        .collect::<Vec<_>>()
        .join(",")
}

/// Writes the file: `roots` are the scene's nodes; `png` is the base-colour texture of
/// every primitive with texture coordinates.
pub fn build(meshes: &[MeshSpec], nodes: &[NodeSpec], roots: &[usize], png: Option<&[u8]>) -> Glb {
    let mut bin = Vec::new();
    let mut views = Vec::new();
    let mut accessors = Vec::new();
    let mut view = |bin: &mut Vec<u8>, bytes: Vec<u8>| -> usize {
        while !bin.len().is_multiple_of(4) {
            bin.push(0);
        }
        views.push(format!(
            "{{\"buffer\":0,\"byteOffset\":{},\"byteLength\":{}}}",
            bin.len(),
            bytes.len()
        ));
        bin.extend_from_slice(&bytes);
        views.len() - 1
    };
    let mut mesh_json = Vec::new();
    let mut any_uv = false;
    for m in meshes {
        let mut prims = Vec::new();
        for p in &m.prims {
            let mut b = Vec::new();
            floats(&mut b, p.positions.iter().flatten().copied());
            let v = view(&mut bin, b);
            let (lo, hi) =
                p.positions
                    .iter()
                    .fold(([f32::MAX; 3], [f32::MIN; 3]), |(lo, hi), q| {
                        (
                            [lo[0].min(q[0]), lo[1].min(q[1]), lo[2].min(q[2])],
                            [hi[0].max(q[0]), hi[1].max(q[1]), hi[2].max(q[2])],
                        )
                    });
            let finite = lo.iter().chain(&hi).all(|x| x.is_finite());
            accessors.push(if finite {
                format!(
                    "{{\"bufferView\":{v},\"componentType\":5126,\"count\":{},\"type\":\"VEC3\",\"min\":[{}],\"max\":[{}]}}",
                    p.positions.len(),
                    list(&lo),
                    list(&hi)
                )
            } else {
                format!(
                    "{{\"bufferView\":{v},\"componentType\":5126,\"count\":{},\"type\":\"VEC3\"}}",
                    p.positions.len()
                )
            });
            let pos = accessors.len() - 1;
            let mut b = Vec::new();
            for i in &p.indices {
                b.extend_from_slice(&i.to_le_bytes());
            }
            let v = view(&mut bin, b);
            accessors.push(format!(
                "{{\"bufferView\":{v},\"componentType\":5125,\"count\":{},\"type\":\"SCALAR\"}}",
                p.indices.len()
            ));
            let ind = accessors.len() - 1;
            let mut targets = Vec::new();
            for t in &p.targets {
                let mut b = Vec::new();
                floats(&mut b, t.iter().flatten().copied());
                let v = view(&mut bin, b);
                accessors.push(format!(
                    "{{\"bufferView\":{v},\"componentType\":5126,\"count\":{},\"type\":\"VEC3\"}}",
                    t.len()
                ));
                targets.push(format!("{{\"POSITION\":{}}}", accessors.len() - 1));
            }
            let mut attrs = format!("\"POSITION\":{pos}");
            let mut material = String::new();
            if let Some(uv) = &p.uv {
                let mut b = Vec::new();
                floats(&mut b, uv.iter().flatten().copied());
                let v = view(&mut bin, b);
                accessors.push(format!(
                    "{{\"bufferView\":{v},\"componentType\":5126,\"count\":{},\"type\":\"VEC2\"}}",
                    uv.len()
                ));
                let _ = write!(attrs, ",\"TEXCOORD_0\":{}", accessors.len() - 1);
                if png.is_some() {
                    material = ",\"material\":0".to_owned();
                    any_uv = true;
                }
            }
            let targets = if targets.is_empty() {
                String::new()
            } else {
                format!(",\"targets\":[{}]", targets.join(","))
            };
            prims.push(format!(
                "{{\"attributes\":{{{attrs}}},\"indices\":{ind}{material}{targets}}}"
            ));
        }
        let names: Vec<String> = m.target_names.iter().map(|n| format!("\"{n}\"")).collect();
        let extras = if names.is_empty() {
            String::new()
        } else {
            format!(",\"extras\":{{\"targetNames\":[{}]}}", names.join(","))
        };
        mesh_json.push(format!("{{\"primitives\":[{}]{extras}}}", prims.join(",")));
    }
    let mut images = String::new();
    if let (Some(png), true) = (png, any_uv) {
        let v = view(&mut bin, png.to_vec());
        images = format!(
            ",\"images\":[{{\"bufferView\":{v},\"mimeType\":\"image/png\"}}],\"textures\":[{{\"source\":0}}],\"materials\":[{{\"pbrMetallicRoughness\":{{\"baseColorTexture\":{{\"index\":0}}}}}}]"
        );
    }
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let node_json: Vec<String> = nodes
        .iter()
        .map(|n| {
            let mut s = format!("{{\"name\":\"{}\"", n.name);
            if let Some(m) = n.mesh {
                let _ = write!(s, ",\"mesh\":{m}");
            }
            if !n.children.is_empty() {
                let _ = write!(s, ",\"children\":[{}]", list(&n.children));
            }
            match &n.place {
                Place::Trs(t, r, sc) => {
                    let _ = write!(
                        s,
                        ",\"translation\":[{}],\"rotation\":[{}],\"scale\":[{}]",
                        list(t),
                        list(r),
                        list(sc)
                    );
                }
                Place::Matrix(m) => {
                    let _ = write!(s, ",\"matrix\":[{}]", list(m));
                }
            }
            s.push('}');
            s
        })
        .collect();
    let json = format!(
        "{{\"asset\":{{\"version\":\"2.0\",\"generator\":\"fap-face tests\"}},\"scene\":0,\"scenes\":[{{\"nodes\":[{}]}}],\"nodes\":[{}],\"meshes\":[{}],\"accessors\":[{}],\"bufferViews\":[{}],\"buffers\":[{{\"byteLength\":{}}}]{images}}}",
        list(roots),
        node_json.join(","),
        mesh_json.join(","),
        accessors.join(","),
        views.join(","),
        bin.len()
    );
    Glb { json, bin }
}

impl Glb {
    /// The file's bytes.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut json = self.json.clone().into_bytes();
        while !json.len().is_multiple_of(4) {
            json.push(b' ');
        }
        let total = 12 + 8 + json.len() + 8 + self.bin.len();
        let mut out = Vec::with_capacity(total);
        out.extend_from_slice(b"glTF");
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&(total as u32).to_le_bytes());
        out.extend_from_slice(&(json.len() as u32).to_le_bytes());
        out.extend_from_slice(b"JSON");
        out.extend_from_slice(&json);
        out.extend_from_slice(&(self.bin.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&self.bin);
        out
    }
}

/// A grid of `n × n` vertices over [-1, 1]² at z = 0, two triangles a cell.
pub fn grid(n: usize) -> (Vec<[f32; 3]>, Vec<u32>) {
    let mut p = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let s = |k: usize| -1.0 + 2.0 * k as f32 / (n - 1) as f32;
            p.push([s(i), s(j), 0.0]);
        }
    }
    let mut t = Vec::new();
    for j in 0..n - 1 {
        for i in 0..n - 1 {
            let a = (j * n + i) as u32;
            let (b, c, d) = (a + 1, a + n as u32, a + n as u32 + 1);
            t.extend_from_slice(&[a, b, d, a, d, c]);
        }
    }
    (p, t)
}

/// The one-target, one-primitive head (a 2 × 2 grid with `jawOpen`) that the tests of bad
/// heads break in their own ways.
pub fn small() -> Glb {
    let (positions, indices) = grid(2);
    let mesh = MeshSpec {
        prims: vec![Prim {
            positions,
            indices,
            targets: vec![vec![[0.0, -0.1, 0.0]; 4]],
            uv: None,
        }],
        target_names: vec!["jawOpen".to_owned()],
    };
    let mut node = NodeSpec::new("Head");
    node.mesh = Some(0);
    build(&[mesh], &[node], &[0], None)
}

/// A mesh of two primitives, one with a morph target and one without (which glTF forbids).
pub fn two_primitives() -> Glb {
    let (positions, indices) = grid(2);
    let prim = |targets| Prim {
        positions: positions.clone(),
        indices: indices.clone(),
        targets,
        uv: None,
    };
    let mesh = MeshSpec {
        prims: vec![prim(vec![vec![[0.0, -0.1, 0.0]; 4]]), prim(Vec::new())],
        target_names: vec!["jawOpen".to_owned()],
    };
    let mut node = NodeSpec::new("Head");
    node.mesh = Some(0);
    build(&[mesh], &[node], &[0], None)
}
