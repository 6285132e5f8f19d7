//! Helpers of the viewer tests (`tests/view_server.rs`,
//! `tests/view_browser.rs`): a `twopass view` child that is killed when
//! dropped, and a hand-written HTTP/1.1 client over `TcpStream` (no crate:
//! the tests need GET, a raw request line, and nothing else).
#![allow(dead_code)]

#[path = "../skip/mod.rs"]
pub mod skip;
pub mod webdriver;

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::Duration;

pub fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_twopass")
}

pub fn example(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(rel)
}

/// A coarse solution of `scene` saved in `dir` (seconds, not minutes).
pub fn coarse_solution(scene: &Path, dir: &Path, name: &str) -> PathBuf {
    let out = dir.join(format!("{name}.tpsol"));
    let status = Command::new(bin())
        .arg("solve")
        .arg(scene)
        .args(["-q", "-o"])
        .arg(&out)
        .args(["--patch-size", "140", "--element-size", "35"])
        .args(["--hemicube-resolution", "32"])
        .status()
        .expect("run twopass solve");
    assert!(status.success(), "twopass solve {}", scene.display());
    out
}

/// A child process killed (and reaped) on drop, so a failing test leaves
/// nothing running.
pub struct Killed(pub Child);

impl Drop for Killed {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// `twopass view ARGS --port 0`, and the address it printed.
pub fn start_view(args: &[&str]) -> (Killed, SocketAddr) {
    let mut child = Command::new(bin())
        .arg("view")
        .args(args)
        .args(["--port", "0", "-q"])
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("start twopass view");
    let stdout = child.stdout.take().unwrap();
    let child = Killed(child);
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let mut line = String::new();
        let _ = BufReader::new(stdout).read_line(&mut line);
        let _ = tx.send(line);
    });
    let line = rx
        .recv_timeout(Duration::from_secs(120))
        .expect("twopass view printed its URL within 120 s");
    let url = line
        .trim()
        .strip_prefix("twopass view: serving http://")
        .unwrap_or_else(|| panic!("unexpected first line {line:?}"));
    let addr: SocketAddr = url.trim_end_matches('/').parse().expect("an address");
    assert!(addr.ip().is_loopback(), "binds loopback by default: {addr}");
    (child, addr)
}

/// An HTTP answer.
#[derive(Debug)]
pub struct Answer {
    pub status: u16,
    pub headers: Vec<(String, String)>,
    pub body: Vec<u8>,
}

impl Answer {
    pub fn header(&self, name: &str) -> Option<&str> {
        self.headers
            .iter()
            .find(|(k, _)| k.eq_ignore_ascii_case(name))
            .map(|(_, v)| v.as_str())
    }
    pub fn text(&self) -> String {
        String::from_utf8_lossy(&self.body).into_owned()
    }
}

/// Sends `METHOD target HTTP/1.1` as given (no normalisation of the
/// target) with an optional body, and reads the whole answer.
pub fn request(addr: SocketAddr, method: &str, target: &str, body: &[u8]) -> Answer {
    try_request(addr, method, target, body, Duration::from_secs(120)).expect("an HTTP answer")
}

/// [`request`] that reports failure (connection refused, time-out), with a
/// JSON content type when there is a body (WebDriver wants it).
pub fn try_request(
    addr: SocketAddr,
    method: &str,
    target: &str,
    body: &[u8],
    timeout: Duration,
) -> std::io::Result<Answer> {
    let mut s = TcpStream::connect_timeout(&addr, Duration::from_secs(10))?;
    s.set_read_timeout(Some(timeout))?;
    s.set_write_timeout(Some(Duration::from_secs(10)))?;
    let content_type = if body.is_empty() {
        ""
    } else {
        "Content-Type: application/json\r\n"
    };
    write!(
        s,
        "{method} {target} HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n{content_type}Content-Length: {}\r\n\r\n",
        body.len()
    )?;
    s.write_all(body)?;
    // Read to the end of the body by Content-Length (chromedriver keeps
    // the connection open whatever `Connection: close` says), or to EOF.
    let mut raw = Vec::new();
    let mut buf = [0u8; 65536];
    loop {
        if let Some(end) = raw.windows(4).position(|w| w == b"\r\n\r\n") {
            let head = String::from_utf8_lossy(&raw[..end]).to_ascii_lowercase();
            let length = head
                .lines()
                .find_map(|l| l.strip_prefix("content-length:"))
                .and_then(|v| v.trim().parse::<usize>().ok());
            if length.is_some_and(|n| raw.len() >= end + 4 + n) {
                break;
            }
        }
        let n = s.read(&mut buf)?;
        if n == 0 {
            break;
        }
        raw.extend_from_slice(&buf[..n]);
    }
    Ok(parse_answer(&raw))
}

