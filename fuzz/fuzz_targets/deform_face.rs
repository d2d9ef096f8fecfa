//! Arbitrary faces through the deformer's standard and Xface modes: a small grid mesh, bent
//! and folded, with feature points (the lips, their corners, the jaw, the lids, the lower
//! teeth) on arbitrary vertices, zones (out-of-range indices too) and influences (any FAP,
//! function and weight: 0, negative, huge). Building the weights and applying a frame of
//! arbitrary values never panics, and every vertex it returns is finite.
#![no_main]

use arbitrary::Arbitrary;
use fap_face::Face;
use fap_face::deform::{DeformMode, DeformOptions, Deformer};
use fap_face::mesh::Mesh;
use fap_format::fap::Frame;
use fap_format::fdp::{Document, FdpBuilder, InfluenceType, PointSpec, write_canonical};
use fap_format::{FapId, Fapu};

const NAMES: [&str; 22] = [
    "2.1", "2.2", "2.3", "2.4", "2.5", "2.6", "2.7", "2.8", "2.9", "2.10", "8.1", "8.2", "8.3",
    "8.4", "8.5", "8.6", "8.7", "8.8", "3.1", "3.3", "9.11", "4.1",
];
const WEIGHTS: [f32; 8] = [0.0, 0.1, 0.25, 0.5, 1.0, -0.1, -1.0, 1e6];

#[derive(Arbitrary, Debug)]
struct Point {
    name: u8,
    vertex: u16,
    zone: Vec<u16>,
    influences: Vec<(u8, u8, u8)>,
}

#[derive(Arbitrary, Debug)]
struct Input {
    columns: u8,
    rows: u8,
    /// Depth offsets of the grid's vertices, in tenths.
    depth: Vec<i8>,
    /// Extra triangles, vertex indices taken modulo the vertex count.
    extra: Vec<[u16; 3]>,
    points: Vec<Point>,
    values: Vec<(u8, i16)>,
}

libfuzzer_sys::fuzz_target!(|input: Input| {
    let (w, h) = (
        usize::from(input.columns % 12) + 2,
        usize::from(input.rows % 12) + 2,
    );
    let n = w * h;
    let positions: Vec<[f32; 3]> = (0..n)
        .map(|k| {
            let z = input.depth.get(k).map_or(0.0, |&d| f32::from(d) / 10.0);
            [(k % w) as f32, (k / w) as f32, z]
        })
        .collect();
    let mut triangles = Vec::new();
    for y in 0..h - 1 {
        for x in 0..w - 1 {
            let a = (y * w + x) as u32;
            let (b, c, d) = (a + 1, a + 1 + w as u32, a + w as u32);
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    triangles.extend(
        input
            .extra
            .iter()
            .take(64)
            .map(|t| t.map(|i| (usize::from(i) % n) as u32)),
    );
    let Ok(mesh) = Mesh::new("face", positions, triangles, Vec::new(), Vec::new()) else {
        return;
    };
    let kinds = [
        InfluenceType::Sph,
        InfluenceType::WaveX,
        InfluenceType::WaveY,
        InfluenceType::WaveZ,
    ];
    let mut builder = FdpBuilder::new()
        .fapu(&Fapu {
            irisd0: 1.0,
            es0: 6.0,
            ens0: 4.0,
            mns0: 3.0,
            mw0: 5.0,
        })
        .rest_mesh("face.obj", "obj");
    for p in input.points.iter().take(24) {
        let zone: Vec<u32> = p
            .zone
            .iter()
            .take(64)
            .map(|&v| u32::from(v) % (n as u32 + 4))
            .collect();
        let influences: Vec<(FapId, InfluenceType, f32)> = p
            .influences
            .iter()
            .take(4)
            .filter_map(|&(fap, kind, weight)| {
                let fap = FapId::from_index(usize::from(fap) % FapId::COUNT);
                (fap.number() >= 3).then(|| {
                    (
                        fap,
                        kinds[usize::from(kind) % 4],
                        WEIGHTS[usize::from(weight) % WEIGHTS.len()],
                    )
                })
            })
            .collect();
        builder = builder.point(&PointSpec {
            name: NAMES[usize::from(p.name) % NAMES.len()],
            mesh: "face",
            vertex: u32::from(p.vertex) % (n as u32 + 4),
            zone: &zone,
            influences: &influences,
        });
    }
    let Ok(document) = Document::parse(&write_canonical(&builder.build())) else {
        return;
    };
    let Ok(face) = Face::from_parts(document, vec![mesh], vec![None], Vec::new()) else {
        return;
    };
    let mut frame = Frame::new(0);
    for &(fap, value) in input.values.iter().take(16) {
        let fap = FapId::from_index(usize::from(fap) % FapId::COUNT);
        if fap.number() >= 3 {
            let _ = frame.set(fap, f32::from(value) * 4.0);
        }
    }
    for mode in [DeformMode::Standard, DeformMode::Xface] {
        let d = Deformer::new(&face, DeformOptions::default().mode(mode));
        let mut out = Vec::new();
        d.apply(&frame, 0, face.meshes[0].positions(), &mut out);
        assert_eq!(out.len(), face.meshes[0].vertex_count());
        assert!(
            out.iter().flatten().all(|c| c.is_finite()),
            "{mode:?}: a vertex is not finite"
        );
    }
});
