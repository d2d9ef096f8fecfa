//! The weight fields of a face's influences, and the standard mode's normalisation.
//!
//! A field is one influence of one bound feature point: a weight for each vertex of the
//! point's zone. [`raw`] computes them as Xface does (raised cosine or the paper's lip RBF);
//! [`normalise`] rescales them so that every feature point moves exactly by its FAP's value
//! in FAPU, and makes the lips follow the jaw the same way on every face.

use fap_format::fdp::InfluenceType;
use fap_format::tables::faps::{Direction, FAPS, MotionKind};
use fap_format::{FapId, FeaturePointId};
use glam::Vec3;

use super::{Falloff, lip_fill};
use crate::face::Face;

/// One influence's weights over its zone, sorted by vertex.
#[derive(Clone, Debug)]
pub(super) struct Field {
    /// The mesh (index in [`Face::meshes`]).
    pub mesh: usize,
    /// The bound point (index in [`Face::points`]).
    pub point: usize,
    /// The driving FAP.
    pub fap: FapId,
    /// `(vertex, weight)`, sorted by vertex, each vertex once.
    pub weights: Vec<(u32, f32)>,
}

impl Field {
    /// The weight at `vertex` (0 outside the zone).
    pub fn at(&self, vertex: u32) -> f32 {
        self.weights
            .binary_search_by_key(&vertex, |w| w.0)
            .map_or(0.0, |i| self.weights[i].1)
    }

    /// Fields on one mesh summed into one (vertex weights added); `None` for none.
    fn merged(parts: &[&Field]) -> Option<Field> {
        let first = parts.first()?;
        let mut weights: Vec<(u32, f32)> = parts
            .iter()
            .flat_map(|f| f.weights.iter().copied())
            .collect();
        weights.sort_by_key(|w| w.0);
        let mut merged: Vec<(u32, f32)> = Vec::with_capacity(weights.len());
        for (v, w) in weights {
            match merged.last_mut() {
                Some(last) if last.0 == v => last.1 += w,
                _ => merged.push((v, w)),
            }
        }
        Some(Field {
            mesh: first.mesh,
            point: first.point,
            fap: first.fap,
            weights: merged,
        })
    }

    fn scale(&mut self, s: f32) {
        for w in &mut self.weights {
            w.1 *= s;
        }
    }
}

fn lip_point(id: Option<FeaturePointId>) -> bool {
    id.is_some_and(|p| matches!((p.group(), p.index()), (2, 2) | (2, 3) | (8, 1) | (8, 2)))
}

/// The fields of every usable influence of `face`, in Xface's order (points in file order,
/// influences in file order). With `with_control` (the standard mode), distances are measured
/// from where the feature point is read ([`crate::face::BoundPoint::vertex`]) and a control
/// vertex that its own zone leaves out is added to it (weight of distance 0), so that the
/// feature point itself moves; without it, from the vertex the file names, as Xface does.
pub(super) fn raw(face: &Face, falloff: Falloff, with_control: bool) -> Vec<Field> {
    let mut out = Vec::new();
    for (k, point) in face.points.iter().enumerate() {
        let positions = face.meshes[point.mesh].positions();
        // Xface measures from the vertex the file names; the standard mode from where the
        // feature point is read (they differ only for a point on another's vertex).
        let control = if with_control {
            point.vertex
        } else {
            point.file_vertex
        };
        let p = positions[control as usize];
        let mut zone = point.zone.clone();
        if with_control && let Err(i) = zone.binary_search(&control) {
            zone.insert(i, control);
        }
        for inf in &point.influences {
            let rbf = falloff == Falloff::Paper && lip_point(point.feature_point);
            let dist = |v: [f32; 3]| -> f32 {
                let d = Vec3::from(v) - Vec3::from(p);
                match (rbf, inf.kind) {
                    (true, _) | (false, InfluenceType::Sph) => d.length(),
                    (false, InfluenceType::WaveX) => d.x.abs(),
                    (false, InfluenceType::WaveY) => d.y.abs(),
                    (false, InfluenceType::WaveZ) => d.z.abs(),
                }
            };
            let far = point
                .zone
                .iter()
                .map(|&v| dist(positions[v as usize]))
                .fold(0.0f32, f32::max);
            let weights = zone
                .iter()
                .map(|&v| {
                    let d = dist(positions[v as usize]);
                    let w = if far == 0.0 || !far.is_finite() {
                        2.0 * inf.weight
                    } else if rbf {
                        2.0 * inf.weight * (-(d * d) / (2.0 * far * far)).exp()
                    } else {
                        ((std::f64::consts::PI * f64::from(d) / f64::from(far)).cos() + 1.0) as f32
                            * inf.weight
                    };
                    (v, w)
                })
                .collect();
            out.push(Field {
                mesh: point.mesh,
                point: k,
                fap: inf.fap,
                weights,
            });
        }
    }
    out
}

