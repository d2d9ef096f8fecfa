//! The typed view of an `.fdp` document: every element Xface reads, with each attribute's
//! text and its place in the source.

use std::ops::Range;

use crate::pos::Pos;
use crate::tables::faps::FapId;
use crate::tables::fapu::Fapu;
use crate::tables::feature_points::FeaturePointId;

/// One attribute as written: name, unescaped value, and where the raw value sits in the
/// source (between the quotes).
#[derive(Clone, Debug, PartialEq)]
pub struct Attr {
    /// The attribute name.
    pub name: String,
    /// The value, with XML escapes resolved.
    pub value: String,
    /// Byte range of the raw value in the source.
    pub span: Range<usize>,
    /// Where the value starts.
    pub pos: Pos,
}

/// The attributes of one element, in source order.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Attrs {
    /// The element's position (its `<`).
    pub pos: Pos,
    /// The attributes in source order.
    pub list: Vec<Attr>,
}

impl Attrs {
    /// The attribute called `name`.
    pub fn get(&self, name: &str) -> Option<&Attr> {
        self.list.iter().find(|a| a.name == name)
    }

    /// The value of `name`, if present.
    pub fn value(&self, name: &str) -> Option<&str> {
        self.get(name).map(|a| a.value.as_str())
    }

    /// The value of `name` as a float, the way Xface reads it (`atof`; missing or
    /// unparsable gives `None`).
    pub fn f32(&self, name: &str) -> Option<f32> {
        self.value(name).and_then(|v| v.trim().parse::<f32>().ok())
    }

    pub(crate) fn get_mut(&mut self, name: &str) -> Option<&mut Attr> {
        self.list.iter_mut().find(|a| a.name == name)
    }
}

/// The four influence functions Xface registers (raised cosine over a distance).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum InfluenceType {
    /// 3-D distance to the control point.
    Sph,
    /// |Δx|.
    WaveX,
    /// |Δy|.
    WaveY,
    /// |Δz|.
    WaveZ,
}

impl InfluenceType {
    /// All four.
    pub const ALL: [InfluenceType; 4] = [
        InfluenceType::Sph,
        InfluenceType::WaveX,
        InfluenceType::WaveY,
        InfluenceType::WaveZ,
    ];

    /// The name written in `.fdp` files (`RaisedCosInfluenceSph`, ...).
    pub const fn xml_name(self) -> &'static str {
        match self {
            InfluenceType::Sph => "RaisedCosInfluenceSph",
            InfluenceType::WaveX => "RaisedCosInfluenceWaveX",
            InfluenceType::WaveY => "RaisedCosInfluenceWaveY",
            InfluenceType::WaveZ => "RaisedCosInfluenceWaveZ",
        }
    }

    /// The type named `name` in a file.
    pub fn from_xml_name(name: &str) -> Option<InfluenceType> {
        InfluenceType::ALL
            .into_iter()
            .find(|t| t.xml_name() == name)
    }
}

/// An `<influence weight fap type/>`.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Influence {
    /// The attributes.
    pub attrs: Attrs,
}

impl Influence {
    /// The weight, if it is a number.
    pub fn weight(&self) -> Option<f32> {
        self.attrs.f32("weight")
    }

    /// The 0-based FAP slot written in the `fap` attribute (Xface's idx), if an integer.
    pub fn fap_slot(&self) -> Option<i64> {
        let v = self.attrs.value("fap")?.trim();
        v.parse::<i64>().ok().or_else(|| {
            // Xface parses it as a float and truncates; accept "3.0" the same way.
            v.parse::<f64>()
                .ok()
                .filter(|f| f.is_finite() && f.fract() == 0.0)
                .map(|f| f as i64)
        })
    }

    /// The MPEG-4 FAP this influence is driven by: slot + 1.
    pub fn fap(&self) -> Option<FapId> {
        self.fap_slot()
            .and_then(|s| u8::try_from(s + 1).ok())
            .and_then(FapId::new)
    }

    /// The influence function, if the type is one of the four.
    pub fn kind(&self) -> Option<InfluenceType> {
        self.attrs
            .value("type")
            .and_then(InfluenceType::from_xml_name)
    }
}

/// One vertex index in `<indices>`, with its place in the source.
#[derive(Clone, Debug, PartialEq)]
pub struct IndexToken {
    /// The token as written.
    pub text: String,
    /// The index, if the token is a non-negative integer that fits in 32 bits.
    pub value: Option<u32>,
    /// Where it is.
    pub pos: Pos,
}

/// An `<fdp name index affects>` feature-point item.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Item {
    /// The attributes.
    pub attrs: Attrs,
    /// The tokens of every `<indices>` element, in order.
    pub indices: Vec<IndexToken>,
    /// The byte range of the text of the first `<indices>` element (for editing).
    pub indices_span: Option<Range<usize>>,
    /// The influences in file order.
    pub influences: Vec<Influence>,
}

impl Item {
    /// The feature-point name as written (`2.1`).
    pub fn name(&self) -> Option<&str> {
        self.attrs.value("name")
    }

    /// The feature point, if the name is one of the 84.
    pub fn feature_point(&self) -> Option<FeaturePointId> {
        self.name().and_then(|n| n.trim().parse().ok())
    }

    /// The mesh the item deforms (`affects`), empty when absent.
    pub fn affects(&self) -> &str {
        self.attrs.value("affects").unwrap_or("")
    }

