//! The canonical `.fdp` writer: the layout Xface 1.0's XFaceEd writes (Xerces-C), so that
//! files we create look like the ones Xface users already have.
//!
//! Layout: UTF-8 declaration with `standalone="no"`, 2-space indentation, an empty line
//! before every child of the root and before `</xfdp>`, XFaceEd's fixed comments,
//! attributes sorted by name, `/>` without a space, numbers as C's `%g` (or, where `%g`
//! would change a value, its shortest exact form). Entities are sorted
//! by category then alias; bindings are written only under `Rest` entities, sorted by
//! submesh, without `None` items, with pivots only for eyes; indices are sorted, without
//! duplicates, each followed by a space; `<indices>` is left out when empty.
//!
//! The writer builds, beside the text, the typed view of what it writes, with every
//! position in that text: [`super::Document::from_fdp`] is a document made in code that
//! needs no parse of its own text.

use std::fmt::Write as _;

use super::escape_attr;
use super::model::{Attr, Attrs, Bind, Entity, Fdp, Head, IndexToken, Influence, Item, Mesh};
use crate::cfloat::format_exact_g6 as format_g6;
use crate::pos::{LineIndex, Pos};

/// The first comment of the files XFaceEd writes, which [`write_canonical`] writes too.
pub const XFACEED_TITLE: &str = "XFaceEd generated MPEG-4 FDP specification file";