/// Rescales the translation fields so that each feature point moves exactly by one FAPU per
/// unit of its FAP, along the FAP's direction: for each mesh and FAP, the scale `s_j` of
/// each point `j` solves `Σ_j s_j · W_j(c_i) = sign(W_i(c_i))` at every control vertex
/// `c_i`, where `W_j` is the sum of point `j`'s fields of that FAP (one equation per point,
/// solved by [`gauss_seidel`]; usually the zones do not reach each other's control vertices
/// and `s_i = 1 / |W_i(c_i)|`).
/// A point whose own weight at its control vertex is 0 keeps its fields as they are (a
/// weight of 0 moves nothing), and a negative own weight keeps its sign (the point moves
/// against the FAP's direction, as the face's author asked). Rotation FAPs are left out
/// (they rotate meshes instead; see [`super::Deformer`]), and so are the pupil's scale and
/// the tongue's curl, which have no single displacement to normalise.
///
/// The lips ride the jaw: for the jaw FAPs (3, 14, 15), riders (see [`ride`]) make every
/// lower-lip feature point move by exactly the jaw's motion and every upper-lip point not
/// at all, whatever share of the face's jaw zone reaches them. This is the convention of the
/// generator's model (the inner-lip gap is FAP 3 − FAP 4 − FAP 5, the lower-lip FAPs move
/// the lip relative to the jaw) and what makes a mouth open equally on every face.
pub(super) fn normalise(face: &Face, fields: &mut Vec<Field>) {
    let primary = primaries(face);
    let mut groups: Vec<(usize, FapId)> = fields
        .iter()
        .filter(|f| f.fap.info().motion == MotionKind::Translation && primary[f.point] == f.point)
        .map(|f| (f.mesh, f.fap))
        .collect();
    // The jaw last: its riders use the lips' fields, normalised first.
    groups.sort_by_key(|&(m, f)| (JAW.contains(&f.number()), m, f.index()));
    groups.dedup();
    // The primary fields of each group (indices stay valid: riders are appended).
    let mut buckets: std::collections::HashMap<(usize, usize), Vec<usize>> =
        std::collections::HashMap::new();
    for (i, f) in fields.iter().enumerate() {
        if primary[f.point] == f.point {
            buckets.entry((f.mesh, f.fap.index())).or_default().push(i);
        }
    }
    let members = |mesh: usize, fap: FapId| -> Vec<usize> {
        buckets
            .get(&(mesh, fap.index()))
            .cloned()
            .unwrap_or_default()
    };
    for &(mesh, fap) in &groups {
        let m = members(mesh, fap);
        scale_points(face, fields, &m);
    }
    let before: Vec<Field> = fields.clone();
    separate_neighbours(face, fields, &primary);
    share_overlaps(face, fields, &before, &primary);
    let sources = fields.len();
    let mut lip_shares = LipShares::default();
    for &(mesh, fap) in &groups {
        let m = members(mesh, fap);
        scale_points(face, fields, &m);
        if JAW.contains(&fap.number()) {
            let riders = ride(face, fields, &m, mesh, fap, &primary, &mut lip_shares);
            fields.extend(riders);
        }
    }
    // The other items of a feature point (on the teeth, the throat, an eyelash mesh) are
    // normalised on their own: each moves by the value at its own control vertex.
    let mut others: std::collections::BTreeMap<(usize, usize), Vec<usize>> =
        std::collections::BTreeMap::new();
    for (i, f) in fields[..sources].iter().enumerate() {
        if primary[f.point] != f.point && f.fap.info().motion == MotionKind::Translation {
            others.entry((f.mesh, f.fap.index())).or_default().push(i);
        }
    }
    for m in others.values() {
        scale_points(face, fields, m);
    }
}

