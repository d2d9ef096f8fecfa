//! Dynamic time warping of a recording's frames against a reference's, in memory linear in
//! their length: a multiscale search (each level halves both sequences; the coarsest is
//! aligned whole; each finer level is aligned only within [`RADIUS`] frames of the coarser
//! path), with a silence model:
//!
//! - a silent recording frame matches a silent reference frame at [`Costs::silence`],
//!   whatever either's spectrum (a noise floor is no speech);
//! - the recording may pause at a reference frame that allows it (silence, or a syllable's
//!   edge): staying there costs [`Costs::silence`] a silent frame, so a speaker's pause
//!   becomes a pause, not a stretched syllable;
//! - the reference's silences may be passed over at [`Costs::silence`] a frame, for a pause
//!   the speaker did not make.

use super::features::{COEFFS, Frame};

/// How far each finer level may leave the coarser path, frames of that level.
pub(crate) const RADIUS: usize = 12;

/// Sequences this short or shorter are aligned whole (4 M cells at most).
const WHOLE_LEN: usize = 2000;

/// One sequence: frames, which are silent, and (for the reference) where a pause may sit.
#[derive(Clone, Debug, Default)]
pub(crate) struct Sequence {
    /// Normalised features.
    pub frames: Vec<Frame>,
    /// Silent frames.
    pub silent: Vec<bool>,
    /// Frames where the other sequence may pause (only the reference's are used).
    pub pausable: Vec<bool>,
}

/// The step costs.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Costs {
    /// Cost of a frame of silence against silence, or of a pause.
    pub silence: f32,
}

/// Euclidean distance of two frames.
pub fn distance(a: &Frame, b: &Frame) -> f32 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f32>()
        .sqrt()
}

impl Sequence {
    fn len(&self) -> usize {
        self.frames.len()
    }

    /// Half as long: frames averaged in pairs; silent where both are, pausable where either is.
    fn halved(&self) -> Sequence {
        let n = self.len().div_ceil(2);
        let mut out = Sequence {
            frames: Vec::with_capacity(n),
            silent: Vec::with_capacity(n),
            pausable: Vec::with_capacity(n),
        };
        for k in 0..n {
            let (a, b) = (2 * k, (2 * k + 1).min(self.len() - 1));
            let mut f = [0f32; COEFFS];
            for (q, v) in f.iter_mut().enumerate() {
                *v = 0.5 * (self.frames[a][q] + self.frames[b][q]);
            }
            out.frames.push(f);
            out.silent.push(self.silent[a] && self.silent[b]);
            out.pausable.push(self.pausable[a] || self.pausable[b]);
        }
        out.standardise();
        out
    }

    /// Brings each coefficient back to mean 0 and variance 1 over the speech frames
    /// (averaging narrows them), so that the silence costs weigh the same at every level.
    fn standardise(&mut self) {
        let speech: Vec<usize> = (0..self.len()).filter(|&k| !self.silent[k]).collect();
        if speech.len() < 2 {
            return;
        }
        for q in 0..COEFFS {
            let n = speech.len() as f64;
            let mean = speech
                .iter()
                .map(|&k| f64::from(self.frames[k][q]))
                .sum::<f64>()
                / n;
            let var = speech
                .iter()
                .map(|&k| (f64::from(self.frames[k][q]) - mean).powi(2))
                .sum::<f64>()
                / n;
            let sd = var.sqrt().max(1e-3);
            for f in &mut self.frames {
                f[q] = ((f64::from(f[q]) - mean) / sd) as f32;
            }
        }
    }
}

/// The columns each row may use: `lo[i]..hi[i]`.
struct Window {
    lo: Vec<usize>,
    hi: Vec<usize>,
}

impl Window {
    fn whole(n: usize, m: usize) -> Window {
        Window {
            lo: vec![0; n],
            hi: vec![m; n],
        }
    }

