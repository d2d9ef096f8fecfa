//! [`Scene`]: a face with its deformer and the rasteriser's buffers, turning FAP frames
//! into images seen by a [`Camera`].

use fap_format::fap::Frame;
use fap_format::fap::fill;
use glam::Vec3;
use tiny_skia::Pixmap;

use super::raster::{Projection, Renderer, SizeError, Stats, View};
use crate::deform::{DeformOptions, Deformer};
use crate::face::Face;
use crate::mesh::{Mesh, vertex_normals_into};

/// Where a frame is seen from, at what size, on what background.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// The direction the face is seen from.
    pub view: View,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Room left around the face's bounding cube, a fraction of the image's smaller side.
    pub margin: f32,
    /// The opaque background colour.
    pub background: [u8; 3],
}

impl Camera {
    /// A front view of `width × height` pixels, with a 3 % margin, on dark grey.
    pub fn new(width: u32, height: u32) -> Camera {
        Camera {
            view: View::FRONT,
            width,
            height,
            margin: 0.03,
            background: [40, 44, 52],
        }
    }

    /// The same camera seen from `view`.
    #[must_use]
    pub fn with_view(self, view: View) -> Camera {
        Camera { view, ..self }
    }

    /// The same camera on `background`.
    #[must_use]
    pub fn with_background(self, background: [u8; 3]) -> Camera {
        Camera { background, ..self }
    }
}

/// Why a scene could not be made.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("the face has no vertices to draw")]
pub struct EmptyFace;

/// What moves the face's vertices.
#[derive(Clone, Debug)]
enum Driver {
    /// The `.fdp`'s feature points and zones.
    Fdp(Box<Deformer>),
    /// A glTF head's morph targets.
    #[cfg(feature = "gltf")]
    Morphs(Box<crate::load::gltf::MorphRig>),
}

/// A face ready to show FAP frames.
///
/// Each frame is filled by the standard's left/right and inner/outer rules (unless
/// [`Scene::with_fill`] turns that off), deformed mesh by mesh, given new normals and drawn.
/// The image and depth buffers and the deformed positions are kept and reused, so
/// rendering an animation allocates nothing per frame once the size is set. A vertex whose
/// deformed position comes out not finite (absurd FAP values) is drawn at rest and counted
/// in [`Scene::bad_vertices`].
///
/// Every view is framed by one cube around the face, so that turning the camera keeps the
/// scale.
///
/// ```
/// use fap_face::render::{Camera, Scene};
/// use fap_format::{FapId, fap::Frame};
///
/// let face = fap_face::builtin::face()?;
/// let mut scene = Scene::new(face, Default::default())?;
/// let mut frame = Frame::new(0);
/// frame.set(FapId::OPEN_JAW, 400.0)?;
/// let image = scene.render(&frame, &Camera::new(128, 128))?;
/// assert_eq!((image.width(), image.height()), (128, 128));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct Scene {
    face: Face,
    driver: Driver,
    cube: ([f32; 3], [f32; 3]),
    fill: bool,
    /// The last frame after filling.
    filled: Frame,
    /// The last frame's deformed positions, one list per mesh.
    posed: Vec<Vec<[f32; 3]>>,
    normals: Vec<[f32; 3]>,
    raster: Option<Renderer>,
    /// Vertices drawn at rest because their deformed position was not finite, summed over
    /// every frame posed so far.
    pub bad_vertices: usize,
}

impl Scene {
    /// A scene for `face`, deformed as `opts` says, with the standard's fill on.
    ///
    /// # Errors
    /// The face has no vertices.
    pub fn new(face: Face, opts: DeformOptions) -> Result<Scene, EmptyFace> {
        let deformer = Deformer::new(&face, opts);
        Scene::with_driver(face, Driver::Fdp(Box::new(deformer)))
    }

    /// A scene for a glTF head ([`crate::load::gltf::Head::into_face`]), its morph targets
    /// driven by `rig`, with the standard's fill on.
    ///
    /// # Errors
    /// The face has no vertices.
    #[cfg(feature = "gltf")]
    pub fn with_rig(face: Face, rig: crate::load::gltf::MorphRig) -> Result<Scene, EmptyFace> {
        Scene::with_driver(face, Driver::Morphs(Box::new(rig)))
    }