/// For each bound point, the index of the first bound point with its name: its primary
/// item. A feature point's other items (on the teeth, the throat, an eyelash mesh) are
/// normalised alone and take no part in the lips' riding or the neighbours' separation.
pub(super) fn primaries(face: &Face) -> Vec<usize> {
    let mut first: std::collections::HashMap<&str, usize> = std::collections::HashMap::new();
    face.points
        .iter()
        .enumerate()
        .map(|(k, p)| *first.entry(p.name.as_str()).or_insert(k))
        .collect()
}

/// Keeps each feature point's motion its own FAP's alone: a field is faded out where a
/// neighbouring point's field of another FAP along the same axis takes over (multiplied by
/// `(1 − N⁴) / (1 − N(c)⁴)`, at most 1, for each such neighbour, N the neighbour's
/// normalised field and c the point's own control vertex), so it is 0 at that neighbour's
/// control vertex and unchanged at its own; the fourth power keeps the fade close to the
/// neighbour, so that between the points the zones still overlap instead of leaving a dip. Then, with neighbouring FAPs at one value (a lip that moves
/// as a whole, or the outer lip filled from the inner), every feature point still moves by
/// exactly that value instead of adding up the overlapping zones; between the points the
/// motions blend. The jaw is left out (the lips ride it, see [`ride`]), and so is a
/// neighbour that covers the point's own control vertex fully (two points on one vertex,
/// such as Song's inner and outer lip corners).
fn separate_neighbours(face: &Face, fields: &mut [Field], primary: &[usize]) {
    let axis = |f: FapId| -> Option<usize> {
        if f.info().motion != MotionKind::Translation || JAW.contains(&f.number()) {
            return None;
        }
        main_axis(f)
    };
    // Every primary point's fields of one FAP, summed: ((mesh, point, fap), field), from one
    // sort of the fields by owner.
    let key = |f: &Field| (f.mesh, f.point, f.fap.index());
    let mut order: Vec<usize> = (0..fields.len())
        .filter(|&i| primary[fields[i].point] == fields[i].point && axis(fields[i].fap).is_some())
        .collect();
    order.sort_by_key(|&i| key(&fields[i]));
    let owners: Vec<((usize, usize, FapId), Field)> = order
        .chunk_by(|&a, &b| key(&fields[a]) == key(&fields[b]))
        .filter_map(|run| {
            let parts: Vec<&Field> = run.iter().map(|&i| &fields[i]).collect();
            Field::merged(&parts).map(|f| ((f.mesh, f.point, f.fap), f))
        })
        .collect();
    let strength = |n: &Field, v: u32| -> f32 { n.at(v).clamp(0.0, 1.0) };
    let mut by_axis: std::collections::HashMap<(usize, usize), Vec<usize>> =
        std::collections::HashMap::new();
    for (k, ((m, _, f), _)) in owners.iter().enumerate() {
        if let Some(a) = axis(*f) {
            by_axis.entry((*m, a)).or_default().push(k);
        }
    }
    for field in fields.iter_mut().filter(|f| primary[f.point] == f.point) {
        let Some(a) = axis(field.fap) else { continue };
        let control = face.points[field.point].vertex;
        let (lo, hi) = match (field.weights.first(), field.weights.last()) {
            (Some(l), Some(h)) => (l.0, h.0),
            _ => continue,
        };
        let Some(bucket) = by_axis
            .get(&(field.mesh, a))
            .filter(|b| b.len() <= MAX_NEIGHBOURS)
        else {
            continue;
        };
        for ((_, point, _), n) in bucket
            .iter()
            .map(|&k| &owners[k])
            .filter(|((_, p, f), _)| *p != field.point && *f != field.fap)
        {
            let c = face.points[*point].vertex;
            // Only neighbours whose control vertex this field reaches.
            let own = strength(n, control).powi(4);
            if c < lo || c > hi || field.at(c) == 0.0 || own >= 0.999 {
                continue;
            }
            // 1 at the point's own control vertex, 0 at the neighbour's, never above 1:
            // the point's own motion and the far side of its zone are left as they were.
            for w in &mut field.weights {
                w.1 *= ((1.0 - strength(n, w.0).powi(4)) / (1.0 - own)).clamp(0.0, 1.0);
            }
        }
    }
}

