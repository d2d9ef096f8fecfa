//! A face: an `.fdp` with its Rest meshes (and textures) loaded, and every feature point
//! bound to a vertex of a named mesh and its zone of influence.

use std::path::{Path, PathBuf};

use fap_format::fdp::{self, Document, InfluenceType, MeshInfo};
use fap_format::{Diagnostic, FapId, Fapu, FeaturePointId, Pos, Severity};

use crate::error::Error;
use crate::limits::MeshLimits;
use crate::mesh::Mesh;
use crate::texture::{self, Texture};

/// How to load a face.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub struct LoadOptions {
    /// Mesh and texture limits. Default: [`MeshLimits::default`].
    pub limits: MeshLimits,
    /// Decode the textures the meshes name. Default: true.
    pub textures: bool,
    /// Where the mesh files are; `None` means the `.fdp`'s own folder (where Xface looks).
    /// Default: `None`.
    pub mesh_dir: Option<PathBuf>,
}

impl Default for LoadOptions {
    fn default() -> Self {
        LoadOptions {
            limits: MeshLimits::default(),
            textures: true,
            mesh_dir: None,
        }
    }
}

impl LoadOptions {
    /// Sets whether textures are decoded.
    pub fn textures(mut self, on: bool) -> LoadOptions {
        self.textures = on;
        self
    }

    /// Sets the folder the mesh files are read from.
    pub fn mesh_dir(mut self, dir: Option<PathBuf>) -> LoadOptions {
        self.mesh_dir = dir;
        self
    }
}

/// Where the face's FAPU came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FapuSource {
    /// The `<fapu>` element.
    File,
    /// Measured on the bound feature points (the file gave none, or not all five).
    Derived,
    /// Neither: FAPs scaled by a missing unit move nothing.
    Missing,
}

/// One influence of a bound feature point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoundInfluence {
    /// The driving FAP.
    pub fap: FapId,
    /// The falloff function.
    pub kind: InfluenceType,
    /// The weight.
    pub weight: f32,
}

/// A feature point of the `.fdp` bound to a mesh: its control vertex and zone exist.
#[derive(Clone, Debug, PartialEq)]
pub struct BoundPoint {
    /// The `<fdp>` item it comes from (index in [`fdp::Fdp::items`]).
    pub item: usize,
    /// The name as written.
    pub name: String,
    /// The MPEG-4 feature point, if the name is one.
    pub feature_point: Option<FeaturePointId>,
    /// The mesh (index in [`Face::meshes`]).
    pub mesh: usize,
    /// The control vertex: where the feature point is. It is the vertex the file names,
    /// except for a point the file puts on another point's vertex while leaving that vertex
    /// out of its own zone (see [`BoundPoint::file_vertex`]).
    pub vertex: u32,
    /// The control vertex as the file names it. It differs from [`BoundPoint::vertex`] only
    /// where the point's zone leaves this vertex out and the vertex is another point's
    /// control vertex, inside that point's zone: two feature points on one vertex whose
    /// surroundings the author split between them (Song's inner and outer lip corners, 2.4
    /// and 8.3, 2.5 and 8.4). Such a point is read at the vertex of its own zone nearest to
    /// this one (when that is within a tenth of the zone's reach), so that each point moves
    /// its own side and the shared vertex is not moved by both. Xface's raw weights
    /// ([`crate::deform::DeformMode::Xface`]) are measured from this vertex, as Xface does.
    pub file_vertex: u32,
    /// The zone of influence: sorted, distinct, all inside the mesh.
    pub zone: Vec<u32>,
    /// The influences that are usable (known type, low-level FAP, finite weight).
    pub influences: Vec<BoundInfluence>,
}

/// Xface's default eye pivots (left, right) when the `.fdp` binds none.
pub const DEFAULT_EYE_PIVOTS: [[f32; 3]; 2] = [[-33.8, -33.2, -28.8], [33.8, -33.2, -28.8]];

