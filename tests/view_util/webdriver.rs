//! Headless Chromium driven by chromedriver through the W3C WebDriver
//! HTTP/JSON protocol, hand-written over the tests' HTTP client (no
//! crate). Software WebGL through SwiftShader. Every call has a time-out,
//! and dropping the [`Browser`] ends the session and kills chromedriver.

use std::net::{SocketAddr, TcpListener};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::{json, Value};

use super::{try_request, Killed};

pub const CHROMIUM: &str = "/usr/bin/chromium";
pub const CHROMEDRIVER: &str = "/usr/bin/chromedriver";

/// Whether the browser tests can run: both tools present; otherwise skip
/// with a message, or fail when `TWOPASS_REQUIRE_TOOLS=1` (scripts/test.sh,
/// CI) says they must run.
pub fn tools_present(test: &str) -> bool {
    let missing: Vec<&str> = [CHROMIUM, CHROMEDRIVER]
        .into_iter()
        .filter(|p| !Path::new(p).exists())
        .collect();
    if missing.is_empty() {
        return true;
    }
    super::skip::skipped(
        test,
        &format!(
            "{} missing (Debian packages chromium, chromium-driver; scripts/test.sh installs them)",
            missing.join(", ")
        ),
    );
    false
}

/// A free loopback port (bound, read, released).
pub fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .map(|a| a.port())
        .expect("a free port")
}

/// A WebDriver session on a chromedriver child.
pub struct Browser {
    driver: SocketAddr,
    session: String,
    _user_dir: tempfile::TempDir,
    // Dropped after the session is deleted (fields drop in order).
    _chromedriver: Killed,
}

impl Drop for Browser {
    fn drop(&mut self) {
        let _ = try_request(
            self.driver,
            "DELETE",
            &format!("/session/{}", self.session),
            b"",
            Duration::from_secs(10),
        );
    }
}

fn call(driver: SocketAddr, method: &str, path: &str, body: &Value, timeout: Duration) -> Value {
    let bytes = if method == "POST" {
        serde_json::to_vec(body).unwrap()
    } else {
        Vec::new()
    };
    let a = try_request(driver, method, path, &bytes, timeout)
        .unwrap_or_else(|e| panic!("WebDriver {method} {path}: {e}"));
    let v: Value = serde_json::from_slice(&a.body)
        .unwrap_or_else(|_| panic!("WebDriver {method} {path}: {} {}", a.status, a.text()));
    assert_eq!(a.status, 200, "WebDriver {method} {path}: {v}");
    v["value"].clone()
}

impl Browser {
    /// Starts chromedriver on a free port and a headless Chromium session
    /// with a window of `width` x `height`.
    pub fn start(width: u32, height: u32) -> Browser {
        let port = free_port();
        let child = Command::new(CHROMEDRIVER)
            .arg(format!("--port={port}"))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("start chromedriver");
        let chromedriver = Killed(child);
        let driver: SocketAddr = ([127, 0, 0, 1], port).into();
        let t0 = Instant::now();
        loop {
            let ready = try_request(driver, "GET", "/status", b"", Duration::from_secs(5))
                .ok()
                .and_then(|a| serde_json::from_slice::<Value>(&a.body).ok())
                .is_some_and(|v| v["value"]["ready"] == json!(true));
            if ready {
                break;
            }
            assert!(
                t0.elapsed() < Duration::from_secs(30),
                "chromedriver not ready in 30 s"
            );
            std::thread::sleep(Duration::from_millis(100));
        }
        let user_dir = tempfile::tempdir().unwrap();
        let args = vec![
            "--headless=new".to_string(),
            "--no-sandbox".into(),
            "--use-angle=swiftshader".into(),
            "--enable-unsafe-swiftshader".into(),
            "--disable-background-networking".into(),
            "--disable-component-update".into(),
            "--disable-sync".into(),
            "--no-first-run".into(),
            "--disable-quic".into(),
            "--disable-dev-shm-usage".into(),
            "--force-color-profile=srgb".into(),
            "--force-device-scale-factor=1".into(),
            format!("--window-size={width},{height}"),
            format!("--user-data-dir={}", user_dir.path().display()),
        ];
        let caps = json!({"capabilities": {"alwaysMatch": {
            "browserName": "chrome",
            "goog:chromeOptions": {"binary": CHROMIUM, "args": args},
        }}});
        let v = call(driver, "POST", "/session", &caps, Duration::from_secs(90));
        let session = v["sessionId"].as_str().expect("a session id").to_string();
        let b = Browser {
            driver,
            session,
            _user_dir: user_dir,
            _chromedriver: chromedriver,
        };
        b.post("timeouts", &json!({"script": 120_000, "pageLoad": 60_000}));
        b
    }

