//! Accessor data read from the real bytes: every buffer, view and accessor range is checked
//! before anything is allocated, so a declared size never allocates more than the file
//! holds.

use std::borrow::Cow;

use gltf::accessor::{DataType, Dimensions};
use gltf::buffer::Source;

use super::container::data_uri;
use super::error::{GlbError, Kind};

/// The bytes of every buffer of the document, in its order.
pub(crate) struct Buffers<'a> {
    data: Vec<Cow<'a, [u8]>>,
}

impl<'a> Buffers<'a> {
    /// Resolves the buffers: the GLB BIN chunk, or `data:` URIs.
    ///
    /// # Errors
    /// A buffer names an external file, a BIN chunk that is not there, or declares more
    /// bytes than its data holds.
    pub(crate) fn resolve(doc: &gltf::Document, bin: Option<&'a [u8]>) -> Result<Self, GlbError> {
        let mut data = Vec::new();
        for b in doc.buffers() {
            let path = format!("buffers[{}]", b.index());
            let bytes: Cow<'a, [u8]> = match b.source() {
                Source::Bin => Cow::Borrowed(bin.ok_or_else(|| {
                    GlbError::at(
                        Kind::Truncated,
                        &path,
                        "the buffer is the GLB's BIN chunk, but the file has none".to_owned(),
                    )
                })?),
                Source::Uri(uri) => match data_uri(uri) {
                    Some(bytes) => Cow::Owned(
                        bytes.map_err(|e| GlbError::at(e.kind(), &path, e.message().to_owned()))?,
                    ),
                    None => {
                        return Err(GlbError::at(
                            Kind::Unsupported,
                            &path,
                            format!(
                                "the buffer is the external file {uri:?}: only GLB files and data: URIs are read (pack the head into one .glb)"
                            ),
                        ));
                    }
                },
            };
            if b.length() > bytes.len() {
                return Err(GlbError::at(
                    Kind::Range,
                    &path,
                    format!(
                        "the buffer declares {} bytes, but its data holds {}",
                        b.length(),
                        bytes.len()
                    ),
                ));
            }
            data.push(bytes);
        }
        Ok(Buffers { data })
    }

    /// The bytes of a buffer view.
    ///
    /// # Errors
    /// The view reaches past its buffer.
    pub(crate) fn view(&self, view: &gltf::buffer::View) -> Result<&[u8], GlbError> {
        let buffer = self
            .data
            .get(view.buffer().index())
            .map(|b| &b[..])
            .unwrap_or_default();
        view.offset()
            .checked_add(view.length())
            .and_then(|end| buffer.get(view.offset()..end))
            .ok_or_else(|| {
                GlbError::at(
                    Kind::Range,
                    format!("bufferViews[{}]", view.index()),
                    format!(
                        "the view's bytes {}..{} run past buffer {}'s {} bytes",
                        view.offset(),
                        view.offset().saturating_add(view.length()),
                        view.buffer().index(),
                        buffer.len()
                    ),
                )
            })
    }
}

fn kind_name(t: DataType, d: Dimensions) -> String {
    format!("{t:?} {d:?}")
}

/// The bytes of `count` elements of `size` bytes, `stride` apart, from `offset` in `bytes`;
/// `what` names them in the error.
fn strided<'b>(
    bytes: &'b [u8],
    offset: usize,
    stride: usize,
    size: usize,
    count: usize,
    path: &str,
    what: &str,
) -> Result<&'b [u8], GlbError> {
    if stride < size {
        return Err(GlbError::at(
            Kind::Invalid,
            path,
            format!("the {what}' byte stride {stride} is smaller than an element ({size} bytes)"),
        ));
    }
    let needed = match count {
        0 => Some(0),
        n => (n - 1)
            .checked_mul(stride)
            .and_then(|x| x.checked_add(size)),
    };
    needed
        .and_then(|n| offset.checked_add(n))
        .and_then(|end| bytes.get(offset..end))
        .ok_or_else(|| {
            GlbError::at(
                Kind::Range,
                path,
                format!(
                    "{count} {what} of {size} bytes from byte {offset} need more than the {} bytes of their buffer view",
                    bytes.len()
                ),
            )
        })
}

/// An accessor's dense elements (its buffer view), checked, as raw element slices.
struct Dense<'b> {
    bytes: &'b [u8],
    stride: usize,
    size: usize,
    count: usize,
}

