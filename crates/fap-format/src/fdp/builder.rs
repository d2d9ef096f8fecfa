//! Building an [`Fdp`] in code, for faces made by programs (the built-in face of
//! `fap-face`), to be written with [`super::write_canonical`].

use super::model::{
    Attr, Attrs, Bind, Entity, Fdp, Head, IndexToken, Influence, InfluenceType, Item, Mesh,
};
use crate::cfloat::format_g6;
use crate::pos::Pos;
use crate::tables::faps::FapId;
use crate::tables::fapu::Fapu;

/// Attributes made in code: no place in any source.
fn attrs(list: Vec<(&str, String)>) -> Attrs {
    Attrs {
        pos: Pos::default(),
        list: list
            .into_iter()
            .map(|(name, value)| Attr {
                name: name.to_owned(),
                value,
                span: 0..0,
                pos: Pos::default(),
            })
            .collect(),
    }
}

/// A feature point's `<fdp>` item: where it is, the vertices it moves, and the FAPs that
/// move it.
#[derive(Clone, Debug, PartialEq)]
pub struct PointSpec<'a> {
    /// The MPEG-4 name (`2.1`).
    pub name: &'a str,
    /// The mesh it is on (`affects`).
    pub mesh: &'a str,
    /// Its vertex in that mesh.
    pub vertex: u32,
    /// Its influence zone: the vertices it moves.
    pub zone: &'a [u32],
    /// Its influences: FAP, function, weight.
    pub influences: &'a [(FapId, InfluenceType, f32)],
}

/// Builds an [`Fdp`]: the head (FAPU, placement), the `Rest` entity's meshes and bindings,
/// and the feature points, in the order given.
///
/// ```
/// use fap_format::fdp::{FdpBuilder, InfluenceType, PointSpec, write_canonical};
/// use fap_format::{FapId, Fapu};
/// let open_jaw = FapId::from_name("open_jaw").expect("a FAP");
/// let fdp = FdpBuilder::new()
///     .fapu(&Fapu { irisd0: 12.0, es0: 60.0, ens0: 40.0, mns0: 30.0, mw0: 50.0 })
///     .rest_mesh("face.obj", "obj")
///     .point(&PointSpec {
///         name: "2.1",
///         mesh: "face",
///         vertex: 7,
///         zone: &[6, 7, 8],
///         influences: &[(open_jaw, InfluenceType::Sph, 1.0)],
///     })
///     .build();
/// assert_eq!(fdp.items[0].zone(), [6, 7, 8]);
/// assert!(write_canonical(&fdp).contains("<fdp affects=\"face\" index=\"7\" name=\"2.1\">"));
/// ```
#[derive(Clone, Debug)]
pub struct FdpBuilder {
    fdp: Fdp,
}

impl Default for FdpBuilder {
    fn default() -> Self {
        FdpBuilder::new()
    }
}

