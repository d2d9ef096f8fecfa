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

use std::fmt::Write as _;

use super::escape_attr;
use super::model::{Attrs, Fdp};
use crate::cfloat::format_exact_g6 as format_g6;

/// One attribute to write: name and text.
type Pair = (&'static str, String);

fn element(out: &mut String, indent: usize, name: &str, mut attrs: Vec<Pair>, close: bool) {
    attrs.sort_by(|a, b| a.0.cmp(b.0));
    out.push_str(&" ".repeat(indent));
    out.push('<');
    out.push_str(name);
    for (k, v) in attrs {
        let _ = write!(out, " {k}=\"{}\"", escape_attr(&v));
    }
    out.push_str(if close { "/>\n" } else { ">\n" });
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
    let mut out = String::new();
    out.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\" standalone=\"no\" ?>\n<xfdp>\n\n");
    out.push_str("  <!--XFaceEd generated MPEG-4 FDP specification file-->\n\n");
    out.push_str("  <!--Header information for the model-->\n\n");
    out.push_str("  <head>\n");
    out.push_str("    <!--Version of the FDP specification file (this file)-->\n");
    element(
        &mut out,
        4,
        "file",
        vec![("version", "0.2".to_owned())],
        true,
    );
    out.push_str("    <!--FAPU (Facial Animation Parameter Units) for the model-->\n");
    let fapu = fdp.head.fapu.as_ref();
    element(
        &mut out,
        4,
        "fapu",
        ["ENS0", "ES0", "IRISD0", "MNS0", "MW0"]
            .iter()
            .map(|n| (*n, num(fapu, n)))
            .collect(),
        true,
    );
    out.push_str("    <!--Global Translation info for the whole face-->\n");
    let tr = fdp.head.translation.as_ref();
    element(
        &mut out,
        4,
        "translation",
        ["x", "y", "z"].iter().map(|n| (*n, num(tr, n))).collect(),
        true,
    );
    out.push_str("    <!--Global Rotation info for the whole face-->\n");
    let rot = fdp.head.rotation.as_ref();
    element(
        &mut out,
        4,
        "rotation",
        ["axis_angle", "axis_x", "axis_y", "axis_z"]
            .iter()
            .map(|n| (*n, num(rot, n)))
            .collect(),
        true,
    );
    out.push_str("  </head>\n\n");
    out.push_str("  <!--3D model files (mesh) configuration-->\n\n");

    let mut entities: Vec<_> = fdp.entities.iter().collect();
    entities.sort_by(|a, b| (a.category(), a.alias()).cmp(&(b.category(), b.alias())));
    if entities.is_empty() {
        out.push_str("  <source/>\n");
    } else {
        out.push_str("  <source>\n");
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
                element(&mut out, 4, "entity", attrs, true);
                continue;
            }
            element(&mut out, 4, "entity", attrs, false);
            for m in &e.meshes {
                element(
                    &mut out,
                    6,
                    "mesh",
                    vec![
                        ("file", m.file().to_owned()),
                        ("format", m.format().to_owned()),
                    ],
                    true,
                );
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
                element(&mut out, 6, "bind", a, true);
            }
            out.push_str("    </entity>\n");
        }
        out.push_str("  </source>\n");
    }

    for item in &fdp.items {
        out.push('\n');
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
            element(&mut out, 2, "fdp", attrs, true);
            continue;
        }
        element(&mut out, 2, "fdp", attrs, false);
        if !zone.is_empty() {
            out.push_str("    <indices>");
            for i in zone {
                let _ = write!(out, "{i} ");
            }
            out.push_str("</indices>\n");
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
            element(
                &mut out,
                4,
                "influence",
                vec![("fap", fap), ("type", kind), ("weight", weight)],
                true,
            );
        }
        out.push_str("  </fdp>\n");
    }
    out.push_str("\n</xfdp>\n");
    out
}
