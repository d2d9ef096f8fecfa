//! OBJ meshes: one [`Mesh`] per object or group (and per material change within one),
//! triangulated as a fan, with per-corner texture coordinates and the `map_Kd` texture and
//! `Kd` colour of its material (from its MTL library, [`super::mtl`]).
//!
//! The text is read once, by [`super::obj_syntax`], so every error has a line and a
//! column. Each mesh holds the vertices its faces use, in the order they first use them,
//! and the texture coordinates likewise; a corner without a texture coordinate, in a file
//! that has some, takes the previous corner's (the first one's, the file's first). These
//! are the rules of tobj, which read OBJ here before, so meshes keep their vertex numbers.

use std::collections::{HashMap, HashSet};
use std::path::Path;

use super::mtl::{self, Material};
use super::obj_syntax::{self, Corner, Corners, Statement};
use crate::error::Error;
use crate::limits::MeshLimits;
use crate::mesh::Mesh;

/// Reads the meshes of an OBJ file (and its MTL materials, when present).
///
/// # Errors
/// I/O errors, a file over the size limit, and text that is not valid OBJ (with its line
/// and column: binary data, numbers out of range, faces of fewer than 3 corners, indices
/// that point nowhere); a mesh over the vertex, texture-coordinate or triangle limit, at
/// the corner that passes it (faces are triangulated as they are read, so no more is held
/// than the limits allow).
pub fn load(path: &Path, limits: MeshLimits) -> Result<Vec<Mesh>, Error> {
    let bytes = super::read_mesh_text(path, limits)?;
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    from_bytes(&bytes, limits, |mtl| {
        let path = dir.join(mtl);
        // Only a regular file (after links): a FIFO or a device such as `/dev/stdin` would
        // block the load or never end. A material library is bounded as the mesh is.
        let regular = std::fs::metadata(&path).is_ok_and(|m| m.is_file());
        regular
            .then(|| super::read_mesh_text(&path, limits).ok())
            .flatten()
    })
}

/// Whether a material library's name stays in the OBJ's folder: a relative path whose
/// `..` never climbs above it.
fn stays_inside(name: &Path) -> bool {
    use std::path::Component;
    let mut depth = 0usize;
    name.components().all(|c| match c {
        Component::Normal(_) => {
            depth += 1;
            true
        }
        Component::CurDir => true,
        Component::ParentDir => depth.checked_sub(1).map(|d| depth = d).is_some(),
        Component::RootDir | Component::Prefix(_) => false,
    })
}

/// Reads the meshes of OBJ text held in memory; the bytes of each `mtllib` file come from
/// `materials` (given the name the OBJ uses), `None` when it cannot be read. Each library
/// is asked for once, however many lines name it, and only when its name is a relative
/// path that stays in the OBJ's folder (no absolute path, no `..` above it). A missing,
/// refused or broken library only loses textures and colours.
///
/// # Errors
/// As [`load`], without the I/O.
pub fn from_bytes(
    bytes: &[u8],
    limits: MeshLimits,
    materials: impl Fn(&Path) -> Option<Vec<u8>>,
) -> Result<Vec<Mesh>, Error> {
    let mut reader = Reader {
        limits,
        positions: Vec::new(),
        texcoords: Vec::new(),
        materials: Vec::new(),
        material_names: HashMap::new(),
        libraries: HashSet::new(),
        meshes: Vec::new(),
        object: Object {
            name: "unnamed_object".to_owned(),
            material: None,
            has_entries: false,
            built: Built::default(),
        },
    };
    obj_syntax::parse(bytes, |statement| reader.statement(statement, &materials))?;
    // The last object ends with the file, faces or not.
    reader.end_object()?;
    Ok(reader.meshes)
}

/// The object being read: its faces are triangulated as they arrive, so what it holds is
/// what its mesh will, within the limits.
struct Object {
    name: String,
    /// Its material, an index into [`Reader::materials`].
    material: Option<usize>,
    /// Whether it has a face or a polyline (which ends it at the next name or material).
    has_entries: bool,
    built: Built,
}

