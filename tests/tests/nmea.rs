//! NMEA 0183 and AIS outputs (issue 18), end to end: the real binary with the harbour
//! scenario feeds UDP and TCP; every sentence is decoded by independent decoders
//! (Python `pynmea2` and `pyais`, installed by `.ci/run`) and compared with the same
//! tick's state from the HTTP API; bad outputs are refused at start and over HTTP; a
//! UDP receiver that goes away costs nothing.
//!
//! Without python3 and those packages the decoding test fails in CI (`CI` set) and is
//! skipped with its reason elsewhere.

use std::collections::{BTreeMap, HashMap};
use std::io::{BufRead, BufReader, Write};
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use serde_json::{json, Value};
use tokio::io::AsyncReadExt;
use wheelhouse_tests::{binary, free_port, http_client, scratch_dir, Server};

const DECODER: &str = include_str!("nmea_support/decode.py");

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Whether python3 can import the decoders; `Err` says what is missing.
fn decoders() -> Result<(), String> {
    let out = Command::new("python3")
        .args(["-c", "import pynmea2, pyais"])
        .output()
        .map_err(|e| format!("python3 cannot be run: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "python3 lacks pynmea2/pyais (pip install pynmea2 pyais): {}",
            String::from_utf8_lossy(&out.stderr).trim()
        ));
    }
    Ok(())
}

/// `true` to go on; in CI a missing decoder is a failure.
fn have_decoders(test: &str) -> bool {
    match decoders() {
        Ok(()) => true,
        Err(why) if std::env::var_os("CI").is_some() => panic!("{test}: {why}"),
        Err(why) => {
            eprintln!("{test}: SKIPPED: {why}");
            false
        }
    }
}

/// A running server and what its banner said.
struct Running {
    _server: Server,
    pid: u32,
    http: String,
    tokens: HashMap<String, String>,
    nmea_lines: Vec<String>,
}

fn serve(args: &[&str]) -> Running {
    let mut child = Command::new(binary())
        .current_dir(repo())
        .args([
            "serve",
            "--http",
            "127.0.0.1:0",
            "--no-zenoh",
            "--no-record",
        ])
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let stdout = child.stdout.take().unwrap();
    let pid = child.id();
    let server = Server(child);
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines().map_while(Result::ok) {
            let _ = tx.send(line);
        }
    });
    let deadline = Instant::now() + Duration::from_secs(60);
    let (mut http, mut tokens, mut nmea_lines) = (None, HashMap::new(), Vec::new());
    loop {
        let line = rx
            .recv_timeout(deadline.saturating_duration_since(Instant::now()))
            .expect("the server prints its banner");
        let line = line.trim().to_owned();
        if let Some(url) = line.strip_prefix("http:") {
            http = Some(url.trim().to_owned());
        }
        if let Some(rest) = line.strip_prefix("token:") {
            let (name, token) = rest.trim().split_once(" = ").unwrap();
            let token = token.split_whitespace().next().unwrap();
            tokens.insert(name.trim().to_owned(), token.to_owned());
        }
        if line.starts_with("nmea:") {
            nmea_lines.push(line.clone());
        }
        if line.starts_with("Ctrl-C") {
            break;
        }
    }
    Running {
        _server: server,
        pid,
        http: http.unwrap(),
        tokens,
        nmea_lines,
    }
}

fn client() -> reqwest::Client {
    http_client(Duration::from_secs(10))
}

async fn call(
    http: &reqwest::Client,
    method: reqwest::Method,
    url: String,
    token: &str,
    body: Option<Value>,
) -> (u16, Value) {
    let mut req = http.request(method, url).bearer_auth(token);
    if let Some(body) = body {
        req = req.json(&body);
    }
    let resp = req.send().await.unwrap();
    let status = resp.status().as_u16();
    let text = resp.text().await.unwrap();
    (status, serde_json::from_str(&text).unwrap_or(Value::Null))
}

/// The XOR checksum, computed here independently of the server's encoder.
fn check_framing(sentence: &str) {
    assert!(sentence.len() <= 82, "over 82 characters: {sentence:?}");
    let s = sentence.strip_suffix("\r\n").expect("ends in CR LF");
    let (body, sum) = s[1..].rsplit_once('*').expect("has a checksum");
    let xor = body.bytes().fold(0u8, |a, b| a ^ b);
    assert_eq!(format!("{xor:02X}"), sum, "{sentence:?}");
    assert!(s.starts_with('$') || s.starts_with('!'));
}