/// The axis (0 x, 1 y, 2 z) that `fap` moves along, if it moves along one (a translation
/// with a direction): what makes two FAPs' fields neighbours that share their skin.
pub(super) fn main_axis(fap: FapId) -> Option<usize> {
    fap.info().unit_vector()?.iter().position(|c| c.abs() > 0.5)
}

/// Fields by owner: (point, FAP index) to the indices of that owner's fields.
type Owners = std::collections::BTreeMap<(usize, usize), Vec<usize>>;

/// Makes overlapping fields share their union instead of adding up: where the fields of
/// several points of different FAPs along one axis (the three brow points of one side)
/// reach a vertex, their weights there are scaled together so that they sum to the union
/// `1 − Π (1 − F)` of the fields `F` before [`separate_neighbours`] faded them (each
/// normalised, clamped to 0..1), and keep the shares [`separate_neighbours`] gave them.
/// With neighbouring FAPs at one value the zones then move as one zone reaching as far as
/// the farthest of them and falling off as fast as the slowest, never faster than one
/// field: summed, three overlapping raised cosines of the brows rose above the brow line by
/// more than any brow point and fell to 0 together, three times as steeply as one, and
/// folded the forehead in surprise; and between the points, where the fades of
/// [`separate_neighbours`] leave a dip, the union fills it (the brow line rises as a
/// whole instead of waving). At a control vertex the neighbours' shares are 0 and its own
/// field is 1, so every feature point keeps its exact motion. The jaw and the lips are
/// left out (the lips ride the jaw, [`ride`], and are filled between their points by the
/// lip fill, which needs their fields as they are), and so are the eyelid FAPs, whose
/// fields must close each column of the lids as far as the opening there asks.
fn share_overlaps(face: &Face, fields: &mut [Field], before: &[Field], primary: &[usize]) {
    let axis = |f: &Field| -> Option<usize> {
        let info = f.fap.info();
        let p = &face.points[f.point];
        let lip = p
            .feature_point
            .is_some_and(|id| matches!(id.group(), 2 | 8));
        if primary[f.point] != f.point
            || lip
            || info.motion != MotionKind::Translation
            || JAW.contains(&f.fap.number())
            || super::lids::slides(f.fap)
        {
            return None;
        }
        main_axis(f.fap)
    };
    // The fields of each (mesh, direction), by owner (point, FAP): their indices.
    let mut groups: std::collections::BTreeMap<(usize, usize), Owners> =
        std::collections::BTreeMap::new();
    for (i, f) in fields.iter().enumerate() {
        let Some(a) = axis(f) else { continue };
        groups
            .entry((f.mesh, a))
            .or_default()
            .entry((f.point, f.fap.index()))
            .or_default()
            .push(i);
    }
    for owners in groups.values() {
        if owners.len() < 2 || owners.len() > MAX_NEIGHBOURS {
            continue;
        }
        // (vertex, owner, weight before the fades, weight now), every owner's fields summed.
        let mut at: Vec<(u32, usize, f32, f32)> = Vec::new();
        for (k, list) in owners.values().enumerate() {
            for &i in list {
                for (&(v, now), &(_, was)) in fields[i].weights.iter().zip(&before[i].weights) {
                    at.push((v, k, was, now));
                }
            }
        }
        at.sort_by_key(|e| (e.0, e.1));
        let mut factor: Vec<(u32, f32)> = Vec::new();
        for run in at.chunk_by(|a, b| a.0 == b.0) {
            // Each owner's sums at this vertex.
            let mut per: Vec<(usize, f32, f32)> = Vec::new();
            for &(_, k, was, now) in run {
                match per.last_mut() {
                    Some(last) if last.0 == k => {
                        last.1 += was;
                        last.2 += now;
                    }
                    _ => per.push((k, was, now)),
                }
            }
            if per.len() < 2 || per.iter().any(|e| e.2 < 0.0) {
                continue;
            }
            let sum: f32 = per.iter().map(|e| e.2).sum();
            let union = 1.0
                - per
                    .iter()
                    .map(|e| 1.0 - e.1.clamp(0.0, 1.0))
                    .product::<f32>();
            if sum > 0.0 {
                factor.push((run[0].0, union / sum));
            }
        }
        for list in owners.values() {
            for &i in list {
                for w in &mut fields[i].weights {
                    if let Ok(j) = factor.binary_search_by_key(&w.0, |f| f.0) {
                        w.1 *= factor[j].1;
                    }
                }
            }
        }
    }
}

