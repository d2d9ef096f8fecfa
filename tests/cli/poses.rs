//! The OBJ poses fap-view writes, read back, and two poses of one face compared vertex by
//! vertex where their meshes pair vertices only by rest position (a GLB leaves out the
//! vertices no drawn triangle uses and adds copies at texture seams).

use std::collections::HashMap;
use std::path::Path;

/// An OBJ's objects: `(name, vertices)`, in order.
pub fn obj_objects(path: &Path) -> Vec<(String, Vec<[f32; 3]>)> {
    let mut out: Vec<(String, Vec<[f32; 3]>)> = Vec::new();
    for line in std::fs::read_to_string(path).expect("obj").lines() {
        if let Some(name) = line.strip_prefix("o ") {
            out.push((name.to_owned(), Vec::new()));
        } else if let Some(v) = line.strip_prefix("v ") {
            out.last_mut().expect("an object").1.push(vertex(v));
        }
    }
    out
}

/// The vertices of an OBJ, in file order (every object's).
pub fn obj_vertices(path: &Path) -> Vec<[f32; 3]> {
    std::fs::read_to_string(path)
        .expect("obj")
        .lines()
        .filter_map(|l| l.strip_prefix("v "))
        .map(vertex)
        .collect()
}

/// The `x y z` after `v `.
fn vertex(text: &str) -> [f32; 3] {
    let v: Vec<f32> = text
        .split_whitespace()
        .map(|x| x.parse().expect("a number"))
        .collect();
    [v[0], v[1], v[2]]
}

fn dist(a: [f32; 3], b: [f32; 3]) -> f32 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// For each vertex of `rest`, the vertices of `other_rest` at its position (to float
/// rounding): the nearest, within 1e-3, and any others within 1e-4 of it. Panics, naming
/// `what` and the vertex, when a vertex has none.
pub fn partners(rest: &[[f32; 3]], other_rest: &[[f32; 3]], what: &str) -> Vec<Vec<usize>> {
    const CELL: f32 = 1e-2;
    let cell = |p: [f32; 3]| p.map(|c| (c / CELL).floor() as i64);
    let mut grid: HashMap<[i64; 3], Vec<usize>> = HashMap::new();
    for (i, p) in other_rest.iter().enumerate() {
        grid.entry(cell(*p)).or_default().push(i);
    }
    rest.iter()
        .enumerate()
        .map(|(j, &r)| {
            let c = cell(r);
            let mut near: Vec<(f32, usize)> = Vec::new();
            for d in 0..27 {
                let key = [c[0] + d % 3 - 1, c[1] + d / 3 % 3 - 1, c[2] + d / 9 - 1];
                if let Some(list) = grid.get(&key) {
                    near.extend(list.iter().map(|&i| (dist(r, other_rest[i]), i)));
                }
            }
            let best = near.iter().map(|n| n.0).fold(f32::INFINITY, f32::min);
            assert!(
                best < 1e-3,
                "{what}: vertex {j} (at {r:?}) is at no rest position of the other mesh"
            );
            near.iter()
                .filter(|n| n.0 <= best + 1e-4)
                .map(|&(_, i)| i)
                .collect()
        })
        .collect()
}

/// The largest distance between a vertex of `posed` and the nearest of its partners (see
/// [`partners`]) in `other_posed`.
pub fn max_paired_distance(
    posed: &[[f32; 3]],
    other_posed: &[[f32; 3]],
    partners: &[Vec<usize>],
) -> f32 {
    posed
        .iter()
        .zip(partners)
        .map(|(&p, near)| {
            near.iter()
                .map(|&i| dist(p, other_posed[i]))
                .fold(f32::INFINITY, f32::min)
        })
        .fold(0.0, f32::max)
}