/// The state of one file's reading.
struct Reader {
    limits: MeshLimits,
    positions: Vec<[f32; 3]>,
    texcoords: Vec<[f32; 2]>,
    /// Every library's materials, in the order read.
    materials: Vec<Material>,
    /// Each material name's last material in [`Reader::materials`].
    material_names: HashMap<String, usize>,
    /// The libraries named so far, read or not.
    libraries: HashSet<String>,
    meshes: Vec<Mesh>,
    object: Object,
}

impl Reader {
    fn statement(
        &mut self,
        statement: Statement<'_>,
        libraries: &impl Fn(&Path) -> Option<Vec<u8>>,
    ) -> Result<(), Error> {
        match statement {
            Statement::Vertex(p) => self.positions.push(p),
            Statement::TexCoord(t) => self.texcoords.push(t),
            Statement::Normal => {}
            Statement::Face(corners) => {
                self.object.has_entries = true;
                self.face(corners)?;
            }
            Statement::Line => self.object.has_entries = true,
            Statement::Object(name) => {
                if self.object.has_entries {
                    self.end_object()?;
                }
                self.object.name = if name.is_empty() {
                    "unnamed_object".to_owned()
                } else {
                    name.to_owned()
                };
            }
            Statement::MaterialLibrary(file) => {
                // Each library once; a later one's material of the same name wins.
                if self.libraries.insert(file.to_owned()) && stays_inside(Path::new(file)) {
                    let library = libraries(Path::new(file)).and_then(|b| mtl::parse(&b));
                    for material in library.into_iter().flatten() {
                        self.material_names
                            .insert(material.name.clone(), self.materials.len());
                        self.materials.push(material);
                    }
                }
            }
            Statement::UseMaterial(name) => {
                // The last material of that name wins; a material change within an
                // object starts a mesh of the same name.
                let material = self.material_names.get(name).copied();
                if material != self.object.material && self.object.has_entries {
                    self.end_object()?;
                }
                self.object.material = material;
            }
        }
        Ok(())
    }

    /// Adds a face to the current object as a fan about its first corner, refusing the
    /// corner at which the mesh would pass a limit.
    fn face(&mut self, corners: Corners<'_>) -> Result<(), Error> {
        let limits = self.limits;
        let object = &mut self.object;
        let built = &mut object.built;
        let (mut first, mut previous) = (None, None);
        for corner in corners {
            let (pos, corner) = corner?;
            let (Some(first), Some(last)) = (first, previous) else {
                // The first two corners make no triangle yet.
                if first.is_none() {
                    first = Some(corner);
                } else {
                    previous = Some(corner);
                }
                continue;
            };
            previous = Some(corner);
            let over = |message: String| Error::Limit { pos, message };
            if built.indices.len() / 3 >= limits.max_triangles {
                return Err(over(format!(
                    "more than {} triangles in `{}` (limit max_triangles)",
                    limits.max_triangles, object.name
                )));
            }
            for c in [first, last, corner] {
                built.corner(c, &self.positions);
            }
            if built.positions.len() > limits.max_vertices {
                return Err(over(format!(
                    "more than {} vertices in `{}` (limit max_vertices)",
                    limits.max_vertices, object.name
                )));
            }
            if built.texcoord_sources.len() > limits.max_vertices {
                return Err(over(format!(
                    "more than {} texture coordinates in `{}` (limit max_vertices)",
                    limits.max_vertices, object.name
                )));
            }
        }
        Ok(())
    }

