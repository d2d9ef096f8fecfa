//! MTL material libraries, as OBJ files name them: each material's name, diffuse colour
//! (`Kd`) and diffuse texture (`map_Kd`), the parts a mesh here uses.
//!
//! A library with a malformed line (a material without a name, a colour or number that does
//! not read, a texture statement without a file) is refused whole, and the meshes that name
//! its materials get none: a broken library loses textures and colours, never the mesh.
//! Statements other than these are ignored.

/// One material of a library.
#[derive(Clone, Debug, Default, PartialEq)]
pub(super) struct Material {
    /// Its name (`newmtl`).
    pub(super) name: String,
    /// Its diffuse colour (`Kd`).
    pub(super) diffuse: Option<[f32; 3]>,
    /// Its diffuse texture (`map_Kd`), as written: a file name, options included.
    pub(super) diffuse_texture: Option<String>,
}

/// The numbers a statement takes: `count` numbers, the first ones on the line.
fn floats<'a>(words: impl Iterator<Item = &'a str>, count: usize) -> Option<Vec<f32>> {
    let x: Vec<f32> = words
        .take(count)
        .map(str::parse)
        .collect::<Result<_, _>>()
        .ok()?;
    (x.len() == count).then_some(x)
}

/// Reads a material library; `None` if it is not one (a malformed line, or not text).
pub(super) fn parse(bytes: &[u8]) -> Option<Vec<Material>> {
    let text = std::str::from_utf8(bytes).ok()?;
    let mut materials: Vec<Material> = Vec::new();
    let mut current: Option<Material> = None;
    for line in text.lines() {
        let line = line.trim();
        let mut words = line.split_whitespace();
        let Some(keyword) = words.next() else {
            continue;
        };
        // What follows the keyword: a name or a file name, which may hold spaces.
        let rest = line[keyword.len()..].trim();
        match keyword {
            "newmtl" => {
                if rest.is_empty() {
                    return None;
                }
                materials.extend(current.take().filter(|m| !m.name.is_empty()));
                current = Some(Material {
                    name: rest.to_owned(),
                    ..Material::default()
                });
            }
            "Kd" => {
                let x = floats(words, 3)?;
                current.get_or_insert_default().diffuse = Some([x[0], x[1], x[2]]);
            }
            "Ka" | "Ks" | "Ke" => {
                floats(words, 3)?;
            }
            "Ns" | "Ni" | "d" => {
                floats(words, 1)?;
            }
            "illum" => {
                words.next()?.parse::<i32>().ok()?;
            }
            "map_Kd" => {
                if rest.is_empty() {
                    return None;
                }
                current.get_or_insert_default().diffuse_texture = Some(rest.to_owned());
            }
            "map_Ka" | "map_Ks" | "map_Bump" | "map_bump" | "map_Ns" | "map_ns" | "map_NS"
            | "bump" | "map_d"
                if rest.is_empty() =>
            {
                return None;
            }
            _ => {}
        }
    }
    // A material is kept once named; statements before the first `newmtl` name none.
    materials.extend(current.filter(|m| !m.name.is_empty()));
    Some(materials)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_colours_and_textures_are_read() {
        let lib = parse(
            b"# two\nnewmtl skin\nKd 1 0.5 0.25\nmap_Kd my skin.png\nNs 10\nillum 2\n\nnewmtl eye\r\nKd 0.1 0.2 0.3 0.4\n",
        )
        .expect("a library");
        assert_eq!(
            lib,
            [
                Material {
                    name: "skin".to_owned(),
                    diffuse: Some([1.0, 0.5, 0.25]),
                    diffuse_texture: Some("my skin.png".to_owned()),
                },
                Material {
                    name: "eye".to_owned(),
                    diffuse: Some([0.1, 0.2, 0.3]),
                    diffuse_texture: None,
                },
            ]
        );
    }

    #[test]
    fn a_malformed_library_is_refused_whole() {
        for text in [
            "newmtl\n",
            "newmtl a\nKd 1 0.5\n",
            "newmtl a\nKd 1 x 1\n",
            "newmtl a\nmap_Kd\n",
            "newmtl a\nNs\n",
            "newmtl a\nillum 1.5\n",
        ] {
            assert_eq!(parse(text.as_bytes()), None, "{text}");
        }
        assert_eq!(parse(&[0xff, 0xfe]), None);
        // What comes before the first name belongs to no material.
        let lib = parse(b"Kd 1 1 1\nnewmtl a\n").expect("a library");
        assert_eq!(lib.len(), 1);
        assert_eq!(lib[0].diffuse, None);
    }
}