/// A loaded face.
#[derive(Clone, Debug)]
pub struct Face {
    /// The face definition.
    pub document: Document,
    /// The Rest meshes, in the order of their files and of the meshes within them.
    pub meshes: Vec<Mesh>,
    /// The decoded texture of each mesh, when it names one that could be read.
    pub textures: Vec<Option<Texture>>,
    /// The feature points that could be bound.
    pub points: Vec<BoundPoint>,
    /// The FAPU.
    pub fapu: Fapu,
    /// Where they came from.
    pub fapu_source: FapuSource,
    /// `(mesh, item)` bindings of the Rest entity (`Hair`, `LeftEye`, ...).
    pub bindings: Vec<(usize, String)>,
    /// Eye pivots (left, right), from the bindings or Xface's defaults.
    pub eye_pivots: [[f32; 3]; 2],
    /// Everything noticed while loading: validation of the `.fdp` against the meshes,
    /// skipped geometry, missing textures. Errors here mean parts were not bound.
    pub diagnostics: Vec<Diagnostic>,
}

/// The Rest entity: the face to load.
fn rest_entity(fdp: &fdp::Fdp) -> Result<&fdp::Entity, Error> {
    fdp.rest().ok_or_else(|| Error::Invalid {
        pos: fdp.source_pos,
        message: "the face definition has no <entity alias=\"Rest\">: there is no face to load"
            .to_owned(),
    })
}

impl Face {
    /// Loads the face defined by the `.fdp` at `path`: parses it, loads the meshes of its
    /// Rest entity from the same folder (plus each mesh's `path`), decodes their textures,
    /// checks the definition against the meshes, and binds the feature points.
    ///
    /// # Errors
    /// The `.fdp` cannot be read or parsed, it has no Rest entity, or a mesh file cannot be
    /// read. Invalid references (an index past a mesh's end, an unknown `affects`) are not
    /// errors here: they are reported in [`Face::diagnostics`] and left unbound.
    pub fn load(path: impl AsRef<Path>, opts: LoadOptions) -> Result<Face, Error> {
        let path = path.as_ref();
        let document = Document::open(path)?;
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Face::from_document(document, &dir, opts)
    }

    /// Loads the face an already parsed `.fdp` defines, reading its meshes from
    /// `opts.mesh_dir`, or from `fdp_dir` (the `.fdp`'s folder) when that is `None`.
    ///
    /// # Errors
    /// As [`Face::load`], without the parsing.
    pub fn from_document(
        document: Document,
        fdp_dir: &Path,
        opts: LoadOptions,
    ) -> Result<Face, Error> {
        let dir = opts
            .mesh_dir
            .clone()
            .unwrap_or_else(|| fdp_dir.to_path_buf());
        let fdp = document.fdp();
        let rest = rest_entity(fdp)?;
        let mut meshes = Vec::new();
        let mut mesh_dirs: Vec<PathBuf> = Vec::new();
        let mut diagnostics = Vec::new();
        for m in &rest.meshes {
            let file = dir.join(m.path()).join(m.file());
            let loaded = crate::load::load(&file, opts.limits).map_err(|e| Error::Mesh {
                file: m.file().to_owned(),
                source: Box::new(e),
            })?;
            diagnostics.extend(loaded.warnings.into_iter().map(|mut d| {
                d.message = format!("{}: {}", m.file(), d.message);
                d.pos = m.attrs.pos;
                d
            }));
            for mesh in loaded.meshes {
                mesh_dirs.push(file.parent().map(Path::to_path_buf).unwrap_or_default());
                meshes.push(mesh);
            }
        }
        // A texture that several meshes name is decoded once and shared.
        let mut decoded: std::collections::HashMap<PathBuf, Result<Texture, String>> =
            std::collections::HashMap::new();
        let textures = meshes
            .iter()
            .zip(&mesh_dirs)
            .map(|(mesh, mdir)| {
                let name = mesh.texture.as_ref()?;
                if !opts.textures {
                    return None;
                }
                let path = mdir.join(name);
                let loaded = decoded
                    .entry(path)
                    .or_insert_with_key(|path| {
                        texture::load(path, opts.limits).map_err(|e| e.to_string())
                    })
                    .clone();
                match loaded {
                    Ok(t) => Some(t),
                    Err(e) => {
                        diagnostics.push(Diagnostic {
                            severity: Severity::Warning,
                            pos: Pos::default(),
                            code: "texture",
                            message: format!("texture {name} of `{}`: {e}", mesh.name()),
                        });
                        None
                    }
                }
            })
            .collect();
        Face::from_parts(document, meshes, textures, diagnostics)
    }

