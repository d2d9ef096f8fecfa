//! glTF output: `--export-face OUT.glb` (the face as an avatar) and `-o OUT.glb` (the
//! stream baked into the avatar's animation, or into a glTF head's own file).

use super::*;
use fap_face::avatar::{Avatar, AvatarOptions, MorphSet};

/// True if `path` names a GLB (`.glb`, any case): what `--export-face` and `-o` write as
/// glTF.
pub(crate) fn is_glb(path: &Path) -> bool {
    has_extension(path, "glb")
}

/// True if `path` names a glTF file (`.glb` or `.gltf`, any case): what `--face` reads as
/// a glTF head.
pub(crate) fn is_gltf(path: &Path) -> bool {
    is_glb(path) || has_extension(path, "gltf")
}

fn has_extension(path: &Path, extension: &str) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case(extension))
}

fn avatar(cli: &Cli, morphs: MorphSet) -> Result<Avatar, Failure> {
    let face = load_face(cli)?;
    let opts = AvatarOptions::default()
        .deform(deform_options(cli))
        .morphs(morphs)
        .fill(!cli.no_fill);
    Ok(Avatar::new(&face, opts))
}

fn failed(e: fap_face::avatar::Error) -> Failure {
    Failure::invalid(format!("cannot write the GLB: {e}"))
}

/// `--export-face OUT.glb`: the face, with the targets `--morphs` chooses.
pub(crate) fn export_glb(cli: &Cli, out: &Path) -> Result<(), Failure> {
    let morphs = match cli.morphs {
        Some(MorphsArg::Fap) => MorphSet::Faps,
        Some(MorphsArg::Rig) | None => MorphSet::Rig,
    };
    let glb = avatar(cli, morphs)?.to_glb(None).map_err(failed)?;
    write_atomic(out, &glb).map_err(Failure::Io)
}

/// `-o OUT.glb`: the face with every target, and the frames as its animation, frame `k`
/// at `(first + k) / fps` seconds.
pub(crate) fn bake(
    cli: &Cli,
    name: &str,
    fps: f64,
    first: u32,
    frames: &[Frame],
    out: &Path,
) -> Result<(), Failure> {
    if cli.to.is_some() {
        return Err(Failure::usage(format!(
            "-o {} is a GLB: --to does not apply",
            out.display()
        )));
    }
    if cli.sheet.is_some() || !cli.overlay.is_empty() || cli.size.is_some() || cli.audio.is_some() {
        return Err(Failure::usage(
            "a .glb output is an avatar and its animation, not a picture: --sheet, --overlay, --size and --audio do not apply",
        ));
    }
    if cli.morphs == Some(MorphsArg::Rig) {
        return Err(Failure::usage(
            "a baked animation drives the FAP targets: --morphs rig cannot be baked (leave --morphs out)",
        ));
    }
    if frames.len() > MAX_RENDERED_FRAMES {
        return Err(Failure::usage(format!(
            "{} frames is more than one run bakes ({MAX_RENDERED_FRAMES}); use --frames",
            frames.len()
        )));
    }
    check_fps(name, fps)?;
    if let Some(head) = cli.face.as_deref().filter(|p| is_gltf(p)) {
        if cli.morphs.is_some() {
            return Err(Failure::usage(format!(
                "{}: a glTF head keeps its own morph targets: --morphs does not apply",
                head.display()
            )));
        }
        return glb_face::bake(head, !cli.no_fill, name, fps, first, frames, out);
    }
    let avatar = avatar(cli, MorphSet::Faps)?;
    let mut bake = avatar.bake().map_err(failed)?;
    for (k, frame) in frames.iter().enumerate() {
        let time_s = (f64::from(first) + k as f64) / fps;
        bake.push(time_s, frame)
            .map_err(|e| Failure::invalid(format!("{name}: {e}")))?;
    }
    let glb = avatar.to_glb(Some(&bake)).map_err(failed)?;
    write_atomic(out, &glb).map_err(Failure::Io)
}
