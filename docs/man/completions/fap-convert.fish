complete -c fap-convert -s o -l output -d 'Write here instead of standard output' -r -F
complete -c fap-convert -l out-dir -d 'Convert every input into DIR (created if missing), each to `<input\'s stem>.<form\'s extension>`: .fap, .json, .csv, or .fdp for .fdp inputs. A bad input is reported and the others still converted; the exit status is the worst outcome' -r -F
complete -c fap-convert -l name -d 'The stream name written in the output\'s header. By default the input\'s, with white space replaced by `_` (and a warning) for forms other than Greta, whose readers split the header at white space' -r
complete -c fap-convert -l to -d 'Output form (default: from the -o extension: .json, .csv, .fba, otherwise xface)' -r -f -a "xface\t'Xface 1.0 .fap that Xface, Greta and VREng all load (68-entry masks, LF)'
xface-exact\t'Xface\'s own sample layout (CRLF, trailing spaces), frames as they are'
xface-old\t'The older Xface / Crystal TTVS form (FAP 1/2 as one number)'
greta\t'Greta (69-entry masks)'
vreng\t'VREng'
json\t'JSON (lossless; the shape is documented in the README)'
csv\t'CSV, one row per frame'
fba\t'The binary MPEG-4 FBA stream (`.fba`), quantised by `--quant`'
arkit-csv\t'Live Link Face\'s CSV: ARKit\'s 52 weights and the head and eye rotations (`docs/rigs.md`)'
arkit-json\t'ARKit weights per frame as JSON, keyed by Apple\'s names'
talkinghead-json\t'TalkingHead\'s `speakAudio` lists: Oculus visemes and words with their times'
rhubarb-json\t'Rhubarb Lip Sync\'s mouth cues A-H and X'
vrm-json\t'VRM 1.0 expression weights per frame'"
complete -c fap-convert -l values -d 'How .fap values are written' -r -f -a "auto\t'Integers if every value is whole, else exact'
int\t'Rounded to integers'
exact\t'The shortest decimals that read back as the same values'"
complete -c fap-convert -l dialect -d 'The input\'s .fap dialect' -r -f -a "auto\t'Detect from the content'
xface\t'Xface 1.0: 68-entry masks, FAP 1/2 as 4 and 6 fields'
xface-old\t'Older Xface and Crystal TTVS: FAP 1/2 as one number each'
greta\t'Greta: 69-entry masks, names with spaces, integers'
vreng\t'VREng: versions 2.0/2.1, frames may be numbered from 1'"
complete -c fap-convert -l frames -d 'Keep only input frames A..B (both included; A.. and ..B are open)' -r
complete -c fap-convert -l fps -d 'Resample to this frame rate, 0.001 to 1000 (linear; FAP 1/2: nearest frame)' -r
complete -c fap-convert -l scale-from -d 'Re-express the values for another face: with --scale-to, each value is scaled by the ratio of the two faces\' FAPU so the motion keeps its size in model units' -r -F
complete -c fap-convert -l scale-to -d 'The face to re-express the values for (see --scale-from)' -r -F
complete -c fap-convert -l quant -d 'For .fba output: fap_quant, 1 to 31 (each FAP\'s step is its QP times this)' -r
complete -c fap-convert -l intra-every -d 'For .fba output: an intra plane at least every N frames (default: only where needed)' -r
complete -c fap-convert -l fill -d 'Fill in missing left/right and inner/outer FAPs from their counterparts' -r -f -a "standard\t'The standard decoder\'s: by mask, inner/outer both ways, left/right too'
xface\t'Xface 1.0\'s `adjustFAPs`: by value, inner/outer only'"
complete -c fap-convert -l print-completions -d 'Print this program\'s completion script for SHELL and exit' -r -f -a "bash\t'GNU Bash (bash-completion)'
zsh\t'Zsh (a `_program` file for a folder on `$fpath`)'
fish\t'Fish'"
complete -c fap-convert -l drop-high-level -d 'Leave FAP 1 (viseme) and FAP 2 (expression) out of the output'
complete -c fap-convert -l comments -d 'Keep `#` comment lines in .fap output (Xface 1.0 rejects them after the header)'
complete -c fap-convert -l no-interpolation -d 'For .fba output: code every FAP, also those a decoder copies from an identical left/right or inner/outer counterpart (by default they are left out, mask type 2)'
complete -c fap-convert -l canonical -d 'For .fdp input: write the canonical (XFaceEd) layout instead of the input\'s own'
complete -c fap-convert -l print-man -d 'Print this program\'s man page (roff) and exit'
complete -c fap-convert -s h -l help -d 'Print help (see more with \'--help\')'
complete -c fap-convert -s V -l version -d 'Print version'