    /// The cells within `radius` of a coarser path, at twice its resolution.
    fn around(path: &[(usize, usize)], n: usize, m: usize, radius: usize) -> Window {
        let mut lo = vec![usize::MAX; n];
        let mut hi = vec![0; n];
        for &(ci, cj) in path {
            let rows = (2 * ci).saturating_sub(radius)..(2 * ci + 2 + radius).min(n);
            let cols = (
                (2 * cj).saturating_sub(radius),
                (2 * cj + 2 + radius).min(m),
            );
            for i in rows {
                lo[i] = lo[i].min(cols.0);
                hi[i] = hi[i].max(cols.1);
            }
        }
        // Rows the path never reached (cannot happen for a full path) take their neighbours'.
        for i in 0..n {
            if lo[i] == usize::MAX {
                lo[i] = if i > 0 { lo[i - 1] } else { 0 };
                hi[i] = if i > 0 { hi[i - 1] } else { m };
            }
        }
        // Monotone, and each row reaches the last column the previous one could end in.
        for i in 1..n {
            lo[i] = lo[i].max(lo[i - 1]);
        }
        for i in (0..n - 1).rev() {
            hi[i] = hi[i].min(hi[i + 1]);
        }
        lo[0] = 0;
        hi[n - 1] = m;
        for i in 1..n {
            lo[i] = lo[i].min(hi[i - 1].saturating_sub(1));
        }
        Window { lo, hi }
    }
}

const DIAGONAL: u8 = 0;
const ACROSS: u8 = 1; // the recording advances, the reference stays
const DOWN: u8 = 2; // the reference advances, the recording stays

/// Aligns `rec` to `refs` within `window`; returns the path from (0, 0) to the last cells.
fn solve(rec: &Sequence, refs: &Sequence, window: &Window, costs: Costs) -> Vec<(usize, usize)> {
    let n = rec.len();
    let mut offsets = Vec::with_capacity(n + 1);
    offsets.push(0usize);
    for i in 0..n {
        let w = window.hi[i].saturating_sub(window.lo[i]);
        offsets.push(offsets[i] + w);
    }
    let mut steps = vec![DIAGONAL; offsets[n]];
    let mut prev: Vec<f32> = Vec::new();
    let mut cur: Vec<f32> = Vec::new();
    for i in 0..n {
        let (lo, hi) = (window.lo[i], window.hi[i]);
        cur.clear();
        cur.resize(hi - lo, f32::INFINITY);
        let (plo, phi) = if i > 0 {
            (window.lo[i - 1], window.hi[i - 1])
        } else {
            (0, 0)
        };
        for j in lo..hi {
            let both_silent = rec.silent[i] && refs.silent[j];
            let d = if both_silent {
                costs.silence
            } else {
                distance(&rec.frames[i], &refs.frames[j])
            };
            let across_cost = if rec.silent[i] && refs.pausable[j] {
                costs.silence
            } else {
                d
            };
            let down_cost = if refs.silent[j] { costs.silence } else { d };
            let mut best = f32::INFINITY;
            let mut step = DIAGONAL;
            if i == 0 && j == 0 {
                best = d;
            }
            if i > 0 && j > 0 && (plo..phi).contains(&(j - 1)) {
                let c = prev[j - 1 - plo] + d;
                if c < best {
                    best = c;
                    step = DIAGONAL;
                }
            }
            if i > 0 && (plo..phi).contains(&j) {
                let c = prev[j - plo] + across_cost;
                if c < best {
                    best = c;
                    step = ACROSS;
                }
            }
            if j > lo {
                let c = cur[j - 1 - lo] + down_cost;
                if c < best {
                    best = c;
                    step = DOWN;
                }
            }
            cur[j - lo] = best;
            steps[offsets[i] + j - lo] = step;
        }
        std::mem::swap(&mut prev, &mut cur);
    }
    // Back from the last cell.
    let mut path = Vec::with_capacity(n + refs.len());
    let (mut i, mut j) = (n - 1, refs.len() - 1);
    loop {
        path.push((i, j));
        if i == 0 && j == 0 {
            break;
        }
        let inside = j >= window.lo[i] && j < window.hi[i];
        let step = if inside {
            steps[offsets[i] + j - window.lo[i]]
        } else if i > 0 {
            ACROSS
        } else {
            DOWN
        };
        match step {
            DIAGONAL if i > 0 && j > 0 => {
                i -= 1;
                j -= 1;
            }
            ACROSS if i > 0 => i -= 1,
            _ if j > 0 => j -= 1,
            _ => i -= 1,
        }
    }
    path.reverse();
    path
}

