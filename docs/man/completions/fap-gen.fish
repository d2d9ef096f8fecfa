complete -c fap-gen -l text -d 'The text itself, instead of a file' -r
complete -c fap-gen -s o -l output -d 'Write the stream here instead of standard output' -r -F
complete -c fap-gen -l out-dir -d 'Generate a stream for every input into DIR (created if missing), each named `<input\'s stem>.<format\'s extension>`. A bad input is reported and the others still generated; the exit status is the worst outcome' -r -F
complete -c fap-gen -l fps -d 'Frames per second, from 0.001 to 1000' -r
complete -c fap-gen -l jobs -d 'Threads computing and formatting frames (default: every core). The output is the same for any number' -r
complete -c fap-gen -l model -d 'A model file (TOML, the shape of the built-in one: `--print-model`)' -r -F
complete -c fap-gen -l mode -d 'How visemes and expressions are combined: `layered` adds the expression to the speech (its mouth stays visible; b/p/m still close), `paper` is the paper\'s Eq. 3' -r -f -a "paper\t''
layered\t''"
complete -c fap-gen -l seed -d 'Seed of blinks and head motion (same seed, same output)' -r
complete -c fap-gen -l timing -d 'Syllable timing from a TTS: a Crystal TTVS syllable file, a TSV `start end syllable`, ElevenLabs\' alignment, Azure or edge-tts word events (JSON lines), SRT or WebVTT' -r -F
complete -c fap-gen -l timing-format -d 'The timing file\'s format (default: ElevenLabs, Azure, edge-tts, SRT and WebVTT by their content; otherwise from the extension, .tsv is TSV, else Crystal)' -r -f -a "crystal\t''
tsv\t''
elevenlabs\t''
azure\t''
edge-tts\t''
srt\t''
vtt\t''"
complete -c fap-gen -l encoding -d 'The text\'s encoding: auto (BOM, else UTF-8, else GB18030), utf-8, utf-16le, utf-16be, gb18030 (gbk)' -r
complete -c fap-gen -l format -d 'Output form: fap, json or csv, or a rig\'s (arkit-csv, arkit-json, talkinghead-json, rhubarb-json, vrm-json: docs/rigs.md); with --stream, jsonl (the default there) or xface-frames' -r -f -a "fap\t''
json\t''
csv\t''
jsonl\t'One JSON object per frame and line (--stream)'
xface-frames\t'Headerless Xface mask/values line pairs (--stream)'
arkit-csv\t'Live Link Face\'s CSV of ARKit weights (docs/rigs.md)'
arkit-json\t'ARKit weights per frame as JSON'
talkinghead-json\t'TalkingHead\'s viseme and word lists, from the generator\'s own visemes'
rhubarb-json\t'Rhubarb Lip Sync\'s mouth cues, from the generator\'s own visemes'
vrm-json\t'VRM 1.0 expression weights per frame'"
complete -c fap-gen -l rig -d 'With --stream --format jsonl: add each frame\'s rig weights to its line, for any of arkit, oculus and vrm (comma-separated): `"arkit":{"weights":{…},"head":[…],…}`, `"oculus":{"viseme_sil":…}`, `"vrm":{"aa":…}`' -r
complete -c fap-gen -l lead -d 'With --realtime: text that arrives during a rest starts this long after the next frame to come (its anticipatory coarticulation before that frame is cut; from the model\'s lookahead up, nothing is cut)' -r
complete -c fap-gen -l trace -d 'Also write the trace (segments, times, dominance parameters, additions) as JSON' -r -F
complete -c fap-gen -l audio -d 'Also synthesize neutral Mandarin speech for the text with eSpeak NG (voice cmn-latn-pinyin) into this WAV (16-bit mono); the face is timed by the audio' -r -F
complete -c fap-gen -l align -d 'Time the face by a recording of the text (WAV of any rate, mono or stereo, 16/24-bit or float; other formats through ffmpeg): each syllable is found where it sounds, by aligning the recording to eSpeak NG saying the text. The face is not made if the alignment\'s confidence is below --min-confidence' -r -F
complete -c fap-gen -l min-confidence -d 'With --align: the lowest confidence (0 to 1) accepted' -r
complete -c fap-gen -l espeak -d 'The eSpeak NG program (default: `espeak-ng` on PATH), for --audio or --align' -r -F
complete -c fap-gen -l timing-out -d 'Write each syllable\'s times as TSV `start end syllable` (seconds), as --timing reads' -r -F
complete -c fap-gen -l print-completions -d 'Print this program\'s completion script for SHELL and exit' -r -f -a "bash\t'GNU Bash (bash-completion)'
zsh\t'Zsh (a `_program` file for a folder on `$fpath`)'
fish\t'Fish'"
complete -c fap-gen -l print-model -d 'Print the built-in model and exit'
complete -c fap-gen -l no-blink -d 'No random blinks'
complete -c fap-gen -l head-motion -d 'Add subtle head motion (FAP 48-50)'
complete -c fap-gen -l pinyin -d 'The text is tone-numbered pinyin (`ni3 hao3`)'
complete -c fap-gen -l stream -d 'Read text from standard input as it arrives (a line, or an SSML fragment ended by a blank line; elements may stay open across lines) and write each frame to standard output as soon as it is final, flushed: jsonl or xface-frames'
complete -c fap-gen -l realtime -d 'Pace the frames to the wall clock (frame n at start + n / fps); while no text comes, rest frames (the mouth at rest, blinks going on, the expression held)'
complete -c fap-gen -l stream-trace -d 'With --stream (jsonl): also write each viseme as it is placed (`{"event":"viseme","syllable","viseme","t_on","t_off"}`) and each rest (`{"event":"rest","from","to"}`)'
complete -c fap-gen -s q -l quiet -d 'No summary on standard error (a batch still ends with one if an input failed)'
complete -c fap-gen -l print-man -d 'Print this program\'s man page (roff) and exit'
complete -c fap-gen -s h -l help -d 'Print help (see more with \'--help\')'
complete -c fap-gen -s V -l version -d 'Print version'
