//! Property tests: read(write(x)) == x for arbitrary streams, in every dialect and in JSON.

use fap_format::FapId;
use fap_format::fap::{
    self, Dialect, ExpressionFields, Fap1, Fap2, Frame, Header, ReadOptions, Stream, ValueFormat,
    VisemeFields, WriteOptions,
};
use proptest::prelude::*;

fn value(integral: bool) -> BoxedStrategy<f32> {
    if integral {
        (-100_000i32..100_000).prop_map(|v| v as f32).boxed()
    } else {
        prop_oneof![
            (-100_000i32..100_000).prop_map(|v| v as f32),
            any::<f32>().prop_filter("finite", |v| v.is_finite()),
            (-1000.0f32..1000.0),
        ]
        .boxed()
    }
}

fn viseme() -> impl Strategy<Value = VisemeFields> {
    (0u8..=14, 0u8..=14, 0u8..=63, any::<bool>()).prop_map(|(select1, select2, blend, def)| {
        VisemeFields {
            select1,
            select2,
            blend,
            def,
        }
    })
}

fn expression() -> impl Strategy<Value = ExpressionFields> {
    (
        0u8..=6,
        0u8..=63,
        0u8..=6,
        0u8..=63,
        any::<bool>(),
        any::<bool>(),
    )
        .prop_map(|(s1, i1, s2, i2, init, def)| ExpressionFields {
            select1: s1,
            intensity1: i1,
            select2: s2,
            intensity2: i2,
            init_face: init,
            def,
        })
}

fn comments() -> impl Strategy<Value = Vec<String>> {
    prop::collection::vec("[ -~]{0,20}", 0..2)
}

/// A stream in `dialect`, with frames 0..n-1.
fn stream(dialect: Dialect, integral: bool, with_comments: bool) -> impl Strategy<Value = Stream> {
    let name = if dialect == Dialect::Greta {
        "[A-Za-z0-9_.:\\\\-]{1,12}( [A-Za-z0-9_]{1,8}){0,2}"
    } else {
        "[A-Za-z0-9_.:\\\\/-]{1,40}"
    };
    let frame = (
        prop::collection::vec((3u8..=68, value(integral)), 0..20),
        prop::option::of(viseme()),
        prop::option::of(expression()),
        prop::option::of(value(integral)),
        prop::option::of(value(integral)),
        comments(),
    );
    let version = if dialect == Dialect::Vreng {
        prop_oneof![Just("2.0"), Just("2.1")].boxed()
    } else {
        Just("2.1").boxed()
    };
    (
        name,
        version,
        prop_oneof![Just(25.0), Just(10.0), Just(12.5), 1.0f64..100.0],
        prop::collection::vec(frame, 0..12),
        comments(),
        comments(),
    )
        .prop_map(
            move |(name, version, fps, frames, head_comments, trailing)| {
                let compound = dialect.compound_high_level();
                let frames: Vec<Frame> = frames
                    .into_iter()
                    .enumerate()
                    .map(|(i, (values, v, e, sv, se, c))| {
                        let mut f = Frame::new(i as u32);
                        for (n, x) in values {
                            f.set(FapId::new(n).expect("3..=68"), x)
                                .expect("a low-level FAP");
                        }
                        if compound {
                            f.viseme = v.map(Fap1::Viseme);
                            f.expression = e.map(Fap2::Expression);
                        } else {
                            f.viseme = sv.map(Fap1::Single);
                            f.expression = se.map(Fap2::Single);
                        }
                        if with_comments {
                            f.comments = c;
                        }
                        f
                    })
                    .collect();
                let mut header = Header::new(name, fps, frames.len() as u64);
                header.version = version.to_owned();
                if with_comments {
                    header.comments = head_comments;
                }
                Stream {
                    header,
                    frames,
                    trailing_comments: if with_comments { trailing } else { vec![] },
                }
            },
        )
}

