//! Checking what an `.fdp` file means, beyond what the parser requires: every finding with
//! its line and column.

use std::collections::HashMap;

use super::Document;
use super::model::{Attr, Item};
use crate::diagnostic::{Diagnostic, Severity};
use crate::pos::Pos;

/// What validation needs to know about a loaded mesh.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MeshInfo {
    /// The mesh name as `affects` and `submesh` use it (`song_head-FACES`, `alice.wrl_3`).
    pub name: String,
    /// Its vertex count.
    pub vertices: usize,
}

fn diag(severity: Severity, pos: Pos, code: &'static str, message: String) -> Diagnostic {
    Diagnostic {
        severity,
        pos,
        code,
        message,
    }
}

fn item_label(item: &Item) -> String {
    format!(
        "feature point {} on `{}`",
        item.name().unwrap_or("?"),
        item.affects()
    )
}

fn attr_pos(attr: Option<&Attr>, fallback: Pos) -> Pos {
    attr.map_or(fallback, |a| a.pos)
}

/// Checks the document on its own. Findings are in document order.
pub fn validate(doc: &Document) -> Vec<Diagnostic> {
    let fdp = doc.fdp();
    let mut out = Vec::new();
    use Severity::{Error as E, Warning as W};

    match &fdp.head.fapu {
        None => out.push(diag(
            W,
            fdp.head.pos,
            "no-fapu",
            "there is no <fapu>: every FAP will be scaled by 0 and move nothing".to_owned(),
        )),
        Some(fapu) => {
            for name in ["ES0", "IRISD0", "ENS0", "MNS0", "MW0"] {
                match fapu.get(name) {
                    None => out.push(diag(
                        W,
                        fapu.pos,
                        "fapu-missing",
                        format!("<fapu> has no {name}; the FAPs it scales will move nothing"),
                    )),
                    Some(a) => match a.value.trim().parse::<f32>() {
                        Ok(v) if v.is_finite() && v > 0.0 => {}
                        _ => out.push(diag(
                            E,
                            a.pos,
                            "bad-fapu",
                            format!("{name} is `{}`; expected a positive distance", a.value),
                        )),
                    },
                }
            }
        }
    }
    for (element, attrs, names) in [
        ("translation", &fdp.head.translation, &["x", "y", "z"][..]),
        (
            "rotation",
            &fdp.head.rotation,
            &["axis_x", "axis_y", "axis_z", "axis_angle"][..],
        ),
    ] {
        if let Some(attrs) = attrs {
            for n in names {
                if let Some(a) = attrs.get(n)
                    && !a.value.trim().parse::<f32>().is_ok_and(f32::is_finite)
                {
                    out.push(diag(
                        E,
                        a.pos,
                        "bad-number",
                        format!("<{element}> {n} is `{}`; expected a number", a.value),
                    ));
                }
            }
        }
    }

    if fdp.rest().is_none() {
        out.push(diag(
            W,
            fdp.source_pos,
            "no-rest",
            "no <entity alias=\"Rest\">: there is no face to render".to_owned(),
        ));
    }
    for e in &fdp.entities {
        if e.meshes.is_empty() {
            out.push(diag(
                W,
                e.attrs.pos,
                "entity-without-mesh",
                format!("entity `{}` has no <mesh>", e.alias()),
            ));
        }
        for m in &e.meshes {
            if m.file().is_empty() {
                out.push(diag(
                    E,
                    m.attrs.pos,
                    "mesh-without-file",
                    "<mesh> has no file".to_owned(),
                ));
            }
        }
        for b in &e.binds {
            if b.pivot().is_some() && !matches!(b.item(), "LeftEye" | "RightEye") {
                out.push(diag(
                    W,
                    b.attrs.pos,
                    "pivot-ignored",
                    format!(
                        "a pivot on `{}`; Xface reads pivots only for LeftEye and RightEye",
                        b.item()
                    ),
                ));
            }
            for n in ["pivotX", "pivotY", "pivotZ"] {
                if let Some(a) = b.attrs.get(n)
                    && !a.value.trim().parse::<f32>().is_ok_and(f32::is_finite)
                {
                    out.push(diag(
                        E,
                        a.pos,
                        "bad-number",
                        format!("{n} is `{}`; expected a number", a.value),
                    ));
                }
            }
        }
    }

    let mut seen: HashMap<(String, String), Pos> = HashMap::new();
    for item in &fdp.items {
        let name = item.name().unwrap_or("");
        let name_pos = attr_pos(item.attrs.get("name"), item.attrs.pos);
        if item.feature_point().is_none() {
            out.push(diag(
                W,
                name_pos,
                "unknown-feature-point",
                format!("`{name}` is not one of the 84 MPEG-4 feature points"),
            ));
        }
        if let Some(first) =
            seen.insert((name.to_owned(), item.affects().to_owned()), item.attrs.pos)
        {
            out.push(diag(
                E,
                item.attrs.pos,
                "duplicate-feature-point",
                format!(
                    "{} is defined again (first at line {})",
                    item_label(item),
                    first.line
                ),
            ));
        }
        match item.attrs.get("affects") {
            None => out.push(diag(
                W,
                item.attrs.pos,
                "no-affects",
                format!("feature point {name} has no `affects` mesh: it deforms nothing"),
            )),
            Some(a) if a.value.is_empty() => out.push(diag(
                W,
                a.pos,
                "no-affects",
                format!("feature point {name} has an empty `affects`: it deforms nothing"),
            )),
            Some(_) => {}
        }
        match item.attrs.get("index") {
            None => out.push(diag(
                W,
                item.attrs.pos,
                "no-index",
                format!("feature point {name} has no `index`; Xface uses vertex 0"),
            )),
            Some(a) if item.index().is_none() => {
                out.push(diag(
                    E,
                    a.pos,
                    "bad-index",
                    format!("the index `{}` is not a vertex number", a.value),
                ));
            }
            Some(a) => {
                let zone = item.zone();
                let idx = item.index().unwrap_or(0);
                if !zone.is_empty() && zone.binary_search(&idx).is_err() {
                    out.push(diag(W, a.pos, "pivot-outside-zone", format!("the control vertex {idx} of feature point {name} is not in its own zone, so it does not move")));
                }
            }
        }
        for t in &item.indices {
            if t.value.is_none() {
                out.push(diag(
                    E,
                    t.pos,
                    "bad-index",
                    format!("`{}` in <indices> is not a vertex number", t.text),
                ));
            }
        }
        for inf in &item.influences {
            let a = &inf.attrs;
            if inf.kind().is_none() {
                let v = a.value("type").unwrap_or("");
                out.push(diag(E, attr_pos(a.get("type"), a.pos), "unknown-influence-type", format!("unknown influence type `{v}`; Xface drops it (expected RaisedCosInfluenceSph, WaveX, WaveY or WaveZ)")));
            }
            let fap_pos = attr_pos(a.get("fap"), a.pos);
            match inf.fap_slot() {
                None => out.push(diag(
                    E,
                    fap_pos,
                    "bad-fap",
                    format!(
                        "fap `{}` is not a FAP slot (0-based: FAP number − 1)",
                        a.value("fap").unwrap_or("")
                    ),
                )),
                Some(s) if !(0..68).contains(&s) => out.push(diag(
                    E,
                    fap_pos,
                    "fap-out-of-range",
                    format!("fap slot {s} is outside 0..67 (Xface reads past its FAP table)"),
                )),
                Some(s) if s < 2 => out.push(diag(
                    W,
                    fap_pos,
                    "high-level-fap",
                    format!("fap slot {s} is FAP {}, which moves no vertex", s + 1),
                )),
                Some(_) => {}
            }
            let w_pos = attr_pos(a.get("weight"), a.pos);
            match inf.weight() {
                Some(w) if w.is_finite() => {}
                _ => out.push(diag(
                    E,
                    w_pos,
                    "bad-weight",
                    format!(
                        "weight `{}` is not a finite number",
                        a.value("weight").unwrap_or("")
                    ),
                )),
            }
        }
    }
    out.sort_by_key(|d| (d.pos.line, d.pos.column));
    out
}