/// The datagrams a socket has received so far, one `Vec<u8>` each.
type Datagrams = Arc<Mutex<Vec<Vec<u8>>>>;

/// Datagrams received on a UDP socket, with when they came.
fn collect_udp(
    socket: tokio::net::UdpSocket,
) -> (Datagrams, tokio::task::JoinHandle<tokio::net::UdpSocket>) {
    let got: Datagrams = Arc::default();
    let sink = got.clone();
    let task = tokio::spawn(async move {
        let mut buf = vec![0u8; 65536];
        let stop = Instant::now() + Duration::from_secs(8);
        while Instant::now() < stop {
            if let Ok(Ok(n)) =
                tokio::time::timeout(Duration::from_millis(200), socket.recv(&mut buf)).await
            {
                sink.lock().unwrap().push(buf[..n].to_vec());
            }
        }
        socket
    });
    (got, task)
}

fn sentences_of(datagram: &[u8]) -> Vec<String> {
    let text = std::str::from_utf8(datagram).unwrap();
    assert!(text.ends_with("\r\n"), "a datagram holds whole sentences");
    text.split_inclusive("\r\n").map(str::to_owned).collect()
}

/// Runs the Python decoders over `(datagram index, sentence)`.
fn decode(sentences: &[(usize, String)]) -> Vec<Value> {
    let mut child = Command::new("python3")
        .args(["-c", DECODER])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut input = String::new();
    for (i, s) in sentences {
        input.push_str(&format!("{i}\t{}\n", s.trim_end()));
    }
    child
        .stdin
        .take()
        .unwrap()
        .write_all(input.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "a decoder refused a sentence: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

fn num(v: &Value) -> f64 {
    match v {
        Value::Number(n) => n.as_f64().unwrap(),
        Value::String(s) => s.parse().unwrap_or_else(|_| panic!("not a number: {s:?}")),
        other => panic!("not a number: {other}"),
    }
}

fn field(d: &Value, name: &str) -> f64 {
    num(&d["fields"][name])
}

/// Metres between two positions (flat, fine at these distances).
fn metres(lat1: f64, lon1: f64, lat2: f64, lon2: f64) -> f64 {
    let dn = (lat1 - lat2) * 111_132.0;
    let de = (lon1 - lon2) * 111_320.0 * lat1.to_radians().cos();
    (dn * dn + de * de).sqrt()
}

fn angle_diff(a: f64, b: f64) -> f64 {
    ((a - b + 540.0).rem_euclid(360.0) - 180.0).abs()
}

fn rot_ais(rot_deg_per_min: f64) -> f64 {
    let v = (4.733 * rot_deg_per_min.abs().sqrt()).round().min(126.0);
    v.copysign(rot_deg_per_min)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_sentence_decodes_and_matches_the_same_ticks_http_state() {
    if !have_decoders("nmea") {
        return;
    }
    let udp1 = tokio::net::UdpSocket::bind("127.0.0.1:0").await.unwrap();
    let p1 = udp1.local_addr().unwrap().port();
    let p2 = free_port();
    let scenario = repo().join("config/scenarios/harbour-approach.toml");
    let scenario = scenario.to_str().unwrap();
    let udp_arg = format!("inbound=127.0.0.1:{p1}");
    let tcp_arg = format!("inbound=127.0.0.1:{p2}");
    let server = serve(&[
        "--scenario",
        scenario,
        "--nmea-udp",
        &udp_arg,
        "--nmea-tcp",
        &tcp_arg,
    ]);
    // The scenario's own outputs (one per bridge, UDP 10110 and 10111), then the two
    // given on the command line.
    assert_eq!(server.nmea_lines.len(), 4, "{:?}", server.nmea_lines);
    assert!(
        server.nmea_lines[0].contains("inbound")
            && server.nmea_lines[0].contains("127.0.0.1:10110"),
        "{:?}",
        server.nmea_lines
    );
    let api = server.http.to_string();
    let boss = server.tokens["instructor"].clone();
    let bridge = server.tokens["bridge-1"].clone();
    let http = client();
    use reqwest::Method;

    // A third output over HTTP, with AIS on a 1 s grid so that each AIS report shares
    // its datagram (and tick) with an RMC.
    let udp3 = tokio::net::UdpSocket::bind("127.0.0.1:0").await.unwrap();
    let p3 = udp3.local_addr().unwrap().port();
    let (status, out3) = call(
        &http,
        Method::POST,
        format!("{api}/nmea"),
        &boss,
        Some(json!({"ship": "inbound", "udp": format!("127.0.0.1:{p3}"), "ais_interval_s": 1.0,
                    "sentences": ["RMC", "GGA", "HDT", "ROT", "RSA", "RPM", "VBW", "VHW", "ROR", "HTD"]})),
    )
    .await;
    assert_eq!(status, 201, "{out3}");
    assert_eq!(out3["id"], "nmea-5");
    assert_eq!(out3["heading_hz"], 10.0);
    assert_eq!(out3["ais"], true);

    // A ship with a given identity, near the inbound ship.
    let (status, created) = call(
        &http,
        Method::POST,
        format!("{api}/ships"),
        &boss,
        Some(
            json!({"id": "pilot", "model": "esso-osaka", "lat_deg": 35.21, "lon_deg": 139.76,
                    "heading_deg": 10.0, "speed_mps": 3.0, "mmsi": 431_999_001u32,
                    "name": "Pilot One", "call_sign": "JP1234"}),
        ),
    )
    .await;
    assert_eq!(status, 201, "{created}");

    let (g1, t1) = collect_udp(udp1);
    let (g3, t3) = collect_udp(udp3);
    // A TCP client reading everything.
    let tcp_bytes: Arc<Mutex<Vec<u8>>> = Arc::default();
    let tcp_sink = tcp_bytes.clone();
    let tcp_task = tokio::spawn(async move {
        let mut stream = tokio::net::TcpStream::connect(("127.0.0.1", p2))
            .await
            .unwrap();
        let mut buf = vec![0u8; 65536];
        let stop = Instant::now() + Duration::from_secs(5);
        while Instant::now() < stop {
            if let Ok(Ok(n)) =
                tokio::time::timeout(Duration::from_millis(200), stream.read(&mut buf)).await
            {
                tcp_sink.lock().unwrap().extend_from_slice(&buf[..n]);
            }
        }
        // Still connected when the outputs are listed below.
        stream
    });

    // Every tick's states, polled over HTTP while the sentences come in.
    let mut states: BTreeMap<(String, u64), Value> = BTreeMap::new();
    let stop = Instant::now() + Duration::from_secs(7);
    while Instant::now() < stop {
        let (status, list) = call(&http, Method::GET, format!("{api}/ships"), &boss, None).await;
        assert_eq!(status, 200);
        for s in list.as_array().unwrap() {
            let s = s.get("state").unwrap_or(s).clone();
            let key = (
                s["id"].as_str().unwrap().to_owned(),
                s["tick"].as_u64().unwrap(),
            );
            states.insert(key, s);
        }
        tokio::time::sleep(Duration::from_millis(15)).await;
    }
    let udp1 = t1.await.unwrap();
    t3.await.unwrap();
    let _tcp_client = tcp_task.await.unwrap();
    let (_, outputs) = call(&http, Method::GET, format!("{api}/nmea"), &boss, None).await;
    let outputs = outputs.as_array().unwrap().clone();
    assert_eq!(outputs.len(), 5);
    let epoch = outputs[4]["utc_at_sim_zero_unix_ms"].as_i64().unwrap();
    assert_eq!(outputs[3]["tcp_clients"], 1, "{:?}", outputs[3]);
    let (_, models) = call(&http, Method::GET, format!("{api}/models"), &boss, None).await;
    let esso = models
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["id"] == "esso-osaka")
        .unwrap()
        .clone();

    // Framing, then the independent decoders.
    let d1 = g1.lock().unwrap().clone();
    let d3 = g3.lock().unwrap().clone();
    assert!(d1.len() > 40 && d3.len() > 40, "{} {}", d1.len(), d3.len());
    let mut all = Vec::new();
    for (i, d) in d1.iter().enumerate() {
        all.extend(sentences_of(d).into_iter().map(|s| (i, s)));
    }
    let offset = d1.len();
    for (i, d) in d3.iter().enumerate() {
        all.extend(sentences_of(d).into_iter().map(|s| (offset + i, s)));
    }
    for (_, s) in &all {
        check_framing(s);
    }
    let decoded = decode(&all);

    // The default set, with the talkers, on the CLI's output.
    let seen: std::collections::BTreeSet<String> = decoded
        .iter()
        .filter(|d| (d["i"].as_u64().unwrap() as usize) < offset)
        .map(|d| {
            format!(
                "{}{}",
                d["talker"].as_str().unwrap(),
                d["formatter"].as_str().unwrap()
            )
        })
        .collect();
    let want = [
        "GPRMC", "GPGGA", "GPVTG", "GPZDA", "HEHDT", "HEROT", "VDVBW", "VDVHW", "AGRSA", "ERRPM",
        "WIMWV", "AIVDM", "AIVDO", "SDDPT",
    ];
    assert_eq!(
        seen,
        want.iter().map(|s| s.to_string()).collect(),
        "sentences sent"
    );

    // Group the decoded sentences by datagram; a datagram with an RMC is one tick's.
    let mut by_datagram: BTreeMap<u64, Vec<&Value>> = BTreeMap::new();
    for d in &decoded {
        by_datagram
            .entry(d["i"].as_u64().unwrap())
            .or_default()
            .push(d);
    }
    let (mut compared, mut ais_compared, mut rmc_times) = (0, 0, Vec::new());
    let mut hdt_count = 0;
    let mut statics: HashMap<u64, Value> = HashMap::new();
    for (i, ds) in &by_datagram {
        let first_output = (*i as usize) < offset;
        for d in ds {
            if first_output && d["formatter"] == "HDT" {
                hdt_count += 1;
            }
            if d["ais"]["msg_type"] == 5 {
                statics.insert(d["ais"]["mmsi"].as_u64().unwrap(), d["ais"].clone());
            }
        }
        let Some(rmc) = ds.iter().find(|d| d["formatter"] == "RMC") else {
            continue;
        };
        let unix_ms = rmc["unix_ms"].as_i64().unwrap();
        let sim_time = (unix_ms - epoch) as f64 / 1000.0;
        if first_output {
            rmc_times.push(sim_time);
        }
        let tick = (sim_time * 10.0).round() as u64;
        let Some(own) = states.get(&("inbound".to_owned(), tick)) else {
            continue;
        };
        // The time field holds hundredths of a second (hhmmss.ss, truncated): within 0.01 s.
        assert!(
            (own["sim_time_s"].as_f64().unwrap() - sim_time).abs() < 0.0101,
            "RMC at sim time {sim_time} (unix {unix_ms} ms) vs the state's {} (tick {tick})",
            own["sim_time_s"]
        );
        compared += 1;
        let (lat, lon) = (
            own["lat_deg"].as_f64().unwrap(),
            own["lon_deg"].as_f64().unwrap(),
        );
        let close = |what: &str, got: f64, want: f64, tol: f64| {
            assert!(
                (got - want).abs() <= tol,
                "{what}: sent {got}, state {want} (tick {tick})"
            );
        };
        for d in ds {
            let f = d["formatter"].as_str().unwrap();
            match f {
                "RMC" | "GGA" => {
                    let m = metres(num(&d["lat"]), num(&d["lon"]), lat, lon);
                    assert!(
                        m <= 0.2,
                        "{f} position {m} m from the state's (tick {tick})"
                    );
                    if f == "RMC" {
                        close(
                            "SOG",
                            field(d, "spd_over_grnd"),
                            own["sog_kn"].as_f64().unwrap(),
                            0.051,
                        );
                        let cog = own["cog_deg"].as_f64().unwrap();
                        assert!(angle_diff(field(d, "true_course"), cog) <= 0.051);
                        assert_eq!(d["fields"]["status"], "A");
                    }
                }
                "VTG" => close(
                    "VTG SOG",
                    field(d, "spd_over_grnd_kts"),
                    own["sog_kn"].as_f64().unwrap(),
                    0.051,
                ),
                "HDT" => {
                    let h = own["heading_deg"].as_f64().unwrap();
                    assert!(angle_diff(field(d, "heading"), h) <= 0.051, "HDT");
                }
                "ROT" => close(
                    "ROT",
                    field(d, "rate_of_turn"),
                    own["r_degps"].as_f64().unwrap() * 60.0,
                    0.051,
                ),
                "RSA" => close(
                    "RSA",
                    field(d, "rsa_starboard"),
                    own["rudder_deg"].as_f64().unwrap(),
                    0.051,
                ),
                "RPM" => {
                    close(
                        "RPM",
                        field(d, "speed"),
                        own["rps"].as_f64().unwrap() * 60.0,
                        0.051,
                    );
                    assert_eq!(d["fields"]["source"], "S");
                }
                "VBW" => close(
                    "VBW",
                    field(d, "lon_water_spd"),
                    own["u_mps"].as_f64().unwrap() * 3600.0 / 1852.0,
                    0.0051,
                ),
                "VHW" => close(
                    "VHW",
                    field(d, "water_speed_knots"),
                    own["stw_kn"].as_f64().unwrap(),
                    0.0051,
                ),
                "DPT" => {
                    // Under the keel, the draught as offset: their sum plus Barrass's squat
                    // (C_B 0.81 for kvlcc2, speed through the water) is a charted depth of
                    // the scenario's chart (16 m approaches, 50 m channel; no tide).
                    let offset = field(d, "offset");
                    close("DPT offset", offset, 20.8, 1e-9);
                    let vk = own["stw_kn"].as_f64().unwrap();
                    let charted = field(d, "depth") + offset + 0.81 * vk * vk / 100.0;
                    assert!(
                        (charted - 50.0).abs() <= 0.06 || (charted - 16.0).abs() <= 0.06,
                        "DPT {} + {offset} + squat = {charted} m: not a charted depth (tick {tick})",
                        field(d, "depth")
                    );
                }
                "VDM" | "VDO" if d["ais"]["msg_type"] == 1 => {
                    let a = &d["ais"];
                    let id = if f == "VDO" {
                        "inbound"
                    } else {
                        match a["mmsi"].as_u64().unwrap() {
                            431_999_001 => "pilot",
                            _ => "outbound",
                        }
                    };
                    let Some(s) = states.get(&(id.to_owned(), tick)) else {
                        continue;
                    };
                    let m = metres(
                        num(&a["lat"]),
                        num(&a["lon"]),
                        s["lat_deg"].as_f64().unwrap(),
                        s["lon_deg"].as_f64().unwrap(),
                    );
                    assert!(m <= 0.2, "AIS {id} position {m} m off (tick {tick})");
                    close(
                        "AIS SOG",
                        num(&a["speed"]),
                        s["sog_kn"].as_f64().unwrap(),
                        0.051,
                    );
                    assert!(angle_diff(num(&a["course"]), s["cog_deg"].as_f64().unwrap()) <= 0.051);
                    assert!(
                        angle_diff(num(&a["heading"]), s["heading_deg"].as_f64().unwrap()) <= 0.5
                    );
                    // pyais gives the rate back in °/min; compare on the wire's scale.
                    let sent = (4.733 * num(&a["turn"]).abs().sqrt())
                        .round()
                        .copysign(num(&a["turn"]));
                    assert_eq!(
                        sent,
                        rot_ais(s["r_degps"].as_f64().unwrap() * 60.0),
                        "ROT_AIS {id}"
                    );
                    assert_eq!(
                        a["second"].as_u64().unwrap(),
                        ((epoch + (sim_time * 1000.0).round() as i64) / 1000 % 60) as u64
                    );
                    ais_compared += 1;
                }
                _ => {}
            }
        }
    }
    assert!(
        compared >= 6,
        "only {compared} RMC datagrams matched a polled tick"
    );
    assert!(
        ais_compared >= 6,
        "only {ais_compared} AIS reports matched a polled tick"
    );

    // Rates: RMC once per simulated second, HDT ten times.
    assert!(rmc_times.len() >= 4, "{rmc_times:?}");
    for w in rmc_times.windows(2) {
        assert!((w[1] - w[0] - 1.0).abs() < 0.011, "RMC interval {w:?}");
    }
    let span = rmc_times.len() as i64;
    assert!(
        (hdt_count as i64 - 10 * span).abs() <= 12,
        "{hdt_count} HDT for {span} RMC"
    );

    // Static data: identities and dimensions.
    let pilot = &statics[&431_999_001];
    assert_eq!(pilot["shipname"], "PILOT ONE");
    assert_eq!(pilot["callsign"], "JP1234");
    let outbound = statics
        .values()
        .find(|s| s["shipname"] == "OUTBOUND")
        .expect("the outbound tanker's static data");
    let loa = esso["length_overall_m"].as_f64().unwrap();
    let beam = esso["beam_m"].as_f64().unwrap();
    let length = num(&outbound["to_bow"]) + num(&outbound["to_stern"]);
    let width = num(&outbound["to_port"]) + num(&outbound["to_starboard"]);
    assert!((length - loa).abs() <= 1.0, "{length} vs LOA {loa}");
    assert!((width - beam).abs() <= 1.0, "{width} vs beam {beam}");
    assert!(num(&outbound["draught"]) > 0.0);
    let own_static = statics
        .values()
        .find(|s| s["shipname"] == "INBOUND")
        .unwrap();
    assert_eq!(own_static["mmsi"].as_u64().unwrap() / 1_000_000, 431);

    // The TCP client got the same kind of stream.
    let tcp = String::from_utf8(tcp_bytes.lock().unwrap().clone()).unwrap();
    let tcp_sentences: Vec<&str> = tcp
        .split_inclusive("\r\n")
        .filter(|s| s.ends_with("\r\n"))
        .collect();
    assert!(
        tcp_sentences
            .iter()
            .filter(|s| s.starts_with("$HEHDT"))
            .count()
            >= 20
    );
    for s in &tcp_sentences {
        check_framing(s);
    }
    // It connected after the start, yet has every ship's static data (message 5) at
    // once, before the next 6-minute slot: own ship's as VDO, outbound's and pilot's as
    // VDM, ahead of the sentences that followed its connection.
    let first_fragments = |talker: &str| {
        tcp_sentences
            .iter()
            .filter(|s| s.starts_with(&format!("!{talker},2,1,")))
            .count()
    };
    assert!(first_fragments("AIVDO") >= 1, "no own static data over TCP");
    assert!(
        first_fragments("AIVDM") >= 2,
        "no targets' static data over TCP"
    );
    let first_static = tcp_sentences
        .iter()
        .position(|s| s.contains(",2,1,"))
        .unwrap();
    // Heading goes out every tick: the greeting comes with the first or second tick
    // the client saw.
    let ticks_before = tcp_sentences[..first_static]
        .iter()
        .filter(|s| s.starts_with("$HEHDT"))
        .count();
    assert!(
        ticks_before <= 1,
        "the static data came after {ticks_before} ticks: {:?}",
        &tcp_sentences[..first_static.min(40)]
    );

    // ROR and HTD (which pynmea2 does not know), read here.
    let ror = all
        .iter()
        .find(|(_, s)| s.starts_with("$AGROR"))
        .expect("ROR on the third output");
    assert_eq!(ror.1.split(',').count(), 6);
    assert!(all.iter().any(|(_, s)| s.starts_with("$AGHTD")));

    // Bad outputs over HTTP: each names its field.
    let bad = [
        (
            json!({"ship": "nosuch", "udp": "127.0.0.1:9"}),
            &boss,
            404,
            "unknown_ship",
            "ship",
        ),
        (
            json!({"ship": "inbound", "udp": "192.0.2.1:10110"}),
            &boss,
            422,
            "not_loopback",
            "udp",
        ),
        (
            json!({"ship": "inbound", "tcp_listen": format!("127.0.0.1:{p2}")}),
            &boss,
            409,
            "address_in_use",
            "tcp_listen",
        ),
        (
            json!({"ship": "inbound", "udp": "127.0.0.1:9", "sentences": ["XDR"]}),
            &boss,
            422,
            "invalid_field",
            "sentences",
        ),
        (
            json!({"ship": "inbound", "udp": "127.0.0.1:9"}),
            &bridge,
            403,
            "",
            "",
        ),
    ];
    for (body, token, status, code, field) in bad {
        let (got, err) = call(
            &http,
            Method::POST,
            format!("{api}/nmea"),
            token,
            Some(body.clone()),
        )
        .await;
        assert_eq!(got, status, "{body}: {err}");
        if !code.is_empty() {
            assert_eq!(err["error"]["code"], code, "{err}");
            assert_eq!(err["error"]["field"], field, "{err}");
        }
    }
    let (status, err) = call(
        &http,
        Method::POST,
        format!("{api}/ships"),
        &boss,
        Some(json!({"model": "kvlcc2", "mmsi": 12})),
    )
    .await;
    assert_eq!(
        (status, err["error"]["field"].as_str()),
        (422, Some("mmsi")),
        "{err}"
    );

    // A UDP receiver that goes away costs nothing: the output goes on, and a receiver
    // back on the port gets sentences again.
    let sent_before = outputs[2]["sentences_sent"].as_u64().unwrap();
    drop(udp1);
    tokio::time::sleep(Duration::from_secs(1)).await;
    let (_, sim1) = call(&http, Method::GET, format!("{api}/sim"), &boss, None).await;
    let (_, list) = call(&http, Method::GET, format!("{api}/nmea"), &boss, None).await;
    assert!(list[2]["sentences_sent"].as_u64().unwrap() > sent_before);
    let back = tokio::net::UdpSocket::bind(("127.0.0.1", p1))
        .await
        .unwrap();
    let mut buf = vec![0u8; 65536];
    let n = tokio::time::timeout(Duration::from_secs(3), back.recv(&mut buf))
        .await
        .unwrap()
        .unwrap();
    assert!(n > 0);
    let (_, sim2) = call(&http, Method::GET, format!("{api}/sim"), &boss, None).await;
    assert!(sim2["tick"].as_u64() > sim1["tick"].as_u64());

    // Removing an output closes it.
    let (status, _) = call(
        &http,
        Method::DELETE,
        format!("{api}/nmea/nmea-5"),
        &boss,
        None,
    )
    .await;
    assert_eq!(status, 204);
    let (status, _) = call(
        &http,
        Method::DELETE,
        format!("{api}/nmea/nmea-5"),
        &boss,
        None,
    )
    .await;
    assert_eq!(status, 404);
    let (_, list) = call(&http, Method::GET, format!("{api}/nmea"), &boss, None).await;
    assert_eq!(list.as_array().unwrap().len(), 4);

    let status = Command::new("kill")
        .args(["-TERM", &server.pid.to_string()])
        .status()
        .unwrap();
    assert!(status.success());
}

/// Runs `serve` with `args` and returns its exit status and stderr.
fn refused(args: &[&str]) -> String {
    let out = Command::new(binary())
        .current_dir(repo())
        .args([
            "serve",
            "--http",
            "127.0.0.1:0",
            "--no-zenoh",
            "--no-record",
        ])
        .args(args)
        .output()
        .unwrap();
    assert!(!out.status.success(), "{args:?} was accepted");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn bad_outputs_are_refused_at_start() {
    let e = refused(&["--nmea-udp", "nosuch=127.0.0.1:10110"]);
    assert!(e.contains("--nmea-udp") && e.contains("nosuch"), "{e}");
    let e = refused(&["--nmea-udp", "kvlcc2=192.0.2.1:10110"]);
    assert!(e.contains("allow_remote"), "{e}");
    let e = refused(&["--nmea-tcp", "kvlcc2"]);
    assert!(e.contains("SHIP=HOST:PORT"), "{e}");
    let taken = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = taken.local_addr().unwrap().port();
    let e = refused(&["--nmea-tcp", &format!("kvlcc2=127.0.0.1:{port}")]);
    assert!(
        e.contains("tcp_listen") && e.contains(&port.to_string()),
        "{e}"
    );
    // The same in a config file: the entry and key are named.
    let dir = scratch_dir("nmea", "config");
    let file = dir.join("bad.toml");
    std::fs::write(
        &file,
        "[[nmea]]\nship = \"ghost\"\nudp = \"127.0.0.1:10110\"\n",
    )
    .unwrap();
    let e = refused(&["--config", file.to_str().unwrap()]);
    assert!(e.contains("nmea[0].ship"), "{e}");
    std::fs::write(
        &file,
        "[[nmea]]\nship = \"kvlcc2\"\nudp = \"10.0.0.1:10110\"\n",
    )
    .unwrap();
    let e = refused(&["--config", file.to_str().unwrap()]);
    assert!(
        e.contains("nmea[0].udp") && e.contains("allow_remote"),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(dir);
}
