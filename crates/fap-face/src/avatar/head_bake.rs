//! A stream baked onto a user's own glTF head: the file as it came, with one animation
//! more.
//!
//! The head is read as [`crate::load::gltf`] reads it for rendering, and each frame goes
//! through the same [`MorphRig`]: the animation's keyframes are the weights the rig gives
//! each morph target and the turns it gives the head and the eyes, so that a player shows
//! at each frame's time what fap-view renders. The turns go to nodes:
//! - the head's to the node named `Head` (any case), else to every root node of the scene;
//! - each eye's to the nodes whose name first says that eye on their path from the roots
//!   (`LeftEye`, `eye_R`...), with the head's turn on top unless they hang under the head's
//!   node.
//!
//! Each such node gets a rotation channel, and a translation channel when the turn's pivot
//! is not its origin. A node given by a matrix is rewritten as the translation, rotation and
//! scale the matrix is (glTF animates only those). A skinned mesh's node is not turned
//! (players place it by its skin; the joints are what turn it).
//!
//! Everything else of the file is kept: its JSON (every extension and extra, as values:
//! the order of an object's keys may change), its binary chunk, byte for byte, with the
//! animation's data after it, and its other animations.

use std::path::Path;

use fap_format::fap::Frame;
use glam::{Mat4, Quat, Vec3};
use serde_json::{Map, Value};

use super::Error;
use crate::load::gltf::container;
use crate::load::gltf::{EmotionReader, GlbError, GlbOptions, Head, MorphRig, Shape};

/// A glTF mesh whose morph targets the rig drives.
#[derive(Clone, Debug)]
struct Driven {
    /// `meshes[mesh]`.
    mesh: usize,
    /// The nodes that draw it.
    nodes: Vec<usize>,
    /// Each target's drivers, in the mesh's target order.
    drivers: Vec<Vec<(Shape, f32)>>,
    /// The weights, one row of targets per keyframe.
    weights: Vec<f32>,
}

/// Which turn a node takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Motion {
    /// The head's.
    Head,
    /// Eye 0's (left) or 1's, then the head's.
    Eye(usize),
}

/// A node the animation turns.
#[derive(Clone, Debug)]
struct Turned {
    node: usize,
    motion: Motion,
    /// The nearest turned ancestor, an index into the list of turned nodes.
    ancestor: Option<usize>,
    /// The parent's world transform at rest, inverted.
    parent_inverse: Mat4,
    /// The node's world transform at rest.
    world: Mat4,
    /// The node's own transform at rest: translation, rotation, scale.
    rest: (Vec3, Quat, Vec3),
    /// Rewrite the node's matrix as its translation, rotation and scale.
    from_matrix: bool,
    /// A turn could only be approximated (and the warning was given).
    approximated: bool,
    rotations: Vec<[f32; 4]>,
    translations: Vec<[f32; 3]>,
}

/// How far two transforms may differ and count as one: 1e-5 of the larger entries.
fn tolerance(m: &Mat4) -> f32 {
    1e-5 * (1.0
        + m.abs()
            .to_cols_array()
            .iter()
            .fold(0.0f32, |a, b| a.max(*b)))
}

/// A stream's frames as a new animation of a glTF head read from a file (`.glb`, or
/// `.gltf` with `data:` URIs), written back as one GLB.
///
/// ```no_run
/// use fap_face::avatar::HeadBake;
/// use fap_face::load::gltf::GlbOptions;
/// use fap_format::{FapId, fap::Frame};
///
/// let bytes = std::fs::read("avatar.glb")?;
/// let mut bake = HeadBake::new(&bytes, GlbOptions::default())?;
/// let mut frame = Frame::new(0);
/// frame.set(FapId::OPEN_JAW, 400.0)?;
/// bake.push(0.0, &frame)?;
/// std::fs::write("talking.glb", bake.to_glb()?)?;
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct HeadBake {
    json: Value,
    bin: Option<Vec<u8>>,
    rig: MorphRig,
    fill: bool,
    filled: Frame,
    driven: Vec<Driven>,
    turned: Vec<Turned>,
    times_s: Vec<f32>,
    warnings: Vec<String>,
}

impl std::fmt::Debug for HeadBake {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("HeadBake")
            .field("meshes", &self.driven.len())
            .field("turned", &self.turned.len())
            .field("frames", &self.times_s.len())
            .finish_non_exhaustive()
    }
}

