//! A small client of Chromium's DevTools protocol for the browser tests: Debian's Chromium started
//! headless with software WebGL, one page driven over a WebSocket (`tungstenite`, no TLS) with
//! JSON messages (`serde_json`). It enables the Runtime, Log, Network and Page domains, navigates,
//! evaluates expressions and takes screenshots, and keeps what the page reported on the way: the
//! URLs it requested and the errors it logged or threw, so that a test can assert that there were
//! none. Every wait has a deadline; the browser is killed and its profile folder removed on drop.

use serde_json::{json, Value};
use std::io::{Read, Write};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};
use tungstenite::{Message, WebSocket};

pub const CHROMIUM: &str = "/usr/bin/chromium";

/// How long Chromium may take to start and open its page, and a call to answer.
const START: Duration = Duration::from_secs(60);
const CALL: Duration = Duration::from_secs(60);

/// What the page did while it was open: the URLs it requested, the errors it reported (console
/// errors, uncaught exceptions, error entries of the browser's log), in the order they came.
#[derive(Debug, Default)]
pub struct Seen {
    pub requests: Vec<String>,
    pub errors: Vec<String>,
}

/// A headless Chromium with one page, connected over the DevTools protocol.
pub struct Browser {
    child: Child,
    profile: PathBuf,
    ws: Option<WebSocket<TcpStream>>,
    next_id: u64,
    /// The Page domain's events not yet waited for (`Page.loadEventFired`).
    pending: Vec<Value>,
    pub seen: Seen,
}

