//! `fap-serve`: serves the web player (`web/`), the avatar and audio it should open, and a
//! live session's frame lines over a WebSocket.

use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{CommandFactory as _, Parser};
use fap_tools::exit::{self, Failure};
use fap_tools::manual::DocArgs;
use fap_tools::serve::{ServeOptions, Server};

/// Serve the web player: a browser page (three.js) that plays a GLB avatar with its audio,
/// and drives any ARKit-rigged GLB from a live `fap-gen --stream --rig arkit` session.
///
/// Open the printed address in a browser. Files can also be dropped on the page.
/// `fap-gen --stream --rig arkit --realtime < dialog.txt | fap-serve --live avatar.glb` relays each
/// frame line from standard input to every page connected at /live; a page plays the frames
/// at their own times ("t"), so paced (`--realtime`) and unpaced sessions look the same.
/// The server answers only GET and HEAD, for files in the player's folder and the files
/// given here; it listens on the loopback address unless told otherwise.
#[derive(Parser, Debug)]
#[command(name = "fap-serve", version, after_help = exit::HELP)]
struct Cli {
    /// The GLB avatar the page opens (e.g. from `fap-view IN -o OUT.glb`).
    #[arg(value_name = "GLB")]
    glb: Option<PathBuf>,

    /// The audio the page plays in step with the avatar's animation (.wav, .mp3, .ogg, .flac).
    #[arg(long, value_name = "FILE")]
    audio: Option<PathBuf>,

    /// Relay a live session's JSON lines from standard input to the page at /live.
    #[arg(long)]
    live: bool,

    /// The address to listen on (port 0 picks a free port).
    #[arg(long, default_value = "127.0.0.1:8000", value_name = "ADDR")]
    addr: SocketAddr,

    /// The player's folder (index.html, player.js, node_modules/three after `npm ci`);
    /// by default `web/` in the current folder, else the repository's.
    #[arg(long, value_name = "DIR")]
    web: Option<PathBuf>,

    #[command(flatten)]
    docs: DocArgs,
}

/// The player's folder: `--web`, else `./web`, else the `web/` folder of the source tree
/// this program was built from.
fn web_dir(given: Option<&Path>) -> PathBuf {
    if let Some(dir) = given {
        return dir.to_path_buf();
    }
    let here = PathBuf::from("web");
    if here.join("index.html").is_file() {
        return here;
    }
    let built = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../web");
    if built.join("index.html").is_file() {
        return built;
    }
    here
}

fn run(cli: &Cli) -> Result<u8, Failure> {
    let opts = ServeOptions {
        web_dir: web_dir(cli.web.as_deref()),
        glb: cli.glb.clone(),
        audio: cli.audio.clone(),
        live: cli.live,
    };
    let server = Server::bind(cli.addr, opts).map_err(Failure::Io)?;
    let addr = server
        .local_addr()
        .ok_or_else(|| Failure::io("the server has no IP address"))?;
    if cli.live {
        server.relay(std::io::BufReader::new(std::io::stdin()), |counts| {
            let skipped = if counts.skipped > 0 {
                format!(
                    ", {} skipped (longer than {} MiB or not UTF-8)",
                    counts.skipped,
                    fap_tools::serve::MAX_LIVE_LINE >> 20
                )
            } else {
                String::new()
            };
            eprintln!(
                "fap-serve: the live input ended ({} relayed{skipped}); still serving",
                fap_tools::diag::count(counts.relayed as usize, "line")
            );
        });
    }
    // The address on standard output, alone, for scripts that start the server on port 0.
    println!("http://{addr}/");
    eprintln!("fap-serve: serving the web player at http://{addr}/ (Ctrl-C stops)");
    server.run();
    Ok(exit::OK)
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    exit::run_main("fap-serve", || {
        if cli.docs.handle(Cli::command)? {
            return Ok(exit::OK);
        }
        run(&cli)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arguments_are_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn parses_flags() {
        let cli = Cli::try_parse_from([
            "fap-serve",
            "a.glb",
            "--audio",
            "a.wav",
            "--live",
            "--addr",
            "127.0.0.1:0",
        ])
        .expect("valid");
        assert_eq!(cli.glb.as_deref(), Some(Path::new("a.glb")));
        assert!(cli.live);
        assert_eq!(cli.addr.port(), 0);
        assert!(Cli::try_parse_from(["fap-serve", "--addr", "localhost"]).is_err());
    }
}
