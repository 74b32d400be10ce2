//! The picker in a real browser (issue 9): headless Chromium driven over WebDriver (Debian `chromium`
//! and `chromium-driver`) opens a project, zooms with the wheel, clicks a target, sees the centred
//! measurement, exports, and the exported `measurements.csv` is checked. A screenshot is kept in
//! `target/ci-artifacts/pick-browser.png`. Without Chromium the test fails under CI (env `CI`) and
//! is skipped with a message elsewhere.

mod support;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use packmap::pick::server::{self, state::AppState, state::Settings};
use serde_json::{Value, json};
use support::pick::{Reply, fixture, raw};

const CHROMIUM: &str = "/usr/bin/chromium";
const DRIVER: &str = "/usr/bin/chromedriver";

/// The chromedriver child, killed (by its own handle) when the test ends however it ends.
struct Driver {
    child: Child,
    port: u16,
    session: Option<String>,
}

impl Drop for Driver {
    fn drop(&mut self) {
        if let Some(s) = self.session.take() {
            let _ = self.call("DELETE", &format!("/session/{s}"), None);
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl Driver {
    fn call(&self, method: &str, path: &str, body: Option<Value>) -> Reply {
        let host = format!("127.0.0.1:{}", self.port);
        let text = body.map(|b| b.to_string()).unwrap_or_default();
        raw(
            ([127, 0, 0, 1], self.port).into(),
            method,
            path,
            &[("Host", &host), ("Content-Type", "application/json")],
            text.as_bytes(),
        )
    }

    /// A session command; panics with the driver's message on failure.
    fn cmd(&self, method: &str, path: &str, body: Option<Value>) -> Value {
        let s = self.session.as_deref().expect("session");
        let r = self.call(method, &format!("/session/{s}{path}"), body);
        assert_eq!(r.status, 200, "{method} {path}: {}", r.text());
        r.json()["value"].clone()
    }

    fn script(&self, js: &str, args: Value) -> Value {
        self.cmd(
            "POST",
            "/execute/sync",
            Some(json!({"script": js, "args": args})),
        )
    }

    /// Polls a script until it returns something truthy, with a deadline.
    fn wait_for(&self, what: &str, js: &str) -> Value {
        let deadline = Instant::now() + Duration::from_secs(60);
        loop {
            let v = self.script(js, json!([]));
            if !(v.is_null() || v == json!(false)) {
                return v;
            }
            if Instant::now() >= deadline {
                let status = self.script(
                    "const s = document.getElementById('status'); return s ? s.textContent : document.title",
                    json!([]),
                );
                panic!("timed out waiting for {what}; the page says {status}");
            }
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    fn element(&self, css: &str) -> String {
        let v = self.cmd(
            "POST",
            "/element",
            Some(json!({"using": "css selector", "value": css})),
        );
        v.as_object()
            .and_then(|o| o.values().next())
            .and_then(Value::as_str)
            .expect("element id")
            .to_string()
    }
}

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .map(|a| a.port())
        .expect("a free port")
}

fn base64_decode(s: &str) -> Vec<u8> {
    let val = |c: u8| match c {
        b'A'..=b'Z' => Some(c - b'A'),
        b'a'..=b'z' => Some(c - b'a' + 26),
        b'0'..=b'9' => Some(c - b'0' + 52),
        b'+' => Some(62),
        b'/' => Some(63),
        _ => None,
    };
    let mut out = Vec::new();
    let (mut acc, mut bits) = (0u32, 0);
    for v in s.bytes().filter_map(val) {
        acc = (acc << 6) | u32::from(v);
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
        }
    }
    out
}

fn artifacts() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("target")
        .join("ci-artifacts")
}

#[test]
fn measure_a_target_in_headless_chromium_and_export() {
    if !(Path::new(CHROMIUM).exists() && Path::new(DRIVER).exists()) {
        support::external::missing(&format!(
            "{CHROMIUM} or {DRIVER} not installed (apt-get install chromium chromium-driver)"
        ));
        return;
    }
    let tmp = tempfile::tempdir().expect("tmp");
    let f = fixture(&tmp.path().join("project"));
    let state = AppState::load(&Settings {
        project: f.project.clone(),
        sigma_floor_px: 0.1,
        ..Settings::default()
    })
    .expect("load");
    let running = server::spawn(state, "127.0.0.1:0".parse().expect("addr")).expect("spawn");
    let url = running.url();

    let port = free_port();
    std::fs::create_dir_all(artifacts()).expect("artifact dir");
    let child = Command::new(DRIVER)
        .arg(format!("--port={port}"))
        .arg(format!(
            "--log-path={}",
            artifacts().join("pick-chromedriver.log").display()
        ))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("start chromedriver");
    let mut d = Driver {
        child,
        port,
        session: None,
    };
    let deadline = Instant::now() + Duration::from_secs(30);
    loop {
        let up = std::net::TcpStream::connect(("127.0.0.1", port)).is_ok()
            && d.call("GET", "/status", None).json()["value"]["ready"] == json!(true);
        if up {
            break;
        }
        assert!(Instant::now() < deadline, "chromedriver did not start");
        std::thread::sleep(Duration::from_millis(50));
    }
    let profile = tmp.path().join("chromium-profile");
    let args = json!([
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--disable-quic",
        "--disable-dev-shm-usage",
        format!("--user-data-dir={}", profile.display()),
        "--window-size=1280,900",
    ]);
    let r = d.call(
        "POST",
        "/session",
        Some(json!({"capabilities": {"alwaysMatch": {
            "browserName": "chrome",
            "goog:chromeOptions": {"binary": CHROMIUM, "args": args}
        }}})),
    );
    assert_eq!(r.status, 200, "new session: {}", r.text());
    d.session = Some(
        r.json()["value"]["sessionId"]
            .as_str()
            .expect("sessionId")
            .to_string(),
    );

    // Open the project.
    d.cmd("POST", "/url", Some(json!({ "url": url })));
    d.wait_for(
        "the picker to load",
        "return !!(window.packmap && window.packmap.state.ready && window.packmap.state.current)",
    );
    d.wait_for(
        "the photo to be drawn",
        "return [...window.packmap.state.levels.values()].some(i => i.complete && i.naturalWidth > 0)",
    );

    // Name the point, then zoom in with the wheel over the target.
    let (photo, point, cx, cy) = f.targets[0].clone();
    assert_eq!(photo, "IMG_0001");
    let input = d.element("#point");
    d.cmd(
        "POST",
        &format!("/element/{input}/value"),
        Some(json!({"text": format!("{point}\u{E007}")})),
    );
    let before = d.script("return window.packmap.state.view.scale", json!([]));
    for _ in 0..3 {
        let at = d.script(
            "return window.packmap.imageToClient(arguments[0], arguments[1])",
            json!([cx, cy]),
        );
        let (x, y) = (at["x"].as_f64().expect("x"), at["y"].as_f64().expect("y"));
        d.cmd(
            "POST",
            "/actions",
            Some(json!({"actions": [{"type": "wheel", "id": "wheel", "actions": [
                {"type": "scroll", "x": x.round() as i64, "y": y.round() as i64, "deltaX": 0, "deltaY": -120, "origin": "viewport"}
            ]}]})),
        );
    }
    let after = d.script("return window.packmap.state.view.scale", json!([]));
    assert!(after.as_f64() > before.as_f64(), "zoom {before} → {after}");

    // Click a little off the target's centre; the picker centres it.
    let at = d.script(
        "return window.packmap.imageToClient(arguments[0], arguments[1])",
        json!([cx + 2.5, cy - 2.0]),
    );
    let (x, y) = (at["x"].as_f64().expect("x"), at["y"].as_f64().expect("y"));
    d.cmd(
        "POST",
        "/actions",
        Some(json!({"actions": [{"type": "pointer", "id": "mouse", "parameters": {"pointerType": "mouse"}, "actions": [
            {"type": "pointerMove", "duration": 0, "x": x.round() as i64, "y": y.round() as i64, "origin": "viewport"},
            {"type": "pointerDown", "button": 0},
            {"type": "pointerUp", "button": 0}
        ]}]})),
    );
    d.cmd("DELETE", "/actions", None);
    let m = d.wait_for(
        "the centred measurement",
        "const m = window.packmap.state.measurements.find(m => m.method === 'centred'); \
         return m && document.querySelector('#measurements tr[data-method=centred]') ? m : null",
    );
    assert_eq!(m["point"], json!(point));
    let (mx, my) = (m["x"].as_f64().expect("x"), m["y"].as_f64().expect("y"));
    assert!(
        (mx - cx).hypot(my - cy) < 0.1,
        "centred at ({mx}, {my}); truth ({cx}, {cy})"
    );

    // Export, and check the file packmap adjust would read.
    let button = d.element("#export");
    d.cmd("POST", &format!("/element/{button}/click"), Some(json!({})));
    d.wait_for(
        "the export",
        "return document.getElementById('export').dataset.done",
    );
    let shot = d.cmd("GET", "/screenshot", None);
    let png = base64_decode(shot.as_str().expect("base64 screenshot"));
    assert!(png.starts_with(b"\x89PNG"), "a PNG screenshot");
    std::fs::create_dir_all(artifacts()).expect("artifact dir");
    std::fs::write(artifacts().join("pick-browser.png"), &png).expect("write screenshot");

    let csv = std::fs::read_to_string(f.dir.join("measurements.csv")).expect("exported file");
    let rows = packmap::pick::measurements_csv::parse(&csv, "measurements.csv").expect("valid CSV");
    assert_eq!(rows.len(), 1, "{csv}");
    assert_eq!(
        (rows[0].photo.as_str(), rows[0].point.as_str()),
        ("IMG_0001", point.as_str())
    );
    assert!((rows[0].x_px - cx).hypot(rows[0].y_px - cy) < 0.1, "{csv}");
    assert!(rows[0].sigma_px.is_some_and(|s| s > 0.0));
    drop(d);
    running.stop().expect("stop");
}