/// One attribute to write: name and text.
type Pair = (&'static str, String);

/// The text being written and where its elements went. Positions are byte offsets
/// (`Pos::offset`) until [`Canonical::finish`] gives them their lines and columns.
struct Canonical {
    out: String,
}

/// A position known by its byte offset only, until [`Canonical::finish`].
fn at(offset: usize) -> Pos {
    Pos::new(0, 0, offset as u64)
}

impl Canonical {
    /// Writes one element with its attributes, sorted by name, and gives them as the
    /// parser would read them back.
    fn element(&mut self, indent: usize, name: &str, mut attrs: Vec<Pair>, close: bool) -> Attrs {
        attrs.sort_by(|a, b| a.0.cmp(b.0));
        self.out.push_str(&" ".repeat(indent));
        let pos = at(self.out.len());
        self.out.push('<');
        self.out.push_str(name);
        let mut list = Vec::with_capacity(attrs.len());
        for (k, v) in attrs {
            let _ = write!(self.out, " {k}=\"");
            let start = self.out.len();
            self.out.push_str(&escape_attr(&v));
            list.push(Attr {
                name: k.to_owned(),
                // XML reads tabs and line breaks in an attribute as spaces.
                value: v.replace(['\t', '\n', '\r'], " "),
                span: start..self.out.len(),
                pos: at(start),
            });
            self.out.push('"');
        }
        self.out.push_str(if close { "/>\n" } else { ">\n" });
        Attrs { pos, list }
    }

    fn push(&mut self, text: &str) {
        self.out.push_str(text);
    }

    /// The text, and the view with every position as line, column and offset.
    fn finish(self, mut view: Fdp) -> (String, Fdp) {
        let text = self.out;
        let lines = LineIndex::new(&text);
        let pos = |p: &mut Pos| *p = lines.pos(&text, usize::try_from(p.offset).unwrap_or(0));
        let attrs = |a: &mut Attrs| {
            pos(&mut a.pos);
            for attr in &mut a.list {
                pos(&mut attr.pos);
            }
        };
        let head = &mut view.head;
        pos(&mut head.pos);
        for a in [
            &mut head.file,
            &mut head.fapu,
            &mut head.translation,
            &mut head.rotation,
        ]
        .into_iter()
        .flatten()
        {
            attrs(a);
        }
        pos(&mut view.source_pos);
        for e in &mut view.entities {
            attrs(&mut e.attrs);
            for m in &mut e.meshes {
                attrs(&mut m.attrs);
            }
            for b in &mut e.binds {
                attrs(&mut b.attrs);
            }
        }
        for item in &mut view.items {
            attrs(&mut item.attrs);
            // An `<indices>` line is ASCII from its first index on: columns follow bytes.
            if let Some(first) = item.indices.first().map(|t| t.pos) {
                let first = lines.pos(&text, usize::try_from(first.offset).unwrap_or(0));
                for t in &mut item.indices {
                    let ahead = t.pos.offset - first.offset;
                    t.pos = Pos::new(
                        first.line,
                        first.column + u32::try_from(ahead).unwrap_or(u32::MAX),
                        t.pos.offset,
                    );
                }
            }
            for inf in &mut item.influences {
                attrs(&mut inf.attrs);
            }
        }
        (text, view)
    }
}

/// A number attribute: reformatted as `%g` when it is a number, kept as written otherwise.
fn num(attrs: Option<&Attrs>, name: &str) -> String {
    match attrs.and_then(|a| a.value(name)) {
        Some(v) => v
            .trim()
            .parse::<f32>()
            .map(format_g6)
            .unwrap_or_else(|_| v.to_owned()),
        None => "0".to_owned(),
    }
}

/// Writes `fdp` in the canonical layout.
pub fn write_canonical(fdp: &Fdp) -> String {
    canonical(fdp, XFACEED_TITLE).0
}

/// Writes `fdp` in the canonical layout with `title` as its first comment (which the
/// caller has checked to be a valid XML comment), and gives the typed view of that text.
pub(crate) fn canonical(fdp: &Fdp, title: &str) -> (String, Fdp) {
    let mut w = Canonical { out: String::new() };
    let mut view = Fdp::default();
    w.push("<?xml version=\"1.0\" encoding=\"UTF-8\" standalone=\"no\" ?>\n<xfdp>\n\n");
    let _ = write!(w.out, "  <!--{title}-->\n\n");
    w.push("  <!--Header information for the model-->\n\n");
    w.push("  ");
    let mut head = Head {
        pos: at(w.out.len()),
        ..Head::default()
    };
    w.push("<head>\n");
    w.push("    <!--Version of the FDP specification file (this file)-->\n");
    head.file = Some(w.element(4, "file", vec![("version", "0.2".to_owned())], true));
    w.push("    <!--FAPU (Facial Animation Parameter Units) for the model-->\n");
    let fapu = fdp.head.fapu.as_ref();
    head.fapu = Some(
        w.element(
            4,
            "fapu",
            ["ENS0", "ES0", "IRISD0", "MNS0", "MW0"]
                .iter()
                .map(|n| (*n, num(fapu, n)))
                .collect(),
            true,
        ),
    );
    w.push("    <!--Global Translation info for the whole face-->\n");
    let tr = fdp.head.translation.as_ref();
    head.translation = Some(w.element(
        4,
        "translation",
        ["x", "y", "z"].iter().map(|n| (*n, num(tr, n))).collect(),
        true,
    ));
    w.push("    <!--Global Rotation info for the whole face-->\n");
    let rot = fdp.head.rotation.as_ref();
    head.rotation = Some(
        w.element(
            4,
            "rotation",
            ["axis_angle", "axis_x", "axis_y", "axis_z"]
                .iter()
                .map(|n| (*n, num(rot, n)))
                .collect(),
            true,
        ),
    );
    view.head = head;
    w.push("  </head>\n\n");
    w.push("  <!--3D model files (mesh) configuration-->\n\n");

    let mut entities: Vec<_> = fdp.entities.iter().collect();
    entities.sort_by(|a, b| (a.category(), a.alias()).cmp(&(b.category(), b.alias())));
    w.push("  ");
    view.source_pos = at(w.out.len());
    if entities.is_empty() {
        w.push("<source/>\n");
    } else {
        w.push("<source>\n");
        for e in entities {
            let attrs = vec![
                ("alias", e.alias().to_owned()),
                ("category", e.category().to_owned()),
            ];
            let mut binds: Vec<_> = if e.alias() == "Rest" {
                e.binds.iter().filter(|b| b.item() != "None").collect()
            } else {
                Vec::new()
            };
            binds.sort_by(|a, b| a.submesh().cmp(b.submesh()));
            if e.meshes.is_empty() && binds.is_empty() {
                let attrs = w.element(4, "entity", attrs, true);
                view.entities.push(Entity {
                    attrs,
                    ..Entity::default()
                });
                continue;
            }
            let mut entity = Entity {
                attrs: w.element(4, "entity", attrs, false),
                ..Entity::default()
            };
            for m in &e.meshes {
                let attrs = w.element(
                    6,
                    "mesh",
                    vec![
                        ("file", m.file().to_owned()),
                        ("format", m.format().to_owned()),
                    ],
                    true,
                );
                entity.meshes.push(Mesh { attrs });
            }
            for b in binds {
                let mut a = vec![
                    ("item", b.item().to_owned()),
                    ("submesh", b.submesh().to_owned()),
                ];
                if matches!(b.item(), "LeftEye" | "RightEye") {
                    let p = b.pivot().unwrap_or([0.0; 3]);
                    a.extend([
                        ("pivotX", format_g6(p[0])),
                        ("pivotY", format_g6(p[1])),
                        ("pivotZ", format_g6(p[2])),
                    ]);
                }
                let attrs = w.element(6, "bind", a, true);
                entity.binds.push(Bind { attrs });
            }
            view.entities.push(entity);
            w.push("    </entity>\n");
        }
        w.push("  </source>\n");
    }

    for item in &fdp.items {
        w.push("\n");
        let attrs = vec![
            ("affects", item.affects().to_owned()),
            (
                "index",
                item.index()
                    .map_or_else(|| "0".to_owned(), |i| i.to_string()),
            ),
            ("name", item.name().unwrap_or("").to_owned()),
        ];
        let zone = item.zone();
        if zone.is_empty() && item.influences.is_empty() {
            let attrs = w.element(2, "fdp", attrs, true);
            view.items.push(Item {
                attrs,
                ..Item::default()
            });
            continue;
        }
        let mut written = Item {
            attrs: w.element(2, "fdp", attrs, false),
            ..Item::default()
        };
        if !zone.is_empty() {
            w.push("    <indices>");
            let start = w.out.len();
            for i in zone {
                let text = i.to_string();
                written.indices.push(IndexToken {
                    value: Some(i),
                    pos: at(w.out.len()),
                    text: text.clone(),
                });
                w.push(&text);
                w.push(" ");
            }
            written.indices_span = Some(start..w.out.len());
            w.push("</indices>\n");
        }
        for inf in &item.influences {
            let fap = inf.fap_slot().map_or_else(
                || inf.attrs.value("fap").unwrap_or("0").to_owned(),
                |s| s.to_string(),
            );
            let weight = inf.weight().map_or_else(
                || inf.attrs.value("weight").unwrap_or("0").to_owned(),
                format_g6,
            );
            let kind = inf.attrs.value("type").unwrap_or("").to_owned();
            let attrs = w.element(
                4,
                "influence",
                vec![("fap", fap), ("type", kind), ("weight", weight)],
                true,
            );
            written.influences.push(Influence { attrs });
        }
        view.items.push(written);
        w.push("  </fdp>\n");
    }
    w.push("\n</xfdp>\n");
    w.finish(view)
}
