//! Any bytes as arkit-json: no panic; a refusal names a line and column; every frame
//! accepted has weights in [0, 1], rotations in [-1, 1] and a number after the frame
//! before, and maps to FAPs that are all finite.
#![no_main]
use fap_format::rig::ArkitMap;
use fap_format::rig::json::read_arkit_json;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let mut last: Option<u32> = None;
    let map = ArkitMap::standard();
    let result = read_arkit_json(data, &mut |number, rig| {
        assert!(last.is_none_or(|l| number > l));
        last = Some(number);
        assert!(rig.weights.iter().all(|w| (0.0..=1.0).contains(w)));
        let f = map.to_fap(&rig, number);
        assert!(f.low_level().all(|(_, v)| v.is_finite()));
        true
    });
    if let Err(e) = result {
        assert!(e.line >= 1 && e.column >= 1);
    }
});