/// The first stage of [`normalise`] for one mesh and FAP: the scale of each point's fields.
fn scale_points(face: &Face, fields: &mut [Field], members: &[usize]) {
    // The members by point: (point, its fields).
    let mut by_point: Vec<(usize, Vec<usize>)> = Vec::new();
    let mut sorted: Vec<usize> = members.to_vec();
    sorted.sort_by_key(|&f| fields[f].point);
    for f in sorted {
        match by_point.last_mut() {
            Some((p, list)) if *p == fields[f].point => list.push(f),
            _ => by_point.push((fields[f].point, vec![f])),
        }
    }
    let own =
        |list: &[usize], v: u32| -> f64 { list.iter().map(|&f| f64::from(fields[f].at(v))).sum() };
    let live: Vec<&(usize, Vec<usize>)> = by_point
        .iter()
        .filter(|(j, list)| own(list, face.points[*j].vertex) != 0.0)
        .collect();
    let scales: Vec<f64> = if live.len() > MAX_COUPLED {
        // Too many to couple (a hostile or machine-made face): each on its own.
        live.iter()
            .map(|(j, list)| 1.0 / own(list, face.points[*j].vertex).abs())
            .collect()
    } else {
        let a: Vec<Vec<f64>> = live
            .iter()
            .map(|(i, _)| {
                live.iter()
                    .map(|(_, list)| own(list, face.points[*i].vertex))
                    .collect()
            })
            .collect();
        let rhs: Vec<f64> = (0..live.len()).map(|i| a[i][i].signum()).collect();
        gauss_seidel(&a, &rhs, live.len())
    };
    let plan: Vec<(Vec<usize>, f32)> = live
        .iter()
        .zip(&scales)
        .map(|((_, list), &s)| (list.clone(), s as f32))
        .collect();
    for (list, s) in plan {
        for f in list {
            fields[f].scale(s);
        }
    }
}

