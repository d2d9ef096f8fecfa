//! Rig shapes as FAP recipes, and the decomposition of a FAP frame into shape weights.
//!
//! A table row gives one FAP value of one shape's recipe (the FAP values a weight of 1
//! stands for). Composing is linear: FAPs = Σ weight × recipe. Decomposing runs the table's
//! steps in order. In a step, the shapes that share a primary FAP are solved together: the
//! weights that best reproduce what is left of their primary FAPs (least squares over every
//! subset of the shapes, keeping the best one whose weights are all non-negative), clamped
//! to [0, 1] and to a `cap` shape's weight; then their whole recipes are taken off what is
//! left. Where no weight was clamped, composing the weights gives back every FAP that a
//! primary reads.

use crate::fap::FapMask;
use crate::tables::faps::FapId;

/// A malformed recipe table: its line (1-based) and what is wrong.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("line {line}: {message}")]
pub struct RecipeError {
    /// The line, 1-based.
    pub line: usize,
    /// What is wrong.
    pub message: String,
}

/// The rows of a tab-separated data table after its `header` line, each with its line
/// (1-based): blank lines and `#` comments are skipped, a CR before the LF is dropped.
///
/// # Errors
/// The first row that is not a comment is not `header`, or there is none.
pub(crate) fn data_rows<'a>(
    text: &'a str,
    header: &[&str],
) -> Result<Vec<(usize, Vec<&'a str>)>, RecipeError> {
    let mut rows = text
        .lines()
        .enumerate()
        .map(|(n, raw)| (n + 1, raw.trim_end_matches('\r')))
        .filter(|(_, row)| !row.trim().is_empty() && !row.starts_with('#'))
        .map(|(line, row)| (line, row.split('\t').collect::<Vec<&str>>()));
    match rows.next() {
        Some((_, cols)) if cols == header => Ok(rows.collect()),
        found => Err(RecipeError {
            line: found.map_or(1, |f| f.0),
            message: format!("expected the header `{}`", header.join("\\t")),
        }),
    }
}

/// One row of a recipe table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RecipeRow {
    /// The step the shape is solved in (steps run in ascending order).
    pub step: u32,
    /// The shape, numbered from 0.
    pub shape: usize,
    /// The FAP.
    pub fap: FapId,
    /// Its value at a weight of 1.
    pub value: f32,
    /// Whether the shape's weight is read from this FAP.
    pub primary: bool,
    /// The shape whose weight this one's may not exceed.
    pub cap: Option<usize>,
}

/// Shapes as FAP recipes, with their decomposition (see the module summary).
#[derive(Debug)]
pub struct Recipes {
    /// Per shape, its recipe: `(FAP index, value)`.
    terms: Vec<Vec<(usize, f32)>>,
    /// Every shape's recipe in one slice, `(FAP index, value)`, shape by shape.
    flat: Vec<(u8, f32)>,
    /// Where each shape's recipe is in `flat`.
    spans: Vec<(u32, u32)>,
    /// Per shape, the shape its weight may not exceed.
    caps: Vec<Option<usize>>,
    /// The groups solved together, in order.
    groups: Vec<Group>,
    /// FAPs some recipe moves.
    touched: FapMask,
    /// FAPs some shape reads its weight from.
    read: FapMask,
}

/// A group of one shape, laid out for the common case.
#[derive(Debug, Clone, Copy)]
struct Single {
    shape: usize,
    /// Up to two primaries with their projection coefficients (`count` of them).
    primaries: [(usize, f32); 2],
    count: usize,
}

/// Shapes solved together from their primary FAPs.
#[derive(Debug)]
struct Group {
    /// The group as a [`Single`], when it is one shape with at most two primaries.
    single: Option<Single>,
    shapes: Vec<usize>,
    primaries: Vec<usize>,
    /// `primaries.len()` rows of `shapes.len()` columns: each shape's value at each primary.
    matrix: Vec<f32>,
    /// Every subset of the shapes whose least-squares problem has one solution, the whole
    /// group first when it has.
    subsets: Vec<Subset>,
    /// Every FAP the group's recipes move (by index).
    moved_list: Vec<usize>,
}