/// A node's own transform at rest, as glam reads the document's.
fn local_of(node: &gltf::Node) -> Mat4 {
    Mat4::from_cols_array_2d(&node.transform().matrix())
}

impl HeadBake {
    /// Reads the head at `path`, at most `opts.limits.max_bytes` bytes.
    ///
    /// # Errors
    /// The file cannot be read ([`crate::Error::Io`]), or it is not a head the rig can
    /// drive ([`crate::Error::Gltf`]), as [`crate::load::gltf::open`] says.
    pub fn open(path: &Path, opts: GlbOptions) -> Result<HeadBake, crate::Error> {
        let bytes = crate::load::gltf::read_file(path, opts.limits.max_bytes)?;
        Ok(HeadBake::new(&bytes, opts)?)
    }

    /// Reads the head in `bytes` (textures are not decoded: the file keeps its own).
    ///
    /// # Errors
    /// It is not a head the rig can drive, as [`crate::load::gltf::from_slice`] says.
    pub fn new(bytes: &[u8], opts: GlbOptions) -> Result<HeadBake, GlbError> {
        let (mut head, doc) =
            crate::load::gltf::from_slice_with_document(bytes, opts.textures(false))?;
        let (json_bytes, bin) = if container::is_glb(bytes) {
            let c = container::split(bytes)?;
            (c.json, c.bin.map(<[u8]>::to_vec))
        } else {
            (bytes, None)
        };
        // The loader parsed this JSON already; it cannot fail here.
        let json: Value = serde_json::from_slice(json_bytes)
            .map_err(|e| GlbError::new(crate::load::gltf::Kind::Json, e.to_string()))?;
        let rig = MorphRig::take(&mut head);
        let mut warnings = head.warnings.clone();
        let driven = driven_meshes(&doc, &head, &rig);
        let turned = turned_nodes(&doc, &head, &mut warnings);
        Ok(HeadBake {
            json,
            bin,
            rig,
            fill: true,
            filled: Frame::new(0),
            driven,
            turned,
            times_s: Vec::new(),
            warnings,
        })
    }

    /// The same bake reading VRM's emotion expressions with `reader` (see
    /// [`MorphRig::with_emotions`]).
    #[must_use]
    pub fn with_emotions(mut self, reader: EmotionReader) -> HeadBake {
        self.rig = self.rig.with_emotions(reader);
        self
    }

    /// Sets whether each frame is given the standard's left/right and inner/outer fill
    /// first, as the renderer does. Default: true.
    #[must_use]
    pub fn with_fill(mut self, fill: bool) -> HeadBake {
        self.fill = fill;
        self
    }

    /// The rig that reads the frames (which shapes drive the head, which it lacks).
    pub fn rig(&self) -> &MorphRig {
        &self.rig
    }

    /// What the loader skipped or approximated, and what the bake cannot turn.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// The number of keyframes.
    pub fn len(&self) -> usize {
        self.times_s.len()
    }

    /// True before the first keyframe.
    pub fn is_empty(&self) -> bool {
        self.times_s.is_empty()
    }

    /// Adds `frame` as the keyframe at `time_s` seconds.
    ///
    /// # Errors
    /// The time is not finite or, as a 32-bit float, not after the last keyframe's
    /// ([`Error::TimeNotIncreasing`]); nothing is added then.
    pub fn push(&mut self, time_s: f64, frame: &Frame) -> Result<(), Error> {
        let t = super::bake::next_keyframe_time(&self.times_s, time_s)?;
        self.filled.clone_from(frame);
        if self.fill {
            fap_format::fap::fill::standard(&mut self.filled);
        }
        self.rig.read(&self.filled);
        for d in &mut self.driven {
            let rig = &self.rig;
            d.weights.extend(
                d.drivers
                    .iter()
                    .map(|list| list.iter().map(|(s, w)| rig.weight(*s) * w).sum::<f32>()),
            );
        }
        let (head, eyes) = self.rig.turns();
        let motion = |m: Motion| match m {
            Motion::Head => head,
            Motion::Eye(k) => head * eyes[k],
        };
        let moves: Vec<Mat4> = self.turned.iter().map(|n| motion(n.motion)).collect();
        for (i, n) in self.turned.iter_mut().enumerate() {
            let above = n.ancestor.map_or(Mat4::IDENTITY, |a| moves[a].inverse());
            let local = n.parent_inverse * above * moves[i] * n.world;
            let (_, mut r, mut t) = local.to_scale_rotation_translation();
            r = r.normalize();
            if !(r.is_finite() && t.is_finite()) {
                // A transform too near to nothing to take apart: the node stays at rest.
                (t, r) = (n.rest.0, n.rest.1);
            }
            // Under a parent scaled unevenly a turn is no rotation of the node's own: the
            // nearest one is written, and said once.
            let written = Mat4::from_scale_rotation_translation(n.rest.2, r, t);
            if !n.approximated && !written.abs_diff_eq(local, tolerance(&local)) {
                n.approximated = true;
                self.warnings.push(format!(
                    "nodes[{}]: its parents scale it unevenly, so its turns are baked as the nearest rotation and the player's pose differs from fap-view's",
                    n.node
                ));
            }
            if let Some(last) = n.rotations.last()
                && Quat::from_array(*last).dot(r) < 0.0
            {
                r = -r;
            }
            n.rotations.push(r.to_array());
            n.translations.push(t.to_array());
        }
        self.times_s.push(t);
        Ok(())
    }

