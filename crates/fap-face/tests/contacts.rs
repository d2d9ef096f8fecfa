//! `fap_face::inspect::contacts` on the built-in face and on Song (skipped, with a note,
//! when the third-party files are absent): the parts are found from the mesh names and
//! feature points, and the rest pose, measured against itself, loses no contact.

mod common;

use fap_face::inspect::contacts::Contacts;
use fap_face::{Face, LoadOptions};

fn parts_found_and_rest_holds(label: &str, face: &Face) {
    let contacts = Contacts::new(face);
    assert_eq!(contacts.eyeballs(), 2, "{label}");
    assert_eq!(contacts.teeth_meshes(), 2, "{label}");
    assert!(contacts.lid_vertices() > 0, "{label}");
    // The outer lip contour 8.1-8.8 at least.
    assert!(
        contacts.lip_points() >= 8,
        "{label}: {}",
        contacts.lip_points()
    );
    let rest: Vec<Vec<[f32; 3]>> = face.meshes.iter().map(|m| m.positions().to_vec()).collect();
    let r = contacts.measure(&rest);
    assert_eq!((r.lids.inside, r.lips.behind), (0, 0), "{label}: {r:?}");
    assert_eq!(r.brow_gap, [Some(1.0), Some(1.0)], "{label}");
    assert!(r.lids.vertices > 0 && r.lips.points > 0, "{label}: {r:?}");
}

#[test]
fn the_builtin_face_has_every_part_and_loses_nothing_at_rest() {
    let face = fap_face::builtin::face().expect("the built-in face");
    parts_found_and_rest_holds("built-in", &face);
}

/// Song's lids are part of its skin: they are found around the eyeballs by the eyelid
/// points. song.WRL defines song_eyeball_left and _right and song_teeth_upper and _lower
/// (`grep -o 'DEF song_[a-z_]*' song.WRL`).
#[test]
fn song_has_every_part_and_loses_nothing_at_rest() {
    let Some(path) = common::song() else { return };
    let face = Face::load(&path, LoadOptions::default()).expect("loads");
    parts_found_and_rest_holds("Song", &face);
}