/// A subset of a group's shapes with its least-squares solver.
#[derive(Debug)]
struct Subset {
    /// Places in the group's `shapes`.
    members: Vec<usize>,
    /// The same, as bits.
    mask: u32,
    /// `members.len()` rows of `primaries.len()` columns: (AᵀA)⁻¹Aᵀ.
    pseudo_inverse: Vec<f32>,
}

/// The most passes [`Recipes::solve`] makes (it stops early when no weight changes).
pub const PASSES: usize = 4;

/// Groups larger than this are refused (the subsets are tried one by one).
const MAX_GROUP: usize = 8;

impl Recipes {
    /// Parses a table whose shapes are `names` (every one must have a recipe).
    pub fn parse(text: &str, names: &[&str]) -> Result<Recipes, RecipeError> {
        let mut terms: Vec<Vec<(usize, f32)>> = vec![Vec::new(); names.len()];
        let mut caps: Vec<Option<usize>> = vec![None; names.len()];
        let mut steps: Vec<(u32, usize, usize)> = Vec::new(); // (step, shape, fap) primaries
        let mut step_of: Vec<Option<u32>> = vec![None; names.len()];
        let header = [
            "step", "shape", "fap", "value", "primary", "au", "cap", "source",
        ];
        for (line, cols) in data_rows(text, &header)? {
            let err = |message: String| RecipeError { line, message };
            let [step, shape, fap, value, primary, _au, cap, source] = cols[..] else {
                return Err(err(format!(
                    "expected 8 tab-separated columns, found {}",
                    cols.len()
                )));
            };
            let step: u32 = step
                .parse()
                .map_err(|_| err(format!("step `{step}` is not a whole number")))?;
            let shape_at = |name: &str| {
                names
                    .iter()
                    .position(|s| *s == name)
                    .ok_or_else(|| err(format!("`{name}` is not a shape of this rig")))
            };
            let s = shape_at(shape)?;
            let fap = fap
                .parse::<u8>()
                .ok()
                .and_then(FapId::new)
                .filter(|f| !f.is_high_level())
                .ok_or_else(|| err(format!("`{fap}` is not a low-level FAP (3 to 68)")))?;
            let value: f32 = value
                .parse()
                .ok()
                .filter(|v: &f32| v.is_finite() && *v != 0.0)
                .ok_or_else(|| err(format!("value `{value}` is not a non-zero number")))?;
            let primary = match primary {
                "yes" => true,
                "no" => false,
                other => return Err(err(format!("primary `{other}` is not yes or no"))),
            };
            if source.trim().is_empty() {
                return Err(err("every row needs a source".into()));
            }
            match step_of[s] {
                Some(prev) if prev != step => {
                    return Err(err(format!("`{shape}` is in steps {prev} and {step}")));
                }
                _ => step_of[s] = Some(step),
            }
            if terms[s].iter().any(|t| t.0 == fap.index()) {
                return Err(err(format!("`{shape}` lists FAP {} twice", fap.number())));
            }
            terms[s].push((fap.index(), value));
            if cap != "-" {
                let c = shape_at(cap)?;
                if c == s {
                    return Err(err(format!("`{shape}` cannot be capped by itself")));
                }
                caps[s] = Some(c);
            }
            if primary {
                steps.push((step, s, fap.index()));
            }
        }
        if let Some(missing) = terms.iter().position(Vec::is_empty) {
            return Err(RecipeError {
                line: text.lines().count().max(1),
                message: format!("`{}` has no recipe", names[missing]),
            });
        }
        Recipes::build(terms, caps, &steps)
    }

