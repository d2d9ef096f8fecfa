//! The built-in face's export pinned byte for byte: the `.fdp`, `.obj`, `.mtl` and the
//! textures that `fap-view --export-face DIR` writes (it writes exactly these bytes), each
//! with its size and FNV-1a 64-bit hash, against `fixtures/snapshots/builtin_export.txt`.
//! Restructuring the face's code must leave every line of that file as it is; a change to
//! the face itself updates it (`UPDATE_SNAPSHOTS=1`) in the same commit.

use std::path::PathBuf;

use fap_face::builtin;

#[path = "../../../tests/support/fnv.rs"]
mod fnv;

use fnv::fnv1a64;

fn manifest_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/snapshots/builtin_export.txt")
}

/// The exported files, by name, in the order `fap-view --export-face` writes them.
fn exported() -> Vec<(String, Vec<u8>)> {
    let parts = builtin::parts().expect("the built-in face's parts");
    let mut files = Vec::new();
    for (m, t) in parts.meshes.iter().zip(&parts.textures) {
        if let (Some(name), Some(t)) = (&m.texture, t) {
            if files.iter().any(|(n, _)| n == name) {
                continue;
            }
            files.push((name.clone(), fap_face::export::png(t).expect("png")));
        }
    }
    files.push((
        "builtin.mtl".to_owned(),
        fap_face::export::mtl(&parts.meshes).into_bytes(),
    ));
    files.push((
        "builtin.obj".to_owned(),
        fap_face::export::obj(&parts.meshes, "builtin.mtl").into_bytes(),
    ));
    files.push(("builtin.fdp".to_owned(), parts.fdp.into_bytes()));
    files
}

#[test]
fn the_export_is_byte_for_byte_the_pinned_one() {
    let actual: String = exported()
        .iter()
        .map(|(name, bytes)| format!("{name} {} {:016x}\n", bytes.len(), fnv1a64(bytes)))
        .collect();
    let path = manifest_path();
    if std::env::var_os("UPDATE_SNAPSHOTS").is_some() {
        std::fs::write(&path, &actual).expect("update the pinned export");
    }
    let expected = std::fs::read_to_string(&path).expect("fixtures/snapshots/builtin_export.txt");
    assert_eq!(actual, expected, "the built-in face's export changed");
}

#[test]
fn the_hash_tells_outputs_apart() {
    // The published FNV-1a 64 test vectors.
    assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
    assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
    assert_eq!(fnv1a64(b"foobar"), 0x8594_4171_f739_67e8);
}

#[test]
fn the_built_definition_is_what_its_text_parses_to() {
    let parts = builtin::parts().expect("the built-in face's parts");
    assert_eq!(parts.fdp, parts.document.source());
    let parsed = fap_format::fdp::Document::parse(&parts.fdp).expect("the text parses");
    assert_eq!(parts.document.fdp(), parsed.fdp());
}
