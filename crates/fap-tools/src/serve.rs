//! `fap-serve`'s server: the web player's files over HTTP, the avatar and audio it was given,
//! and a live session's frame lines over a WebSocket at `/live`.
//!
//! Only `GET` (and `HEAD`) of files inside the player's folder are answered, by paths made of
//! plain name characters (no `..`, no hidden files) that lead, links followed, to a regular
//! file inside that folder; so the server never shows anything outside it but the files
//! named on its command line. A few worker threads answer requests, so that one client that
//! stops reading holds up only its own.

use std::io::{BufRead, Read as _};
use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError, SyncSender, TrySendError, sync_channel};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use anyhow::Context as _;
use fap_format::fap::live::MAX_LINE_BYTES;

/// The longest live line relayed, the frame lines' own limit; longer ones are skipped with a
/// note (fap-gen's frame lines are a few kilobytes).
pub const MAX_LIVE_LINE: usize = MAX_LINE_BYTES;

/// Frame lines queued for one page (a few kilobytes each); a page that falls this far
/// behind loses lines, not its connection.
const CLIENT_QUEUE: usize = 256;

/// The most pages following the live session at once; more are turned away (503).
pub(crate) const MAX_LIVE_PAGES: usize = 32;

/// Threads answering requests.
const WORKERS: usize = 4;

/// How often a quiet live connection is checked for a page that went away.
const PING_EVERY: Duration = Duration::from_secs(5);

/// What the server offers.
#[derive(Clone, Debug)]
pub struct ServeOptions {
    /// The player's folder: `index.html`, `player.js` and `node_modules/three`.
    pub web_dir: PathBuf,
    /// The avatar the page opens (served as `media/NAME`).
    pub glb: Option<PathBuf>,
    /// The audio the page plays with it.
    pub audio: Option<PathBuf>,
    /// Whether a live session is relayed at `/live` (the page then connects).
    pub live: bool,
}

/// The live session's pages, and whether the session has ended.
#[derive(Default)]
struct Live {
    /// Each page's share of the lines.
    pages: Mutex<Vec<SyncSender<Arc<str>>>>,
    /// The input ended: pages were told, and new ones are turned away.
    ended: AtomicBool,
}

type Clients = Arc<Live>;

/// A bound server, ready to run.
pub struct Server {
    http: Arc<tiny_http::Server>,
    opts: Arc<ServeOptions>,
    clients: Clients,
}

/// How many live lines were relayed, and how many were skipped.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LiveCounts {
    /// Lines sent on to the pages.
    pub relayed: u64,
    /// Lines longer than [`MAX_LIVE_LINE`] or not UTF-8, skipped.
    pub skipped: u64,
}

impl Server {
    /// Binds `addr` (port 0 picks a free one) after checking that the player's folder holds
    /// the page and three.js.
    ///
    /// # Errors
    /// The folder lacks the page or three.js (`npm ci` was not run), a given file cannot be
    /// read, or the address cannot be bound.
    pub fn bind(addr: SocketAddr, mut opts: ServeOptions) -> anyhow::Result<Server> {
        for file in opts.glb.iter().chain(&opts.audio) {
            let meta = std::fs::metadata(file)
                .with_context(|| format!("cannot read {}", file.display()))?;
            if !meta.is_file() {
                anyhow::bail!("cannot read {}: not a regular file", file.display());
            }
        }
        let index = opts.web_dir.join("index.html");
        if !index.is_file() {
            anyhow::bail!(
                "{}: the web player's folder has no index.html (pass --web with the repository's web/ folder)",
                opts.web_dir.display()
            );
        }
        let three = opts
            .web_dir
            .join("node_modules/three/build/three.module.js");
        if !three.is_file() {
            anyhow::bail!(
                "{}: three.js is not installed there (run `npm ci` in that folder)",
                opts.web_dir.display()
            );
        }
        // Served paths are checked against the folder itself, links followed.
        opts.web_dir = std::fs::canonicalize(&opts.web_dir)
            .with_context(|| format!("cannot read {}", opts.web_dir.display()))?;
        let http = tiny_http::Server::http(addr)
            .map_err(|e| anyhow::anyhow!("cannot listen on {addr}: {e}"))?;
        Ok(Server {
            http: Arc::new(http),
            opts: Arc::new(opts),
            clients: Arc::default(),
        })
    }