    /// The recipes of `rows` for `shapes` shapes (numbered from 0), as a table would give
    /// them.
    ///
    /// # Errors
    /// A shape with no recipe or listing a FAP twice, a shape in two steps, a cap that is
    /// the shape itself or out of range, or shapes solved together that their primaries
    /// cannot tell apart. The error's line is the row's place in `rows`, from 1.
    pub fn from_rows(shapes: usize, rows: &[RecipeRow]) -> Result<Recipes, RecipeError> {
        let mut terms: Vec<Vec<(usize, f32)>> = vec![Vec::new(); shapes];
        let mut caps: Vec<Option<usize>> = vec![None; shapes];
        let mut step_of: Vec<Option<u32>> = vec![None; shapes];
        let mut steps = Vec::new();
        for (i, r) in rows.iter().enumerate() {
            let err = |message: String| RecipeError {
                line: i + 1,
                message,
            };
            if r.shape >= shapes || r.cap.is_some_and(|c| c >= shapes || c == r.shape) {
                return Err(err(format!(
                    "shape {} or its cap is not one of {shapes}",
                    r.shape
                )));
            }
            if r.fap.is_high_level() || !r.value.is_finite() {
                return Err(err(format!(
                    "FAP {} = {} is not a low-level value",
                    r.fap.number(),
                    r.value
                )));
            }
            if step_of[r.shape].is_some_and(|s| s != r.step) {
                return Err(err(format!("shape {} is in two steps", r.shape)));
            }
            step_of[r.shape] = Some(r.step);
            if terms[r.shape].iter().any(|t| t.0 == r.fap.index()) {
                return Err(err(format!(
                    "shape {} lists FAP {} twice",
                    r.shape,
                    r.fap.number()
                )));
            }
            terms[r.shape].push((r.fap.index(), r.value));
            if r.cap.is_some() {
                caps[r.shape] = r.cap;
            }
            if r.primary {
                steps.push((r.step, r.shape, r.fap.index()));
            }
        }
        if let Some(missing) = terms.iter().position(Vec::is_empty) {
            return Err(RecipeError {
                line: rows.len().max(1),
                message: format!("shape {missing} has no recipe"),
            });
        }
        Recipes::build(terms, caps, &steps)
    }

    fn build(
        terms: Vec<Vec<(usize, f32)>>,
        caps: Vec<Option<usize>>,
        steps: &[(u32, usize, usize)],
    ) -> Result<Recipes, RecipeError> {
        let groups = groups(steps, &terms)?;
        let mut flat = Vec::new();
        let mut spans = Vec::new();
        for t in &terms {
            let start = flat.len() as u32;
            // FAP indices are below 68, so they fit a byte.
            flat.extend(t.iter().map(|&(f, v)| (f as u8, v)));
            spans.push((start, flat.len() as u32));
        }
        let mut touched = FapMask::EMPTY;
        let mut read = FapMask::EMPTY;
        for t in terms.iter().flatten() {
            touched.insert(FapId::from_index(t.0));
        }
        for &(_, _, f) in steps {
            read.insert(FapId::from_index(f));
        }
        Ok(Recipes {
            terms,
            flat,
            spans,
            caps,
            groups,
            touched,
            read,
        })
    }

    /// Decomposes FAP `values` (by `FapId::index`; what is left stays there) into `weights`
    /// (which start at 0): [`PASSES`] passes over the groups, each group re-solved from what
    /// the others leave (block coordinate descent of the least-squares fit).
    pub fn solve(&self, values: &mut [f32; FapId::COUNT], weights: &mut [f32]) {
        let mut hints = self.hints();
        self.solve_with(values, weights, &mut hints);
    }

    /// The hints of [`Recipes::solve_with`] for a first frame.
    pub fn hints(&self) -> Vec<u16> {
        vec![0; self.groups.len()]
    }

    /// [`Recipes::solve`], trying first in each group the shapes that were the answer for
    /// the frame before (`hints`, from [`Recipes::hints`] and kept between frames): the
    /// same weights, found faster where frames follow one another.
    pub fn solve_with(
        &self,
        values: &mut [f32; FapId::COUNT],
        weights: &mut [f32],
        hints: &mut [u16],
    ) {
        weights.iter_mut().for_each(|w| *w = 0.0);
        // When each FAP last changed, and when each group was last solved: a group is solved
        // again only if another group's change reached one of its primaries since.
        let mut clock = 1u32;
        let mut changed_at = [0u32; FapId::COUNT];
        let mut solved_at = [0u32; 64];
        for pass in 0..PASSES {
            let mut changed = false;
            for (i, g) in self.groups.iter().enumerate() {
                let last = solved_at.get(i).copied().unwrap_or(0);
                if pass > 0 && g.primaries.iter().all(|&p| changed_at[p] <= last) {
                    continue;
                }
                if let Some(one) = &g.single {
                    clock += 1;
                    if self.solve_single(one, values, weights) {
                        changed = true;
                        let (a, b) = self.spans[one.shape];
                        for &(f, _) in &self.flat[a as usize..b as usize] {
                            changed_at[usize::from(f)] = clock;
                        }
                    }
                    if let Some(at) = solved_at.get_mut(i) {
                        *at = clock;
                    }
                    continue;
                }
                let mut spare = 0;
                let hint = match hints.get_mut(i) {
                    Some(h) => h,
                    None => &mut spare,
                };
                clock += 1;
                if self.solve_group(g, values, weights, pass > 0, hint) {
                    changed = true;
                    for &f in &g.moved_list {
                        changed_at[f] = clock;
                    }
                }
                if let Some(at) = solved_at.get_mut(i) {
                    *at = clock;
                }
            }
            if !changed {
                break;
            }
        }
    }