    fn post(&self, what: &str, body: &Value) -> Value {
        call(
            self.driver,
            "POST",
            &format!("/session/{}/{what}", self.session),
            body,
            Duration::from_secs(150),
        )
    }

    pub fn goto(&self, url: &str) {
        self.post("url", &json!({"url": url}));
    }

    /// Runs `script` (a function body; `arguments` are `args`) in the page.
    pub fn exec(&self, script: &str, args: Value) -> Value {
        self.post("execute/sync", &json!({"script": script, "args": args}))
    }

    /// Runs `script` whose last argument is the callback to call with the
    /// result.
    pub fn exec_async(&self, script: &str, args: Value) -> Value {
        self.post("execute/async", &json!({"script": script, "args": args}))
    }

    /// Polls `condition` (a script returning a truthy value when done)
    /// until it holds; returns its value. Fails after `limit`.
    pub fn wait_for(&self, condition: &str, limit: Duration, what: &str) -> Value {
        let t0 = Instant::now();
        loop {
            let v = self.exec(condition, json!([]));
            if !(v.is_null() || v == json!(false)) {
                return v;
            }
            assert!(t0.elapsed() < limit, "{what}: not within {limit:?}");
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    /// A mouse drag: press at viewport point `from`, move by `by` in
    /// `steps` moves, release (the W3C Actions API).
    pub fn drag(&self, from: (i64, i64), by: (i64, i64), steps: i64) {
        let mut actions = vec![
            json!({"type": "pointerMove", "duration": 0, "origin": "viewport", "x": from.0, "y": from.1}),
            json!({"type": "pointerDown", "button": 0}),
        ];
        for i in 1..=steps {
            actions.push(
                json!({"type": "pointerMove", "duration": 20, "origin": "viewport",
                "x": from.0 + by.0 * i / steps, "y": from.1 + by.1 * i / steps}),
            );
        }
        actions.push(json!({"type": "pointerUp", "button": 0}));
        self.post(
            "actions",
            &json!({"actions": [{"type": "pointer", "id": "mouse",
                "parameters": {"pointerType": "mouse"}, "actions": actions}]}),
        );
    }
}

/// The bytes of a `data:image/png;base64,...` URL.
pub fn data_url_bytes(url: &str) -> Vec<u8> {
    let b64 = url
        .strip_prefix("data:image/png;base64,")
        .unwrap_or_else(|| panic!("not a PNG data URL: {:.40}", url));
    let value = |c: u8| match c {
        b'A'..=b'Z' => c - b'A',
        b'a'..=b'z' => c - b'a' + 26,
        b'0'..=b'9' => c - b'0' + 52,
        b'+' => 62,
        b'/' => 63,
        _ => panic!("bad base64 byte {c}"),
    };
    let digits: Vec<u8> = b64.bytes().filter(|&c| c != b'=').map(value).collect();
    let mut out = Vec::with_capacity(digits.len() * 3 / 4);
    for chunk in digits.chunks(4) {
        let mut acc = 0u32;
        for (i, &d) in chunk.iter().enumerate() {
            acc |= (d as u32) << (18 - 6 * i);
        }
        for i in 0..chunk.len().saturating_sub(1) {
            out.push((acc >> (16 - 8 * i)) as u8);
        }
    }
    out
}
