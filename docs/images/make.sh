#!/usr/bin/env bash
# Regenerates the README's pictures from the release binaries. Run from the repository
# root after `cargo build --release`. The Song pictures need ../shared/third_party (the
# Crystal TTVS head, Apache-2.0) and Xface's samples (FBK-irst), and are skipped without it.
set -euo pipefail
cd "$(dirname "$0")/../.."
bin=target/release
out=docs/images
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
song=../shared/third_party/crystal-ttvs/Song/song.fdp
xface=../shared/third_party/xface/faps

# The built-in face at rest, and the paper's joy and surprise sentences (8 frames each).
$bin/fap-gen fixtures/paper/joy.ssml -o "$tmp/joy.fap" -q
$bin/fap-gen fixtures/paper/surprise.ssml -o "$tmp/surprise.fap" -q
$bin/fap-view "$tmp/joy.fap" --frame 0 --no-fill -o $out/neutral_views.png --size 240x240 -q
$bin/fap-view "$tmp/joy.fap" -o $out/sheet_joy.png --sheet 4x2 --size 200x200 -q
$bin/fap-view "$tmp/surprise.fap" -o $out/sheet_surprise.png --sheet 4x2 --size 200x200 -q

# The expression atlas: neutral and the six expressions at intensity 1, mouth at rest
# (fixtures/expressions/atlas.ssml holds each for 2 s; frames 32, 82, ..., 332 are the
# middle of each span).
$bin/fap-gen fixtures/expressions/atlas.ssml -o "$tmp/atlas.fap" --no-blink -q
$bin/fap-view "$tmp/atlas.fap" --frames 32..332 --sheet 7x1 --size 200x200 -o $out/atlas_builtin.png -q

# Fig. 6: /er4 ba2/ from neutral to surprise: the dominance functions of FAP 3 above, the
# blended values below.
$bin/fap-gen fixtures/paper/fig6.ssml -o "$tmp/fig6.fap" --trace "$tmp/fig6.json" -q
$bin/fap-view "$tmp/fig6.fap" --plot-dominance "$tmp/fig6.json" --plot 3,4,5,33 \
  -o $out/fig6_plot.png --size 900x640 -q

if [ -f "$song" ]; then
  $bin/fap-view "$tmp/atlas.fap" --frames 32..332 --sheet 7x1 --size 200x200 --face "$song" \
    -o $out/atlas_song.png -q
  # Crystal TTVS's own expressions, authored against Song's weights: played as Xface plays them.
  $bin/fap-view ../shared/third_party/crystal-ttvs/Fap/7_basic_emotion.fap --face "$song" \
    --deform xface --sheet 7x1 --size 160x200 -o $out/song_expressions.png -q
  $bin/fap-view "$tmp/atlas.fap" --frame 32 --face "$song" --view side --size 200x240 \
    -o $out/song_side_neutral.png -q
  $bin/fap-view "$tmp/atlas.fap" --frame 332 --face "$song" --view side --size 200x240 \
    -o $out/song_side_surprise.png -q
  # Xface's eight samples on the built-in face, each at the middle frame of its stream: one
  # frame of each, joined into one 8-frame stream for the sheet.
  k=0
  {
    echo "2.1 xface_samples 25 8"
    for f in anger beg disgust fear happy-for hate joy pride; do
      n=$(head -n 1 "$xface/$f.fap" | tr -d '\r' | awk '{print $NF}')
      $bin/fap-convert "$xface/$f.fap" --frames $((n / 2)) --to xface | tail -n 2 |
        awk -v k=$k 'NR == 2 { $1 = k } { print }'
      k=$((k + 1))
    done
  } > "$tmp/samples.fap"
  $bin/fap-view "$tmp/samples.fap" --sheet 4x2 --size 200x200 -o $out/xface_samples_sheet.png -q
else
  echo "note: $song is absent; the Song and Xface pictures are left as they are" >&2
fi

# The alignment figure (docs/audio.md): Crystal TTVS's Putonghua demo aligned to its text by
# `fap-gen --align` (needs espeak-ng), drawn by the project's plotting.
demo=../shared/third_party/crystal-ttvs/Demo
if [ -f "$demo/demoPutonghua.wav" ]; then
  $bin/fap-gen --pinyin --text "zhei4 ge4 shi1 ge1 shi4 yi1 ge4 ce4 shi4" \
    --align "$demo/demoPutonghua.wav" -o "$tmp/demo.fap" --timing-out "$tmp/demo.tsv" -q
  cargo run --release -q -p fap-tools --example align_figure -- "$demo/demoPutonghua.wav" \
    "$demo/demoPutonghua.txt" "$tmp/demo.tsv" "$tmp/demo.fap" $out/align_demo.png \
    "demoPutonghua.wav: true onsets (black), found by --align (orange); FAP 3 below"
else
  echo "note: $demo is absent; the alignment figure is left as it is" >&2
fi
