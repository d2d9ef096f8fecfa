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