impl FdpBuilder {
    /// An empty face definition: file version 0.2, no translation or rotation, FAPU 0.
    pub fn new() -> FdpBuilder {
        let zero =
            |names: &[&'static str]| attrs(names.iter().map(|n| (*n, "0".to_owned())).collect());
        FdpBuilder {
            fdp: Fdp {
                head: Head {
                    pos: Pos::default(),
                    file: Some(attrs(vec![("version", "0.2".to_owned())])),
                    model: None,
                    fapu: Some(zero(&["ENS0", "ES0", "IRISD0", "MNS0", "MW0"])),
                    translation: Some(zero(&["x", "y", "z"])),
                    rotation: Some(zero(&["axis_angle", "axis_x", "axis_y", "axis_z"])),
                },
                ..Fdp::default()
            },
        }
    }

    /// Sets the five FAPU distances.
    pub fn fapu(mut self, f: &Fapu) -> Self {
        self.fdp.head.fapu = Some(attrs(vec![
            ("ENS0", format_g6(f.ens0)),
            ("ES0", format_g6(f.es0)),
            ("IRISD0", format_g6(f.irisd0)),
            ("MNS0", format_g6(f.mns0)),
            ("MW0", format_g6(f.mw0)),
        ]));
        self
    }

    /// Sets the global translation.
    pub fn translation(mut self, [x, y, z]: [f32; 3]) -> Self {
        self.fdp.head.translation = Some(attrs(vec![
            ("x", format_g6(x)),
            ("y", format_g6(y)),
            ("z", format_g6(z)),
        ]));
        self
    }

    /// Sets the global rotation: an axis and an angle (radians).
    pub fn rotation(mut self, [x, y, z]: [f32; 3], angle: f32) -> Self {
        self.fdp.head.rotation = Some(attrs(vec![
            ("axis_angle", format_g6(angle)),
            ("axis_x", format_g6(x)),
            ("axis_y", format_g6(y)),
            ("axis_z", format_g6(z)),
        ]));
        self
    }

    fn rest(&mut self) -> &mut Entity {
        if let Some(k) = self.fdp.entities.iter().position(|e| e.alias() == "Rest") {
            return &mut self.fdp.entities[k];
        }
        self.fdp.entities.push(Entity {
            attrs: attrs(vec![
                ("alias", "Rest".to_owned()),
                ("category", "Expression".to_owned()),
            ]),
            ..Entity::default()
        });
        let last = self.fdp.entities.len() - 1;
        &mut self.fdp.entities[last]
    }

    /// Adds a mesh file of the rendered face (`format`: `obj` or `wrl`).
    pub fn rest_mesh(mut self, file: &str, format: &str) -> Self {
        self.rest().meshes.push(Mesh {
            attrs: attrs(vec![
                ("file", file.to_owned()),
                ("format", format.to_owned()),
            ]),
        });
        self
    }

    /// Binds a mesh as a part (`LeftEye`, `RightEye`, `Hair`, ...); eyes have a pivot.
    pub fn bind(mut self, item: &str, submesh: &str, pivot: Option<[f32; 3]>) -> Self {
        let mut list = vec![("item", item.to_owned()), ("submesh", submesh.to_owned())];
        if let Some([x, y, z]) = pivot {
            list.extend([
                ("pivotX", format_g6(x)),
                ("pivotY", format_g6(y)),
                ("pivotZ", format_g6(z)),
            ]);
        }
        self.rest().binds.push(Bind { attrs: attrs(list) });
        self
    }

    /// Adds a feature point.
    pub fn point(mut self, p: &PointSpec<'_>) -> Self {
        self.fdp.items.push(Item {
            attrs: attrs(vec![
                ("affects", p.mesh.to_owned()),
                ("index", p.vertex.to_string()),
                ("name", p.name.to_owned()),
            ]),
            indices: p
                .zone
                .iter()
                .map(|&v| IndexToken {
                    text: v.to_string(),
                    value: Some(v),
                    pos: Pos::default(),
                })
                .collect(),
            indices_span: None,
            influences: p
                .influences
                .iter()
                .map(|&(fap, kind, weight)| Influence {
                    attrs: attrs(vec![
                        ("fap", (u32::from(fap.number()) - 1).to_string()),
                        ("type", kind.xml_name().to_owned()),
                        ("weight", format_g6(weight)),
                    ]),
                })
                .collect(),
        });
        self
    }

    /// The face definition.
    pub fn build(self) -> Fdp {
        self.fdp
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fdp::{Document, write_canonical};

    fn fap(name: &str) -> FapId {
        FapId::from_name(name).expect("a FAP name of Table C-1")
    }

    #[test]
    fn an_empty_builder_is_version_0_2_with_zero_fapu_and_placement() {
        let fdp = FdpBuilder::default().build();
        assert_eq!(
            fdp.head.file.as_ref().and_then(|f| f.value("version")),
            Some("0.2")
        );
        // The five FAPU are written, as 0: present, but not usable until set.
        assert_eq!(fdp.fapu(), Fapu::default());
        assert!(!fdp.has_fapu());
        assert_eq!(fdp.translation(), [0.0; 3]);
        assert_eq!(fdp.rotation(), ([0.0; 3], 0.0));
        assert!(fdp.rest().is_none() && fdp.items.is_empty());
    }

    #[test]
    fn what_is_built_is_what_the_written_file_reads_back() {
        let fapu = Fapu {
            irisd0: 1.25,
            es0: 6.5,
            ens0: 4.0,
            mns0: 3.0,
            mw0: 5.5,
        };
        let jaw = [(fap("open_jaw"), InfluenceType::Sph, 1.0)];
        let lip = [
            (fap("lower_t_midlip"), InfluenceType::Sph, 0.75),
            (fap("open_jaw"), InfluenceType::WaveY, -0.5),
        ];
        let built = FdpBuilder::new()
            .fapu(&fapu)
            .translation([1.0, -2.0, 0.5])
            .rotation([0.0, 1.0, 0.0], 0.25)
            .rest_mesh("face.obj", "obj")
            .rest_mesh("eyes.wrl", "wrl")
            .bind("LeftEye", "eye_l", Some([3.0, 4.0, 5.0]))
            .bind("Hair", "hair", None)
            .point(&PointSpec {
                name: "2.1",
                mesh: "face",
                vertex: 7,
                zone: &[6, 7, 8],
                influences: &jaw,
            })
            .point(&PointSpec {
                name: "2.3",
                mesh: "face",
                vertex: 9,
                zone: &[9],
                influences: &lip,
            })
            .build();
        let doc = Document::parse(&write_canonical(&built)).expect("the written file parses");
        for fdp in [&built, doc.fdp()] {
            assert_eq!(fdp.fapu(), fapu);
            assert!(fdp.has_fapu());
            assert_eq!(fdp.translation(), [1.0, -2.0, 0.5]);
            assert_eq!(fdp.rotation(), ([0.0, 1.0, 0.0], 0.25));
            // Both meshes and both bindings sit in the one `Rest` entity, in order.
            assert_eq!(fdp.entities.len(), 1);
            let rest = fdp.rest().expect("a Rest entity");
            assert_eq!(rest.category(), "Expression");
            let meshes: Vec<_> = rest.meshes.iter().map(|m| (m.file(), m.format())).collect();
            assert_eq!(meshes, [("face.obj", "obj"), ("eyes.wrl", "wrl")]);
            let binds: Vec<_> = rest
                .binds
                .iter()
                .map(|b| (b.item(), b.submesh(), b.pivot()))
                .collect();
            assert_eq!(
                binds,
                [
                    ("LeftEye", "eye_l", Some([3.0, 4.0, 5.0])),
                    ("Hair", "hair", None)
                ]
            );
            // Feature points in the order given, FAPs written as 0-based slots.
            let points: Vec<_> = fdp
                .items
                .iter()
                .map(|i| (i.name(), i.affects(), i.index(), i.zone()))
                .collect();
            assert_eq!(
                points,
                [
                    (Some("2.1"), "face", Some(7), vec![6, 7, 8]),
                    (Some("2.3"), "face", Some(9), vec![9]),
                ]
            );
            let influences: Vec<_> = fdp.items[1]
                .influences
                .iter()
                .map(|i| (i.fap(), i.kind(), i.weight()))
                .collect();
            assert_eq!(
                influences,
                [
                    (Some(lip[0].0), Some(InfluenceType::Sph), Some(0.75)),
                    (Some(lip[1].0), Some(InfluenceType::WaveY), Some(-0.5)),
                ]
            );
            assert_eq!(
                fdp.items[0].influences[0].fap_slot(),
                Some(i64::from(jaw[0].0.number()) - 1)
            );
        }
        // A document made from the built definition is what parsing its text gives,
        // positions included, and its text is the canonical one but for the title.
        let made = Document::from_fdp(&built, "Made by a test").expect("a valid title");
        let reparsed = Document::parse(made.source()).expect("the made text parses");
        assert_eq!(made.fdp(), reparsed.fdp());
        // So edits land where they would in the parsed document.
        let (mut a, mut b) = (made.clone(), reparsed.clone());
        for d in [&mut a, &mut b] {
            d.set_fapu(crate::FapuKind::Mw, 9.25).expect("MW0");
            d.set_indices(0, &[8, 2]).expect("indices");
            d.set_influence_weight(1, 1, 0.125).expect("weight");
        }
        assert_eq!(a.to_string(), b.to_string());
        assert_ne!(a.to_string(), made.to_string());
        let canonical = Document::from_fdp(&built, crate::fdp::XFACEED_TITLE).expect("title");
        assert_eq!(canonical.fdp(), doc.fdp());
        assert_eq!(
            made.source(),
            write_canonical(&built).replacen(crate::fdp::XFACEED_TITLE, "Made by a test", 1)
        );
        assert!(Document::from_fdp(&built, "a -- b").is_err());
        assert!(Document::from_fdp(&built, "ends in -").is_err());
        // Nothing in the built face is wrong by the validator's lights.
        let findings = crate::fdp::validate(&doc);
        assert!(findings.is_empty(), "{findings:?}");
    }

    #[test]
    fn a_later_setting_replaces_an_earlier_one_and_parts_share_one_rest_entity() {
        let first = Fapu {
            irisd0: 1.0,
            es0: 1.0,
            ens0: 1.0,
            mns0: 1.0,
            mw0: 1.0,
        };
        let second = Fapu { mw0: 7.5, ..first };
        let fdp = FdpBuilder::new()
            .fapu(&first)
            .fapu(&second)
            .translation([1.0, 1.0, 1.0])
            .translation([0.0, 2.0, 0.0])
            .rotation([1.0, 0.0, 0.0], 1.0)
            .rotation([0.0, 0.0, 1.0], -0.5)
            // A binding before any mesh makes the `Rest` entity; the mesh joins it.
            .bind("RightEye", "eye_r", Some([-1.0, 0.5, 0.0]))
            .rest_mesh("face.wrl", "wrl")
            // A point that moves nothing: no zone, no influence.
            .point(&PointSpec {
                name: "11.1",
                mesh: "face",
                vertex: 0,
                zone: &[],
                influences: &[],
            })
            .build();
        assert_eq!(fdp.fapu(), second);
        assert_eq!(fdp.translation(), [0.0, 2.0, 0.0]);
        assert_eq!(fdp.rotation(), ([0.0, 0.0, 1.0], -0.5));
        assert_eq!(fdp.entities.len(), 1);
        let rest = fdp.rest().expect("a Rest entity");
        assert_eq!(rest.binds.len(), 1);
        assert_eq!(rest.binds[0].pivot(), Some([-1.0, 0.5, 0.0]));
        assert_eq!(rest.meshes.len(), 1);
        assert!(fdp.items[0].zone().is_empty() && fdp.items[0].influences.is_empty());
        // The written file says the same.
        let doc = Document::parse(&write_canonical(&fdp)).expect("parses");
        assert_eq!(doc.fdp().fapu(), second);
        assert_eq!(doc.fdp().items[0].name(), Some("11.1"));
        assert!(doc.fdp().items[0].zone().is_empty());
    }

    #[test]
    fn an_unset_builder_writes_what_the_validator_refuses() {
        // The five FAPU are written as 0: the <fapu> is there, but unusable; and with no
        // mesh there is no `Rest` entity.
        let codes = |b: FdpBuilder| -> Vec<&'static str> {
            let doc = Document::parse(&write_canonical(&b.build())).expect("parses");
            crate::fdp::validate(&doc).iter().map(|d| d.code).collect()
        };
        let mut empty = codes(FdpBuilder::new());
        empty.sort_unstable();
        assert_eq!(
            empty,
            ["bad-fapu"; 5]
                .iter()
                .chain(&["no-rest"])
                .copied()
                .collect::<Vec<_>>()
        );
        let with_mesh = codes(FdpBuilder::new().rest_mesh("face.obj", "obj"));
        assert_eq!(with_mesh, ["bad-fapu"; 5]);
    }
}
