//! Just enough of WebDriver BiDi (the W3C protocol's WebSocket form, which Firefox speaks
//! natively on `--remote-debugging-port`) for the stations' Firefox tests: a session, one
//! browsing context, navigation, scripts, key presses and clicks as real input, the
//! viewport, screenshots and the console's messages.
//!
//! Why BiDi and not classic WebDriver: classic WebDriver reaches Firefox only through
//! `geckodriver`, which Debian does not package; BiDi needs nothing but the browser. The
//! client is blocking (one command in flight at a time, on `tungstenite`, which the suite
//! already has), with a read timeout so that a silent browser fails the test.

use std::net::TcpStream;
use std::os::unix::process::CommandExt;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::{json, Value};
use tungstenite::{Message, WebSocket};

/// How long one command may wait for its answer.
const PATIENCE: Duration = Duration::from_secs(60);

pub type BidiResult<T> = Result<T, String>;

/// How long Firefox may take to start and listen (its first start fills the profile).
const START_PATIENCE: Duration = Duration::from_secs(90);

/// The profile's preferences: no update, telemetry, safe-browsing, captive-portal,
/// prefetch or remote-settings traffic, DNS over HTTPS off, and every non-loopback
/// request sent to a closed loopback port (Firefox never proxies loopback itself).
const PREFS: &str = r#"
user_pref("browser.shell.checkDefaultBrowser", false);
user_pref("browser.startup.homepage_override.mstone", "ignore");
user_pref("browser.aboutwelcome.enabled", false);
user_pref("app.update.disabledForTesting", true);
user_pref("app.normandy.enabled", false);
user_pref("datareporting.policy.dataSubmissionEnabled", false);
user_pref("datareporting.healthreport.uploadEnabled", false);
user_pref("toolkit.telemetry.enabled", false);
user_pref("browser.safebrowsing.malware.enabled", false);
user_pref("browser.safebrowsing.phishing.enabled", false);
user_pref("browser.safebrowsing.downloads.enabled", false);
user_pref("extensions.update.enabled", false);
user_pref("extensions.getAddons.cache.enabled", false);
user_pref("network.captive-portal-service.enabled", false);
user_pref("network.connectivity-service.enabled", false);
user_pref("network.dns.disablePrefetch", true);
user_pref("network.prefetch-next", false);
user_pref("network.http.speculative-parallel-limit", 0);
user_pref("network.trr.mode", 5);
user_pref("services.settings.server", "http://127.0.0.1:9/");
user_pref("browser.region.network.url", "");
user_pref("geo.provider.network.url", "");
user_pref("network.proxy.type", 1);
user_pref("network.proxy.http", "127.0.0.1");
user_pref("network.proxy.http_port", 9);
user_pref("network.proxy.ssl", "127.0.0.1");
user_pref("network.proxy.ssl_port", 9);
user_pref("network.proxy.socks", "127.0.0.1");
user_pref("network.proxy.socks_port", 9);
user_pref("network.proxy.allow_hijacking_localhost", false);
user_pref("remote.prefs.recommended", true);
"#;

/// Starts `program` (Firefox) headless on the profile directory `profile` (its
/// preferences written there first, its home there too, its log in `firefox.log`) with
/// BiDi on a free loopback port, and opens a session with it. The process is returned so
/// that the caller ends it; it leads a process group of its own, so that
/// [`wheelhouse_tests::kill_group`] ends its content processes with it.
pub fn launch(program: &Path, profile: &Path) -> BidiResult<(Child, Bidi)> {
    std::fs::write(profile.join("user.js"), PREFS).map_err(|e| e.to_string())?;
    let port = wheelhouse_tests::free_port();
    let log_path = profile.join("firefox.log");
    let log = std::fs::File::create(&log_path).map_err(|e| e.to_string())?;
    let mut child = Command::new(program)
        .args(["--headless", "--no-remote", "--profile"])
        .arg(profile)
        .args(["--remote-debugging-port", &port.to_string()])
        .args(["--width", "1280", "--height", "800", "about:blank"])
        // Its home is the profile directory too: nothing is written to the user's.
        .env("HOME", profile)
        .env("MOZ_HEADLESS", "1")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(log)
        .process_group(0)
        .spawn()
        .map_err(|e| format!("firefox does not start: {e}"))?;
    // The port opens before the BiDi endpoint answers: retry the session until then.
    let deadline = Instant::now() + START_PATIENCE;
    let mut last = String::new();
    loop {
        let log = || std::fs::read_to_string(&log_path).unwrap_or_default();
        if let Some(status) = child.try_wait().map_err(|e| e.to_string())? {
            return Err(format!(
                "Firefox exited ({status}) before listening:\n{}",
                log()
            ));
        }
        if Instant::now() > deadline {
            wheelhouse_tests::kill_group(&mut child);
            return Err(format!(
                "no BiDi session with Firefox on port {port}: {last}\n{}",
                log()
            ));
        }
        match Bidi::connect(port) {
            Ok(b) => return Ok((child, b)),
            Err(e) => {
                last = e;
                std::thread::sleep(Duration::from_millis(250));
            }
        }
    }
}

pub struct Bidi {
    ws: WebSocket<TcpStream>,
    next_id: u64,
    /// The top-level browsing context (the one tab).
    context: String,
    /// `log.entryAdded` events received so far: "level text".
    console: Vec<String>,
}