/// The second stage of [`normalise`] for a jaw FAP: new fields of the jaw FAP on the lip
/// points of the mesh, so that the lower-lip feature points move with the jaw and the
/// upper-lip points do not, whatever share of the face's jaw zone reaches them. With J the
/// jaw's (normalised) field and B a lip point's own vertical field, a lower-lip rider is
/// `t · B · (1 − J)` and an upper-lip rider `t · B · J`: both vanish where the jaw already
/// moves as wanted, so the jaw's own feature point keeps its exact motion; the `t` solve the
/// riders' equations together (their zones overlap). A face whose jaw zone already carries
/// the lower lip and leaves the upper lip alone gets no riders.
fn ride(
    face: &Face,
    fields: &[Field],
    members: &[usize],
    mesh: usize,
    fap: FapId,
    primary: &[usize],
    lip_shares: &mut LipShares,
) -> Vec<Field> {
    let parts: Vec<&Field> = members.iter().map(|&f| &fields[f]).collect();
    let Some(merged) = Field::merged(&parts) else {
        return Vec::new();
    };
    let jaw = |v: u32| -> f64 { f64::from(merged.at(v)).clamp(0.0, 1.0) };
    let mut on_jaw: Vec<usize> = members.iter().map(|&f| fields[f].point).collect();
    on_jaw.sort_unstable();
    // (point, its vertical field, lower lip?): the primary lip points of the mesh, at most
    // one a feature point name.
    let riders: Vec<(usize, usize, bool)> = face
        .points
        .iter()
        .enumerate()
        .filter_map(|(q, p)| {
            let (vfap, lower) = p.feature_point.and_then(vertical_lip_fap)?;
            if primary[q] != q || p.mesh != mesh || on_jaw.binary_search(&q).is_ok() {
                return None;
            }
            let f = fields
                .iter()
                .position(|f| f.point == q && f.fap == vfap && f.mesh == mesh)?;
            (fields[f].at(p.vertex) != 0.0).then_some((q, f, lower))
        })
        .collect();
    let basis = |r: &(usize, usize, bool), v: u32| -> f64 {
        let j = jaw(v);
        f64::from(fields[r.1].at(v)) * if r.2 { 1.0 - j } else { j }
    };
    let controls: Vec<u32> = riders.iter().map(|r| face.points[r.0].vertex).collect();
    let a: Vec<Vec<f64>> = controls
        .iter()
        .map(|&c| riders.iter().map(|r| basis(r, c)).collect())
        .collect();
    let rhs: Vec<f64> = riders
        .iter()
        .zip(&controls)
        .map(|(r, &c)| if r.2 { 1.0 } else { 0.0 } - jaw(c))
        .collect();
    // A rider whose control vertex the jaw already moves as wanted has a zero basis there.
    let keep: Vec<usize> = (0..riders.len())
        .filter(|&i| a[i][i].abs() > 1e-6)
        .collect();
    let a: Vec<Vec<f64>> = keep
        .iter()
        .map(|&i| keep.iter().map(|&k| a[i][k]).collect())
        .collect();
    let rhs: Vec<f64> = keep.iter().map(|&i| rhs[i]).collect();
    let t = gauss_seidel(&a, &rhs, 0);
    let mut out: Vec<(bool, Field)> = keep
        .iter()
        .zip(&t)
        .filter(|(_, t)| t.abs() > 1e-9)
        .map(|(&i, &t)| {
            let r = &riders[i];
            let field = Field {
                mesh,
                point: r.0,
                fap,
                weights: fields[r.1]
                    .weights
                    .iter()
                    .map(|&(v, _)| (v, (basis(r, v) * t) as f32))
                    .collect(),
            };
            (r.2, field)
        })
        .collect();
    // Between the lip points, overlapping riders never carry a vertex further than the jaw
    // itself (lower lip) or hold it back further than the jaw moves it (upper lip).
    for lower in [true, false] {
        let mut vertices: Vec<u32> = out
            .iter()
            .filter(|(l, _)| *l == lower)
            .flat_map(|(_, f)| f.weights.iter().map(|w| w.0))
            .collect();
        vertices.sort_unstable();
        vertices.dedup();
        for v in vertices {
            let total: f64 = out
                .iter()
                .filter(|(l, _)| *l == lower)
                .map(|(_, f)| f64::from(f.at(v)))
                .sum();
            let cap = if lower { 1.0 - jaw(v) } else { -jaw(v) };
            let over = if lower { total > cap } else { total < cap };
            if !over || total == 0.0 {
                continue;
            }
            let k = (cap / total) as f32;
            for (_, f) in out.iter_mut().filter(|(l, _)| *l == lower) {
                if let Ok(i) = f.weights.binary_search_by_key(&v, |w| w.0) {
                    f.weights[i].1 *= k;
                }
            }
        }
    }
    // Between the lower-lip points, where their faded fields fall short of the jaw.
    let (zone, anchors) = lower_lip(face, fields, &riders, mesh, primary);
    let shares = lip_shares.get(mesh, zone, anchors, |zone, anchors| {
        let m = &face.meshes[mesh];
        lip_fill::shares(m.positions(), m.triangles(), zone, anchors)
    });
    let current = |v: u32| -> f64 {
        out.iter()
            .filter(|(lower, _)| *lower)
            .map(|(_, f)| f64::from(f.at(v)))
            .sum()
    };
    let fill = lip_fill::fill(shares, current, |v| 1.0 - jaw(v));
    let mut out: Vec<Field> = out.into_iter().map(|(_, f)| f).collect();
    if let (Some(first), false) = (riders.iter().find(|r| r.2), fill.is_empty()) {
        out.push(Field {
            mesh,
            point: first.0,
            fap,
            weights: fill,
        });
    }
    out
}

