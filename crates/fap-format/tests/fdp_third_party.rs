//! The two real `.fdp` files in `../shared/third_party/` (skipped, with a note, when absent;
//! a failure under CI, `CI=true`).

use fap_format::FapId;
use fap_format::fdp::{self, Document, InfluenceType};

#[path = "../../../tests/support/third_party.rs"]
mod shared;
use shared::third_party;

fn kinds(doc: &Document) -> [usize; 4] {
    let mut n = [0; 4];
    for inf in doc.fdp().items.iter().flat_map(|i| &i.influences) {
        let k = inf.kind().expect("known type");
        n[InfluenceType::ALL
            .iter()
            .position(|t| *t == k)
            .expect("listed")] += 1;
    }
    n
}

#[test]
fn alice_round_trips_and_has_the_documented_content() {
    let Some(path) = third_party("xface/alice/alice.fdp") else {
        return;
    };
    let text = std::fs::read_to_string(&path).expect("read");
    let doc = Document::parse(&text).expect("valid");
    assert_eq!(doc.to_string(), text, "unedited output is the input");
    let f = doc.fdp();
    // The counts and values below are the file's own, read outside this parser:
    // `grep -o '<entity ' alice.fdp | wc -l` (29), `grep -c '<fdp ' alice.fdp` (35),
    // `grep -o 'type="[^"]*"' alice.fdp | sort | uniq -c` (36 Sph, 3 WaveX, 4 WaveY), and
    // the `<fapu>`, `<translation>` and `<bind>` tags' attributes as written.
    assert_eq!(f.entities.len(), 29);
    assert_eq!(f.items.len(), 35);
    assert_eq!(kinds(&doc), [36, 3, 4, 0], "Sph, WaveX, WaveY, WaveZ");
    // The 35 `<indices>` lists hold 2888 vertex numbers, the largest 5819, counted outside
    // this parser: `grep -o '<indices>[^<]*' alice.fdp | cut -d'>' -f2 | wc -w` (each list
    // sits on one line) and `... | tr ' ' '\n' | sort -n | tail -1`.
    let total: usize = f.items.iter().map(|i| i.zone().len()).sum();
    assert_eq!(total, 2888);
    assert_eq!(f.items.iter().flat_map(|i| i.zone()).max(), Some(5819));
    let fapu = f.fapu();
    assert_eq!(
        (fapu.es0, fapu.irisd0, fapu.ens0, fapu.mns0, fapu.mw0),
        (69.0, 16.0, 51.0, 30.0, 50.0)
    );
    assert_eq!(f.translation(), [0.0, -1.0, -659.0]);
    let rest = f.rest().expect("Rest");
    assert_eq!(rest.binds.len(), 6);
    assert_eq!(rest.binds[1].pivot(), Some([-33.8, -33.2, -28.8]));
    // FDP 2.1 drives FAP 3 (slot 2).
    assert_eq!(f.items[0].influences[0].fap(), FapId::new(3));
    // XFaceEd wrote this file; our canonical writer writes it again byte for byte.
    assert_eq!(fdp::write_canonical(f), text);
    let diags = fdp::validate(&doc);
    assert!(
        diags
            .iter()
            .all(|d| d.severity == fap_format::Severity::Warning),
        "{diags:#?}"
    );
}

#[test]
fn song_round_trips_in_the_tinyxml_style() {
    let Some(path) = third_party("crystal-ttvs/Song/song.fdp") else {
        return;
    };
    let text = std::fs::read_to_string(&path).expect("read");
    let doc = Document::parse(&text).expect("valid");
    assert_eq!(doc.to_string(), text);
    let f = doc.fdp();
    // The file's own counts and values, read outside this parser: `grep -c '<fdp '
    // song.fdp` (53 points), `grep -o 'type="[^"]*"' song.fdp | sort | uniq -c` (54 Sph,
    // 9 WaveX, 12 WaveY, 1 WaveZ), its `<fapu MNS0="13.9485">`, its `fdpcount="51"` (the
    // file's own header undercounts its 53 points, and we keep what it says), and
    // `grep -o 'affects="song_head-FACES"' song.fdp | wc -l` (39).
    assert_eq!(f.items.len(), 53);
    assert_eq!(kinds(&doc), [54, 9, 12, 1]);
    assert_eq!(f.fapu().mns0, 13.9485);
    assert_eq!(
        f.head.model.as_ref().and_then(|m| m.value("fdpcount")),
        Some("51")
    );
    assert_eq!(f.rest().map(|e| e.meshes[0].file()), Some("song.WRL"));
    assert_eq!(
        f.items
            .iter()
            .filter(|i| i.affects() == "song_head-FACES")
            .count(),
        39
    );
    // The canonical form reads back to the same content.
    let canonical = fdp::write_canonical(f);
    let again = Document::parse(&canonical).expect("canonical output is valid");
    assert_eq!(fdp::write_canonical(again.fdp()), canonical);
    assert_eq!(again.fdp().items.len(), 53);
    assert_eq!(kinds(&again), kinds(&doc));
}

#[test]
fn editing_a_value_changes_only_that_value() {
    let Some(path) = third_party("crystal-ttvs/Song/song.fdp") else {
        return;
    };
    let text = std::fs::read_to_string(&path).expect("read");
    let mut doc = Document::parse(&text).expect("valid");
    doc.set_influence_weight(0, 1, 0.3).expect("exists");
    doc.set_fapu(fap_format::FapuKind::Mns, 14.5)
        .expect("exists");
    let out = doc.to_string();
    let changed: Vec<(usize, &str, &str)> = text
        .lines()
        .zip(out.lines())
        .enumerate()
        .filter(|(_, (a, b))| a != b)
        .map(|(i, (a, b))| (i + 1, a, b))
        .collect();
    assert_eq!(changed.len(), 2, "{changed:#?}");
    assert_eq!(
        changed[0].2.trim(),
        r#"<fapu ES0="35.3143" IRISD0="5.66434" ENS0="25.5803" MNS0="14.5" MW0="24.9496" />"#
    );
    assert_eq!(
        changed[1].2.trim(),
        r#"<influence weight="0.3" fap="3" type="RaisedCosInfluenceWaveY" />"#
    );
    assert_eq!(doc.fdp().items[0].influences[1].weight(), Some(0.3));
    let reread = Document::parse(&out).expect("still valid");
    assert_eq!(reread.fdp().fapu().mns0, 14.5);
}