    /// Makes the current object's faces a mesh; the object's name and material stay.
    fn end_object(&mut self) -> Result<(), Error> {
        let built = std::mem::take(&mut self.object.built);
        self.object.has_entries = false;
        let name = self.object.name.clone();
        let triangles = triples(&built.indices);
        // Texture coordinates when the file has some (by its end, or by the object's).
        let (texcoords, tex_triangles) = if self.texcoords.is_empty() {
            (Vec::new(), Vec::new())
        } else {
            let texcoords = built
                .texcoord_sources
                .iter()
                .map(|&vt| self.texcoords.get(vt).copied().unwrap_or_default())
                .collect();
            (texcoords, triples(&built.texcoord_indices))
        };
        let mut mesh = Mesh::new(
            name.clone(),
            built.positions,
            triangles,
            texcoords,
            tex_triangles,
        )
        .map_err(|e| Error::obj_caused(&format!("`{name}`: "), e))?;
        if let Some(material) = self.object.material.and_then(|i| self.materials.get(i)) {
            mesh.texture.clone_from(&material.diffuse_texture);
            if let Some(d) = material.diffuse {
                mesh.diffuse = d;
            }
        }
        self.meshes.push(mesh);
        Ok(())
    }
}

/// Consecutive triples.
fn triples(indices: &[u32]) -> Vec<[u32; 3]> {
    indices
        .chunks_exact(3)
        .map(|c| [c[0], c[1], c[2]])
        .collect()
}

/// One mesh as its corners arrive: the vertices and texture coordinates it uses, in the
/// order of first use.
#[derive(Default)]
struct Built {
    /// The file's position index to the mesh's.
    position_map: HashMap<usize, u32>,
    positions: Vec<[f32; 3]>,
    indices: Vec<u32>,
    /// The file's texture-coordinate index to the mesh's.
    texcoord_map: HashMap<usize, u32>,
    /// The file's index of each of the mesh's texture coordinates: a corner without one
    /// may name one the file has not reached yet (the file's first), so they are looked
    /// up when the mesh ends.
    texcoord_sources: Vec<usize>,
    texcoord_indices: Vec<u32>,
}

