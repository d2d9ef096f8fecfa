//! Prints the texture coordinate at a feature point and the texture colour there under both
//! row conventions (a diagnostic for texture orientation).
use fap_face::{Face, LoadOptions};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let face = Face::load(&args[1], LoadOptions::default())?;
    for name in ["8.1", "8.2", "9.3", "3.5", "4.1", "2.1"] {
        let Some(p) = face
            .points
            .iter()
            .find(|p| p.name == name && face.meshes[p.mesh].name().contains("head"))
        else {
            continue;
        };
        let m = &face.meshes[p.mesh];
        // A texcoord of the vertex: any corner that uses it.
        let uv = m
            .triangles()
            .iter()
            .zip(m.tex_triangles())
            .find_map(|(t, tt)| {
                t.iter()
                    .position(|&v| v == p.vertex)
                    .map(|k| m.texcoords()[tt[k] as usize])
            });
        let t = face.textures[p.mesh].as_ref().ok_or("no texture")?;
        let (s, tt) = uv.map_or((f32::NAN, f32::NAN), |u| (u[0], u[1]));
        println!(
            "{name}: pos {:?} uv ({s:.3}, {tt:.3}) colour t-from-bottom {:?} t-from-top {:?}",
            m.positions()[p.vertex as usize],
            t.sample(s, tt),
            t.sample(s, 1.0 - tt)
        );
    }
    Ok(())
}