    /// The head's file as one GLB with the keyframes as a new animation named `fap`.
    ///
    /// # Errors
    /// No keyframe was pushed ([`Error::NoFrames`]), or the file would pass 4 GiB.
    pub fn to_glb(&self) -> Result<Vec<u8>, Error> {
        if self.times_s.is_empty() {
            return Err(Error::NoFrames);
        }
        let mut json = self.json.clone();
        let mut data = self.bin.clone().unwrap_or_default();
        let obj = json.as_object_mut().ok_or(Error::NoMeshes)?;
        // The binary chunk is buffer 0; a file without one gets it in front, and every
        // reference to a buffer moves up by one.
        if self.bin.is_none() {
            if let Some(Value::Array(views)) = obj.get_mut("bufferViews") {
                for v in views {
                    shift_buffer(v);
                }
            }
            let buffers = obj
                .entry("buffers")
                .or_insert_with(|| Value::Array(Vec::new()));
            if let Value::Array(list) = buffers {
                list.insert(0, serde_object(&[("byteLength", Value::from(0))]));
            }
        }
        let mut out = Writer {
            views: take_array(obj, "bufferViews"),
            accessors: take_array(obj, "accessors"),
            data: &mut data,
        };
        let frames = self.times_s.len();
        let lo = self.times_s[0];
        let hi = self.times_s[frames - 1];
        let input = out.floats(
            self.times_s.iter().copied(),
            frames,
            "SCALAR",
            Some((lo, hi)),
        );
        let mut samplers = Vec::new();
        let mut channels = Vec::new();
        let mut channel = |node: usize, path: &str, output: usize| {
            samplers.push(serde_object(&[
                ("input", Value::from(input)),
                ("interpolation", Value::from("LINEAR")),
                ("output", Value::from(output)),
            ]));
            channels.push(serde_object(&[
                ("sampler", Value::from(samplers.len() - 1)),
                (
                    "target",
                    serde_object(&[("node", Value::from(node)), ("path", Value::from(path))]),
                ),
            ]));
        };
        for d in &self.driven {
            let output = out.floats(d.weights.iter().copied(), d.weights.len(), "SCALAR", None);
            for &node in &d.nodes {
                channel(node, "weights", output);
            }
        }
        let nodes = obj.get_mut("nodes").and_then(Value::as_array_mut);
        let mut nodes = nodes.map(std::mem::take).unwrap_or_default();
        for n in &self.turned {
            let (t0, r0, s0) = n.rest;
            if n.from_matrix
                && let Some(Value::Object(node)) = nodes.get_mut(n.node)
            {
                node.remove("matrix");
                node.insert("translation".to_owned(), numbers(&t0.to_array()));
                node.insert("rotation".to_owned(), numbers(&r0.to_array()));
                node.insert("scale".to_owned(), numbers(&s0.to_array()));
            }
            let output = out.floats(n.rotations.iter().flatten().copied(), frames, "VEC4", None);
            channel(n.node, "rotation", output);
            let reach = 1e-6 * (1.0 + t0.abs().max_element());
            if n.translations
                .iter()
                .any(|t| (Vec3::from(*t) - t0).abs().max_element() > reach)
            {
                let output = out.floats(
                    n.translations.iter().flatten().copied(),
                    frames,
                    "VEC3",
                    None,
                );
                channel(n.node, "translation", output);
            }
        }
        obj.insert("nodes".to_owned(), Value::Array(nodes));
        let (views, accessors) = (out.views, out.accessors);
        obj.insert("bufferViews".to_owned(), Value::Array(views));
        obj.insert("accessors".to_owned(), Value::Array(accessors));
        if let Some(Value::Object(b)) = obj
            .get_mut("buffers")
            .and_then(Value::as_array_mut)
            .and_then(|l| l.first_mut())
        {
            b.insert("byteLength".to_owned(), Value::from(data.len()));
        }
        let animation = serde_object(&[
            ("name", Value::from("fap")),
            ("samplers", Value::Array(samplers)),
            ("channels", Value::Array(channels)),
        ]);
        match obj.get_mut("animations").and_then(Value::as_array_mut) {
            Some(list) => list.push(animation),
            None => {
                obj.insert("animations".to_owned(), Value::Array(vec![animation]));
            }
        }
        super::glb::container(serde_json::to_vec(&json)?, data)
    }
}