impl Bidi {
    /// A BiDi session with the browser listening on loopback `port`, subscribed to the
    /// console's messages.
    pub fn connect(port: u16) -> BidiResult<Bidi> {
        let stream = TcpStream::connect(("127.0.0.1", port)).map_err(|e| e.to_string())?;
        stream
            .set_read_timeout(Some(PATIENCE))
            .map_err(|e| e.to_string())?;
        let url = format!("ws://127.0.0.1:{port}/session");
        let (ws, _) = tungstenite::client(url, stream).map_err(|e| e.to_string())?;
        let mut bidi = Bidi {
            ws,
            next_id: 0,
            context: String::new(),
            console: Vec::new(),
        };
        bidi.send("session.new", json!({ "capabilities": {} }))?;
        let tree = bidi.send("browsingContext.getTree", json!({}))?;
        bidi.context = tree["contexts"][0]["context"]
            .as_str()
            .ok_or_else(|| format!("no browsing context in {tree}"))?
            .to_owned();
        bidi.send("session.subscribe", json!({ "events": ["log.entryAdded"] }))?;
        Ok(bidi)
    }

    /// Sends one command and waits for its result, keeping the events that come first.
    pub fn send(&mut self, method: &str, params: Value) -> BidiResult<Value> {
        self.next_id += 1;
        let id = self.next_id;
        let command = json!({ "id": id, "method": method, "params": params });
        self.ws
            .send(Message::text(command.to_string()))
            .map_err(|e| format!("{method}: {e}"))?;
        loop {
            let message = self.ws.read().map_err(|e| format!("{method}: {e}"))?;
            let Message::Text(text) = message else {
                continue;
            };
            let v: Value =
                serde_json::from_str(text.as_str()).map_err(|e| format!("{method}: {e}"))?;
            if v["type"] == "event" {
                if v["method"] == "log.entryAdded" {
                    let p = &v["params"];
                    self.console.push(format!("{} {}", p["level"], p["text"]));
                }
                continue;
            }
            if v["id"] != json!(id) {
                continue;
            }
            if v["type"] == "error" {
                return Err(format!("{method}: {} {}", v["error"], v["message"]));
            }
            return Ok(v["result"].clone());
        }
    }

    /// Loads `url` and waits for its load event.
    pub fn goto(&mut self, url: &str) -> BidiResult<()> {
        let context = self.context.clone();
        self.send(
            "browsingContext.navigate",
            json!({ "context": context, "url": url, "wait": "complete" }),
        )?;
        Ok(())
    }

    /// The value of the JavaScript `expression` in the page (a string, number, boolean or
    /// null; `Value::Null` for what BiDi serialises otherwise).
    pub fn eval(&mut self, expression: &str) -> BidiResult<Value> {
        let context = self.context.clone();
        let r = self.send(
            "script.evaluate",
            json!({
                "expression": expression,
                "target": { "context": context },
                "awaitPromise": false,
            }),
        )?;
        if r["type"] == "exception" {
            return Err(format!("{expression}: {}", r["exceptionDetails"]["text"]));
        }
        Ok(r["result"]["value"].clone())
    }

    /// The text of the element `#id`, or "" where there is none.
    pub fn text(&mut self, id: &str) -> String {
        let expression = format!(
            "(document.getElementById({}) || {{}}).textContent || ''",
            json!(id)
        );
        self.eval(&expression)
            .ok()
            .and_then(|v| v.as_str().map(str::to_owned))
            .unwrap_or_default()
    }

    /// Presses and releases each key of `keys` in turn, as real key input to whatever has
    /// the focus (the document, when nothing was clicked).
    pub fn press(&mut self, keys: &str) -> BidiResult<()> {
        let actions = wheelhouse_tests::key_actions(keys);
        let context = self.context.clone();
        self.send(
            "input.performActions",
            json!({
                "context": context,
                "actions": [{ "type": "key", "id": "keyboard", "actions": actions }],
            }),
        )?;
        Ok(())
    }

    /// A real mouse click in the middle of the first element matching `selector`.
    pub fn click(&mut self, selector: &str) -> BidiResult<()> {
        let context = self.context.clone();
        let r = self.send(
            "script.evaluate",
            json!({
                "expression": format!("document.querySelector({})", json!(selector)),
                "target": { "context": context },
                "awaitPromise": false,
            }),
        )?;
        let shared = r["result"]["sharedId"]
            .as_str()
            .ok_or_else(|| format!("no element {selector}: {r}"))?
            .to_owned();
        self.send(
            "input.performActions",
            json!({
                "context": context,
                "actions": [{
                    "type": "pointer",
                    "id": "mouse",
                    "parameters": { "pointerType": "mouse" },
                    "actions": [
                        { "type": "pointerMove", "x": 0, "y": 0,
                          "origin": { "type": "element", "element": { "sharedId": shared } } },
                        { "type": "pointerDown", "button": 0 },
                        { "type": "pointerUp", "button": 0 },
                    ],
                }],
            }),
        )?;
        Ok(())
    }

    /// The viewport's size in CSS pixels.
    pub fn set_viewport(&mut self, width: u32, height: u32) -> BidiResult<()> {
        let context = self.context.clone();
        self.send(
            "browsingContext.setViewport",
            json!({ "context": context, "viewport": { "width": width, "height": height } }),
        )?;
        Ok(())
    }

    /// The viewport as a PNG.
    pub fn screenshot(&mut self) -> BidiResult<Vec<u8>> {
        let context = self.context.clone();
        let r = self.send(
            "browsingContext.captureScreenshot",
            json!({ "context": context }),
        )?;
        let data = r["data"]
            .as_str()
            .ok_or_else(|| format!("no screenshot data: {r}"))?;
        wheelhouse_tests::base64_decode(data).ok_or_else(|| "the screenshot is not base64".into())
    }

    /// The console's messages so far, "level text" each.
    pub fn console(&self) -> &[String] {
        &self.console
    }

    /// Ends the session and closes the browser.
    pub fn close(mut self) {
        let _ = self.send("browser.close", json!({}));
    }
}
