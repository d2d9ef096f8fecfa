//! `fap_face::inspect::contacts` on the built-in face and on Song (skipped, with a note,
//! when the third-party files are absent): the parts are found from the mesh names and
//! feature points, the rest pose, measured against itself, loses no contact, and the eyelid
//! FAPs slide the lids over the eyeballs instead of into them.

mod common;

use fap_blend::model::Model;
use fap_face::deform::{DeformOptions, Deformer};
use fap_face::inspect::contacts::Contacts;
use fap_face::{Face, LoadOptions};
use fap_format::FapId;
use fap_format::fap::Frame;
use fap_format::tables::expressions::ExpressionId;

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

/// The eyelid FAPs at large values both ways (each lid alone, and the upper and lower
/// together), a full blink (FAP 19/20 at the model's closing value, 21/22 at its lift), and
/// the expressions with those lower lids: no lid vertex of `face` goes into its eyeball
/// (beyond [`fap_face::inspect::contacts::LID_TOLERANCE`] radii deeper than at rest).
fn lids_stay_outside_the_eyeballs(label: &str, face: &Face) {
    let contacts = Contacts::new(face);
    assert_eq!(contacts.eyeballs(), 2, "{label}");
    let d = Deformer::new(face, DeformOptions::default());
    let model = Model::builtin();
    let lid = |n: u8| FapId::new(n).expect("an eyelid FAP");
    let with = |base: &Frame, faps: &[(u8, f32)]| {
        let mut f = base.clone();
        for &(n, v) in faps {
            f.set(lid(n), v).expect("a low-level FAP");
        }
        f
    };
    let (upper, lower) = (model.blink.upper as f32, model.blink.lower as f32);
    let mut poses: Vec<(String, Frame)> = Vec::new();
    let rest = Frame::new(0);
    for v in [1000.0f32, -1000.0] {
        poses.push((format!("upper {v}"), with(&rest, &[(19, v), (20, v)])));
        poses.push((format!("lower {v}"), with(&rest, &[(21, v), (22, v)])));
        poses.push((
            format!("all {v}"),
            with(&rest, &[(19, v), (20, v), (21, v), (22, v)]),
        ));
    }
    let blink = [(19, upper), (20, upper), (21, lower), (22, lower)];
    poses.push(("blink".into(), with(&rest, &blink)));
    for id in ExpressionId::ALL {
        let mut e = Frame::new(0);
        for t in &model.expression(id).targets {
            e.set(t.fap, t.target as f32).expect("a low-level FAP");
        }
        poses.push((format!("{id:?}"), e.clone()));
        poses.push((format!("{id:?} with a blink"), with(&e, &blink)));
        for v in [1000.0f32, -1000.0] {
            poses.push((format!("{id:?}, lower {v}"), with(&e, &[(21, v), (22, v)])));
        }
    }
    for (name, frame) in &poses {
        let posed: Vec<Vec<[f32; 3]>> = face
            .meshes
            .iter()
            .enumerate()
            .map(|(k, m)| {
                let mut out = Vec::new();
                d.apply(frame, k, m.positions(), &mut out);
                out
            })
            .collect();
        let r = contacts.measure(&posed).lids;
        assert_eq!(
            r.inside, 0,
            "{label}, {name}: {} lid vertices up to {:.3} eyeball radii inside",
            r.inside, r.worst_depth
        );
    }
    println!(
        "{label}: {} poses, no lid vertex inside an eyeball",
        poses.len()
    );
}

#[test]
fn the_eyelid_faps_keep_the_builtin_lids_outside_the_eyeballs() {
    let face = fap_face::builtin::face().expect("the built-in face");
    lids_stay_outside_the_eyeballs("built-in", &face);
}

/// Song's lids are its skin: moved straight along y, the lower lids of anger (FAP 21/22 at
/// 650 IRISD) went 0.13 eyeball radii into the eyeballs, and at 1000 IRISD 0.18.
#[test]
fn the_eyelid_faps_keep_songs_lids_outside_the_eyeballs() {
    let Some(path) = common::song() else { return };
    let face = Face::load(&path, LoadOptions::default().textures(false)).expect("loads");
    lids_stay_outside_the_eyeballs("Song", &face);
}