/// Where [`lip_fill`] works on `mesh`: the vertices of the lower-lip riders' vertical
/// fields (sorted), and its anchors: those points, and the corners and upper-lip points.
fn lower_lip(
    face: &Face,
    fields: &[Field],
    riders: &[(usize, usize, bool)],
    mesh: usize,
    primary: &[usize],
) -> (Vec<u32>, lip_fill::Anchors) {
    let control = |q: usize| face.points[q].vertex;
    let lower: Vec<u32> = riders
        .iter()
        .filter(|r| r.2)
        .map(|r| control(r.0))
        .collect();
    let corners = face.points.iter().enumerate().filter(|&(q, p)| {
        primary[q] == q
            && p.mesh == mesh
            && p.feature_point
                .is_some_and(|id| matches!((id.group(), id.index()), (2, 4 | 5) | (8, 3 | 4)))
    });
    let still: Vec<u32> = riders
        .iter()
        .filter(|r| !r.2)
        .map(|r| control(r.0))
        .chain(corners.map(|(_, p)| p.vertex))
        .collect();
    let mut zone: Vec<u32> = riders
        .iter()
        .filter(|r| r.2)
        .flat_map(|r| fields[r.1].weights.iter().map(|w| w.0))
        .collect();
    zone.sort_unstable();
    zone.dedup();
    (zone, lip_fill::Anchors { lower, still })
}

/// One computation of [`lip_fill::shares`]: what it was asked for, and its answer.
struct LipShare {
    mesh: usize,
    zone: Vec<u32>,
    anchors: lip_fill::Anchors,
    shares: Vec<(u32, f32)>,
}

/// The lower lip's shares of the jaw already computed: the jaw's three FAPs (open, thrust,
/// shift) usually ask for the same.
#[derive(Default)]
struct LipShares(Vec<LipShare>);

impl LipShares {
    /// The shares for `mesh`, `zone` and `anchors`, computed by `compute` the first time.
    fn get(
        &mut self,
        mesh: usize,
        zone: Vec<u32>,
        anchors: lip_fill::Anchors,
        compute: impl FnOnce(&[u32], &lip_fill::Anchors) -> Vec<(u32, f32)>,
    ) -> &[(u32, f32)] {
        let found = self.0.iter().position(|e| {
            e.mesh == mesh
                && e.zone == zone
                && e.anchors.lower == anchors.lower
                && e.anchors.still == anchors.still
        });
        let k = found.unwrap_or_else(|| {
            let shares = compute(&zone, &anchors);
            self.0.push(LipShare {
                mesh,
                zone,
                anchors,
                shares,
            });
            self.0.len() - 1
        });
        &self.0[k].shares
    }
}

/// Solves `a · x = b` (a square, with a non-zero diagonal) by Gauss-Seidel sweeps: each
/// unknown in turn is set so that its own equation holds. The systems here are small and
/// nearly diagonal (zones rarely reach other points' control vertices), so a few sweeps
/// make every equation exact; where two equations cannot both hold (two points on one
/// vertex asked to move differently) the sweeps stay bounded and split the difference.
/// The first `positive` unknowns are scales of the author's weights and stay positive:
/// one that would turn negative falls back to its own equation alone, `b_i / a_ii`, and none
/// grows past 4 times that; the others stay within ±2.
fn gauss_seidel(a: &[Vec<f64>], b: &[f64], positive: usize) -> Vec<f64> {
    /// The largest free unknown (a rider's share of the jaw is about −1).
    const LIMIT: f64 = 2.0;
    let n = b.len();
    let alone = |i: usize| b[i] / a[i][i];
    let mut x: Vec<f64> = (0..n)
        .map(|i| if i < positive { alone(i) } else { 0.0 })
        .collect();
    for _ in 0..64 {
        let mut change: f64 = 0.0;
        for i in 0..n {
            let rest: f64 = (0..n).filter(|&k| k != i).map(|k| a[i][k] * x[k]).sum();
            let mut xi = (b[i] - rest) / a[i][i];
            if !xi.is_finite() || (i < positive && xi <= 0.0) {
                xi = if i < positive { alone(i) } else { 0.0 };
            }
            // Bounded even where two equations cannot both hold.
            xi = if i < positive {
                xi.min(4.0 * alone(i).abs())
            } else {
                xi.clamp(-LIMIT, LIMIT)
            };
            change = change.max((xi - x[i]).abs());
            x[i] = xi;
        }
        if change < 1e-9 {
            break;
        }
    }
    x
}