/// Checks the document against the meshes it names: `affects` and `submesh` must name a
/// mesh, and every vertex index must exist in it. Includes [`validate`]'s findings.
pub fn validate_with_meshes(doc: &Document, meshes: &[MeshInfo]) -> Vec<Diagnostic> {
    let mut out = validate(doc);
    let by_name: HashMap<&str, usize> = meshes
        .iter()
        .map(|m| (m.name.as_str(), m.vertices))
        .collect();
    let names = || {
        let mut n: Vec<&str> = meshes.iter().map(|m| m.name.as_str()).collect();
        n.sort_unstable();
        n.join(", ")
    };
    use Severity::{Error as E, Warning as W};
    for item in &doc.fdp().items {
        let affects = item.affects();
        if affects.is_empty() {
            continue;
        }
        let Some(&count) = by_name.get(affects) else {
            let pos = attr_pos(item.attrs.get("affects"), item.attrs.pos);
            out.push(diag(
                E,
                pos,
                "unknown-mesh",
                format!(
                    "`affects` names `{affects}`, which is no mesh of this face (meshes: {})",
                    names()
                ),
            ));
            continue;
        };
        if let (Some(i), Some(a)) = (item.index(), item.attrs.get("index"))
            && i as usize >= count
        {
            out.push(diag(
                E,
                a.pos,
                "index-out-of-range",
                format!("vertex {i} does not exist: `{affects}` has {count} vertices"),
            ));
        }
        let bad: Vec<_> = item
            .indices
            .iter()
            .filter(|t| t.value.is_some_and(|v| v as usize >= count))
            .collect();
        if let Some(first) = bad.first() {
            out.push(diag(E, first.pos, "index-out-of-range", format!("{} zone indices of feature point {} do not exist in `{affects}` ({count} vertices); the first is {}", bad.len(), item.name().unwrap_or("?"), first.text)));
        }
    }
    for e in &doc.fdp().entities {
        for b in &e.binds {
            if !b.submesh().is_empty() && !by_name.contains_key(b.submesh()) {
                out.push(diag(
                    W,
                    b.attrs.pos,
                    "unknown-submesh",
                    format!(
                        "<bind> names `{}`, which is no mesh of this face",
                        b.submesh()
                    ),
                ));
            }
        }
    }
    out.sort_by_key(|d| (d.pos.line, d.pos.column));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A face definition on two meshes, `face` (10 vertices) and `eye_l` (4), with one
    /// fault of each kind the mesh check finds; line 1 is the `<xfdp>` tag.
    const FDP: &str = "<xfdp><head><file version=\"0.2\"/>\
<fapu ENS0=\"1\" ES0=\"1\" IRISD0=\"1\" MNS0=\"1\" MW0=\"1\"/></head>
<source><entity alias=\"Rest\" category=\"Expression\"><mesh file=\"f.obj\" format=\"obj\"/>
<bind item=\"LeftEye\" submesh=\"eye_l\"/><bind item=\"Hair\" submesh=\"hair\"/></entity></source>
<fdp name=\"2.1\" index=\"9\" affects=\"face\"><indices>8 9</indices></fdp>
<fdp name=\"2.2\" index=\"10\" affects=\"face\"><indices>9 10 11</indices></fdp>
<fdp name=\"3.5\" index=\"0\" affects=\"nose\"><indices>0</indices></fdp>
</xfdp>
";

    fn meshes() -> Vec<MeshInfo> {
        [("face", 10), ("eye_l", 4)]
            .into_iter()
            .map(|(name, vertices)| MeshInfo {
                name: name.to_owned(),
                vertices,
            })
            .collect()
    }

    fn found(diags: &[Diagnostic]) -> Vec<(Severity, String, &'static str)> {
        diags
            .iter()
            .map(|d| (d.severity, d.pos.to_string(), d.code))
            .collect()
    }

    #[test]
    fn every_name_and_vertex_is_checked_against_the_meshes() {
        let doc = Document::parse(FDP).expect("parses");
        assert!(validate(&doc).is_empty(), "{:?}", validate(&doc));
        let diags = validate_with_meshes(&doc, &meshes());
        use Severity::{Error as E, Warning as W};
        assert_eq!(
            found(&diags),
            // A `<bind>` is placed at its tag (the second one on line 3 starts after the
            // 38 columns of the first), an attribute at its value (`index="` takes columns
            // 17-23 of line 5, `affects="` 27-35 of line 6), a zone index at its token
            // (`<indices>` ends at column 51 of line 5, then `9 `).
            [
                (W, "3:39".to_owned(), "unknown-submesh"),
                (E, "5:24".to_owned(), "index-out-of-range"),
                (E, "5:54".to_owned(), "index-out-of-range"),
                (E, "6:36".to_owned(), "unknown-mesh"),
            ],
            "{diags:#?}"
        );
        // Vertex 9 of 10 is the last one; 10 is one past it. Of the zone 9 10 11, two are
        // past the end and the first of them is reported.
        assert!(diags[1].message.contains("vertex 10 does not exist"));
        assert!(diags[1].message.contains("has 10 vertices"));
        assert!(
            diags[2]
                .message
                .starts_with("2 zone indices of feature point 2.2")
        );
        assert!(diags[2].message.ends_with("the first is 10"));
        // The unknown mesh's message lists the meshes there are, sorted.
        assert!(diags[3].message.contains("(meshes: eye_l, face)"));
    }

    #[test]
    fn the_document_findings_are_kept_and_merged_in_document_order() {
        // No <fapu> and a weight that is no number (`validate`'s findings), and a zone
        // index (12) past the end of `face` (10 vertices).
        let text = "<xfdp><head/><source/>\n<fdp name=\"2.1\" index=\"0\" affects=\"face\"><indices>0 12</indices>\
<influence fap=\"2\" type=\"RaisedCosInfluenceSph\" weight=\"x\"/></fdp></xfdp>\n";
        let doc = Document::parse(text).expect("parses");
        let alone = validate(&doc);
        assert!(alone.iter().any(|d| d.code == "no-fapu"), "{alone:#?}");
        assert!(alone.iter().any(|d| d.code == "bad-weight"), "{alone:#?}");
        let with = validate_with_meshes(&doc, &meshes());
        assert_eq!(with.len(), alone.len() + 1, "{with:#?}");
        assert!(alone.iter().all(|d| with.contains(d)));
        let zone = with
            .iter()
            .find(|d| d.code == "index-out-of-range")
            .expect("the zone index 12 is reported");
        // `<indices>` takes columns 42-50 of line 2, then `0 `, then `12`.
        assert_eq!(zone.pos.to_string(), "2:53");
        let order: Vec<_> = with.iter().map(|d| (d.pos.line, d.pos.column)).collect();
        assert!(order.is_sorted(), "{order:?}");
    }

    #[test]
    fn a_face_whose_names_and_vertices_all_exist_adds_nothing() {
        let text = FDP
            .replace("submesh=\"hair\"", "submesh=\"face\"")
            .replace("index=\"10\"", "index=\"3\"")
            .replace("9 10 11", "1 2 3")
            .replace("affects=\"nose\"", "affects=\"eye_l\"");
        let doc = Document::parse(&text).expect("parses");
        assert_eq!(validate_with_meshes(&doc, &meshes()), validate(&doc));
        assert!(validate(&doc).is_empty());
    }

    #[test]
    fn items_and_bindings_that_name_no_mesh_are_not_checked_against_one() {
        // A point with no `affects` and a <bind> with no submesh: nothing to look up. With
        // no meshes at all, a named one is unknown and the list of meshes is empty.
        let text = "<xfdp><head><fapu ENS0=\"1\" ES0=\"1\" IRISD0=\"1\" MNS0=\"1\" MW0=\"1\"/></head>\n\
<source><entity alias=\"Rest\"><bind item=\"Hair\"/></entity></source>\n\
<fdp name=\"2.1\" index=\"99\"><indices>99</indices></fdp>\n\
<fdp name=\"2.2\" index=\"0\" affects=\"face\"><indices>0</indices></fdp>\n</xfdp>\n";
        let doc = Document::parse(text).expect("parses");
        assert_eq!(validate_with_meshes(&doc, &meshes()), validate(&doc));
        let diags = validate_with_meshes(&doc, &[]);
        let added: Vec<_> = diags
            .iter()
            .filter(|d| !validate(&doc).contains(d))
            .collect();
        assert_eq!(added.len(), 1, "{diags:#?}");
        assert_eq!(added[0].code, "unknown-mesh");
        assert_eq!(added[0].severity, Severity::Error);
        assert_eq!(added[0].pos.line, 4);
        assert!(
            added[0].message.ends_with("(meshes: )"),
            "{}",
            added[0].message
        );
    }
}