    /// Solves a group of one shape: its weight plus the projection of what is left, at
    /// least 0 (its own recipe projects to 1), clamped and capped; true if it changed.
    #[inline]
    fn solve_single(
        &self,
        one: &Single,
        values: &mut [f32; FapId::COUNT],
        weights: &mut [f32],
    ) -> bool {
        let s = one.shape;
        let mut proj = 0.0f32;
        for &(f, c) in &one.primaries[..one.count] {
            proj += c * values[f];
        }
        let mut x = (weights[s] + proj).clamp(0.0, 1.0);
        if let Some(cap) = self.caps[s] {
            x = x.min(weights[cap]);
        }
        let delta = x - weights[s];
        if delta == 0.0 {
            return false;
        }
        weights[s] = x;
        let (a, b) = self.spans[s];
        for &(f, v) in &self.flat[a as usize..b as usize] {
            values[usize::from(f)] -= delta * v;
        }
        delta.abs() > 1e-3
    }

    /// Solves one group from what is left of its primaries (its own weights put back
    /// first when `again`); true if a weight changed.
    fn solve_group(
        &self,
        g: &Group,
        values: &mut [f32; FapId::COUNT],
        weights: &mut [f32],
        again: bool,
        hint: &mut u16,
    ) -> bool {
        let m = g.primaries.len();
        let k = g.shapes.len();
        let mut best = [0.0f32; MAX_GROUP];
        if k == 1 {
            // One shape: its projection, or 0 if that is negative. Its own weight counts
            // back in as itself (the projection of its own recipe is 1).
            let s = g.shapes[0];
            let coef = &g.subsets[0].pseudo_inverse;
            let x: f32 = coef
                .iter()
                .zip(&g.primaries)
                .map(|(c, &p)| c * values[p])
                .sum();
            best[0] = (weights[s] + x).max(0.0);
        } else {
            // What is left of the primaries with the group's own weights put back.
            let mut r = [0.0f32; MAX_GROUP * 4];
            for (row, &p) in g.primaries.iter().enumerate() {
                let own: f32 = if again {
                    let a = &g.matrix[row * k..(row + 1) * k];
                    a.iter().zip(&g.shapes).map(|(x, &s)| x * weights[s]).sum()
                } else {
                    0.0
                };
                r[row] = values[p] + own;
            }
            self.best_subset(g, &r[..m], k, &mut best, hint);
        }
        let mut changed = false;
        for (c, &s) in g.shapes.iter().enumerate() {
            let mut x = best[c].clamp(0.0, 1.0);
            if let Some(cap) = self.caps[s] {
                x = x.min(weights[cap]);
            }
            let delta = x - weights[s];
            if delta != 0.0 {
                changed |= delta.abs() > 1e-3;
                weights[s] = x;
                for &(f, v) in &self.terms[s] {
                    values[f] -= delta * v;
                }
            }
        }
        changed
    }