/// The most points of one FAP on one mesh whose scales are solved together; more are
/// scaled each on its own.
const MAX_COUPLED: usize = 64;

/// The most neighbours of one axis on one mesh that [`separate_neighbours`] considers; a
/// mesh with more (a hostile or machine-made face) keeps its overlaps.
const MAX_NEIGHBOURS: usize = 256;

/// The jaw FAPs: open (3), thrust (14), shift (15).
const JAW: [u8; 3] = [3, 14, 15];

/// The vertical lip FAP of feature point `id` (FAP 4 for 2.2, 52 for 8.2, ...), from the
/// standard's table, and whether the point is on the lower lip (the FAP's positive
/// direction is up). The corners (2.4, 2.5, 8.3, 8.4) are neither: they take what the
/// face's jaw zone gives them.
fn vertical_lip_fap(id: FeaturePointId) -> Option<(FapId, bool)> {
    // The lips without the corners: inner 2.2, 2.3, 2.6-2.9 and outer 8.1, 8.2, 8.5-8.8 (2.1
    // and 2.10-2.14 are the jaw and chin).
    let lip = match id.group() {
        2 => matches!(id.index(), 2 | 3 | 6..=9),
        8 => matches!(id.index(), 1 | 2 | 5..=8),
        _ => false,
    };
    if !lip {
        return None;
    }
    FAPS.iter()
        .find(|f| {
            f.feature_points == [id]
                && f.motion == MotionKind::Translation
                && matches!(f.direction, Some(Direction::Up | Direction::Down))
                && f.unit == Some(fap_format::FapuKind::Mns)
                && !JAW.contains(&f.id.number())
        })
        .map(|f| (f.id, f.direction == Some(Direction::Up)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_seidel_solves_coupled_points() {
        let a = vec![vec![2.0, 0.5], vec![0.25, 1.0]];
        let x = gauss_seidel(&a, &[1.0, 1.0], 2);
        assert!((2.0 * x[0] + 0.5 * x[1] - 1.0).abs() < 1e-8);
        assert!((0.25 * x[0] + x[1] - 1.0).abs() < 1e-8);
        // Two equations on one vertex that disagree: bounded, finite.
        let x = gauss_seidel(&[vec![1.0, 1.0], vec![1.0, 1.0]], &[1.0, 0.0], 1);
        assert!(x.iter().all(|v| v.is_finite() && v.abs() < 10.0), "{x:?}");
        // A scale that would have to turn negative keeps its own equation.
        let x = gauss_seidel(&[vec![1.0, 4.0], vec![0.0, 1.0]], &[1.0, 1.0], 1);
        assert_eq!(x[0], 1.0);
    }

    #[test]
    fn lip_points_know_their_vertical_fap() {
        let fp = |g, i| FeaturePointId::new(g, i).expect("fp");
        let n = |p| vertical_lip_fap(p).map(|(f, lower)| (f.number(), lower));
        assert_eq!(n(fp(2, 2)), Some((4, false)));
        assert_eq!(n(fp(2, 3)), Some((5, true)));
        assert_eq!(n(fp(2, 8)), Some((10, true)));
        assert_eq!(n(fp(8, 1)), Some((51, false)));
        assert_eq!(n(fp(8, 8)), Some((58, true)));
        assert_eq!(n(fp(2, 1)), None, "the chin is the jaw itself");
        assert_eq!(n(fp(2, 10)), None, "the chin boss is not a lip");
        assert_eq!(
            n(fp(2, 4)),
            None,
            "the corners take what the jaw gives them"
        );
        assert_eq!(n(fp(4, 1)), None);
    }
}
