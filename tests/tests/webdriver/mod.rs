//! Just enough of the W3C WebDriver protocol (JSON over HTTP to `chromedriver` on
//! loopback) for the stations' browser tests: a session, navigation, elements by CSS,
//! their text, clicks, typed text, key presses at document level and screenshots.
//!
//! Written on the `reqwest` client the suite already has, rather than a WebDriver crate
//! whose dependencies (cookie, time features, ICU) would rebuild much of the workspace.

use std::os::unix::process::CommandExt;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::{json, Value};

/// The key of an element reference in WebDriver replies.
const ELEMENT: &str = "element-6066-11e4-a52e-4f735466cecf";

/// A WebDriver error: the driver's `error` and `message`.
#[derive(Debug)]
pub struct WdError(pub String);

impl std::fmt::Display for WdError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

pub type WdResult<T> = Result<T, WdError>;

/// Starts `driver_bin` (chromedriver) on a free loopback port and a headless `chromium`
/// session through it, with the suite's flags, a `window` size and the profile `profile`.
/// The driver process is returned so that the caller ends it: it leads a process group of
/// its own, so that [`wheelhouse_tests::kill_group`] ends the browser with it.
pub async fn chromium(
    chromium: &Path,
    driver_bin: &Path,
    profile: &Path,
    window: (u32, u32),
) -> WdResult<(Child, Session)> {
    let port = wheelhouse_tests::free_port();
    let mut driver = Command::new(driver_bin)
        .arg(format!("--port={port}"))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .process_group(0)
        .spawn()
        .map_err(|e| WdError(format!("chromedriver does not start: {e}")))?;
    let url = format!("http://127.0.0.1:{port}");
    let deadline = Instant::now() + Duration::from_secs(20);
    while std::net::TcpStream::connect(("127.0.0.1", port)).is_err() {
        if Instant::now() > deadline {
            wheelhouse_tests::kill_group(&mut driver);
            return Err(WdError(format!("chromedriver did not listen on {port}")));
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    let args = wheelhouse_tests::chromium::FLAGS
        .iter()
        .map(|s| s.to_string())
        .chain([
            "--disable-dev-shm-usage".to_owned(),
            format!("--window-size={},{}", window.0, window.1),
            "--hide-scrollbars".to_owned(),
            format!("--user-data-dir={}", profile.display()),
        ])
        .collect::<Vec<_>>();
    let caps = json!({
        "browserName": "chrome",
        "goog:chromeOptions": { "binary": chromium, "args": args },
        "goog:loggingPrefs": { "browser": "ALL" },
    });
    match Session::new(&url, caps).await {
        Ok(c) => Ok((driver, c)),
        Err(e) => {
            wheelhouse_tests::kill_group(&mut driver);
            Err(WdError(format!(
                "no browser session through chromedriver: {e}"
            )))
        }
    }
}

pub struct Session {
    http: reqwest::Client,
    base: String,
}

impl Session {
    /// A new browser session at `driver` (e.g. `http://127.0.0.1:9515`).
    pub async fn new(driver: &str, capabilities: Value) -> WdResult<Session> {
        let http = reqwest::Client::builder()
            .timeout(std::time::Duration::from_secs(60))
            .build()
            .unwrap();
        let body = json!({ "capabilities": { "alwaysMatch": capabilities } });
        let reply = send(
            &http,
            reqwest::Method::POST,
            &format!("{driver}/session"),
            Some(body),
        )
        .await?;
        let id = reply["sessionId"]
            .as_str()
            .ok_or_else(|| WdError(format!("no session id in {reply}")))?;
        Ok(Session {
            http,
            base: format!("{driver}/session/{id}"),
        })
    }

    async fn cmd(
        &self,
        method: reqwest::Method,
        path: &str,
        body: Option<Value>,
    ) -> WdResult<Value> {
        send(&self.http, method, &format!("{}{path}", self.base), body).await
    }

    pub async fn goto(&self, url: &str) -> WdResult<()> {
        self.cmd(reqwest::Method::POST, "/url", Some(json!({ "url": url })))
            .await?;
        Ok(())
    }

    /// The value of the function body `script` run in the page (`return ...;`).
    #[allow(dead_code)] // the stations bench's; the tests read the page through elements
    pub async fn execute(&self, script: &str) -> WdResult<Value> {
        let body = json!({ "script": script, "args": [] });
        self.cmd(reqwest::Method::POST, "/execute/sync", Some(body))
            .await
    }

    pub async fn current_url(&self) -> WdResult<String> {
        let v = self.cmd(reqwest::Method::GET, "/url", None).await?;
        Ok(v.as_str().unwrap_or_default().to_owned())
    }

    /// The first element matching the CSS `selector`.
    pub async fn find(&self, selector: &str) -> WdResult<String> {
        let body = json!({ "using": "css selector", "value": selector });
        let v = self
            .cmd(reqwest::Method::POST, "/element", Some(body))
            .await?;
        element_id(&v)
    }

    pub async fn find_all(&self, selector: &str) -> WdResult<Vec<String>> {
        let body = json!({ "using": "css selector", "value": selector });
        let v = self
            .cmd(reqwest::Method::POST, "/elements", Some(body))
            .await?;
        v.as_array()
            .ok_or_else(|| WdError(format!("not a list: {v}")))?
            .iter()
            .map(element_id)
            .collect()
    }

    /// An element's rendered text.
    pub async fn text(&self, element: &str) -> WdResult<String> {
        let v = self
            .cmd(
                reqwest::Method::GET,
                &format!("/element/{element}/text"),
                None,
            )
            .await?;
        Ok(v.as_str().unwrap_or_default().to_owned())
    }

    pub async fn displayed(&self, element: &str) -> WdResult<bool> {
        let v = self
            .cmd(
                reqwest::Method::GET,
                &format!("/element/{element}/displayed"),
                None,
            )
            .await?;
        Ok(v.as_bool().unwrap_or(false))
    }

    pub async fn click(&self, element: &str) -> WdResult<()> {
        self.cmd(
            reqwest::Method::POST,
            &format!("/element/{element}/click"),
            Some(json!({})),
        )
        .await?;
        Ok(())
    }

    /// Types `text` into an element (an input).
    pub async fn type_into(&self, element: &str, text: &str) -> WdResult<()> {
        let body = json!({ "text": text });
        self.cmd(
            reqwest::Method::POST,
            &format!("/element/{element}/value"),
            Some(body),
        )
        .await?;
        Ok(())
    }

    /// Presses and releases each key of `keys` in turn, sent to whatever has the focus
    /// (the document, when nothing was clicked): a key press, not typed text.
    pub async fn press(&self, keys: &str) -> WdResult<()> {
        let actions = wheelhouse_tests::key_actions(keys);
        let body = json!({ "actions": [{ "type": "key", "id": "keyboard", "actions": actions }] });
        self.cmd(reqwest::Method::POST, "/actions", Some(body))
            .await?;
        self.cmd(reqwest::Method::DELETE, "/actions", None).await?;
        Ok(())
    }

    pub async fn set_window_size(&self, width: u32, height: u32) -> WdResult<()> {
        let body = json!({ "width": width, "height": height });
        self.cmd(reqwest::Method::POST, "/window/rect", Some(body))
            .await?;
        Ok(())
    }

    /// The page as a PNG.
    pub async fn screenshot(&self) -> WdResult<Vec<u8>> {
        let v = self.cmd(reqwest::Method::GET, "/screenshot", None).await?;
        let text = v
            .as_str()
            .ok_or_else(|| WdError(format!("not base64: {v}")))?;
        wheelhouse_tests::base64_decode(text)
            .ok_or_else(|| WdError("the screenshot is not base64".into()))
    }

    /// The browser console's messages so far (needs `goog:loggingPrefs`).
    pub async fn console(&self) -> Vec<String> {
        let body = json!({ "type": "browser" });
        match self.cmd(reqwest::Method::POST, "/se/log", Some(body)).await {
            Ok(Value::Array(entries)) => entries
                .iter()
                .map(|e| format!("{} {}", e["level"], e["message"]))
                .collect(),
            Ok(other) => vec![format!("{other}")],
            Err(e) => vec![format!("no console log: {e}")],
        }
    }

    pub async fn quit(&self) {
        let _ = self.cmd(reqwest::Method::DELETE, "", None).await;
    }
}

async fn send(
    http: &reqwest::Client,
    method: reqwest::Method,
    url: &str,
    body: Option<Value>,
) -> WdResult<Value> {
    let mut req = http.request(method, url);
    if let Some(b) = body {
        req = req.json(&b);
    }
    let response = req
        .send()
        .await
        .map_err(|e| WdError(format!("{url}: {e}")))?;
    let reply: Value = response
        .json()
        .await
        .map_err(|e| WdError(format!("{url}: {e}")))?;
    let value = reply.get("value").cloned().unwrap_or(Value::Null);
    if let Some(error) = value.get("error").and_then(Value::as_str) {
        let message = value["message"].as_str().unwrap_or_default();
        return Err(WdError(format!("{error}: {message}")));
    }
    Ok(value)
}

fn element_id(v: &Value) -> WdResult<String> {
    v[ELEMENT]
        .as_str()
        .map(str::to_owned)
        .ok_or_else(|| WdError(format!("not an element: {v}")))
}