/// Aligns `rec` (rows) to `refs` (columns); the path runs from (0, 0) to the last frame of
/// both, every step advancing one or both. Memory and time grow with `len × RADIUS`.
///
/// Empty sequences give an empty path.
pub fn align(rec: &Sequence, refs: &Sequence, costs: Costs) -> Vec<(usize, usize)> {
    if rec.len() == 0 || refs.len() == 0 {
        return Vec::new();
    }
    if rec.len().max(refs.len()) <= WHOLE_LEN || rec.len() < 4 || refs.len() < 4 {
        return solve(rec, refs, &Window::whole(rec.len(), refs.len()), costs);
    }
    let coarse = align(&rec.halved(), &refs.halved(), costs);
    let window = Window::around(&coarse, rec.len(), refs.len(), RADIUS);
    solve(rec, refs, &window, costs)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seq(values: &[f32]) -> Sequence {
        Sequence {
            frames: values
                .iter()
                .map(|&v| {
                    let mut f = [0f32; COEFFS];
                    f[0] = v;
                    f[1] = (v * 3.0).sin();
                    f
                })
                .collect(),
            silent: values.iter().map(|&v| v == 0.0).collect(),
            pausable: values.iter().map(|&v| v == 0.0).collect(),
        }
    }

    #[test]
    fn a_stretched_copy_aligns_to_its_original() {
        // A wavy ramp, and the same at 0.7 times the speed.
        let refs: Vec<f32> = (0..3000)
            .map(|k| 1.0 + (k as f32 * 0.01).sin() * 3.0 + k as f32 * 0.002)
            .collect();
        let mut rec = Vec::new();
        for k in 0..4286 {
            let j = (k as f32 * 0.7) as usize;
            rec.push(refs[j.min(2999)]);
        }
        let costs = Costs { silence: 0.1 };
        let path = align(&seq(&rec), &seq(&refs), costs);
        assert_eq!(path.first(), Some(&(0, 0)));
        // From the first sample of each to the last: 4286 recorded, 3000 reference.
        assert_eq!(path.last(), Some(&(4285, 2999)));
        for w in path.windows(2) {
            let (di, dj) = (w[1].0 - w[0].0, w[1].1 - w[0].1);
            assert!(di <= 1 && dj <= 1 && di + dj >= 1, "{w:?}");
        }
        // Every recording frame maps within 3 frames of its true reference frame.
        let worst = path
            .iter()
            .map(|&(i, j)| ((i as f32 * 0.7) as i64 - j as i64).abs())
            .max()
            .unwrap_or(0);
        assert!(worst <= 3, "{worst}");
    }

    #[test]
    fn a_pause_in_the_recording_stays_at_a_pausable_frame() {
        // Reference: a, a gap frame, b. Recording: a, a long silence, b.
        let mut refs = vec![2.0; 50];
        refs.push(0.0);
        refs.extend(vec![4.0; 50]);
        let mut rec = vec![2.0; 50];
        rec.extend(vec![0.0; 200]);
        rec.extend(vec![4.0; 50]);
        let path = align(&seq(&rec), &seq(&refs), Costs { silence: 0.1 });
        // The silence sits on the gap frame; b starts where it starts in the recording.
        let first_b = path.iter().find(|&&(_, j)| j == 51).map(|&(i, _)| i);
        assert_eq!(first_b, Some(250));
        let last_a = path.iter().rev().find(|&&(_, j)| j == 49).map(|&(i, _)| i);
        assert_eq!(last_a, Some(49));
    }
}
