//! Property tests of the `.fdp` codec: write_canonical → parse preserves the model, and
//! edits survive to_string → parse while everything else stays as it was.

use fap_format::Pos;
use fap_format::fdp::{
    self, Attr, Attrs, Bind, Document, Entity, Fdp, IndexToken, Influence, Item, Mesh,
};
use proptest::prelude::*;

fn attrs(pairs: &[(&str, String)]) -> Attrs {
    Attrs {
        pos: Pos::default(),
        list: pairs
            .iter()
            .map(|(n, v)| Attr {
                name: (*n).to_owned(),
                value: v.clone(),
                span: 0..0,
                pos: Pos::default(),
            })
            .collect(),
    }
}

/// Text that survives XML attribute round trips (escapes included, no control characters).
fn text() -> impl Strategy<Value = String> {
    "[A-Za-z0-9_.,&<>\"' -]{0,12}"
}

fn number() -> impl Strategy<Value = f32> {
    prop_oneof![
        (-1000i32..1000).prop_map(|v| v as f32 / 10.0),
        -1.0f32..1.0,
        Just(0.0f32),
        Just(69.0f32)
    ]
}

fn fdp_model() -> impl Strategy<Value = Fdp> {
    let influence = (
        0u8..68,
        prop::sample::select(vec![
            "RaisedCosInfluenceSph",
            "RaisedCosInfluenceWaveX",
            "RaisedCosInfluenceWaveY",
            "RaisedCosInfluenceWaveZ",
        ]),
        number(),
    );
    let item = (
        "[0-9]{1,2}\\.[0-9]{1,2}",
        0u32..100_000,
        text(),
        prop::collection::vec(0u32..100_000, 0..20),
        prop::collection::vec(influence, 0..4),
    );
    let entity = (
        text(),
        text(),
        prop::collection::vec((text(), text()), 0..3),
        prop::collection::vec(
            (
                text(),
                prop::sample::select(vec!["Hair", "LeftEye", "RightEye", "Tongue"]),
                number(),
            ),
            0..3,
        ),
    );
    (
        prop::collection::vec(number(), 5),
        prop::collection::vec(number(), 3),
        prop::collection::vec(number(), 4),
        prop::collection::vec(entity, 0..4),
        prop::collection::vec(item, 0..6),
    )
        .prop_map(|(fapu, tr, rot, entities, items)| {
            let mut f = Fdp::default();
            f.head.fapu = Some(attrs(&[
                ("ES0", fapu[0].to_string()),
                ("IRISD0", fapu[1].to_string()),
                ("ENS0", fapu[2].to_string()),
                ("MNS0", fapu[3].to_string()),
                ("MW0", fapu[4].to_string()),
            ]));
            f.head.translation = Some(attrs(&[
                ("x", tr[0].to_string()),
                ("y", tr[1].to_string()),
                ("z", tr[2].to_string()),
            ]));
            f.head.rotation = Some(attrs(&[
                ("axis_x", rot[0].to_string()),
                ("axis_y", rot[1].to_string()),
                ("axis_z", rot[2].to_string()),
                ("axis_angle", rot[3].to_string()),
            ]));
            f.entities = entities
                .into_iter()
                .enumerate()
                .map(|(k, (alias, category, meshes, binds))| Entity {
                    attrs: attrs(&[
                        ("alias", if k == 0 { "Rest".to_owned() } else { alias }),
                        ("category", category),
                    ]),
                    meshes: meshes
                        .into_iter()
                        .map(|(file, format)| Mesh {
                            attrs: attrs(&[("file", file), ("format", format)]),
                        })
                        .collect(),
                    binds: binds
                        .into_iter()
                        .map(|(sub, item, p)| {
                            let mut a = vec![("submesh", sub), ("item", item.to_owned())];
                            if item.ends_with("Eye") {
                                a.extend([
                                    ("pivotX", p.to_string()),
                                    ("pivotY", (-p).to_string()),
                                    ("pivotZ", "1".to_owned()),
                                ]);
                            }
                            Bind { attrs: attrs(&a) }
                        })
                        .collect(),
                })
                .collect();
            f.items = items
                .into_iter()
                .map(|(name, index, affects, zone, infl)| Item {
                    attrs: attrs(&[
                        ("name", name),
                        ("index", index.to_string()),
                        ("affects", affects),
                    ]),
                    indices: zone
                        .iter()
                        .map(|z| IndexToken {
                            text: z.to_string(),
                            value: Some(*z),
                            pos: Pos::default(),
                        })
                        .collect(),
                    indices_span: None,
                    influences: infl
                        .into_iter()
                        .map(|(slot, kind, w)| Influence {
                            attrs: attrs(&[
                                ("weight", w.to_string()),
                                ("fap", slot.to_string()),
                                ("type", kind.to_owned()),
                            ]),
                        })
                        .collect(),
                })
                .collect();
            f
        })
}