impl<'b> Dense<'b> {
    fn element(&self, i: usize) -> &'b [u8] {
        // In range: `strided` checked (count - 1) · stride + size.
        &self.bytes[i * self.stride..i * self.stride + self.size]
    }
}

fn dense<'b>(
    acc: &gltf::Accessor,
    buffers: &'b Buffers,
    path: &str,
) -> Result<Option<Dense<'b>>, GlbError> {
    let Some(view) = acc.view() else {
        return Ok(None);
    };
    let bytes = buffers.view(&view)?;
    let size = acc.size();
    let stride = view.stride().unwrap_or(size);
    let count = acc.count();
    let bytes = strided(bytes, acc.offset(), stride, size, count, path, "elements")?;
    Ok(Some(Dense {
        bytes,
        stride,
        size,
        count,
    }))
}

/// The sparse substitutions of an accessor: `(index, element bytes)`, indices checked
/// against the accessor's count.
fn sparse<'b>(
    acc: &gltf::Accessor,
    buffers: &'b Buffers,
    path: &str,
) -> Result<Vec<(u32, &'b [u8])>, GlbError> {
    let Some(s) = acc.sparse() else {
        return Ok(Vec::new());
    };
    let n = s.count();
    let iv = s.indices();
    let isize = match iv.index_type() {
        gltf::accessor::sparse::IndexType::U8 => 1,
        gltf::accessor::sparse::IndexType::U16 => 2,
        gltf::accessor::sparse::IndexType::U32 => 4,
    };
    let ibytes = strided(
        buffers.view(&iv.view())?,
        iv.offset(),
        isize,
        isize,
        n,
        path,
        "sparse indices",
    )?;
    let vv = s.values();
    let size = acc.size();
    let vbytes = strided(
        buffers.view(&vv.view())?,
        vv.offset(),
        size,
        size,
        n,
        path,
        "sparse values",
    )?;
    // Both slices hold n elements: the allocation is bounded by the file.
    let mut out: Vec<(u32, &[u8])> = Vec::with_capacity(n);
    for k in 0..n {
        let index = index_at(&ibytes[k * isize..(k + 1) * isize]);
        // glTF §3.6.2.3: the indices strictly increase.
        if let Some(&(before, _)) = out.last()
            && index <= before
        {
            return Err(GlbError::at(
                Kind::Invalid,
                path,
                format!(
                    "sparse index {index} follows {before}: sparse indices must strictly increase"
                ),
            ));
        }
        if index as usize >= acc.count() {
            return Err(GlbError::at(
                Kind::Range,
                path,
                format!(
                    "sparse index {index} is past the accessor's {} elements",
                    acc.count()
                ),
            ));
        }
        out.push((index, &vbytes[k * size..(k + 1) * size]));
    }
    Ok(out)
}

/// A little-endian unsigned index of 1, 2 or 4 bytes.
fn index_at(b: &[u8]) -> u32 {
    match b.len() {
        1 => u32::from(b[0]),
        2 => u32::from(u16::from_le_bytes([b[0], b[1]])),
        _ => u32::from_le_bytes([b[0], b[1], b[2], b[3]]),
    }
}

fn f32_at(b: &[u8], k: usize) -> f32 {
    f32::from_le_bytes([b[4 * k], b[4 * k + 1], b[4 * k + 2], b[4 * k + 3]])
}

fn vec3(b: &[u8]) -> [f32; 3] {
    [f32_at(b, 0), f32_at(b, 1), f32_at(b, 2)]
}

/// The element types an accessor may have: `ok(type, dimensions, normalized)`, and
/// `expected` names them in the error.
struct Types {
    ok: fn(DataType, Dimensions, bool) -> bool,
    expected: &'static str,
}

/// `FLOAT VEC3`: positions and their displacements.
const FLOAT_VEC3: Types = Types {
    ok: |t, d, _| t == DataType::F32 && d == Dimensions::Vec3,
    expected: "FLOAT VEC3",
};

/// How many elements an accessor may have.
enum Count {
    /// Any number.
    Any,
    /// At most `max` vertices (a [`Kind::Limit`]).
    AtMostVertices(usize),
    /// One per vertex of a primitive of this many vertices (else [`Kind::Invalid`], with
    /// `message(count, vertices)`).
    PerVertex(usize, fn(usize, usize) -> String),
}