    /// The non-negative least-squares weights of a group's shapes: the subset whose
    /// unconstrained solution is non-negative and that no left-out shape would improve
    /// (the optimality conditions of non-negative least squares). `hint` is the subset
    /// that was the answer last time, tried after the whole group; it is updated.
    fn best_subset(
        &self,
        g: &Group,
        r: &[f32],
        k: usize,
        best: &mut [f32; MAX_GROUP],
        hint: &mut u16,
    ) {
        let m = r.len();
        let mut w = [0.0f32; MAX_GROUP];
        let mut best_err = f32::INFINITY;
        // The whole group first (most frames need every shape of it), then the subset that
        // was the answer last time, then the rest.
        let hinted = usize::from(*hint).min(g.subsets.len() - 1);
        let order = std::iter::once(0)
            .chain((hinted != 0).then_some(hinted))
            .chain((1..g.subsets.len()).filter(|&i| i != hinted));
        for i in order {
            let sub = &g.subsets[i];
            w[..k].fill(0.0);
            let mut ok = true;
            for (row, &member) in sub.members.iter().enumerate() {
                let coef = &sub.pseudo_inverse[row * m..(row + 1) * m];
                let x: f32 = coef.iter().zip(r).map(|(c, v)| c * v).sum();
                if x < 0.0 {
                    ok = false;
                    break;
                }
                w[member] = x;
            }
            if !ok {
                continue;
            }
            // The residual, and whether a left-out shape points along it.
            let mut residual = [0.0f32; MAX_GROUP * 4];
            let mut err = 0.0f32;
            for row in 0..m {
                let a = &g.matrix[row * k..(row + 1) * k];
                let fit: f32 = a.iter().zip(&w[..k]).map(|(x, y)| x * y).sum();
                residual[row] = r[row] - fit;
                err += residual[row] * residual[row];
            }
            let optimal = (0..k).filter(|c| sub.mask & (1 << c) == 0).all(|c| {
                let grad: f32 = (0..m)
                    .map(|row| g.matrix[row * k + c] * residual[row])
                    .sum();
                grad <= 1e-3 * (1.0 + err.sqrt())
            });
            if err < best_err {
                best_err = err;
                best[..k].copy_from_slice(&w[..k]);
                *hint = i as u16;
            }
            if optimal {
                best[..k].copy_from_slice(&w[..k]);
                *hint = i as u16;
                return;
            }
        }
    }

    /// Adds every shape's recipe times its weight to `values`.
    pub fn compose(&self, weights: &[f32], values: &mut [f32; FapId::COUNT]) {
        for (terms, &x) in self.terms.iter().zip(weights) {
            if x != 0.0 {
                for &(f, v) in terms {
                    values[f] += x * v;
                }
            }
        }
    }

    /// True if some recipe moves `fap`.
    pub fn touches(&self, fap: FapId) -> bool {
        self.touched.contains(fap)
    }

    /// True if some shape's weight is read from `fap`.
    pub fn reads(&self, fap: FapId) -> bool {
        self.read.contains(fap)
    }

    /// The recipe of shape `s`.
    pub fn recipe(&self, s: usize) -> Vec<(FapId, f32)> {
        self.terms
            .get(s)
            .map(|t| t.iter().map(|&(f, v)| (FapId::from_index(f), v)).collect())
            .unwrap_or_default()
    }
}

/// The groups of the primaries `(step, shape, fap)`: by step, then shapes that share a
/// primary FAP (transitively), in step order.
fn groups(
    steps: &[(u32, usize, usize)],
    terms: &[Vec<(usize, f32)>],
) -> Result<Vec<Group>, RecipeError> {
    let mut order: Vec<u32> = steps.iter().map(|s| s.0).collect();
    order.sort_unstable();
    order.dedup();
    let mut out = Vec::new();
    for step in order {
        let rows: Vec<(usize, usize)> = steps
            .iter()
            .filter(|s| s.0 == step)
            .map(|s| (s.1, s.2))
            .collect();
        let mut shapes: Vec<usize> = rows.iter().map(|r| r.0).collect();
        shapes.sort_unstable();
        shapes.dedup();
        // Union the shapes that share a primary.
        let mut root: Vec<usize> = (0..shapes.len()).collect();
        fn find(root: &mut [usize], mut i: usize) -> usize {
            while root[i] != i {
                root[i] = root[root[i]];
                i = root[i];
            }
            i
        }
        let at = |s: usize| shapes.iter().position(|x| *x == s).unwrap_or(0);
        for a in &rows {
            for b in &rows {
                if a.1 == b.1 {
                    let (x, y) = (find(&mut root, at(a.0)), find(&mut root, at(b.0)));
                    root[x] = y;
                }
            }
        }
        let mut done = vec![false; shapes.len()];
        for i in 0..shapes.len() {
            let ri = find(&mut root, i);
            if done[ri] {
                continue;
            }
            done[ri] = true;
            let members: Vec<usize> = (0..shapes.len())
                .filter(|&j| find(&mut root, j) == ri)
                .map(|j| shapes[j])
                .collect();
            let mut primaries: Vec<usize> = rows
                .iter()
                .filter(|r| members.contains(&r.0))
                .map(|r| r.1)
                .collect();
            primaries.sort_unstable();
            primaries.dedup();
            if members.len() > MAX_GROUP || primaries.len() > MAX_GROUP * 4 {
                return Err(RecipeError {
                    line: 1,
                    message: format!(
                        "step {step} solves {} shapes over {} FAPs together (at most {MAX_GROUP} shapes, {} FAPs)",
                        members.len(),
                        primaries.len(),
                        MAX_GROUP * 4
                    ),
                });
            }
            out.push(group(members, primaries, terms, step)?);
        }
    }
    Ok(out)
}