/// The meshes with a target the rig drives, and the nodes (in the scene) that draw them.
fn driven_meshes(doc: &gltf::Document, head: &Head, rig: &MorphRig) -> Vec<Driven> {
    let mut driven: Vec<Driven> = Vec::new();
    for (k, source) in head.sources.iter().enumerate() {
        if let Some(d) = driven.iter_mut().find(|d| d.mesh == source.mesh) {
            if !d.nodes.contains(&source.node) {
                d.nodes.push(source.node);
            }
            continue;
        }
        let drivers: Vec<Vec<(Shape, f32)>> = head.targets[k]
            .iter()
            .map(|t| {
                t.drivers
                    .iter()
                    .copied()
                    .filter(|(s, _)| rig.drives(*s))
                    .collect()
            })
            .collect();
        let count = doc
            .meshes()
            .nth(source.mesh)
            .and_then(|m| m.primitives().next())
            .map_or(0, |p| p.morph_targets().len());
        if drivers.iter().any(|d| !d.is_empty()) && drivers.len() == count {
            driven.push(Driven {
                mesh: source.mesh,
                nodes: vec![source.node],
                drivers,
                weights: Vec::new(),
            });
        }
    }
    driven
}

/// The nodes that take the head's and the eyes' turns.
fn turned_nodes(doc: &gltf::Document, head: &Head, warnings: &mut Vec<String>) -> Vec<Turned> {
    let count = doc.nodes().len();
    let mut parent = vec![None; count];
    for n in doc.nodes() {
        for c in n.children() {
            parent[c.index()].get_or_insert(n.index());
        }
    }
    // World transforms at rest, walked down from the nodes without a parent (each node once,
    // as the loader draws it).
    let mut world = vec![None; count];
    let mut stack: Vec<(usize, Mat4)> = (0..count)
        .filter(|&n| parent[n].is_none())
        .map(|n| (n, Mat4::IDENTITY))
        .collect();
    let nodes: Vec<gltf::Node> = doc.nodes().collect();
    while let Some((n, above)) = stack.pop() {
        if world[n].is_some() {
            continue;
        }
        let w = above * local_of(&nodes[n]);
        world[n] = Some(w);
        for c in nodes[n].children() {
            stack.push((c.index(), w));
        }
    }
    let mut chosen: Vec<(usize, Motion)> = Vec::new();
    for side in 0..2 {
        let before = chosen.len();
        for &n in &head.eye_nodes[side] {
            if nodes[n].skin().is_none() {
                chosen.push((n, Motion::Eye(side)));
            }
        }
        if chosen.len() == before && !head.eyes[side].is_empty() {
            warnings.push(format!(
                "the {} eye's turns are not baked: its only node is a skinned mesh, which players place by its skin",
                ["left", "right"][side]
            ));
        }
    }
    let heads: Vec<usize> = match head.head_node {
        Some(n) => vec![n],
        None => {
            let scene = doc.default_scene().or_else(|| doc.scenes().next());
            match scene {
                Some(s) => s.nodes().map(|n| n.index()).collect(),
                None => (0..count).filter(|&n| parent[n].is_none()).collect(),
            }
        }
    };
    for n in heads {
        if nodes[n].skin().is_none() && !chosen.iter().any(|c| c.0 == n) {
            chosen.push((n, Motion::Head));
        }
    }
    let mut turned: Vec<Turned> = Vec::new();
    for (n, motion) in chosen {
        let Some(w) = world[n] else { continue };
        let local = local_of(&nodes[n]);
        let (s, r, t) = local.to_scale_rotation_translation();
        let from_matrix = matches!(nodes[n].transform(), gltf::scene::Transform::Matrix { .. });
        let again = Mat4::from_scale_rotation_translation(s, r, t);
        if from_matrix && !again.abs_diff_eq(local, tolerance(&local)) {
            warnings.push(format!(
                "nodes[{n}]: its matrix is not a translation, rotation and scale, so it cannot be animated; its turns are not baked"
            ));
            continue;
        }
        let parent_world = parent[n].and_then(|p| world[p]).unwrap_or(Mat4::IDENTITY);
        if !(parent_world.determinant().is_normal() && w.determinant().is_normal()) {
            warnings.push(format!(
                "nodes[{n}]: it or a parent is scaled to nothing, so it cannot be turned; its turns are not baked"
            ));
            continue;
        }
        turned.push(Turned {
            node: n,
            motion,
            ancestor: None,
            parent_inverse: parent_world.inverse(),
            world: w,
            rest: (t, r, s),
            from_matrix,
            approximated: false,
            rotations: Vec::new(),
            translations: Vec::new(),
        });
    }
    let index: Vec<usize> = turned.iter().map(|t| t.node).collect();
    for t in &mut turned {
        let mut up = parent[t.node];
        let mut steps = 0;
        while let Some(p) = up {
            if let Some(i) = index.iter().position(|&n| n == p) {
                t.ancestor = Some(i);
                break;
            }
            steps += 1;
            if steps > count {
                break;
            }
            up = parent[p];
        }
    }
    turned
}