fn round_trip(s: &Stream, opts: WriteOptions, dialect: Dialect) -> Stream {
    let bytes = fap::write(Vec::new(), s, &opts).expect("writes");
    let loaded = fap::read_with(&bytes[..], ReadOptions::default().dialect(Some(dialect)))
        .unwrap_or_else(|e| {
            panic!(
                "reading back failed: {e}\n{}",
                String::from_utf8_lossy(&bytes)
            )
        });
    loaded.stream
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn xface_shortest_values(s in stream(Dialect::Xface, false, true)) {
        let opts = WriteOptions::default().values(ValueFormat::Shortest).comments(true);
        prop_assert_eq!(round_trip(&s, opts, Dialect::Xface), s);
    }

    #[test]
    fn xface_integers_by_default(s in stream(Dialect::Xface, true, false)) {
        prop_assert_eq!(round_trip(&s, WriteOptions::default(), Dialect::Xface), s.clone());
        // Detected without being told, too (no FAP 1/2 form ambiguity when compound).
        let bytes = fap::write(Vec::new(), &s, &WriteOptions::default()).expect("writes");
        prop_assert_eq!(fap::read(&bytes[..]).expect("reads"), s);
    }

    #[test]
    fn xface_exact_layout(s in stream(Dialect::Xface, true, false)) {
        prop_assert_eq!(round_trip(&s, WriteOptions::xface_exact(), Dialect::Xface), s);
    }

    #[test]
    fn xface_old_single_token_high_level(s in stream(Dialect::XfaceOld, false, false)) {
        let opts = WriteOptions::default().dialect(Dialect::XfaceOld).values(ValueFormat::Shortest);
        prop_assert_eq!(round_trip(&s, opts, Dialect::XfaceOld), s);
    }

    #[test]
    fn greta_69_entry_masks(s in stream(Dialect::Greta, true, false)) {
        let opts = WriteOptions::default().dialect(Dialect::Greta).trailing_space(true);
        prop_assert_eq!(round_trip(&s, opts, Dialect::Greta), s);
    }

    #[test]
    fn vreng(s in stream(Dialect::Vreng, false, false)) {
        let opts = WriteOptions::default().dialect(Dialect::Vreng).values(ValueFormat::Shortest);
        prop_assert_eq!(round_trip(&s, opts, Dialect::Vreng), s);
    }

    #[test]
    fn json(s in stream(Dialect::Xface, false, true)) {
        let bytes = fap::json::to_writer(Vec::new(), &s).expect("writes");
        prop_assert_eq!(fap::json::from_reader(&bytes[..]).expect("reads"), s);
    }

    #[test]
    fn json_frame_by_frame(s in stream(Dialect::Xface, false, true), stop in 0usize..6) {
        let bytes = fap::json::to_writer(Vec::new(), &s).expect("writes");
        let mut frames = Vec::new();
        let outline = fap::json::for_each_frame(&bytes[..], &mut |f| {
            frames.push(f);
            true
        })
        .expect("reads");
        prop_assert_eq!(outline.header.as_ref(), Some(&s.header));
        prop_assert_eq!(&outline.trailing_comments, &s.trailing_comments);
        prop_assert_eq!(&frames, &s.frames);
        // Stopping after `stop` frames reads no further.
        let mut n = 0;
        let outline = fap::json::for_each_frame(&bytes[..], &mut |_| {
            n += 1;
            n < stop
        })
        .expect("reads");
        let at = stop.max(1);
        prop_assert_eq!(outline.stopped, at <= s.frames.len());
        prop_assert_eq!(n, at.min(s.frames.len()));
    }

    #[test]
    fn json_single_token_high_level(s in stream(Dialect::Greta, false, true)) {
        let bytes = fap::json::to_writer(Vec::new(), &s).expect("writes");
        prop_assert_eq!(fap::json::from_reader(&bytes[..]).expect("reads"), s);
    }

    /// One byte per read gives the same frames as the whole input at once.
    #[test]
    fn lines_formatted_apart_are_the_writers_bytes(
        s in stream(Dialect::Xface, false, true),
        cut in 0usize..8,
        exact in proptest::bool::ANY,
    ) {
        let opts = if exact { WriteOptions::xface_exact() } else { WriteOptions::default() }
            .values(ValueFormat::Shortest)
            .comments(true);
        let whole = fap::write(Vec::new(), &s, &opts).expect("writes");
        // The frames in two runs, each formatted by its own formatter (as two threads
        // would), their lines written in order.
        let mut w = fap::Writer::new(Vec::new(), &s.header, opts).expect("header");
        let cut = cut.min(s.frames.len());
        for run in [&s.frames[..cut], &s.frames[cut..]] {
            let mut lines = w.frame_lines();
            let mut bytes = Vec::new();
            for f in run {
                lines.push_frame(f, &mut bytes).expect("formats");
            }
            w.write_lines(&bytes, run.len() as u64).expect("writes");
        }
        for c in &s.trailing_comments {
            w.comment(c).expect("comment");
        }
        prop_assert_eq!(w.finish().expect("finishes"), whole);
    }

    #[test]
    fn independent_of_read_sizes(s in stream(Dialect::Xface, false, true)) {
        let opts = WriteOptions::default().values(ValueFormat::Shortest).comments(true);
        let bytes = fap::write(Vec::new(), &s, &opts).expect("writes");
        let slow = std::io::BufReader::with_capacity(1, &bytes[..]);
        prop_assert_eq!(fap::read(slow).expect("reads"), s);
    }
}