fn group(
    shapes: Vec<usize>,
    primaries: Vec<usize>,
    terms: &[Vec<(usize, f32)>],
    step: u32,
) -> Result<Group, RecipeError> {
    let (m, k) = (primaries.len(), shapes.len());
    let mut matrix = vec![0.0f32; m * k];
    for (c, &s) in shapes.iter().enumerate() {
        for &(f, v) in &terms[s] {
            if let Some(row) = primaries.iter().position(|p| *p == f) {
                matrix[row * k + c] = v;
            }
        }
    }
    // Every non-empty subset, largest first (the whole group first).
    let mut masks: Vec<u32> = (1..(1u32 << k)).collect();
    masks.sort_by_key(|b| std::cmp::Reverse(b.count_ones()));
    let subsets: Vec<Subset> = masks
        .into_iter()
        .filter_map(|bits| {
            let members: Vec<usize> = (0..k).filter(|c| bits & (1 << c) != 0).collect();
            pseudo_inverse(&matrix, m, k, &members).map(|p| Subset {
                members,
                mask: bits,
                pseudo_inverse: p,
            })
        })
        .collect();
    if subsets.first().is_none_or(|s| s.members.len() != k) {
        return Err(RecipeError {
            line: 1,
            message: format!(
                "the shapes solved together in step {step} cannot be told apart by their primary FAPs"
            ),
        });
    }
    let mut moved_list: Vec<usize> = shapes
        .iter()
        .flat_map(|&s| terms[s].iter().map(|t| t.0))
        .collect();
    moved_list.sort_unstable();
    moved_list.dedup();
    let single = (shapes.len() == 1 && primaries.len() <= 2).then(|| {
        let coef = &subsets[0].pseudo_inverse;
        let mut p = [(0usize, 0.0f32); 2];
        for (slot, (&f, &c)) in p.iter_mut().zip(primaries.iter().zip(coef)) {
            *slot = (f, c);
        }
        Single {
            shape: shapes[0],
            primaries: p,
            count: primaries.len(),
        }
    });
    Ok(Group {
        single,
        shapes,
        primaries,
        matrix,
        subsets,
        moved_list,
    })
}