    /// Builds a face from a parsed `.fdp` and meshes already in memory (in the order of
    /// the Rest entity's meshes), with their textures: checks the definition against the
    /// meshes and binds the feature points. `diagnostics` are kept in front of those found
    /// here.
    ///
    /// # Errors
    /// The `.fdp` has no Rest entity.
    pub fn from_parts(
        document: Document,
        meshes: Vec<Mesh>,
        textures: Vec<Option<Texture>>,
        mut diagnostics: Vec<Diagnostic>,
    ) -> Result<Face, Error> {
        let fdp = document.fdp();
        let rest = rest_entity(fdp)?;
        let mut textures = textures;
        textures.resize_with(meshes.len(), || None);
        let infos: Vec<MeshInfo> = meshes
            .iter()
            .map(|m| MeshInfo {
                name: m.name().to_owned(),
                vertices: m.vertex_count(),
            })
            .collect();
        diagnostics.extend(fdp::validate_with_meshes(&document, &infos));
        let points = bind(fdp, &meshes);

        let bindings = rest
            .binds
            .iter()
            .filter_map(|b| {
                meshes
                    .iter()
                    .position(|m| m.name() == b.submesh())
                    .map(|i| (i, b.item().to_owned()))
            })
            .collect();
        let mut eye_pivots = DEFAULT_EYE_PIVOTS;
        // The first bind of a submesh wins, as in Xface.
        for (k, item) in ["LeftEye", "RightEye"].iter().enumerate() {
            if let Some(p) = rest
                .binds
                .iter()
                .find(|b| b.item() == *item)
                .and_then(|b| b.pivot())
            {
                eye_pivots[k] = p;
            }
        }

        let (fapu, fapu_source) = if fdp.has_fapu() {
            (fdp.fapu(), FapuSource::File)
        } else {
            match Fapu::from_feature_points(|id| point_position(&points, &meshes, id)) {
                Ok(f) => (f, FapuSource::Derived),
                Err(e) => {
                    diagnostics.push(Diagnostic {
                        severity: Severity::Warning,
                        pos: fdp.head.pos,
                        code: "no-fapu",
                        message: format!("the file gives no FAPU and they cannot be derived: {e}"),
                    });
                    (fdp.fapu(), FapuSource::Missing)
                }
            }
        };
        diagnostics.sort_by_key(|d| (d.pos.line, d.pos.column));
        Ok(Face {
            document,
            meshes,
            textures,
            points,
            fapu,
            fapu_source,
            bindings,
            eye_pivots,
            diagnostics,
        })
    }

    /// The mesh called `name`.
    pub fn mesh(&self, name: &str) -> Option<(usize, &Mesh)> {
        self.meshes
            .iter()
            .enumerate()
            .find(|(_, m)| m.name() == name)
    }

    /// The axis-aligned bounds `(min, max)` of all the face's meshes at rest, or `None`
    /// when they have no vertices.
    pub fn bounds(&self) -> Option<([f32; 3], [f32; 3])> {
        self.meshes
            .iter()
            .filter_map(Mesh::bounds)
            .reduce(|(a, b), (c, d)| {
                (
                    [a[0].min(c[0]), a[1].min(c[1]), a[2].min(c[2])],
                    [b[0].max(d[0]), b[1].max(d[1]), b[2].max(d[2])],
                )
            })
    }

    /// True if loading found errors (parts of the definition are not bound).
    pub fn has_errors(&self) -> bool {
        self.diagnostics
            .iter()
            .any(|d| d.severity == Severity::Error)
    }