    fn with_driver(face: Face, driver: Driver) -> Result<Scene, EmptyFace> {
        let (lo, hi) = face.bounds().ok_or(EmptyFace)?;
        let (lo, hi) = (Vec3::from(lo), Vec3::from(hi));
        let c = lo.midpoint(hi);
        let r = Vec3::splat((hi - lo).max_element() / 2.0);
        let posed = vec![Vec::new(); face.meshes.len()];
        Ok(Scene {
            face,
            driver,
            cube: ((c - r).to_array(), (c + r).to_array()),
            fill: true,
            filled: Frame::new(0),
            posed,
            normals: Vec::new(),
            raster: None,
            bad_vertices: 0,
        })
    }

    /// The same scene with the standard's fill rules applied to each frame (`true`, the
    /// default) or not: a FAP the frame leaves out then stays at rest.
    #[must_use]
    pub fn with_fill(self, fill: bool) -> Scene {
        Scene { fill, ..self }
    }

    /// Another scene of the same face, deformation and fill, with buffers of its own and
    /// no bad vertices counted: one for each thread that renders frames.
    pub fn worker(&self) -> Scene {
        Scene {
            face: self.face.clone(),
            driver: self.driver.clone(),
            cube: self.cube,
            fill: self.fill,
            filled: Frame::new(0),
            posed: vec![Vec::new(); self.face.meshes.len()],
            normals: Vec::new(),
            raster: None,
            bad_vertices: 0,
        }
    }

    /// The face.
    pub fn face(&self) -> &Face {
        &self.face
    }

    /// The cube, centred on the face, that every view is fitted to.
    pub fn cube(&self) -> ([f32; 3], [f32; 3]) {
        self.cube
    }

    /// How model coordinates map to the pixels of `camera`'s images.
    pub fn projection(&self, camera: &Camera) -> Projection {
        Projection::fit(
            self.cube,
            camera.view,
            camera.width,
            camera.height,
            camera.margin,
        )
    }

    /// Deforms every mesh for `frame` and returns the positions, one list per mesh (in
    /// the order of [`Face::meshes`]).
    pub fn pose(&mut self, frame: &Frame) -> &[Vec<[f32; 3]>] {
        let frame = if self.fill {
            self.filled.clone_from(frame);
            fill::standard(&mut self.filled);
            &self.filled
        } else {
            frame
        };
        #[cfg(feature = "gltf")]
        if let Driver::Morphs(rig) = &mut self.driver {
            rig.read(frame);
        }
        for (k, (mesh, out)) in self.face.meshes.iter().zip(&mut self.posed).enumerate() {
            let rest = mesh.positions();
            match &self.driver {
                Driver::Fdp(d) => d.apply(frame, k, rest, out),
                #[cfg(feature = "gltf")]
                Driver::Morphs(rig) => rig.apply(k, rest, out),
            }
            for (p, rest) in out.iter_mut().zip(rest) {
                if !p.iter().all(|v| v.is_finite()) {
                    *p = *rest;
                    self.bad_vertices += 1;
                }
            }
        }
        &self.posed
    }

    /// The positions of the last frame posed or rendered, one list per mesh (empty lists
    /// before the first).
    pub fn positions(&self) -> &[Vec<[f32; 3]>] {
        &self.posed
    }

    /// The face's meshes deformed by `frame`, for export.
    pub fn posed_meshes(&mut self, frame: &Frame) -> Vec<Mesh> {
        self.pose(frame);
        self.face
            .meshes
            .iter()
            .zip(&self.posed)
            .map(|(m, p)| m.with_positions(p.clone()).unwrap_or_else(|| m.clone()))
            .collect()
    }