/// (AᵀA)⁻¹Aᵀ for the columns `cols` of the m×k `matrix`, or `None` if AᵀA is singular.
fn pseudo_inverse(matrix: &[f32], m: usize, k: usize, cols: &[usize]) -> Option<Vec<f32>> {
    let n = cols.len();
    let a = |row: usize, c: usize| f64::from(matrix[row * k + cols[c]]);
    // Gauss-Jordan on [AᵀA | Aᵀ].
    let width = n + m;
    let mut t = vec![0.0f64; n * width];
    for i in 0..n {
        for j in 0..n {
            t[i * width + j] = (0..m).map(|r| a(r, i) * a(r, j)).sum();
        }
        for r in 0..m {
            t[i * width + n + r] = a(r, i);
        }
    }
    let scale = (0..n).map(|i| t[i * width + i].abs()).fold(0.0, f64::max);
    for col in 0..n {
        let pivot = (col..n).max_by(|&x, &y| {
            t[x * width + col]
                .abs()
                .total_cmp(&t[y * width + col].abs())
        })?;
        if t[pivot * width + col].abs() <= scale * 1e-9 {
            return None;
        }
        for j in 0..width {
            t.swap(col * width + j, pivot * width + j);
        }
        let p = t[col * width + col];
        for j in 0..width {
            t[col * width + j] /= p;
        }
        for i in 0..n {
            if i != col {
                let f = t[i * width + col];
                if f != 0.0 {
                    for j in 0..width {
                        t[i * width + j] -= f * t[col * width + j];
                    }
                }
            }
        }
    }
    Some(
        (0..n)
            .flat_map(|i| (0..m).map(move |r| (i, r)))
            .map(|(i, r)| t[i * width + n + r] as f32)
            .collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    const HEAD: &str = "step\tshape\tfap\tvalue\tprimary\tau\tcap\tsource\n";

    #[test]
    fn composing_the_decomposition_gives_back_the_primaries() {
        let table = format!(
            "{HEAD}1\ta\t3\t100\tyes\t-\t-\tt\n1\ta\t4\t50\tno\t-\t-\tt\n2\tb\t4\t200\tyes\t-\t-\tt\n2\tc\t4\t-100\tyes\t-\t-\tt\n2\tc\t5\t100\tyes\t-\t-\tt\n"
        );
        let r = Recipes::parse(&table, &["a", "b", "c"]).expect("valid");
        let mut values = [0.0f32; FapId::COUNT];
        values[2] = 50.0; // FAP 3
        values[3] = 125.0; // FAP 4: a's 25, b's 150, c's -50
        values[4] = 50.0; // FAP 5
        let mut w = [0.0f32; 3];
        r.solve(&mut values, &mut w);
        assert!((w[0] - 0.5).abs() < 1e-5, "{w:?}");
        assert!((w[1] - 0.75).abs() < 1e-5, "{w:?}");
        assert!((w[2] - 0.5).abs() < 1e-5, "{w:?}");
        assert!(values.iter().all(|v| v.abs() < 1e-3), "{values:?}");
        let mut back = [0.0f32; FapId::COUNT];
        r.compose(&w, &mut back);
        assert!((back[3] - 125.0).abs() < 1e-3);
    }

    #[test]
    fn negative_weights_are_dropped_and_caps_hold() {
        let table = format!("{HEAD}1\ta\t3\t100\tyes\t-\t-\tt\n2\tb\t4\t100\tyes\t-\ta\tt\n");
        let r = Recipes::parse(&table, &["a", "b"]).expect("valid");
        let mut values = [0.0f32; FapId::COUNT];
        values[2] = -40.0;
        values[3] = 80.0;
        let mut w = [0.0f32; 2];
        r.solve(&mut values, &mut w);
        assert_eq!(w, [0.0, 0.0], "a is negative; b is capped by a");
        assert_eq!(values[3], 80.0);
    }

    #[test]
    fn malformed_tables_say_where() {
        let bad = [
            (
                format!("{HEAD}1\tx\t3\t1\tyes\t-\t-\tt\n"),
                "line 2: `x` is not a shape",
            ),
            (
                format!("{HEAD}1\ta\t2\t1\tyes\t-\t-\tt\n"),
                "line 2: `2` is not a low-level FAP",
            ),
            (
                format!("{HEAD}1\ta\t3\tnan\tyes\t-\t-\tt\n"),
                "line 2: value `nan`",
            ),
            (
                format!("{HEAD}1\ta\t3\t1\tmaybe\t-\t-\tt\n"),
                "line 2: primary `maybe`",
            ),
            (
                format!("{HEAD}1\ta\t3\t1\tyes\t-\t-\t\n"),
                "line 2: every row needs a source",
            ),
            (format!("{HEAD}1\ta\t3\t1\tyes\n"), "line 2: expected 8"),
            (
                "1\ta\t3\t1\tyes\t-\t-\tt\n".to_owned(),
                "line 1: expected the header",
            ),
            (HEAD.to_string(), "`a` has no recipe"),
            (
                format!("{HEAD}1\ta\t3\t1\tyes\t-\t-\tt\n1\tb\t3\t2\tyes\t-\t-\tt\n"),
                "cannot be told apart",
            ),
        ];
        for (table, want) in bad {
            let names: &[&str] = if table.contains("\tb\t") {
                &["a", "b"]
            } else {
                &["a"]
            };
            let e = Recipes::parse(&table, names).expect_err(&table).to_string();
            assert!(e.contains(want), "{e} (wanted {want})");
        }
    }
}