/// What the canonical form keeps, normalised as it writes it.
fn meaning(f: &Fdp) -> String {
    let mut entities: Vec<_> = f
        .entities
        .iter()
        .map(|e| {
            let mut binds: Vec<_> = if e.alias() == "Rest" {
                e.binds
                    .iter()
                    .filter(|b| b.item() != "None")
                    .map(|b| {
                        (
                            b.submesh().to_owned(),
                            b.item().to_owned(),
                            b.pivot().map(|p| p.map(|v| v.to_bits())),
                        )
                    })
                    .collect()
            } else {
                vec![]
            };
            binds.sort();
            let meshes: Vec<_> = e
                .meshes
                .iter()
                .map(|m| (m.file().to_owned(), m.format().to_owned()))
                .collect();
            (e.category().to_owned(), e.alias().to_owned(), meshes, binds)
        })
        .collect();
    entities.sort_by(|a, b| (&a.0, &a.1).cmp(&(&b.0, &b.1)));
    let items: Vec<_> = f
        .items
        .iter()
        .map(|i| {
            let infl: Vec<_> = i
                .influences
                .iter()
                .map(|x| (x.fap_slot(), x.kind(), x.weight().map(f32::to_bits)))
                .collect();
            (
                i.name().map(str::to_owned),
                i.index(),
                i.affects().to_owned(),
                i.zone(),
                infl,
            )
        })
        .collect();
    let fapu = f.fapu();
    format!(
        "{:?}|{:?}|{:?}|{entities:?}|{items:?}",
        [fapu.es0, fapu.irisd0, fapu.ens0, fapu.mns0, fapu.mw0],
        f.translation(),
        f.rotation()
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn canonical_write_then_parse_keeps_the_model(f in fdp_model()) {
        let text = fdp::write_canonical(&f);
        let doc = Document::parse(&text).unwrap_or_else(|e| panic!("{e}\n{text}"));
        prop_assert_eq!(doc.to_string(), text.clone(), "unedited output is the input");
        prop_assert_eq!(meaning(doc.fdp()), meaning(&f));
        prop_assert_eq!(fdp::write_canonical(doc.fdp()), text, "canonical form is a fixed point");
    }

    #[test]
    fn edits_survive_and_change_nothing_else(f in fdp_model(), w in number(), idx in 0u32..1000, zone in prop::collection::vec(0u32..1000, 1..10)) {
        let text = fdp::write_canonical(&f);
        let mut doc = Document::parse(&text).expect("valid");
        let mut expected = doc.fdp().clone();
        if let Some((i, j)) = expected.items.iter().enumerate().find_map(|(i, it)| (!it.influences.is_empty()).then_some((i, 0))) {
            doc.set_influence_weight(i, j, w).expect("exists");
            expected.items[i].influences[j].attrs.list.iter_mut().filter(|a| a.name == "weight").for_each(|a| a.value = fap_format::cfloat::format_exact_g6(w));
        }
        if !expected.items.is_empty() {
            doc.set_item_index(0, idx).expect("exists");
            expected.items[0].attrs.list.iter_mut().filter(|a| a.name == "index").for_each(|a| a.value = idx.to_string());
            if expected.items[0].indices_span.is_some() {
                doc.set_indices(0, &zone).expect("exists");
                expected.items[0].indices = zone.iter().map(|z| IndexToken { text: z.to_string(), value: Some(*z), pos: Pos::default() }).collect();
            }
        }
        doc.set_fapu(fap_format::FapuKind::Mw, w.abs() + 1.0).expect("exists");
        expected.head.fapu.as_mut().expect("fapu").list.iter_mut().filter(|a| a.name == "MW0").for_each(|a| a.value = fap_format::cfloat::format_exact_g6(w.abs() + 1.0));
        let edited = doc.to_string();
        let reread = Document::parse(&edited).unwrap_or_else(|e| panic!("{e}\n{edited}"));
        prop_assert_eq!(meaning(reread.fdp()), meaning(&expected));
        prop_assert_eq!(edited.lines().count(), text.lines().count(), "edits do not add or remove lines");
    }
}