    /// The address the server listens on.
    pub fn local_addr(&self) -> Option<SocketAddr> {
        self.http.server_addr().to_ip()
    }

    /// Starts relaying `input`'s lines to every page connected at `/live`, on a thread of
    /// its own; `on_end` is called with the counts when the input ends.
    pub fn relay(
        &self,
        input: impl BufRead + Send + 'static,
        on_end: impl FnOnce(LiveCounts) + Send + 'static,
    ) {
        let clients = Arc::clone(&self.clients);
        std::thread::spawn(move || on_end(relay_lines(input, &clients)));
    }

    /// Answers requests, on [`WORKERS`] threads, until the process ends.
    pub fn run(self) {
        let workers: Vec<_> = (0..WORKERS)
            .map(|_| {
                let (http, opts, clients) = (
                    Arc::clone(&self.http),
                    Arc::clone(&self.opts),
                    Arc::clone(&self.clients),
                );
                std::thread::spawn(move || {
                    for request in http.incoming_requests() {
                        respond(request, &opts, &clients);
                    }
                })
            })
            .collect();
        for w in workers {
            let _ = w.join();
        }
    }
}

/// Sends each line of `input` to every page; when it ends, tells them, closes their
/// connections and turns new ones away. Returns the counts.
fn relay_lines(mut input: impl BufRead, clients: &Clients) -> LiveCounts {
    let mut counts = LiveCounts::default();
    let mut line = Vec::new();
    loop {
        line.clear();
        let n = match (&mut input)
            .take(MAX_LIVE_LINE as u64 + 1)
            .read_until(b'\n', &mut line)
        {
            Ok(0) | Err(_) => break,
            Ok(n) => n,
        };
        if n > MAX_LIVE_LINE && line.last() != Some(&b'\n') {
            // The rest of an overlong line, up to its end, is skipped too.
            counts.skipped += 1;
            if crate::live_generation::skip_line(&mut input).is_err() {
                break;
            }
            continue;
        }
        let Ok(text) = std::str::from_utf8(&line) else {
            counts.skipped += 1;
            continue;
        };
        let text = text.trim_end_matches(['\n', '\r']);
        if text.trim().is_empty() {
            continue;
        }
        broadcast(clients, Arc::from(text));
        counts.relayed += 1;
    }
    broadcast(clients, Arc::from(r#"{"event":"end"}"#));
    clients.ended.store(true, Ordering::SeqCst);
    // The pages' senders dropped: each page's loop sends what is queued, then closes.
    if let Ok(mut pages) = clients.pages.lock() {
        pages.clear();
    }
    counts
}

fn broadcast(clients: &Clients, line: Arc<str>) {
    let Ok(mut list) = clients.pages.lock() else {
        return;
    };
    list.retain(|tx| match tx.try_send(Arc::clone(&line)) {
        // A page too far behind loses this line, not its place.
        Ok(()) | Err(TrySendError::Full(_)) => true,
        Err(TrySendError::Disconnected(_)) => false,
    });
}

fn header(name: &str, value: &str) -> tiny_http::Header {
    #[allow(clippy::expect_used)]
    tiny_http::Header::from_bytes(name.as_bytes(), value.as_bytes())
        .expect("header names and values here are ASCII")
}

fn text_response(status: u16, body: &str) -> tiny_http::Response<std::io::Cursor<Vec<u8>>> {
    tiny_http::Response::from_data(body.as_bytes().to_vec())
        .with_status_code(status)
        .with_header(header("Content-Type", "text/plain; charset=utf-8"))
}

/// The content type of a served file, by its extension.
fn content_type(path: &Path) -> &'static str {
    match path.extension().and_then(|e| e.to_str()).unwrap_or("") {
        "html" => "text/html; charset=utf-8",
        "js" | "mjs" => "text/javascript; charset=utf-8",
        "css" => "text/css; charset=utf-8",
        "json" => "application/json",
        "png" => "image/png",
        "glb" => "model/gltf-binary",
        "gltf" => "model/gltf+json",
        "wav" => "audio/wav",
        "mp3" => "audio/mpeg",
        "ogg" => "audio/ogg",
        "flac" => "audio/flac",
        _ => "application/octet-stream",
    }
}

/// The file under `web_dir` that `url_path` names, if it is a plain relative path.
pub(crate) fn resolve(web_dir: &Path, url_path: &str) -> Option<PathBuf> {
    let path = url_path.split(['?', '#']).next().unwrap_or("");
    let path = path.strip_prefix('/')?;
    let path = if path.is_empty() || path.ends_with('/') {
        format!("{path}index.html")
    } else {
        path.to_owned()
    };
    let plain = |part: &str| {
        !part.is_empty()
            && !part.starts_with('.')
            && part
                .bytes()
                .all(|b| b.is_ascii_alphanumeric() || matches!(b, b'.' | b'_' | b'-' | b'@'))
    };
    if !path.split('/').all(plain) {
        return None;
    }
    Some(web_dir.join(path))
}

/// The URL a given file is served at.
fn media_url(file: &Path) -> String {
    let name = file
        .file_name()
        .map(|n| n.to_string_lossy())
        .unwrap_or_default();
    let safe: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-') {
                c
            } else {
                '_'
            }
        })
        .collect();
    format!("media/{safe}")
}

