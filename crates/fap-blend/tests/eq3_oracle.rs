//! An oracle for the paper's Eq. 2 and Eq. 3, written apart from the generator: it reads
//! only the trace's segments and parameters (through JSON, as a user would) and the
//! formulas as `docs/model.md` states them, and must give every value of the stream.
//!
//! Eq. 2 with magnitude and plateau: D(t) = α·exp(−θ⁻·(t_on − t)) before t_on, α on
//! [t_on, t_off], α·exp(−θ⁺·(t − t_off)) after t_off; 0 where the exponent's magnitude
//! exceeds ln(1/ε). Eq. 3: F(t) = Σ D·T / Σ D over the segments that define the FAP (0 when
//! none reaches t). Then the additive part (blinks, head motion), and rounding.

use std::collections::BTreeMap;

use fap_blend::BlendMode;
use fap_blend::generate::{GenOptions, generate};
use fap_blend::model::Model;
use fap_blend::ssml::{self, TextOptions};
use serde_json::Value;

/// Eq. 2 for one segment and FAP.
fn dominance(p: &Value, t_on: f64, t_off: f64, t: f64, epsilon: f64) -> f64 {
    let alpha = p["alpha"].as_f64().expect("alpha");
    let exponent = if t < t_on {
        p["theta_minus"].as_f64().expect("theta_minus") * (t_on - t)
    } else if t > t_off {
        p["theta_plus"].as_f64().expect("theta_plus") * (t - t_off)
    } else {
        0.0
    };
    if exponent > (1.0 / epsilon).ln() {
        0.0
    } else {
        alpha * (-exponent).exp()
    }
}

/// A JSON number that may be written as a string for infinity.
fn time(v: &Value) -> f64 {
    v.as_f64().expect("a finite time in a finished trace")
}

/// Eq. 3 at frame `n` for every FAP some segment defines, plus the additive part.
fn oracle(trace: &Value, n: u32) -> BTreeMap<u8, f64> {
    let fps = trace["fps"].as_f64().expect("fps");
    let epsilon = trace["epsilon"].as_f64().expect("epsilon");
    let t = f64::from(n) / fps;
    let mut sums: BTreeMap<u8, (f64, f64)> = BTreeMap::new();
    for seg in trace["segments"].as_array().expect("segments") {
        let (t_on, t_off) = (time(&seg["t_on"]), time(&seg["t_off"]));
        for (fap, p) in seg["fap"].as_object().expect("fap") {
            let fap: u8 = fap.parse().expect("FAP number");
            let d = dominance(p, t_on, t_off, t, epsilon);
            let e = sums.entry(fap).or_insert((0.0, 0.0));
            e.0 += d * p["target"].as_f64().expect("target");
            e.1 += d;
        }
    }
    let mut values: BTreeMap<u8, f64> = sums
        .into_iter()
        .map(|(fap, (num, den))| (fap, if den > 0.0 { num / den } else { 0.0 }))
        .collect();
    for (fap, additions) in trace["additive"].as_object().expect("additive") {
        let fap: u8 = fap.parse().expect("FAP number");
        for a in additions.as_array().expect("pairs") {
            if a[0].as_u64() == Some(u64::from(n)) {
                *values.entry(fap).or_insert(0.0) += a[1].as_f64().expect("value");
            }
        }
    }
    values
}

fn check(text: &str, pinyin: bool) -> usize {
    let script = ssml::parse(text, TextOptions::pinyin(pinyin)).expect("text");
    let out = generate(
        &script,
        Model::builtin(),
        GenOptions::default().mode(BlendMode::Paper),
    )
    .expect("generates");
    let trace: Value =
        serde_json::from_str(&serde_json::to_string(&out.trace).expect("json")).expect("json");
    let mut checked = 0;
    for f in &out.stream.frames {
        let want = oracle(&trace, f.number);
        for (fap, value) in f.low_level() {
            let w = want.get(&fap.number()).copied().unwrap_or(0.0);
            // The stream rounds; a tie may round either way after a different summation
            // order, so allow half a unit plus float noise.
            assert!(
                (f64::from(value) - w).abs() <= 0.5 + 1e-6,
                "frame {} FAP {}: stream {value}, Eq. 3 {w}",
                f.number,
                fap.number()
            );
            checked += 1;
        }
        assert_eq!(
            f.low_level().count(),
            want.len(),
            "frame {}: the FAPs",
            f.number
        );
    }
    checked
}

#[test]
fn the_figure_6_sentence_is_eq3() {
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/paper/fig6.ssml"),
    )
    .expect("fixture");
    assert!(check(&text, false) > 1000);
}

/// A long random sentence: 300 syllables in pinyin, with pauses, rate changes and
/// expression spans (a fixed seed, so a failure can be rerun).
#[test]
fn a_long_random_sentence_is_eq3() {
    const SYLLABLES: [&str; 40] = [
        "ba", "pa", "ma", "fa", "da", "ta", "na", "la", "ga", "ka", "ha", "ji", "qi", "xi", "zhi",
        "chi", "shi", "ri", "zi", "ci", "si", "wo", "ni", "ta", "hao", "bu", "mei", "you", "zai",
        "jian", "peng", "you", "gao", "xing", "er", "yu", "lü", "zhuang", "chuan", "shuo",
    ];
    const EXPRESSIONS: [&str; 7] = [
        "neutral", "joy", "sadness", "anger", "fear", "disgust", "surprise",
    ];
    let mut state: u64 = 0x0005_EED0_FE93;
    let mut next = |n: u64| {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (state >> 33) % n
    };
    let mut text = String::from("<speak>");
    let mut open = false;
    for k in 0..300 {
        if k % 37 == 0 {
            if open {
                text.push_str("</expression>");
            }
            let e = EXPRESSIONS[next(7) as usize];
            let i = 0.3 + 0.1 * next(8) as f64;
            text.push_str(&format!("<expression type=\"{e}\" intensity=\"{i:.1}\">"));
            open = true;
        }
        if k % 53 == 11 {
            text.push_str(&format!("<break time=\"{}ms\"/>", 100 + 50 * next(20)));
        }
        if k % 61 == 20 {
            text.push_str("<prosody rate=\"fast\">kuai4 kuai4</prosody>");
        }
        let s = SYLLABLES[next(SYLLABLES.len() as u64) as usize];
        text.push_str(&format!("{s}{} ", 1 + next(5)));
        if next(9) == 0 {
            text.push_str(", ");
        }
    }
    if open {
        text.push_str("</expression>");
    }
    text.push_str("</speak>");
    assert!(check(&text, true) > 20_000);
}