    /// The rest position of a feature point's control vertex (the first item with that
    /// point, in file order).
    pub fn feature_point_position(&self, id: FeaturePointId) -> Option<[f32; 3]> {
        point_position(&self.points, &self.meshes, id)
    }
}

fn point_position(points: &[BoundPoint], meshes: &[Mesh], id: FeaturePointId) -> Option<[f32; 3]> {
    let p = points.iter().find(|p| p.feature_point == Some(id))?;
    meshes
        .get(p.mesh)?
        .positions()
        .get(p.vertex as usize)
        .copied()
}

/// Binds every item whose mesh and control vertex exist; zone indices past the mesh's end
/// and unusable influences are left out (validation reports them).
fn bind(fdp: &fdp::Fdp, meshes: &[Mesh]) -> Vec<BoundPoint> {
    let mut out = Vec::new();
    for (k, item) in fdp.items.iter().enumerate() {
        let Some(mesh) = meshes.iter().position(|m| m.name() == item.affects()) else {
            continue;
        };
        let count = meshes[mesh].vertex_count();
        let Some(vertex) = item.index().filter(|&i| (i as usize) < count) else {
            continue;
        };
        let zone: Vec<u32> = item
            .zone()
            .into_iter()
            .filter(|&i| (i as usize) < count)
            .collect();
        let influences = item
            .influences
            .iter()
            .filter_map(|inf| {
                let fap = inf.fap().filter(|f| !f.is_high_level())?;
                let weight = inf.weight().filter(|w| w.is_finite())?;
                Some(BoundInfluence {
                    fap,
                    kind: inf.kind()?,
                    weight,
                })
            })
            .collect();
        out.push(BoundPoint {
            item: k,
            name: item.name().unwrap_or("").to_owned(),
            feature_point: item.feature_point(),
            mesh,
            vertex,
            file_vertex: vertex,
            zone,
            influences,
        });
    }
    read_shared_vertices(&mut out, meshes);
    out
}

/// Reads a point that the file puts on another point's control vertex, inside that point's
/// zone but outside its own, at the vertex of its own zone nearest to it (see
/// [`BoundPoint::file_vertex`]), when that vertex is within a tenth of the zone's reach (the
/// largest distance from the named vertex to a vertex of the zone).
fn read_shared_vertices(points: &mut [BoundPoint], meshes: &[Mesh]) {
    // The points whose own zone holds their control vertex, by (mesh, vertex): one pass,
    // so that a file with many points is not compared point by point with every other.
    let mut holders: std::collections::HashMap<(usize, u32), Vec<&str>> =
        std::collections::HashMap::new();
    for q in points.iter() {
        if q.zone.binary_search(&q.vertex).is_ok() {
            holders.entry((q.mesh, q.vertex)).or_default().push(&q.name);
        }
    }
    let moved: Vec<(usize, u32)> = points
        .iter()
        .enumerate()
        .filter_map(|(k, p)| {
            let c = p.vertex;
            if p.zone.is_empty() || p.zone.binary_search(&c).is_ok() {
                return None;
            }
            let shared = holders
                .get(&(p.mesh, c))
                .is_some_and(|names| names.iter().any(|n| *n != p.name));
            if !shared {
                return None;
            }
            let positions = meshes.get(p.mesh)?.positions();
            let at = |v: u32| positions.get(v as usize).copied().map(glam::Vec3::from);
            let centre = at(c)?;
            let (reach, nearest) = p
                .zone
                .iter()
                .filter_map(|&v| Some((v, at(v)?.distance(centre))))
                .fold((0.0f32, None::<(u32, f32)>), |(reach, best), (v, d)| {
                    let best = match best {
                        Some(b) if b.1 <= d => Some(b),
                        _ => Some((v, d)),
                    };
                    (reach.max(d), best)
                });
            let (v, d) = nearest?;
            (d <= 0.1 * reach).then_some((k, v))
        })
        .collect();
    for (k, v) in moved {
        points[k].vertex = v;
    }
}