/// Moves a buffer view's buffer (and EXT/KHR meshopt's) up by one.
fn shift_buffer(view: &mut Value) {
    let bump = |v: &mut Value| {
        if let Some(b) = v.as_u64() {
            *v = Value::from(b + 1);
        }
    };
    if let Some(b) = view.get_mut("buffer") {
        bump(b);
    }
    if let Some(ext) = view.get_mut("extensions").and_then(Value::as_object_mut) {
        for (name, e) in ext.iter_mut() {
            if name.ends_with("_meshopt_compression")
                && let Some(b) = e.get_mut("buffer")
            {
                bump(b);
            }
        }
    }
}

fn serde_object(pairs: &[(&str, Value)]) -> Value {
    Value::Object(
        pairs
            .iter()
            .map(|(k, v)| ((*k).to_owned(), v.clone()))
            .collect(),
    )
}

fn take_array(obj: &mut Map<String, Value>, key: &str) -> Vec<Value> {
    match obj.remove(key) {
        Some(Value::Array(list)) => list,
        _ => Vec::new(),
    }
}

/// Exact JSON numbers for 32-bit floats.
fn numbers(v: &[f32]) -> Value {
    Value::Array(v.iter().map(|&x| Value::from(f64::from(x))).collect())
}

/// Appends buffer views and accessors to buffer 0.
struct Writer<'a> {
    views: Vec<Value>,
    accessors: Vec<Value>,
    data: &'a mut Vec<u8>,
}

impl Writer<'_> {
    /// A float accessor of `count` elements of `type_` over the values, in a new view.
    fn floats(
        &mut self,
        values: impl IntoIterator<Item = f32>,
        count: usize,
        type_: &str,
        bounds: Option<(f32, f32)>,
    ) -> usize {
        while !self.data.len().is_multiple_of(4) {
            self.data.push(0);
        }
        let offset = self.data.len();
        self.data
            .extend(values.into_iter().flat_map(f32::to_le_bytes));
        self.views.push(serde_object(&[
            ("buffer", Value::from(0)),
            ("byteOffset", Value::from(offset)),
            ("byteLength", Value::from(self.data.len() - offset)),
        ]));
        let mut accessor = vec![
            ("bufferView", Value::from(self.views.len() - 1)),
            ("componentType", Value::from(5126)),
            ("count", Value::from(count)),
            ("type", Value::from(type_)),
        ];
        if let Some((lo, hi)) = bounds {
            accessor.push(("min", numbers(&[lo])));
            accessor.push(("max", numbers(&[hi])));
        }
        self.accessors.push(serde_object(&accessor));
        self.accessors.len() - 1
    }
}
