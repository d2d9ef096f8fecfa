complete -c fap-view -s o -l output -d 'The output file or folder; without it, the stream plays in a window' -r -F
complete -c fap-view -l to -d 'The output\'s form, whatever its name says: needed for `-o -` (standard output: png, gif, apng or y4m)' -r -f -a "png\t'One PNG image (or a sheet)'
gif\t'Animated GIF'
apng\t'Animated PNG'
y4m\t'YUV4MPEG2 video (4:4:4), for piping into a player or encoder'
mp4\t'H.264 MP4 through ffmpeg (a file only)'"
complete -c fap-view -l live -d 'Record a live stream (jsonl or xface-frames, as `fap-gen --stream` writes it) into OUT as it arrives: .y4m, .mp4 (through ffmpeg), .gif or a folder of PNGs. The recording is complete when the stream ends' -r -F
complete -c fap-view -l jobs -d 'Threads rendering an animation (default: every core)' -r
complete -c fap-view -l face -d 'A face definition (.fdp) with its meshes, or a glTF head (.glb) with morph targets named for ARKit, Oculus visemes or VRM; default: the built-in face' -r -F
complete -c fap-view -l export-face -d 'Write the face as OUT.glb, or the built-in face into the folder OUT' -r -F
complete -c fap-view -l morphs -d 'The morph targets of a GLB: `rig` (ARKit and Oculus, the default of --export-face) or `fap` (those and one per translational FAP, which a baked -o OUT.glb always has)' -r -f -a "rig\t'The 52 ARKit shapes and the 15 Oculus visemes'
fap\t'Those, and one target per translational FAP'"
complete -c fap-view -l frame -d 'Render this frame (index in the stream, from 0)' -r
complete -c fap-view -l frames -d 'Render frames A..B (indices, both included)' -r
complete -c fap-view -l size -d 'Image size (default 512x512; 900x360 for --plot)' -r
complete -c fap-view -l view -d 'Camera' -r -f -a "front\t'Straight in front'
side\t'From the face\'s left'
three-quarter\t'Three-quarter'
orbit\t'Turning around the head over the animation (one turn per 8 s)'"
complete -c fap-view -l supersample -d 'Anti-aliasing: render each picture at N times its size and average it down (1 to 4; 1 is none). Default 2 for a PNG picture or sheet, 1 for animations, frame folders and the window, where speed counts. Lowered where the rendered size would pass 8192' -r
complete -c fap-view -l sheet -d 'A sheet of COLSxROWS frames (each at most 20) spread evenly over the chosen range, in one PNG' -r
complete -c fap-view -l overlay -d 'Draw over the face (repeatable, or comma-separated)' -r -f -a "points\t'Bound feature points, with their names'
zones\t'Influence zones (the vertices each feature point moves)'
counter\t'Frame number and time code'"
complete -c fap-view -l plot -d 'Plot these FAPs (numbers, comma-separated) over time instead of rendering' -r
complete -c fap-view -l plot-dominance -d 'Draw the paper\'s Fig. 6 from this trace (written by `fap-gen --trace` with the stream): each segment\'s dominance for the first --plot FAP (default 3, open_jaw) above, the blended values of the --plot FAPs below' -r -F
complete -c fap-view -l audio -d 'A WAV file muxed into .mp4 output, or played with the window (by ffplay)' -r -F
complete -c fap-view -l background -d 'Background colour, as RRGGBB hex' -r
complete -c fap-view -l deform -d 'What a FAP value means to the face: `standard` moves every feature point by exactly its value in FAPU on any face; `xface` plays the .fdp\'s weights as Xface 1.0 does (with its raised cosine on the lips too)' -r -f -a "standard\t'Every feature point moves by exactly its FAP\'s value in FAPU'
xface\t'Xface 1.0\'s raw influence weights'"
complete -c fap-view -l print-completions -d 'Print this program\'s completion script for SHELL and exit' -r -f -a "bash\t'GNU Bash (bash-completion)'
zsh\t'Zsh (a `_program` file for a folder on `$fpath`)'
fish\t'Fish'"
complete -c fap-view -l loop -d 'In the window, start with loop on (`l` toggles it)'
complete -c fap-view -l no-fill -d 'Do not fill missing left/right and inner/outer FAPs before deforming'
complete -c fap-view -l xface-falloff -d 'Use Xface\'s raised cosine for the lip points too (instead of the paper\'s RBF)'
complete -c fap-view -s q -l quiet -d 'No progress on standard error'
complete -c fap-view -l print-man -d 'Print this program\'s man page (roff) and exit'
complete -c fap-view -s h -l help -d 'Print help (see more with \'--help\')'
complete -c fap-view -s V -l version -d 'Print version'
