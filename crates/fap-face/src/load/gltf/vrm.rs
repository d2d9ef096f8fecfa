//! VRM expressions bound to morph targets by index: VRM 0.x's
//! `extensions.VRM.blendShapeMaster.blendShapeGroups` and VRM 1.0's
//! `extensions.VRMC_vrm.expressions`.

use std::collections::BTreeMap;

use gltf::json::Value;

use super::names::Shape;

/// The VRM binds: `(mesh, target) -> [(expression, weight 0..1)]`.
pub(crate) type Binds = BTreeMap<(usize, usize), Vec<(Shape, f32)>>;

/// The VRM binds of a document (empty when it has none). Binds naming a mesh, node or
/// target that does not exist are left out (the targets are checked when read).
pub(crate) fn binds(json: &[u8], doc: &gltf::Document) -> Binds {
    let mut out = Binds::new();
    if !json.windows(3).any(|w| w == b"VRM") {
        return out;
    }
    let Ok(root) = gltf::json::deserialize::from_slice::<Value>(json) else {
        return out;
    };
    let ext = &root["extensions"];
    let index = |v: &Value| v.as_u64().and_then(|i| usize::try_from(i).ok());
    // VRM 0.x: weights 0..100, binds by mesh.
    if let Some(groups) = ext["VRM"]["blendShapeMaster"]["blendShapeGroups"].as_array() {
        for g in groups {
            let shape = g["presetName"]
                .as_str()
                .and_then(Shape::from_vrm0_preset)
                .or_else(|| g["name"].as_str().and_then(Shape::from_vrm0_preset));
            let (Some(shape), Some(binds)) = (shape, g["binds"].as_array()) else {
                continue;
            };
            for b in binds {
                if let (Some(mesh), Some(target)) = (index(&b["mesh"]), index(&b["index"])) {
                    let w = b["weight"].as_f64().unwrap_or(100.0) as f32 / 100.0;
                    add(&mut out, mesh, target, shape, w);
                }
            }
        }
    }
    // VRM 1.0: weights 0..1, binds by node.
    let expressions = &ext["VRMC_vrm"]["expressions"];
    for group in ["preset", "custom"] {
        let Some(map) = expressions[group].as_object() else {
            continue;
        };
        for (name, e) in map {
            let (Some(shape), Some(binds)) = (
                Shape::from_vrm0_preset(name),
                e["morphTargetBinds"].as_array(),
            ) else {
                continue;
            };
            for b in binds {
                let mesh = index(&b["node"])
                    .and_then(|n| doc.nodes().nth(n))
                    .and_then(|n| n.mesh())
                    .map(|m| m.index());
                if let (Some(mesh), Some(target)) = (mesh, index(&b["index"])) {
                    let w = b["weight"].as_f64().unwrap_or(1.0) as f32;
                    add(&mut out, mesh, target, shape, w);
                }
            }
        }
    }
    out
}

fn add(out: &mut Binds, mesh: usize, target: usize, shape: Shape, w: f32) {
    if w.is_finite() && w != 0.0 {
        out.entry((mesh, target))
            .or_default()
            .push((shape, w.clamp(-1.0, 1.0)));
    }
}