    /// The control vertex (`index`), if it is a non-negative integer.
    pub fn index(&self) -> Option<u32> {
        self.attrs
            .value("index")
            .and_then(|v| v.trim().parse().ok())
    }

    /// The zone of influence: the valid indices, sorted, without duplicates (as Xface
    /// stores them).
    pub fn zone(&self) -> Vec<u32> {
        let mut z: Vec<u32> = self.indices.iter().filter_map(|t| t.value).collect();
        z.sort_unstable();
        z.dedup();
        z
    }
}

/// A `<mesh>` of an entity.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Mesh {
    /// `file`, `format`, `path`.
    pub attrs: Attrs,
}

impl Mesh {
    /// The mesh file name.
    pub fn file(&self) -> &str {
        self.attrs.value("file").unwrap_or("")
    }

    /// The format (`wrl`, `WRL`, `obj`), empty when absent.
    pub fn format(&self) -> &str {
        self.attrs.value("format").unwrap_or("")
    }

    /// The folder prefix, empty when absent (XFaceEd never writes it).
    pub fn path(&self) -> &str {
        self.attrs.value("path").unwrap_or("")
    }
}

/// A `<bind submesh item [pivotX pivotY pivotZ]>` of an entity.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Bind {
    /// The attributes.
    pub attrs: Attrs,
}

impl Bind {
    /// The bound mesh name (`alice.wrl_1`).
    pub fn submesh(&self) -> &str {
        self.attrs.value("submesh").unwrap_or("")
    }

    /// What it is bound as (`LeftEye`, `Hair`, ..., `None`).
    pub fn item(&self) -> &str {
        self.attrs.value("item").unwrap_or("")
    }

    /// The pivot, for eyes (missing coordinates are 0, as in Xface).
    pub fn pivot(&self) -> Option<[f32; 3]> {
        let any = ["pivotX", "pivotY", "pivotZ"]
            .iter()
            .any(|n| self.attrs.get(n).is_some());
        any.then(|| {
            [
                self.attrs.f32("pivotX").unwrap_or(0.0),
                self.attrs.f32("pivotY").unwrap_or(0.0),
                self.attrs.f32("pivotZ").unwrap_or(0.0),
            ]
        })
    }
}

/// An `<entity alias category>` of `<source>`: a mesh set (the rendered face for alias
/// `Rest`, morph targets otherwise).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Entity {
    /// `alias`, `category`.
    pub attrs: Attrs,
    /// The meshes.
    pub meshes: Vec<Mesh>,
    /// The bindings.
    pub binds: Vec<Bind>,
}

impl Entity {
    /// The alias (`Rest`, `Anger`, `b`, ...).
    pub fn alias(&self) -> &str {
        self.attrs.value("alias").unwrap_or("")
    }

    /// The category (`Expression`, `Viseme`, `Modifier`).
    pub fn category(&self) -> &str {
        self.attrs.value("category").unwrap_or("")
    }
}

/// The `<head>`.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Head {
    /// The `<head>` element's position.
    pub pos: Pos,
    /// `<file version>`.
    pub file: Option<Attrs>,
    /// `<model fdpcount>` (older writers; ignored by Xface).
    pub model: Option<Attrs>,
    /// `<fapu ES0 IRISD0 ENS0 MNS0 MW0>`.
    pub fapu: Option<Attrs>,
    /// `<translation x y z>`.
    pub translation: Option<Attrs>,
    /// `<rotation axis_x axis_y axis_z axis_angle>`.
    pub rotation: Option<Attrs>,
}

/// The typed content of an `.fdp` file.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Fdp {
    /// The head.
    pub head: Head,
    /// The `<source>` element's position.
    pub source_pos: Pos,
    /// The entities of `<source>`.
    pub entities: Vec<Entity>,
    /// The feature-point items in document order.
    pub items: Vec<Item>,
}

impl Fdp {
    /// The five FAPU distances as Xface reads them (a missing or unparsable one is 0).
    pub fn fapu(&self) -> Fapu {
        let get = |n: &str| {
            self.head
                .fapu
                .as_ref()
                .and_then(|a| a.f32(n))
                .unwrap_or(0.0)
        };
        Fapu {
            irisd0: get("IRISD0"),
            es0: get("ES0"),
            ens0: get("ENS0"),
            mns0: get("MNS0"),
            mw0: get("MW0"),
        }
    }

    /// True if the file gives all five FAPU distances as positive numbers.
    pub fn has_fapu(&self) -> bool {
        let f = self.fapu();
        [f.irisd0, f.es0, f.ens0, f.mns0, f.mw0]
            .iter()
            .all(|v| v.is_finite() && *v > 0.0)
    }

    /// The global translation (0 where absent).
    pub fn translation(&self) -> [f32; 3] {
        let get = |n: &str| {
            self.head
                .translation
                .as_ref()
                .and_then(|a| a.f32(n))
                .unwrap_or(0.0)
        };
        [get("x"), get("y"), get("z")]
    }

    /// The global rotation as (axis, angle in radians), 0 where absent.
    pub fn rotation(&self) -> ([f32; 3], f32) {
        let get = |n: &str| {
            self.head
                .rotation
                .as_ref()
                .and_then(|a| a.f32(n))
                .unwrap_or(0.0)
        };
        (
            [get("axis_x"), get("axis_y"), get("axis_z")],
            get("axis_angle"),
        )
    }

    /// The entity with alias `Rest` (the face that is rendered), if any.
    pub fn rest(&self) -> Option<&Entity> {
        self.entities.iter().find(|e| e.alias() == "Rest")
    }
}