fn media_list(opts: &ServeOptions) -> String {
    serde_json::json!({
        "glb": opts.glb.as_deref().map(media_url),
        "audio": opts.audio.as_deref().map(media_url),
        "live": opts.live,
    })
    .to_string()
}

/// True if `file`, links followed, is inside the (canonical) folder `root`.
fn inside(root: &Path, file: &Path) -> bool {
    std::fs::canonicalize(file).is_ok_and(|f| f.starts_with(root))
}

fn respond(request: tiny_http::Request, opts: &ServeOptions, clients: &Clients) {
    let method = request.method().clone();
    if !matches!(method, tiny_http::Method::Get | tiny_http::Method::Head) {
        let _ = request.respond(text_response(405, "only GET and HEAD are answered\n"));
        return;
    }
    let url = request
        .url()
        .split(['?', '#'])
        .next()
        .unwrap_or("")
        .to_owned();
    if url == "/live" {
        accept_live(request, opts, clients);
        return;
    }
    if url == "/media.json" {
        let body = media_list(opts);
        let _ = request.respond(
            tiny_http::Response::from_data(body.into_bytes())
                .with_header(header("Content-Type", "application/json"))
                .with_header(header("Cache-Control", "no-store")),
        );
        return;
    }
    let given = opts
        .glb
        .iter()
        .chain(&opts.audio)
        .find(|f| format!("/{}", media_url(f)) == url);
    let file = match given {
        Some(f) => Some(f.clone()),
        None => resolve(&opts.web_dir, &url),
    };
    let file = file.filter(|f| given.is_some() || inside(&opts.web_dir, f));
    let Some(file) = file else {
        let _ = request.respond(text_response(404, "not found\n"));
        return;
    };
    match std::fs::File::open(&file) {
        Ok(f) if f.metadata().is_ok_and(|m| m.is_file()) => {
            let response = tiny_http::Response::from_file(f)
                .with_header(header("Content-Type", content_type(&file)))
                .with_header(header("Cache-Control", "no-cache"));
            let _ = request.respond(response);
        }
        _ => {
            let _ = request.respond(text_response(404, "not found\n"));
        }
    }
}

