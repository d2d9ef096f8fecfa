complete -c fap-validate -l dialect -d 'The .fap dialect to check against' -r -f -a "auto\t'Detect from the content'
xface\t'Xface 1.0: 68-entry masks, FAP 1/2 as 4 and 6 fields'
xface-old\t'Older Xface and Crystal TTVS: FAP 1/2 as one number each'
greta\t'Greta: 69-entry masks, names with spaces, integers'
vreng\t'VREng: versions 2.0/2.1, frames may be numbered from 1'"
complete -c fap-validate -l mesh -d 'Check .fdp files against their meshes, read from DIR (e.g. the .fdp\'s folder)' -r -F
complete -c fap-validate -l format -d 'Output format' -r -f -a "text\t'Lines for people and editors'
json\t'One JSON document for scripts'"
complete -c fap-validate -l print-completions -d 'Print this program\'s completion script for SHELL and exit' -r -f -a "bash\t'GNU Bash (bash-completion)'
zsh\t'Zsh (a `_program` file for a folder on `$fpath`)'
fish\t'Fish'"
complete -c fap-validate -l strict -d 'Stop at the first error in each .fap file (by default every error is reported)'
complete -c fap-validate -s q -l quiet -d 'Print only errors and the summary lines, not warnings'
complete -c fap-validate -l print-man -d 'Print this program\'s man page (roff) and exit'
complete -c fap-validate -s h -l help -d 'Print help (see more with \'--help\')'
complete -c fap-validate -s V -l version -d 'Print version'
