//! Each program's man page and shell completions, generated from its clap definition
//! (`--print-man`, `--print-completions SHELL`). The copies shipped under `docs/man/` are
//! these outputs; a test keeps them up to date.

use std::io::Write as _;

use anyhow::Context as _;
use clap::ValueEnum;

use crate::exit::{self, Failure};

/// The shells completions are generated for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Shell {
    /// GNU Bash (bash-completion).
    Bash,
    /// Zsh (a `_program` file for a folder on `$fpath`).
    Zsh,
    /// Fish.
    Fish,
}

impl Shell {
    fn generator(self) -> clap_complete::Shell {
        match self {
            Shell::Bash => clap_complete::Shell::Bash,
            Shell::Zsh => clap_complete::Shell::Zsh,
            Shell::Fish => clap_complete::Shell::Fish,
        }
    }
}

/// The five programs, for the man pages' SEE ALSO.
pub const PROGRAMS: [&str; 5] = [
    "fap-gen",
    "fap-view",
    "fap-validate",
    "fap-convert",
    "fap-serve",
];

/// The man page (roff, section 1) of `cmd`: name, synopsis, description, options (by
/// heading), exit status, see also, version.
///
/// # Errors
/// Rendering fails (it writes to memory, so only on a clap error).
pub(crate) fn man_page(cmd: clap::Command) -> anyhow::Result<Vec<u8>> {
    let name = cmd.get_name().to_owned();
    let man = clap_mangen::Man::new(cmd).manual("fap-toolchain");
    let mut page = Vec::new();
    let render = |page: &mut Vec<u8>| -> std::io::Result<()> {
        man.render_title(page)?;
        man.render_name_section(page)?;
        man.render_synopsis_section(page)?;
        man.render_description_section(page)?;
        man.render_options_section(page)?;
        writeln!(page, ".SH \"EXIT STATUS\"")?;
        for (code, meaning) in [
            (exit::OK, "success (warnings allowed)"),
            (exit::INVALID, "invalid content"),
            (
                exit::USAGE_OR_IO,
                "a usage error, or a file that cannot be read or written",
            ),
        ] {
            writeln!(page, ".TP\n{code}\n{meaning}")?;
        }
        writeln!(page, ".SH \"SEE ALSO\"")?;
        let others: Vec<String> = PROGRAMS
            .iter()
            .filter(|p| **p != name)
            .map(|p| format!(".BR {} (1)", p.replace('-', "\\-")))
            .collect();
        writeln!(page, "{}", others.join(",\n"))?;
        man.render_version_section(page)
    };
    render(&mut page).context("cannot render the man page")?;
    Ok(page)
}

/// The completion script of `cmd` for `shell`.
pub fn completions(mut cmd: clap::Command, shell: Shell) -> Vec<u8> {
    let name = cmd.get_name().to_owned();
    let mut script = Vec::new();
    // Into memory: clap_complete panics when its writer fails (a closed pipe).
    clap_complete::generate(shell.generator(), &mut cmd, name, &mut script);
    script
}

/// The documentation flags every program has: `--print-man` and `--print-completions SHELL`.
/// Each is used alone (no input needed).
#[derive(clap::Args, Debug, Default)]
#[command(next_help_heading = "Documentation")]
pub struct DocArgs {
    /// Print this program's man page (roff) and exit.
    #[arg(long, exclusive = true)]
    pub print_man: bool,

    /// Print this program's completion script for SHELL and exit.
    #[arg(long, value_enum, value_name = "SHELL", exclusive = true)]
    pub print_completions: Option<Shell>,
}

impl DocArgs {
    /// Prints the man page or completions if one was asked for; `Ok(true)` then, and the
    /// program exits. `command` gives the program's clap definition.
    ///
    /// # Errors
    /// Standard output cannot be written (exit 2).
    pub fn handle(&self, command: impl FnOnce() -> clap::Command) -> Result<bool, Failure> {
        let bytes = if self.print_man {
            man_page(command()).map_err(Failure::Io)?
        } else if let Some(shell) = self.print_completions {
            completions(command(), shell)
        } else {
            return Ok(false);
        };
        print(&bytes).map_err(Failure::Io)?;
        Ok(true)
    }
}

/// Writes `bytes` to standard output, all at once.
///
/// # Errors
/// Standard output cannot be written (a closed pipe counts as success in `run_main`).
pub fn print(bytes: &[u8]) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    out.write_all(bytes)
        .and_then(|()| out.flush())
        .context("cannot write to standard output")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> clap::Command {
        clap::Command::new("fap-sample")
            .version("1.2.3")
            .about("A sample program.")
            .arg(clap::Arg::new("input").help("The input file."))
            .arg(clap::Arg::new("fps").long("fps").help("Frames per second."))
    }

    #[test]
    fn man_page_names_the_program_and_its_options() {
        let page = String::from_utf8(man_page(sample()).expect("renders")).expect("utf-8");
        assert!(page.starts_with(".ie"), "{page}");
        assert!(page.contains(".TH fap-sample 1"), "{page}");
        assert!(page.contains("fps"), "{page}");
        assert!(page.contains("1.2.3"), "{page}");
    }

    #[test]
    fn completions_for_every_shell() {
        for shell in [Shell::Bash, Shell::Zsh, Shell::Fish] {
            let script = String::from_utf8(completions(sample(), shell)).expect("utf-8");
            assert!(script.contains("fap-sample"), "{shell:?}");
            assert!(script.contains("fps"), "{shell:?}");
        }
    }
}