pub fn get(addr: SocketAddr, target: &str) -> Answer {
    request(addr, "GET", target, b"")
}

fn parse_answer(raw: &[u8]) -> Answer {
    let end = raw
        .windows(4)
        .position(|w| w == b"\r\n\r\n")
        .expect("a header block");
    let head = std::str::from_utf8(&raw[..end]).expect("ASCII headers");
    let mut lines = head.split("\r\n");
    let status: u16 = lines
        .next()
        .and_then(|l| l.split(' ').nth(1))
        .and_then(|c| c.parse().ok())
        .expect("a status line");
    let headers: Vec<(String, String)> = lines
        .filter_map(|l| l.split_once(':'))
        .map(|(k, v)| (k.trim().to_string(), v.trim().to_string()))
        .collect();
    let mut body = raw[end + 4..].to_vec();
    if let Some(n) = headers
        .iter()
        .find(|(k, _)| k.eq_ignore_ascii_case("content-length"))
        .and_then(|(_, v)| v.parse::<usize>().ok())
    {
        assert!(body.len() >= n, "body shorter than Content-Length");
        body.truncate(n);
    }
    Answer {
        status,
        headers,
        body,
    }
}

/// The 8-bit RGB pixels of a PNG.
pub fn decode_png(bytes: &[u8]) -> (u32, u32, Vec<u8>) {
    let img = image::load_from_memory_with_format(bytes, image::ImageFormat::Png)
        .expect("a PNG")
        .to_rgb8();
    (img.width(), img.height(), img.into_raw())
}

/// The `/refine` query of a camera JSON value at `width` x `height`.
pub fn refine_query(cam: &serde_json::Value, width: u32, height: u32) -> String {
    let v = |k: &str| {
        cam[k]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.to_string())
            .collect::<Vec<_>>()
            .join(",")
    };
    format!(
        "/refine?eye={}&target={}&up={}&vfov={}&width={width}&height={height}",
        v("eye"),
        v("target"),
        v("up"),
        cam["vfov_deg"]
    )
}

/// A static file server on a free loopback port (tiny_http in a thread,
/// stopped on drop): `/PREFIX/REST` is `ROOT/REST` for each `(PREFIX,
/// ROOT)`; `..` and unknown prefixes are 404. JavaScript as
/// `text/javascript` (module scripts need it).
pub struct StaticServer {
    server: std::sync::Arc<tiny_http::Server>,
    pub addr: SocketAddr,
}

impl Drop for StaticServer {
    fn drop(&mut self) {
        self.server.unblock();
    }
}

pub fn serve_dirs(roots: &[(&str, PathBuf)]) -> StaticServer {
    let server = std::sync::Arc::new(tiny_http::Server::http("127.0.0.1:0").expect("bind"));
    let addr = server.server_addr().to_ip().expect("an IP address");
    let roots: Vec<(String, PathBuf)> = roots
        .iter()
        .map(|(p, r)| (format!("/{}/", p.trim_matches('/')), r.clone()))
        .collect();
    let s = server.clone();
    std::thread::spawn(move || {
        for rq in s.incoming_requests() {
            let url = rq.url().split('?').next().unwrap_or("").to_string();
            let file = roots.iter().find_map(|(p, root)| {
                let rest = url.strip_prefix(p.as_str())?;
                (!rest.split('/').any(|c| c == "..")).then(|| root.join(rest))
            });
            let answer = match file.and_then(|f| std::fs::read(&f).ok().map(|b| (f, b))) {
                Some((f, bytes)) => {
                    let kind = match f.extension().and_then(|e| e.to_str()) {
                        Some("js" | "mjs") => "text/javascript",
                        Some("html") => "text/html; charset=utf-8",
                        Some("png") => "image/png",
                        _ => "application/octet-stream",
                    };
                    let h = tiny_http::Header::from_bytes("Content-Type", kind).unwrap();
                    rq.respond(tiny_http::Response::from_data(bytes).with_header(h))
                }
                None => rq.respond(tiny_http::Response::empty(404)),
            };
            let _ = answer;
        }
    });
    StaticServer { server, addr }
}

/// Per-pixel sum over the channels of |a - b|, 8-bit RGB.
pub fn pixel_diff(a: &[u8], b: &[u8]) -> Vec<u32> {
    a.chunks(3)
        .zip(b.chunks(3))
        .map(|(p, q)| {
            (0..3)
                .map(|c| (p[c] as i32 - q[c] as i32).unsigned_abs())
                .sum()
        })
        .collect()
}

/// The `q` quantile (0..=1) of `v`.
pub fn percentile(v: &[u32], q: f64) -> u32 {
    let mut s = v.to_vec();
    s.sort_unstable();
    s[((s.len() - 1) as f64 * q) as usize]
}
