#!/usr/bin/env bash
# Seeds the fuzz corpora from the project's fixtures (and, when present, from the shared
# third-party files, copied at run time and never committed).
set -euo pipefail
cd "$(dirname "$0")"
for t in fap_read fap_split_reads; do
  mkdir -p "corpus/$t"
  for sub in fap warn bad; do
    for f in ../fixtures/$sub/*.fap; do
      [ "$(stat -c %s "$f")" -le 8192 ] && cp "$f" "corpus/$t/${sub}_$(basename "$f")"
    done
  done
  if [ -d ../../shared/third_party ]; then
    find ../../shared/third_party -name '*.fap' -size -40k | while read -r f; do
      cp "$f" "corpus/$t/shared_$(basename "$f")"
    done
  fi
done
mkdir -p corpus/fap_json
for f in ../fixtures/fap/*.fap; do
  cargo run -q --manifest-path ../Cargo.toml -p fap-tools --bin fap-convert -- "$f" --to json > "corpus/fap_json/$(basename "$f" .fap).json"
done
mkdir -p corpus/fdp_parse corpus/vrml_parse
cp ../fixtures/face/grid.fdp ../fixtures/fdp_001.fdp ../fixtures/bad/*.fdp corpus/fdp_parse/
cp ../fixtures/face/grid.wrl ../fixtures/bad/*.wrl corpus/vrml_parse/
if [ -d ../../shared/third_party ]; then
  cp ../../shared/third_party/xface/alice/alice.fdp ../../shared/third_party/crystal-ttvs/Song/song.fdp corpus/fdp_parse/
fi
mkdir -p corpus/ssml_parse corpus/generate
cp ../fixtures/paper/*.ssml ../fixtures/bad-text/*.ssml corpus/ssml_parse/
for f in ../fixtures/paper/*.ssml; do
  # The first byte is the generate target's flags (pinyin, layered, head motion).
  { printf '\x00'; cat "$f"; } > "corpus/generate/$(basename "$f")"
done
printf '\x03er4 ba2, ni3 hao3' > corpus/generate/pinyin_layered.txt
mkdir -p corpus/fba_decode
for f in ../fixtures/fap/xface_00*.fap; do
  cargo run -q --manifest-path ../Cargo.toml -p fap-tools --bin fap-convert -- "$f" --to fba > "corpus/fba_decode/$(basename "$f" .fap).fba"
done
mkdir -p corpus/obj_parse corpus/timing_parse
cp ../fixtures/mesh/*.obj corpus/obj_parse/
cp ../fixtures/bad-text/*.tsv corpus/timing_parse/ 2>/dev/null || true
printf '0.3\t0.5\tni3\n0.5\t0.8\thao3\n' > corpus/timing_parse/tsv.tsv
mkdir -p corpus/tts_timing_parse
cp ../fixtures/timing/* corpus/tts_timing_parse/
if [ -d ../../shared/third_party ]; then
  cp ../../shared/third_party/crystal-ttvs/Demo/demoPutonghua.txt corpus/timing_parse/
fi
mkdir -p corpus/live_rest
# The first byte is the flags (pinyin, layered, lead); `|` cuts fragments.
printf '\x02\x05你好。|\x0f今天天气很好，|<expression type="joy">真高兴|</expression>' > corpus/live_rest/pauses.txt
printf '\x13ni3 hao3|\x1e|zai4 jian4' > corpus/live_rest/pinyin.txt
mkdir -p corpus/rig_live_link corpus/rig_arkit_json
cp ../fixtures/rig/*.csv corpus/rig_live_link/
cp ../fixtures/rig/*.json corpus/rig_arkit_json/
mkdir -p corpus/glb_load
cp ../fixtures/glb/*.glb corpus/glb_load/
mkdir -p corpus/glb_bake
cp ../fixtures/glb/*.glb corpus/glb_bake/