fn accept_live(request: tiny_http::Request, opts: &ServeOptions, clients: &Clients) {
    let key = request
        .headers()
        .iter()
        .find(|h| h.field.equiv("Sec-WebSocket-Key"))
        .map(|h| h.value.as_str().to_owned());
    let upgrade = request
        .headers()
        .iter()
        .any(|h| h.field.equiv("Upgrade") && h.value.as_str().eq_ignore_ascii_case("websocket"));
    let (Some(key), true, true) = (key, upgrade, opts.live) else {
        let why = if opts.live {
            "/live takes a WebSocket\n"
        } else {
            "no live session: start fap-serve with --live\n"
        };
        let _ = request.respond(text_response(400, why));
        return;
    };
    if clients.ended.load(Ordering::SeqCst) {
        let _ = request.respond(text_response(410, "the live session has ended\n"));
        return;
    }
    let Ok(mut pages) = clients.pages.lock() else {
        return;
    };
    if pages.len() >= MAX_LIVE_PAGES {
        drop(pages);
        let _ = request.respond(text_response(
            503,
            "too many pages follow the live session already\n",
        ));
        return;
    }
    let accept = tungstenite::handshake::derive_accept_key(key.as_bytes());
    let response = tiny_http::Response::empty(tiny_http::StatusCode(101))
        .with_header(header("Sec-WebSocket-Accept", &accept));
    let (tx, rx) = sync_channel(CLIENT_QUEUE);
    pages.push(tx);
    drop(pages);
    let stream = request.upgrade("websocket", response);
    std::thread::spawn(move || send_lines(stream, rx));
}

fn send_lines(stream: Box<dyn tiny_http::ReadWrite + Send>, lines: Receiver<Arc<str>>) {
    let mut socket =
        tungstenite::WebSocket::from_raw_socket(stream, tungstenite::protocol::Role::Server, None);
    loop {
        let sent = match lines.recv_timeout(PING_EVERY) {
            Ok(line) => socket.send(tungstenite::Message::text(line.as_ref())),
            // Quiet: a ping finds a page that went away.
            Err(RecvTimeoutError::Timeout) => {
                socket.send(tungstenite::Message::Ping(Vec::new().into()))
            }
            Err(RecvTimeoutError::Disconnected) => break,
        };
        if sent.is_err() {
            return;
        }
    }
    let _ = socket.close(None);
    let _ = socket.flush();
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resolves_plain_paths_only() {
        let web = Path::new("/srv/web");
        assert_eq!(resolve(web, "/"), Some(web.join("index.html")));
        assert_eq!(resolve(web, "/player.js?v=1"), Some(web.join("player.js")));
        assert_eq!(
            resolve(web, "/node_modules/three/build/three.module.js"),
            Some(web.join("node_modules/three/build/three.module.js"))
        );
        for bad in [
            "/../etc/passwd",
            "/a/../../b",
            "/.git/config",
            "//etc/passwd",
            "/a%2e%2e/b",
            "x",
            "/a b",
        ] {
            assert_eq!(resolve(web, bad), None, "{bad}");
        }
    }

    #[test]
    fn media_urls_are_plain() {
        assert_eq!(
            media_url(Path::new("/tmp/my avatar.glb")),
            "media/my_avatar.glb"
        );
        assert_eq!(media_url(Path::new("a/你好.wav")), "media/__.wav");
    }

    #[test]
    fn relays_lines_and_skips_overlong_ones() {
        let clients: Clients = Arc::default();
        let (tx, rx) = sync_channel(16);
        clients.pages.lock().expect("lock").push(tx);
        let long = "x".repeat(MAX_LIVE_LINE + 10);
        let mut input =
            format!("{{\"frame\":0}}\n\n{long}\n{{\"frame\":1}}\r\n\u{0}\n").into_bytes();
        input.extend_from_slice(b"\xff not UTF-8\n");
        let counts = relay_lines(std::io::Cursor::new(input), &clients);
        assert_eq!(
            counts,
            LiveCounts {
                relayed: 3,
                skipped: 2
            }
        );
        // The end closes every page's connection and turns new pages away.
        assert!(clients.ended.load(Ordering::SeqCst));
        assert!(clients.pages.lock().expect("lock").is_empty());
        let got: Vec<String> = rx.try_iter().map(|s| s.to_string()).collect();
        assert_eq!(
            got,
            [
                "{\"frame\":0}",
                "{\"frame\":1}",
                "\u{0}",
                r#"{"event":"end"}"#
            ]
        );
    }
}
