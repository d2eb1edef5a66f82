// The stations' link to the server: the JSON API with the session's token, and the live
// stream read with a streaming fetch() (EventSource cannot send an Authorization header).
// The token lives in sessionStorage only: never in a URL, gone when the tab closes.

const TOKEN_KEY = "wheelhouse.token";

export function token() {
  return sessionStorage.getItem(TOKEN_KEY);
}

export function setToken(value) {
  if (value) sessionStorage.setItem(TOKEN_KEY, value);
  else sessionStorage.removeItem(TOKEN_KEY);
}

/** An API error: the server's `{"error":{code,message,field}}` with its HTTP status. */
export class ApiFailure extends Error {
  constructor(status, body) {
    const e = (body && body.error) || {};
    super(e.message || `HTTP ${status}`);
    this.status = status;
    this.code = e.code || "http_error";
    this.field = e.field || null;
  }
}

function headers(extra) {
  const h = { ...extra };
  const t = token();
  if (t) h.Authorization = `Bearer ${t}`;
  return h;
}

/** One API call; resolves to the parsed reply (null for 204), rejects with ApiFailure. */
export async function api(method, path, body) {
  const init = { method, headers: headers(body === undefined ? {} : { "Content-Type": "application/json" }) };
  if (body !== undefined) init.body = JSON.stringify(body);
  let response;
  try {
    response = await fetch(path, init);
  } catch (e) {
    throw new ApiFailure(0, { error: { code: "network", message: `the server cannot be reached (${e.message})` } });
  }
  const text = await response.text();
  let json = null;
  if (text) {
    try { json = JSON.parse(text); } catch { json = null; }
  }
  if (!response.ok) throw new ApiFailure(response.status, json);
  return json;
}

/**
 * Reads `GET /api/v1/stream?query` for as long as the page lives, reconnecting after a
 * break. `on` maps event names (state, sim, event, fleet, lagged) to handlers of the
 * parsed data; `on.link(state)` hears "live", "retrying" and "unauthorized".
 */
export function openStream(query, on) {
  let stopped = false;
  let controller = null;
  let delay = 500;
  const link = (s) => on.link && on.link(s);
  async function run() {
    while (!stopped) {
      controller = new AbortController();
      try {
        const response = await fetch(`/api/v1/stream${query ? "?" + query : ""}`, {
          headers: headers({ Accept: "text/event-stream" }),
          signal: controller.signal,
          cache: "no-store",
        });
        if (response.status === 401) { link("unauthorized"); return; }
        if (!response.ok) {
          let body = null;
          try { body = await response.json(); } catch { body = null; }
          throw new ApiFailure(response.status, body);
        }
        link("live");
        delay = 500;
        await readEvents(response.body, (name, data) => {
          const handler = on[name];
          if (!handler) return;
          let parsed;
          try { parsed = JSON.parse(data); } catch { return; }
          handler(parsed);
        });
      } catch (e) {
        if (stopped) return;
        if (e instanceof ApiFailure && e.status >= 400 && e.status < 500) { link("error: " + e.message); return; }
      }
      if (stopped) return;
      link("retrying");
      await new Promise((r) => setTimeout(r, delay));
      delay = Math.min(delay * 2, 5000);
    }
  }
  run();
  return { close() { stopped = true; if (controller) controller.abort(); } };
}

/** Splits a text/event-stream body into (event, data) pairs, as the SSE spec says. */
async function readEvents(body, dispatch) {
  const reader = body.pipeThrough(new TextDecoderStream()).getReader();
  let buffer = "";
  let name = "message";
  let data = [];
  for (;;) {
    const { value, done } = await reader.read();
    if (done) return;
    buffer += value;
    let nl;
    while ((nl = buffer.search(/\r\n|\n|\r/)) >= 0) {
      const line = buffer.slice(0, nl);
      buffer = buffer.slice(nl + (buffer.startsWith("\r\n", nl) ? 2 : 1));
      if (line === "") {
        if (data.length) dispatch(name, data.join("\n"));
        name = "message";
        data = [];
      } else if (line.startsWith(":")) {
        // A keep-alive comment.
      } else {
        const colon = line.indexOf(":");
        const field = colon < 0 ? line : line.slice(0, colon);
        let value = colon < 0 ? "" : line.slice(colon + 1);
        if (value.startsWith(" ")) value = value.slice(1);
        if (field === "event") name = value;
        else if (field === "data") data.push(value);
      }
    }
  }
}

/**
 * The login step, shared by every page: when the server wants a token and none works,
 * shows the `#login` form and resolves once a token is accepted. Resolves at once on an
 * open server (no tokens configured) or with a stored token that works.
 */
export async function signIn() {
  const panel = document.getElementById("login-panel");
  const form = document.getElementById("login");
  const error = document.getElementById("login-error");
  const tryIt = async () => {
    try { await api("GET", "/api/v1/sim"); return true; } catch (e) {
      if (e.status === 401) return false;
      throw e;
    }
  };
  let ok = await tryIt().catch(() => true);
  if (ok) { showWho(); return; }
  setToken(null);
  panel.hidden = false;
  document.getElementById("token").focus();
  await new Promise((resolve) => {
    form.addEventListener("submit", async (ev) => {
      ev.preventDefault();
      setToken(form.token.value.trim());
      if (await tryIt().catch(() => false)) {
        panel.hidden = true;
        form.token.value = "";
        document.activeElement && document.activeElement.blur();
        resolve();
      } else {
        setToken(null);
        error.textContent = "That token is not accepted.";
      }
    });
  });
  showWho();
}

function showWho() {
  const who = document.getElementById("who");
  if (!who) return;
  who.textContent = "";
  if (!token()) { who.innerHTML = '<span class="label">OPEN SESSION</span>'; return; }
  const out = document.createElement("button");
  out.className = "btn small";
  out.type = "button";
  out.textContent = "SIGN OUT";
  out.addEventListener("click", () => { setToken(null); location.reload(); });
  const label = document.createElement("span");
  label.className = "label";
  label.textContent = "SIGNED IN ";
  who.append(label, out);
}