/// Checks an accessor's element type, then its count; `what` names it in the type error.
fn check(
    acc: &gltf::Accessor,
    path: &str,
    what: &str,
    types: &Types,
    count: Count,
) -> Result<(), GlbError> {
    if !(types.ok)(acc.data_type(), acc.dimensions(), acc.normalized()) {
        return Err(GlbError::at(
            Kind::Unsupported,
            path,
            format!(
                "{what} is {}{}: expected {}",
                kind_name(acc.data_type(), acc.dimensions()),
                if acc.normalized() { " normalized" } else { "" },
                types.expected
            ),
        ));
    }
    let n = acc.count();
    match count {
        Count::AtMostVertices(max) if n > max => Err(GlbError::at(
            Kind::Limit,
            path,
            format!("{n} vertices in one primitive; the limit is {max}"),
        )),
        Count::PerVertex(vertices, message) if n != vertices => {
            Err(GlbError::at(Kind::Invalid, path, message(n, vertices)))
        }
        _ => Ok(()),
    }
}

/// An accessor's elements, each read with `read`: the dense ones with the sparse
/// substitutions applied, or `None` when it has no buffer view (its sparse part unread).
fn elements<T>(
    acc: &gltf::Accessor,
    buffers: &Buffers,
    path: &str,
    read: impl Fn(&[u8]) -> T,
) -> Result<Option<Vec<T>>, GlbError> {
    let Some(d) = dense(acc, buffers, path)? else {
        return Ok(None);
    };
    let mut out: Vec<T> = (0..d.count).map(|i| read(d.element(i))).collect();
    for (i, b) in sparse(acc, buffers, path)? {
        // In range: `sparse` checked every index against the accessor's count, which is
        // `d.count`.
        out[i as usize] = read(b);
    }
    Ok(Some(out))
}

/// Reads a `FLOAT VEC3` accessor (positions) densely, sparse substitutions applied; at
/// most `max` elements.
///
/// # Errors
/// Another type, a range past the data, more than `max` elements, a value that is not
/// finite, or no buffer view (positions must be stored).
pub(crate) fn positions(
    acc: &gltf::Accessor,
    buffers: &Buffers,
    path: &str,
    max: usize,
) -> Result<Vec<[f32; 3]>, GlbError> {
    check(
        acc,
        path,
        "POSITION",
        &FLOAT_VEC3,
        Count::AtMostVertices(max),
    )?;
    let Some(out) = elements(acc, buffers, path, vec3)? else {
        return Err(GlbError::at(
            Kind::Unsupported,
            path,
            "POSITION has no buffer view: the vertices are not stored".to_owned(),
        ));
    };
    if let Some(i) = out.iter().position(|p| !p.iter().all(|v| v.is_finite())) {
        return Err(GlbError::at(
            Kind::NonFinite,
            path,
            format!("vertex {i} is at {:?}: positions must be finite", out[i]),
        ));
    }
    Ok(out)
}

/// Takes `amount` elements from what is left of the file's `budget` (`max_elements`): the
/// vertices, triangle corners and morph-target displacements of every primitive a node
/// draws, counted again for each node that draws a mesh.
///
/// # Errors
/// The budget is used up.
pub(super) fn spend(budget: &mut usize, amount: usize, path: &str) -> Result<(), GlbError> {
    *budget = budget.checked_sub(amount).ok_or_else(|| {
        GlbError::at(
            Kind::Limit,
            path,
            "the file's vertices, triangles and morph targets hold more elements than the limit (max_elements)"
                .to_owned(),
        )
    })?;
    Ok(())
}

/// A morph target's displacements: the vertices it moves and by how much (zero
/// displacements left out).
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Displacements {
    /// The vertices moved, ascending.
    pub indices: Vec<u32>,
    /// Their displacements.
    pub deltas: Vec<[f32; 3]>,
}