/// A fresh folder for one browser's profile.
fn profile_dir() -> PathBuf {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static N: AtomicUsize = AtomicUsize::new(0);
    let n = N.fetch_add(1, Ordering::SeqCst);
    let dir = std::env::temp_dir().join(format!("armc-chromium-{}-{n}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("cannot make {}: {e}", dir.display()));
    dir
}

/// An HTTP GET on Chromium's DevTools port: the body, parsed as JSON.
fn http_get_json(port: u16, path: &str, deadline: Instant) -> Result<Value, String> {
    let addr = std::net::SocketAddr::from(([127, 0, 0, 1], port));
    let left = deadline.saturating_duration_since(Instant::now()).max(Duration::from_millis(100));
    let mut s = TcpStream::connect_timeout(&addr, left).map_err(|e| format!("connect to {addr}: {e}"))?;
    s.set_read_timeout(Some(left)).map_err(|e| e.to_string())?;
    s.set_write_timeout(Some(left)).map_err(|e| e.to_string())?;
    write!(s, "GET {path} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nConnection: close\r\n\r\n")
        .map_err(|e| e.to_string())?;
    // The head, then as many bytes of body as it says (the server may keep the connection open).
    let mut raw = Vec::new();
    let mut chunk = [0u8; 4096];
    let (head_len, body_len) = loop {
        if let Some(i) = raw.windows(4).position(|w| w == b"\r\n\r\n") {
            let head = String::from_utf8_lossy(&raw[..i]).to_ascii_lowercase();
            let len = head
                .lines()
                .find_map(|l| l.strip_prefix("content-length:"))
                .and_then(|v| v.trim().parse::<usize>().ok());
            break (i + 4, len);
        }
        let n = s.read(&mut chunk).map_err(|e| format!("GET {path}: {e}"))?;
        if n == 0 {
            return Err(format!("GET {path}: the connection closed in the head: {:?}", String::from_utf8_lossy(&raw)));
        }
        raw.extend_from_slice(&chunk[..n]);
    };
    loop {
        let have = raw.len() - head_len;
        if body_len.is_some_and(|len| have >= len) {
            break;
        }
        let n = s.read(&mut chunk).map_err(|e| format!("GET {path}: {e}"))?;
        if n == 0 {
            break;
        }
        raw.extend_from_slice(&chunk[..n]);
    }
    let head = String::from_utf8_lossy(&raw[..head_len]);
    let status = head.lines().next().unwrap_or("");
    if !status.contains(" 200") {
        return Err(format!("GET {path}: {status}"));
    }
    let body = String::from_utf8_lossy(&raw[head_len..]);
    serde_json::from_str(&body).map_err(|e| format!("GET {path}: {e}: {body:?}"))
}

/// Waits for `file` to hold a complete first line (Chromium writes `DevToolsActivePort` once its
/// port is open) or for the browser to exit.
fn read_port(child: &mut Child, file: &Path, log: &Path, deadline: Instant) -> Result<u16, String> {
    loop {
        if let Ok(text) = std::fs::read_to_string(file) {
            if let Some((first, _)) = text.split_once('\n') {
                return first.trim().parse().map_err(|e| format!("{}: {first:?}: {e}", file.display()));
            }
        }
        if let Ok(Some(status)) = child.try_wait() {
            let err = std::fs::read_to_string(log).unwrap_or_default();
            return Err(format!("chromium exited ({status}) before opening its DevTools port:\n{err}"));
        }
        if Instant::now() > deadline {
            return Err(format!("chromium wrote no {} within {START:?}", file.display()));
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

impl Browser {
    /// Starts Chromium headless (software WebGL through SwiftShader, no background networking:
    /// this machine's network is closed), and connects to its page.
    pub fn start() -> Browser {
        assert!(
            Path::new(CHROMIUM).exists(),
            "the browser tests need Debian's chromium at {CHROMIUM} (scripts/test installs it: apt-get install chromium)"
        );
        let profile = profile_dir();
        let log = profile.join("chromium.log");
        let log_file = std::fs::File::create(&log).expect("chromium's log file");
        let mut cmd = Command::new(CHROMIUM);
        cmd.args([
            "--headless",
            "--no-sandbox",
            "--remote-debugging-port=0",
            &format!("--user-data-dir={}", profile.display()),
            "--window-size=1280,800",
            "--use-angle=swiftshader",
            "--enable-unsafe-swiftshader",
            "--enable-webgl",
            "--ignore-gpu-blocklist",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--no-first-run",
            "--disable-quic",
            "--disable-extensions",
            "--disable-default-apps",
            "--disable-dev-shm-usage",
            "--force-color-profile=srgb",
            "about:blank",
        ])
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(log_file);
        // Its own process group, so that the renderer and GPU processes go with it on drop.
        #[cfg(unix)]
        std::os::unix::process::CommandExt::process_group(&mut cmd, 0);
        let child = cmd.spawn().unwrap_or_else(|e| panic!("{CHROMIUM} does not start: {e}"));
        let mut b = Browser { child, profile, ws: None, next_id: 0, pending: vec![], seen: Seen::default() };
        if let Err(e) = b.connect(&log) {
            panic!("{e}");
        }
        b
    }

    fn connect(&mut self, log: &Path) -> Result<(), String> {
        let deadline = Instant::now() + START;
        let port = read_port(&mut self.child, &self.profile.join("DevToolsActivePort"), log, deadline)?;
        // The page Chromium opened (about:blank): its WebSocket.
        let url = loop {
            let list = http_get_json(port, "/json/list", deadline)?;
            let page = list.as_array().and_then(|l| l.iter().find(|t| t["type"] == "page"));
            if let Some(url) = page.and_then(|p| p["webSocketDebuggerUrl"].as_str()) {
                break url.to_string();
            }
            if Instant::now() > deadline {
                return Err(format!("chromium lists no page within {START:?}: {list}"));
            }
            std::thread::sleep(Duration::from_millis(50));
        };
        let addr = std::net::SocketAddr::from(([127, 0, 0, 1], port));
        let stream = TcpStream::connect_timeout(&addr, Duration::from_secs(10)).map_err(|e| format!("{url}: {e}"))?;
        stream.set_read_timeout(Some(Duration::from_secs(10))).map_err(|e| e.to_string())?;
        stream.set_write_timeout(Some(Duration::from_secs(10))).map_err(|e| e.to_string())?;
        let (ws, _) = tungstenite::client(url.as_str(), stream).map_err(|e| format!("WebSocket {url}: {e}"))?;
        // Reads wake up often, so that a call's deadline is checked.
        ws.get_ref().set_read_timeout(Some(Duration::from_millis(100))).map_err(|e| e.to_string())?;
        self.ws = Some(ws);
        for domain in ["Runtime", "Log", "Network", "Page"] {
            self.call(&format!("{domain}.enable"), json!({}))?;
        }
        Ok(())
    }

    /// Sends one command and waits for its answer (events that come meanwhile are kept); the
    /// answer's `result`, or its error as text.
    pub fn call(&mut self, method: &str, params: Value) -> Result<Value, String> {
        self.next_id += 1;
        let id = self.next_id;
        let text = json!({ "id": id, "method": method, "params": params }).to_string();
        let ws = self.ws.as_mut().ok_or("not connected")?;
        ws.send(Message::text(text)).map_err(|e| format!("{method}: {e}"))?;
        let deadline = Instant::now() + CALL;
        loop {
            let Some(m) = self.receive(deadline).map_err(|e| format!("{method}: {e}"))? else {
                return Err(format!("{method}: no answer within {CALL:?}"));
            };
            if m["id"].as_u64() == Some(id) {
                return match m.get("error") {
                    Some(e) => Err(format!("{method}: {e}")),
                    None => Ok(m["result"].clone()),
                };
            }
        }
    }

    /// The next message, or `None` once `deadline` has passed; events are recorded on the way.
    fn receive(&mut self, deadline: Instant) -> Result<Option<Value>, String> {
        let ws = self.ws.as_mut().ok_or("not connected")?;
        loop {
            if Instant::now() > deadline {
                return Ok(None);
            }
            match ws.read() {
                Ok(Message::Text(t)) => {
                    let m: Value = serde_json::from_str(t.as_str()).map_err(|e| format!("{e}: {t}"))?;
                    if m.get("method").is_some() {
                        self.record(&m);
                    }
                    return Ok(Some(m));
                }
                Ok(_) => {}
                Err(tungstenite::Error::Io(e))
                    if matches!(e.kind(), std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut) => {}
                Err(e) => return Err(e.to_string()),
            }
        }
    }

    /// Keeps what the tests assert on: requests and errors; other events wait in `pending`.
    fn record(&mut self, m: &Value) {
        let p = &m["params"];
        match m["method"].as_str().unwrap_or("") {
            "Network.requestWillBeSent" => self.seen.requests.push(p["request"]["url"].as_str().unwrap_or("?").into()),
            "Runtime.exceptionThrown" => {
                let d = &p["exceptionDetails"];
                let what = d["exception"]["description"].as_str().or(d["text"].as_str()).unwrap_or("?");
                self.seen.errors.push(format!("exception: {what}"));
            }
            "Runtime.consoleAPICalled" if p["type"] == "error" => {
                let args: Vec<String> = p["args"]
                    .as_array()
                    .map(|a| {
                        a.iter().map(|v| v["value"].as_str().map_or_else(|| v.to_string(), str::to_string)).collect()
                    })
                    .unwrap_or_default();
                self.seen.errors.push(format!("console.error: {}", args.join(" ")));
            }
            "Log.entryAdded" if p["entry"]["level"] == "error" => {
                let e = &p["entry"];
                self.seen.errors.push(format!("log: {} ({})", e["text"].as_str().unwrap_or("?"), e["url"]));
            }
            // The page's own events, for waits on them; the others are not needed.
            method if method.starts_with("Page.") => self.pending.push(m.clone()),
            _ => {}
        }
    }

    /// Waits until `done` holds of what was seen, or `within` passes; whether it held.
    pub fn wait_until(&mut self, within: Duration, done: impl Fn(&Seen) -> bool) -> Result<bool, String> {
        let deadline = Instant::now() + within;
        while !done(&self.seen) {
            if self.receive(deadline)?.is_none() {
                return Ok(false);
            }
        }
        Ok(true)
    }

    /// Waits for an event of this method (one that came already counts), dropping older ones.
    pub fn wait_for_event(&mut self, method: &str, within: Duration) -> Result<Value, String> {
        let deadline = Instant::now() + within;
        loop {
            if let Some(k) = self.pending.iter().position(|m| m["method"] == method) {
                let m = self.pending.remove(k);
                self.pending.drain(..k);
                return Ok(m["params"].clone());
            }
            if self.receive(deadline)?.is_none() {
                return Err(format!("no {method} within {within:?}"));
            }
        }
    }

    /// Opens `url` in the page and waits for its load event.
    pub fn navigate(&mut self, url: &str) -> Result<(), String> {
        self.pending.clear();
        let r = self.call("Page.navigate", json!({ "url": url }))?;
        if let Some(e) = r["errorText"].as_str() {
            return Err(format!("Page.navigate {url}: {e}"));
        }
        self.wait_for_event("Page.loadEventFired", START).map(|_| ())
    }

    /// Evaluates an expression in the page (a promise is awaited); its value as JSON. An
    /// exception is an error, with its text.
    pub fn eval(&mut self, js: &str) -> Result<Value, String> {
        let wrapped = format!("(async () => JSON.stringify(await ({js})))()");
        let params = json!({ "expression": wrapped, "awaitPromise": true, "returnByValue": true });
        let r = self.call("Runtime.evaluate", params)?;
        if let Some(d) = r.get("exceptionDetails") {
            let what = d["exception"]["description"].as_str().or(d["text"].as_str()).unwrap_or("?");
            return Err(format!("{js}: {what}"));
        }
        let value = &r["result"]["value"];
        if let Value::String(s) = value {
            serde_json::from_str(s).map_err(|e| format!("{js}: {e}: {s}"))
        } else {
            Err(format!("{js}: no JSON value ({value}); the result: {}", r["result"]))
        }
    }

    /// A screenshot of the page as PNG bytes.
    pub fn screenshot_png(&mut self) -> Result<Vec<u8>, String> {
        let r = self.call("Page.captureScreenshot", json!({ "format": "png", "fromSurface": true }))?;
        let data = r["data"].as_str().ok_or_else(|| format!("no screenshot data: {r}"))?;
        base64_decode(data)
    }
}

impl Drop for Browser {
    fn drop(&mut self) {
        if let Some(mut ws) = self.ws.take() {
            let _ = ws.close(None);
        }
        // The whole group: the browser, its renderers and its GPU process.
        #[cfg(unix)]
        let _ =
            Command::new("kill").args(["-KILL", "--", &format!("-{}", self.child.id())]).stderr(Stdio::null()).status();
        let _ = self.child.kill();
        let _ = self.child.wait();
        // A process of the group may still be closing its files there: try for a while.
        let until = Instant::now() + Duration::from_secs(5);
        while std::fs::remove_dir_all(&self.profile).is_err() && self.profile.exists() && Instant::now() < until {
            std::thread::sleep(Duration::from_millis(50));
        }
    }
}

/// Standard base64 (with padding) to bytes: the screenshot's encoding.
pub fn base64_decode(text: &str) -> Result<Vec<u8>, String> {
    let value = |c: u8| -> Result<u32, String> {
        Ok(match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' => 62,
            b'/' => 63,
            _ => return Err(format!("not base64: {:?}", c as char)),
        } as u32)
    };
    let bytes: Vec<u8> = text.bytes().filter(|c| !c.is_ascii_whitespace()).collect();
    if !bytes.len().is_multiple_of(4) {
        return Err(format!("base64 of {} characters, not a multiple of 4", bytes.len()));
    }
    let mut out = Vec::with_capacity(bytes.len() / 4 * 3);
    for chunk in bytes.chunks(4) {
        let pad = chunk.iter().rev().take_while(|&&c| c == b'=').count();
        if pad > 2 {
            return Err("base64 with more than two '='".into());
        }
        let mut n = 0u32;
        for &c in &chunk[..4 - pad] {
            n = n << 6 | value(c)?;
        }
        n <<= 6 * pad as u32;
        let three = [(n >> 16) as u8, (n >> 8) as u8, n as u8];
        out.extend_from_slice(&three[..3 - pad]);
    }
    Ok(out)
}

#[test]
fn base64_decodes_what_it_should() {
    assert_eq!(base64_decode("").unwrap(), b"");
    assert_eq!(base64_decode("Zg==").unwrap(), b"f");
    assert_eq!(base64_decode("Zm8=").unwrap(), b"fo");
    assert_eq!(base64_decode("Zm9v").unwrap(), b"foo");
    assert_eq!(base64_decode("Zm9vYmFy\n").unwrap(), b"foobar");
    assert_eq!(base64_decode("+/+/").unwrap(), [0xfb, 0xff, 0xbf]);
    assert!(base64_decode("Zm9").is_err() && base64_decode("Zm9*").is_err() && base64_decode("Z===").is_err());
}