    /// Renders `frame` as `camera` sees it. The image stays the scene's until the next
    /// call; [`Scene::positions`] then holds the frame's deformed positions and
    /// [`Scene::projection`] maps them to its pixels, for overlays.
    ///
    /// # Errors
    /// The camera's size is zero or too large to allocate.
    pub fn render(&mut self, frame: &Frame, camera: &Camera) -> Result<&Pixmap, SizeError> {
        let (w, h) = (camera.width, camera.height);
        let mut raster = match self.raster.take() {
            Some(r) if r.pixmap().width() == w && r.pixmap().height() == h => r,
            _ => Renderer::new(w, h)?,
        };
        raster.clear(camera.background);
        let proj = self.projection(camera);
        self.pose(frame);
        for ((mesh, posed), texture) in self
            .face
            .meshes
            .iter()
            .zip(&self.posed)
            .zip(&self.face.textures)
        {
            vertex_normals_into(posed, mesh.triangles(), &mut self.normals);
            raster.draw(mesh, posed, &self.normals, texture.as_ref(), &proj);
        }
        Ok(self.raster.insert(raster).pixmap())
    }

    /// What the last [`Scene::render`] drew and skipped.
    pub fn stats(&self) -> Stats {
        self.raster.as_ref().map(|r| r.stats).unwrap_or_default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fap_format::FapId;

    fn fap(n: u8) -> FapId {
        FapId::new(n).expect("a FAP number")
    }

    #[test]
    fn renders_and_reuses_its_image() {
        let face = crate::builtin::face().expect("the built-in face");
        let mut scene = Scene::new(face, DeformOptions::default()).expect("vertices");
        let camera = Camera::new(96, 80);
        let rest = scene.render(&Frame::new(0), &camera).expect("size").clone();
        assert_eq!((rest.width(), rest.height()), (96, 80));
        assert!(scene.stats().drawn > 100);
        let mut open = Frame::new(1);
        open.set(fap(3), 800.0).expect("a low-level FAP");
        let opened = scene.render(&open, &camera).expect("size").clone();
        assert_ne!(rest.data(), opened.data(), "the open jaw shows");
        // Back to rest: the same picture as the first time (buffers cleared properly).
        let again = scene.render(&Frame::new(2), &camera).expect("size");
        assert_eq!(rest.data(), again.data());
        assert_eq!(scene.bad_vertices, 0);
    }

    #[test]
    fn fill_mirrors_a_one_sided_frame_unless_turned_off() {
        let face = crate::builtin::face().expect("the built-in face");
        let mut frame = Frame::new(0);
        // raise_l_cornerlip only: the fill copies it to the right corner (and outer lip).
        frame.set(fap(12), 300.0).expect("a low-level FAP");
        let mut filled = Scene::new(face.clone(), DeformOptions::default()).expect("vertices");
        let mut unfilled = Scene::new(face, DeformOptions::default())
            .expect("vertices")
            .with_fill(false);
        let a = filled.pose(&frame).to_vec();
        let b = unfilled.pose(&frame).to_vec();
        let moved = |p: &[Vec<[f32; 3]>], scene: &Scene| {
            p.iter()
                .zip(&scene.face().meshes)
                .flat_map(|(p, m)| p.iter().zip(m.positions()))
                .filter(|(a, b)| a != b)
                .count()
        };
        assert!(moved(&a, &filled) > moved(&b, &unfilled));
        assert!(moved(&b, &unfilled) > 0);
    }

    #[test]
    fn absurd_values_draw_at_rest_and_are_counted() {
        let face = crate::builtin::face().expect("the built-in face");
        let mut scene = Scene::new(face, DeformOptions::default()).expect("vertices");
        let mut frame = Frame::new(0);
        frame.set(fap(3), f32::MAX).expect("a low-level FAP");
        frame.set(fap(48), f32::MAX).expect("a low-level FAP");
        let meshes = scene.posed_meshes(&frame);
        assert!(
            meshes
                .iter()
                .flat_map(|m| m.positions())
                .all(|p| p.iter().all(|v| v.is_finite()))
        );
        scene.render(&frame, &Camera::new(32, 32)).expect("size");
    }

    #[test]
    fn a_zero_size_is_an_error() {
        let face = crate::builtin::face().expect("the built-in face");
        let mut scene = Scene::new(face, DeformOptions::default()).expect("vertices");
        assert!(scene.render(&Frame::new(0), &Camera::new(0, 10)).is_err());
    }
}
