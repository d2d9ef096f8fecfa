complete -c fap-serve -l audio -d 'The audio the page plays in step with the avatar\'s animation (.wav, .mp3, .ogg, .flac)' -r -F
complete -c fap-serve -l addr -d 'The address to listen on (port 0 picks a free port)' -r
complete -c fap-serve -l web -d 'The player\'s folder (index.html, player.js, node_modules/three after `npm ci`); by default `web/` in the current folder, else the repository\'s' -r -F
complete -c fap-serve -l print-completions -d 'Print this program\'s completion script for SHELL and exit' -r -f -a "bash\t'GNU Bash (bash-completion)'
zsh\t'Zsh (a `_program` file for a folder on `$fpath`)'
fish\t'Fish'"
complete -c fap-serve -l live -d 'Relay a live session\'s JSON lines from standard input to the page at /live'
complete -c fap-serve -l print-man -d 'Print this program\'s man page (roff) and exit'
complete -c fap-serve -s h -l help -d 'Print help (see more with \'--help\')'
complete -c fap-serve -s V -l version -d 'Print version'