/// Reads a morph target's `POSITION` displacements (`FLOAT VEC3`, dense or sparse, or
/// sparse over nothing) for a primitive of `vertices` vertices. `budget` is what is left of
/// the elements the whole file may read; it is charged with every element read.
///
/// # Errors
/// Another type, a count other than `vertices`, a range past the data, a value that is not
/// finite, or the budget used up.
pub(crate) fn displacements(
    acc: &gltf::Accessor,
    buffers: &Buffers,
    path: &str,
    vertices: usize,
    budget: &mut usize,
) -> Result<Displacements, GlbError> {
    check(
        acc,
        path,
        "the morph target's POSITION",
        &FLOAT_VEC3,
        Count::PerVertex(vertices, |n, vertices| {
            format!("the morph target has {n} displacements for {vertices} vertices")
        }),
    )?;
    let base = dense(acc, buffers, path)?;
    let subs = sparse(acc, buffers, path)?;
    let read = base.as_ref().map_or(0, |d| d.count) + subs.len();
    spend(budget, read, path)?;
    let mut out = Displacements::default();
    let mut push = |i: u32, d: [f32; 3]| -> Result<(), GlbError> {
        if !d.iter().all(|v| v.is_finite()) {
            return Err(GlbError::at(
                Kind::NonFinite,
                path,
                format!("the displacement of vertex {i} is {d:?}: it must be finite"),
            ));
        }
        if d != [0.0; 3] {
            out.indices.push(i);
            out.deltas.push(d);
        }
        Ok(())
    };
    match base {
        Some(d) if subs.is_empty() => {
            // The common case, one tight pass: every element of `d.bytes` is in range.
            for (i, e) in d.bytes.chunks(d.stride).take(d.count).enumerate() {
                push(i as u32, vec3(e))?;
            }
        }
        Some(d) => {
            // Sparse indices strictly increase (checked by `sparse`).
            let mut subs = subs.into_iter().peekable();
            for i in 0..d.count {
                let v = match subs.next_if(|(k, _)| *k as usize == i) {
                    Some((_, b)) => vec3(b),
                    None => vec3(d.element(i)),
                };
                push(i as u32, v)?;
            }
        }
        None => {
            for (i, b) in subs {
                push(i, vec3(b))?;
            }
        }
    }
    Ok(out)
}

/// Reads triangle-list indices (`SCALAR` of unsigned bytes, shorts or ints), each checked
/// against `vertices`.
///
/// # Errors
/// Another type, a range past the data, or an index past the vertices.
pub(crate) fn indices(
    acc: &gltf::Accessor,
    buffers: &Buffers,
    path: &str,
    vertices: usize,
) -> Result<Vec<u32>, GlbError> {
    const INDEX_TYPES: Types = Types {
        ok: |t, d, n| {
            !n && d == Dimensions::Scalar
                && matches!(t, DataType::U8 | DataType::U16 | DataType::U32)
        },
        expected: "UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT SCALAR",
    };
    check(acc, path, "the indices", &INDEX_TYPES, Count::Any)?;
    let Some(out) = elements(acc, buffers, path, index_at)? else {
        return Err(GlbError::at(
            Kind::Unsupported,
            path,
            "the indices have no buffer view".to_owned(),
        ));
    };
    if let Some(&bad) = out.iter().find(|&&i| i as usize >= vertices) {
        return Err(GlbError::at(
            Kind::Range,
            path,
            format!("index {bad} is past the primitive's {vertices} vertices"),
        ));
    }
    Ok(out)
}

/// Reads texture coordinates (`VEC2` of floats, or of normalized unsigned bytes or shorts)
/// for `vertices` vertices.
///
/// # Errors
/// Another type or count, a range past the data, or a value that is not finite.
pub(crate) fn texcoords(
    acc: &gltf::Accessor,
    buffers: &Buffers,
    path: &str,
    vertices: usize,
) -> Result<Vec<[f32; 2]>, GlbError> {
    const TEXCOORD_TYPES: Types = Types {
        ok: |t, d, n| {
            d == Dimensions::Vec2
                && (t == DataType::F32 || (n && matches!(t, DataType::U8 | DataType::U16)))
        },
        expected: "FLOAT VEC2, or normalized UNSIGNED_BYTE or UNSIGNED_SHORT VEC2",
    };
    check(
        acc,
        path,
        "TEXCOORD",
        &TEXCOORD_TYPES,
        Count::PerVertex(vertices, |n, vertices| {
            format!("{n} texture coordinates for {vertices} vertices")
        }),
    )?;
    let t = acc.data_type();
    let read = |b: &[u8]| -> [f32; 2] {
        match t {
            DataType::U8 => [f32::from(b[0]) / 255.0, f32::from(b[1]) / 255.0],
            DataType::U16 => [
                f32::from(u16::from_le_bytes([b[0], b[1]])) / 65535.0,
                f32::from(u16::from_le_bytes([b[2], b[3]])) / 65535.0,
            ],
            _ => [f32_at(b, 0), f32_at(b, 1)],
        }
    };
    let Some(out) = elements(acc, buffers, path, read)? else {
        return Ok(Vec::new());
    };
    if out.iter().flatten().any(|v| !v.is_finite()) {
        return Err(GlbError::at(
            Kind::NonFinite,
            path,
            "a texture coordinate is not finite".to_owned(),
        ));
    }
    Ok(out)
}