impl Built {
    /// Adds one triangle corner. Its indices were checked when read, and the file's
    /// positions only grow since.
    fn corner(&mut self, c: Corner, positions: &[[f32; 3]]) {
        let index = match self.position_map.get(&c.v) {
            Some(&i) => i,
            None => {
                let next = self.positions.len() as u32;
                self.positions
                    .push(positions.get(c.v).copied().unwrap_or_default());
                self.position_map.insert(c.v, next);
                next
            }
        };
        self.indices.push(index);
        let tex = match (c.vt, self.texcoord_indices.last()) {
            // No texture coordinate: the previous corner's, or the file's first.
            (None, Some(&last)) => last,
            (vt, _) => {
                let vt = vt.unwrap_or(0);
                match self.texcoord_map.get(&vt) {
                    Some(&i) => i,
                    None => {
                        let next = self.texcoord_sources.len() as u32;
                        self.texcoord_sources.push(vt);
                        self.texcoord_map.insert(vt, next);
                        next
                    }
                }
            }
        };
        self.texcoord_indices.push(tex);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(text: &str, mtl: &'static str) -> Vec<Mesh> {
        from_bytes(text.as_bytes(), MeshLimits::default(), |_| {
            Some(mtl.as_bytes().to_vec())
        })
        .expect(text)
    }

    #[test]
    fn objects_groups_and_materials_make_meshes() {
        let meshes = read(
            "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 1\n\
             o first\nusemtl red\nf 1/1 2/2 3/2 4/1\nusemtl blue\nf 4 3 1\n\
             g second\nf -1 -2 -3\n",
            "newmtl red\nKd 1 0 0\nmap_Kd red.png\nnewmtl blue\nKd 0 0 1\n",
        );
        let names: Vec<_> = meshes.iter().map(Mesh::name).collect();
        assert_eq!(names, ["first", "first", "second"]);
        // The quad as a fan; vertices in the order the corners first use them.
        assert_eq!(meshes[0].triangles(), [[0, 1, 2], [0, 2, 3]]);
        assert_eq!(
            meshes[0].positions(),
            [
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [1.0, 1.0, 0.0],
                [0.0, 1.0, 0.0]
            ]
        );
        assert_eq!(meshes[0].tex_triangles(), [[0, 1, 1], [0, 1, 0]]);
        assert_eq!(meshes[0].texture.as_deref(), Some("red.png"));
        assert_eq!(meshes[0].diffuse, [1.0, 0.0, 0.0]);
        // A material change in an object: a mesh of the same name, its own vertices; the
        // corners without texture coordinates take the previous one's (the file's first).
        assert_eq!(
            meshes[1].positions(),
            [[0.0, 1.0, 0.0], [1.0, 1.0, 0.0], [0.0, 0.0, 0.0]]
        );
        assert_eq!(meshes[1].tex_triangles(), [[0, 0, 0]]);
        assert_eq!(meshes[1].texture, None);
        assert_eq!(meshes[1].diffuse, [0.0, 0.0, 1.0]);
        // The material goes on into the next group.
        assert_eq!(meshes[2].diffuse, [0.0, 0.0, 1.0]);
        assert_eq!(meshes[2].triangles(), [[0, 1, 2]]);
    }

    #[test]
    fn a_file_without_objects_is_one_unnamed_mesh_and_a_broken_library_only_loses_materials() {
        let meshes = read(
            "mtllib m.mtl\nusemtl red\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
            "newmtl red\nKd 1 0\n",
        );
        assert_eq!(meshes.len(), 1);
        assert_eq!(meshes[0].name(), "unnamed_object");
        assert_eq!(meshes[0].texture, None);
        assert_eq!(meshes[0].tex_triangles(), [] as [[u32; 3]; 0]);
        // An object's faces end it; an object without faces merges into the next name.
        let meshes = read("v 0 0 0\nv 1 0 0\nv 0 1 0\no a\no b\nf 1 2 3\no\n", "");
        let names: Vec<_> = meshes.iter().map(Mesh::name).collect();
        assert_eq!(names, ["b", "unnamed_object"]);
        assert_eq!(meshes[1].vertex_count(), 0);
    }

    #[test]
    fn a_mesh_over_the_vertex_limit_is_refused() {
        let limits = MeshLimits {
            max_vertices: 2,
            ..MeshLimits::default()
        };
        let e = from_bytes(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", limits, |_| None)
            .expect_err("three vertices");
        assert!(
            e.to_string()
                .contains("more than 2 vertices in `unnamed_object`"),
            "{e}"
        );
        // At the corner that passes the limit.
        assert_eq!(e.pos().map(|p| (p.line, p.column)), Some((4, 7)));
    }

    #[test]
    fn each_library_is_read_once_and_only_from_the_obj_folder() {
        let asked = std::cell::RefCell::new(Vec::new());
        let text = "mtllib m.mtl\nmtllib m.mtl\nmtllib /dev/stdin\nmtllib ../up.mtl\n\
                    mtllib a/../b/../../up.mtl\nmtllib ./a/../n.mtl\nmtllib m.mtl\n\
                    v 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n";
        let meshes = from_bytes(text.as_bytes(), MeshLimits::default(), |name| {
            asked.borrow_mut().push(name.to_owned());
            Some(b"newmtl red\nKd 1 0 0\nnewmtl red\nKd 0 1 0\n".to_vec())
        })
        .expect("valid");
        assert_eq!(
            *asked.borrow(),
            [Path::new("m.mtl"), Path::new("./a/../n.mtl")]
        );
        // The last material of the name, from the last library that has it.
        assert_eq!(meshes[0].diffuse, [0.0, 1.0, 0.0]);
        assert!(stays_inside(Path::new("lib/skin.mtl")));
        assert!(!stays_inside(Path::new("/etc/passwd")));
        assert!(!stays_inside(Path::new("..")));
    }

    #[cfg(unix)]
    #[test]
    fn a_library_that_is_not_a_regular_file_is_not_read() {
        let dir = tempfile::tempdir().expect("temp");
        let obj = dir.path().join("f.obj");
        std::fs::write(
            &obj,
            "mtllib pipe.mtl\nmtllib dev.mtl\nmtllib good.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n",
        )
        .expect("write");
        // A FIFO nobody writes to: opening it would wait for ever.
        let made = std::process::Command::new("mkfifo")
            .arg(dir.path().join("pipe.mtl"))
            .status()
            .expect("mkfifo");
        assert!(made.success());
        std::os::unix::fs::symlink("/dev/stdin", dir.path().join("dev.mtl")).expect("link");
        std::fs::write(dir.path().join("good.mtl"), "newmtl red\nKd 1 0 0\n").expect("write");
        // Were it opened, the load would never return: wait for it, but not for ever.
        let (send, receive) = std::sync::mpsc::channel();
        std::thread::spawn(move || send.send(load(&obj, MeshLimits::default())));
        let meshes = receive
            .recv_timeout(std::time::Duration::from_secs(60))
            .expect("the load returns")
            .expect("valid");
        assert_eq!(meshes[0].diffuse, [1.0, 0.0, 0.0]);
    }

    fn refused(text: &str, limits: MeshLimits) -> ((u32, u32), String) {
        let e = from_bytes(text.as_bytes(), limits, |_| None).expect_err(text);
        let pos = e.pos().map(|p| (p.line, p.column)).expect("a position");
        (pos, e.to_string())
    }

    #[test]
    fn texture_coordinates_and_triangles_are_limited_as_they_arrive() {
        let quad = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";
        let limits = MeshLimits {
            max_vertices: 4,
            ..MeshLimits::default()
        };
        let texcoords = "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5 0.5\n";
        let text = format!("{quad}{texcoords}o a\nf 1/1 2/2 3/3\nf 1/4 3/3 4/5\n");
        let (at, m) = refused(&text, limits);
        assert_eq!(at, (12, 11));
        assert!(
            m.contains("more than 4 texture coordinates in `a` (limit max_vertices)"),
            "{m}"
        );
        // Another object is another mesh, with limits of its own.
        let text = format!("{quad}{texcoords}o a\nf 1/1 2/2 3/3\no b\nf 1/4 3/3 4/5\n");
        assert_eq!(
            from_bytes(text.as_bytes(), limits, |_| None)
                .expect("valid")
                .len(),
            2
        );
        let mut limits = MeshLimits {
            max_triangles: 2,
            ..MeshLimits::default()
        };
        let (at, m) = refused(&format!("{quad}f 1 2 3\nf 1 2 3 4 1\n"), limits);
        assert_eq!(at, (6, 9));
        assert!(
            m.contains("more than 2 triangles in `unnamed_object` (limit max_triangles)"),
            "{m}"
        );
        // A face of a million corners is refused at the corner that passes the limit,
        // having held no more than the limit allows.
        limits.max_triangles = 1000;
        let mut text = format!("{quad}f");
        for _ in 0..1_000_000 {
            text.push_str(" 1");
        }
        let (at, _) = refused(&text, limits);
        // Corner 1,003 would make triangle 1,001.
        assert_eq!(at, (5, 1 + 2 * 1003));
    }

    #[test]
    fn a_face_before_the_first_texture_coordinate_takes_it() {
        // As when the faces were kept until their object ended: the corners without
        // texture coordinates take the file's first, read after them.
        let meshes = read(
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nvt 0.5 0.25\nf 3/1 2/1 1/1\n",
            "",
        );
        assert_eq!(meshes.len(), 1);
        assert_eq!(meshes[0].texcoords(), [[0.5, 0.25]]);
        assert_eq!(meshes[0].tex_triangles(), [[0, 0, 0], [0, 0, 0]]);
        let meshes = read("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "");
        assert_eq!(meshes[0].texcoords(), [] as [[f32; 2]; 0]);
    }
}
