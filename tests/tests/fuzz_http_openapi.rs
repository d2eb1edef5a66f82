//! The HTTP API driven from its own OpenAPI document with generated requests, good and bad.
//!
//! For every operation of `server/src/http/openapi.json` that takes a body, proptest
//! builds bodies from the operation's schema: values inside the schema's ranges, and
//! bad ones made by one mutation (a wrong type, an unknown field, a number beyond any
//! f64, a value beyond a documented minimum or maximum, a missing required field, an
//! over-long id, broken JSON, a body over the size limit), sent to a known ship, an
//! unknown one or an over-long id. Every answer must be a status the document lists for
//! the operation (or the framework-wide 413), with the shared JSON error body for every
//! error, the field named where the mutation was on one; never a 5xx. The bad phase runs
//! first and must leave the session exactly as it was: the same ships at rest, the same
//! environment, the same clock. Case counts are fixed (the test takes seconds).

use std::collections::BTreeSet;
use std::sync::Arc;
use std::time::Duration;

use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};
use serde_json::{json, Map, Value};
use wheelhouse::config::{InitialShip, ServerConfig};
use wheelhouse::http::openapi_document;
use wheelhouse::server;
use wheelhouse_tests::http_client;

const BAD_CASES: u32 = 400;
const GOOD_CASES: u32 = 150;
const BODY_LIMIT: usize = 4096;

/// One operation that takes a JSON body.
#[derive(Debug, Clone)]
struct Operation {
    method: reqwest::Method,
    path: String,
    schema: Value,
    responses: BTreeSet<u16>,
}

fn resolve<'a>(doc: &'a Value, schema: &'a Value) -> &'a Value {
    match schema.get("$ref").and_then(Value::as_str) {
        Some(r) => {
            let name = r.rsplit('/').next().unwrap();
            &doc["components"]["schemas"][name]
        }
        None => schema,
    }
}

/// The schema's type: its `type`, or the first of a list that is not `null` (an
/// `Option` field is `["number", "null"]`).
fn type_of(schema: &Value) -> Option<&str> {
    match &schema["type"] {
        Value::String(t) => Some(t),
        Value::Array(ts) => ts.iter().filter_map(Value::as_str).find(|t| *t != "null"),
        _ => None,
    }
}

/// One alternative of a `oneOf`/`anyOf` (the last that is not `null`: the object, to
/// exercise it), or the schema itself; references resolved.
fn chosen<'a>(doc: &'a Value, schema: &'a Value) -> &'a Value {
    let schema = resolve(doc, schema);
    match schema.get("oneOf").or(schema.get("anyOf")) {
        Some(Value::Array(alts)) => {
            let alt = alts
                .iter()
                .rev()
                .find(|a| a["type"] != "null")
                .unwrap_or(&alts[0]);
            resolve(doc, alt)
        }
        _ => schema,
    }
}

fn operations(doc: &Value) -> Vec<Operation> {
    let mut ops = Vec::new();
    for (path, item) in doc["paths"].as_object().unwrap() {
        for (method, op) in item.as_object().unwrap() {
            let Some(schema) = op["requestBody"]["content"]["application/json"].get("schema")
            else {
                continue;
            };
            // A body the document describes only as an object (a GeoJSON chart, which its
            // parser checks): nothing to mutate field by field; schemathesis sends it
            // generated objects (tests/tests/openapi_conformance.rs).
            if chosen(doc, schema)["properties"]
                .as_object()
                .is_none_or(|p| p.is_empty())
            {
                continue;
            }
            let responses = op["responses"]
                .as_object()
                .unwrap()
                .keys()
                .map(|k| k.parse().unwrap())
                .collect();
            ops.push(Operation {
                method: method.to_uppercase().parse().unwrap(),
                path: path.clone(),
                // A tagged enum (the manoeuvres): one of its variants.
                schema: chosen(doc, schema).clone(),
                responses,
            });
        }
    }
    assert!(ops.len() >= 6, "the document lost its write operations");
    ops
}

/// A value inside what `schema` allows (a number between its bounds, an enum member, a
/// nested object from its own schema), chosen by `pick` in [0, 1).
fn good_value(doc: &Value, schema: &Value, pick: f64, name: &str) -> Value {
    let schema = chosen(doc, schema);
    if let Some(c) = schema.get("const") {
        return c.clone();
    }
    if let Some(Value::Array(members)) = schema.get("enum") {
        return members[(pick * members.len() as f64) as usize % members.len()].clone();
    }
    match type_of(schema) {
        Some("number") | Some("integer") => {
            let lo = schema["minimum"]
                .as_f64()
                .or(schema["exclusiveMinimum"].as_f64())
                .unwrap_or(0.0);
            let hi = schema["maximum"]
                .as_f64()
                .or(schema["exclusiveMaximum"].as_f64())
                .unwrap_or(lo + 10.0);
            // Away from both ends, so that an exclusive bound is never hit.
            let x = lo + (hi - lo) * (0.05 + 0.9 * pick);
            if type_of(schema) == Some("integer") {
                json!(x.round() as i64)
            } else {
                json!((x * 100.0).round() / 100.0)
            }
        }
        Some("boolean") => json!(pick < 0.5),
        Some("string") if name == "model" => json!("kvlcc2"),
        // A bounded string (an AIS name or call sign: upper case, digits) within its bound.
        Some("string") if schema["maxLength"].is_u64() => {
            let max = schema["maxLength"].as_u64().unwrap() as usize;
            let mut v = format!("F{}", (pick * 1e6) as u64);
            v.truncate(max.max(1));
            json!(v)
        }
        Some("string") => json!(format!("fuzz-{}", (pick * 1e6) as u64)),
        Some("object") => good_object(doc, schema, pick),
        _ => Value::Null,
    }
}

/// Properties that a body may not hold together.
const EXCLUSIVE: &[[&str; 2]] = &[["rudder_deg", "heading_deg"], ["telegraph", "rps"]];

/// The required properties and a `pick`-chosen few of the others.
fn good_object(doc: &Value, schema: &Value, pick: f64) -> Value {
    let required: BTreeSet<&str> = schema["required"]
        .as_array()
        .map(|r| r.iter().filter_map(Value::as_str).collect())
        .unwrap_or_default();
    let mut out = Map::new();
    if let Some(props) = schema["properties"].as_object() {
        for (i, (name, prop)) in props.iter().enumerate() {
            let include =
                required.contains(name.as_str()) || ((pick * 997.0) as usize >> i) & 1 == 1;
            // The helm's rudder order and autopilot heading exclude each other (the
            // operation's 422 says so): only one of them in a good body.
            let excluded = EXCLUSIVE.iter().any(|pair| {
                pair.contains(&name.as_str()) && pair.iter().any(|p| out.contains_key(*p))
            });
            // Grids and gusts are heavy to generate right; the decoders' fuzzer covers them.
            if include && !excluded && !["current_grid", "id"].contains(&name.as_str()) {
                out.insert(
                    name.clone(),
                    good_value(doc, prop, (pick * 7.3 + i as f64 * 0.37) % 1.0, name),
                );
            }
        }
    }
    Value::Object(out)
}

/// What a bad request must get, beyond a documented status and the error body.
#[derive(Debug, Clone)]
enum Expect {
    /// Exactly this status, code and field.
    Exactly(u16, &'static str, Option<String>),
    /// This status, naming this field (any code).
    Field(u16, String),
    /// A 4xx.
    Refused,
    /// 404 `unknown_ship`; or 422 if the generated body is itself wrong in a way the
    /// schema cannot say (a turning manoeuvre without its rudder): the body is decoded
    /// before the ship is looked up.
    UnknownShip,
}

#[derive(Debug, Clone)]
struct Case {
    op: usize,
    target: String,
    body: Vec<u8>,
    expect: Expect,
}

fn number_props(schema: &Value) -> Vec<String> {
    schema["properties"]
        .as_object()
        .map(|p| {
            p.iter()
                .filter(|(_, s)| ["number", "integer"].contains(&type_of(s).unwrap_or("")))
                .map(|(k, _)| k.clone())
                .collect()
        })
        .unwrap_or_default()
}

/// One bad request, from the operation `op`, the mutation `kind` and the picks.
fn bad_case(doc: &Value, ops: &[Operation], op: usize, kind: u8, pick: f64, junk: &str) -> Case {
    let o = &ops[op];
    let mut body = good_object(doc, &o.schema, pick);
    let props: Vec<String> = o.schema["properties"]
        .as_object()
        .map(|p| p.keys().cloned().collect())
        .unwrap_or_default();
    let prop = props[(pick * props.len() as f64) as usize % props.len()].clone();
    let target = "hold".to_owned();
    let closed = o.schema["additionalProperties"] == false;
    let (body, expect) = match kind {
        // A wrong type: a string for anything but a string, an object for a string.
        0 => {
            let wrong = if type_of(&o.schema["properties"][&prop]) == Some("string") {
                json!({ "x": 1 })
            } else {
                json!(junk)
            };
            body[&prop] = wrong;
            (body.to_string().into_bytes(), Expect::Field(422, prop))
        }
        // An unknown field: refused, and named, where the schema is closed.
        1 if closed => {
            body["no_such_field"] = json!(1);
            (
                body.to_string().into_bytes(),
                Expect::Exactly(422, "invalid_field", Some("no_such_field".into())),
            )
        }
        // A number beyond every f64, written as text into the JSON.
        2 => {
            let numbers = number_props(&o.schema);
            let Some(field) = numbers
                .get((pick * 13.0) as usize % numbers.len().max(1))
                .cloned()
            else {
                return bad_case(doc, ops, op, 4, pick, junk);
            };
            body[&field] = json!(123456789);
            let text = body.to_string().replace("123456789", "-1e999");
            (
                text.into_bytes(),
                Expect::Exactly(422, "out_of_range", Some(field)),
            )
        }
        // Beyond a documented bound.
        3 => {
            let bounded: Vec<(String, f64)> = o.schema["properties"]
                .as_object()
                .unwrap()
                .iter()
                .filter_map(|(k, s)| {
                    let max = s["maximum"].as_f64().or(s["exclusiveMaximum"].as_f64());
                    let min = s["minimum"].as_f64().or(s["exclusiveMinimum"].as_f64());
                    match (max, min) {
                        (Some(max), _) if pick < 0.5 => Some((k.clone(), max + 1.0 + pick)),
                        (_, Some(min)) => Some((k.clone(), min - 1.0 - pick)),
                        (Some(max), None) => Some((k.clone(), max + 1.0)),
                        _ => None,
                    }
                })
                .collect();
            let Some((field, value)) = bounded.first().cloned() else {
                return bad_case(doc, ops, op, 4, pick, junk);
            };
            body[&field] = json!(value);
            (body.to_string().into_bytes(), Expect::Field(422, field))
        }
        // Broken JSON: the good body cut short, or with junk in it.
        4 => {
            let text = body.to_string();
            let cut = ((pick * text.len() as f64) as usize).clamp(1, text.len() - 1);
            let mut bytes = text.as_bytes()[..cut].to_vec();
            if pick > 0.5 {
                bytes.extend_from_slice(b"\x00}{");
            }
            (bytes, Expect::Exactly(400, "malformed_json", None))
        }
        // A body over the limit.
        5 => {
            let mut v = body;
            v["padding"] = json!("x".repeat(BODY_LIMIT + 10));
            (
                v.to_string().into_bytes(),
                Expect::Exactly(413, "body_too_large", None),
            )
        }
        // A missing required field.
        6 if o.schema["required"]
            .as_array()
            .is_some_and(|r| !r.is_empty()) =>
        {
            let req = o.schema["required"][0].as_str().unwrap().to_owned();
            body.as_object_mut().unwrap().remove(&req);
            (body.to_string().into_bytes(), Expect::Field(422, req))
        }
        // An over-long ship id, in the body (create) or in the path.
        7 if o.path == "/api/v1/ships" => {
            body["id"] = json!("x".repeat(65 + (pick * 1000.0) as usize));
            (
                body.to_string().into_bytes(),
                Expect::Exactly(422, "invalid_id", Some("id".into())),
            )
        }
        7 if o.path.contains("{id}") => {
            return Case {
                op,
                target: "x".repeat(65 + (pick * 1000.0) as usize),
                body: body.to_string().into_bytes(),
                expect: Expect::Refused,
            }
        }
        // An unknown ship (a good body otherwise).
        _ if o.path.contains("{id}") => {
            return Case {
                op,
                target: "no-such-ship".into(),
                body: body.to_string().into_bytes(),
                expect: Expect::UnknownShip,
            }
        }
        // Not JSON at all.
        _ => (junk.as_bytes().to_vec(), Expect::Refused),
    };
    Case {
        op,
        target,
        body,
        expect,
    }
}

struct Harness {
    base: String,
    http: reqwest::Client,
}

impl Harness {
    async fn send(&self, op: &Operation, target: &str, body: Vec<u8>) -> (u16, Value) {
        let path = op.path.replace("{id}", target);
        let r = self
            .http
            .request(op.method.clone(), format!("{}{path}", self.base))
            .body(body)
            .send()
            .await
            .expect("the server answers");
        let status = r.status().as_u16();
        let bytes = r.bytes().await.unwrap();
        let v = serde_json::from_slice(&bytes).unwrap_or_else(|e| {
            panic!(
                "{path} {status}: not JSON ({e}): {:?}",
                String::from_utf8_lossy(&bytes)
            )
        });
        (status, v)
    }

    /// What a rejected request must not change.
    async fn snapshot(&self) -> Value {
        let get = |p: &'static str| {
            let url = format!("{}{p}", self.base);
            let http = self.http.clone();
            async move {
                http.get(url)
                    .send()
                    .await
                    .unwrap()
                    .json::<Value>()
                    .await
                    .unwrap()
            }
        };
        let mut ships = get("/api/v1/ships").await;
        for s in ships.as_array_mut().unwrap() {
            for k in ["tick", "seq", "sim_time_s", "wall_time_unix_ms"] {
                s.as_object_mut().unwrap().remove(k);
            }
        }
        let mut sim = get("/api/v1/sim").await;
        for k in ["tick", "sim_time_s"] {
            sim.as_object_mut().unwrap().remove(k);
        }
        // The environment's `tick` is the latest frame's on a GET: time, not state.
        let mut environment = get("/api/v1/environment").await;
        environment.as_object_mut().unwrap().remove("tick");
        json!({ "ships": ships, "environment": environment, "sim": sim })
    }
}

fn check_error(status: u16, v: &Value) -> Result<(), TestCaseError> {
    let e = &v["error"];
    prop_assert!(
        e["code"].is_string() && e["message"].is_string(),
        "{status}: {v}"
    );
    let keys: Vec<&String> = e.as_object().unwrap().keys().collect();
    prop_assert!(
        keys.iter()
            .all(|k| ["code", "message", "field"].contains(&k.as_str())),
        "{v}"
    );
    Ok(())
}

#[test]
fn the_api_answers_generated_requests_as_its_document_says() {
    let doc: Value = serde_json::from_str(openapi_document()).unwrap();
    let ops = Arc::new(operations(&doc));
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .unwrap();
    let mut config = ServerConfig::default();
    config.http.listen = "127.0.0.1:0".parse().unwrap();
    config.http.body_limit_bytes = BODY_LIMIT;
    config.zenoh.enabled = false;
    config.recording.enabled = false;
    config.session.tick_hz = 20.0;
    config.limits.orders_per_s = 0.0;
    config.ships = vec![InitialShip {
        id: Some("hold".into()),
        model: "kvlcc2".into(),
        ..Default::default()
    }];
    let server = rt.block_on(server::start(config)).unwrap();
    let h = Harness {
        base: format!("http://{}", server.http_addr),
        http: http_client(Duration::from_secs(30)),
    };
    let before = rt.block_on(h.snapshot());

    // Bad requests.
    let counts = std::cell::RefCell::new(std::collections::BTreeMap::<String, u32>::new());
    let mut runner = TestRunner::new(Config {
        cases: BAD_CASES,
        failure_persistence: None,
        ..Config::default()
    });
    let strategy = (0..ops.len(), 0u8..10, 0.0f64..1.0, "\\PC{1,20}");
    let result = runner.run(&strategy, |(op, kind, pick, junk)| {
        let case = bad_case(&doc, &ops, op, kind, pick, &junk);
        let o = &ops[case.op];
        let (status, v) = rt.block_on(h.send(o, &case.target, case.body.clone()));
        let what = format!(
            "{} {} {:?}",
            o.method,
            o.path,
            String::from_utf8_lossy(&case.body[..case.body.len().min(120)])
        );
        prop_assert!(status < 500, "{what} -> {status} {v}");
        prop_assert!(
            o.responses.contains(&status) || status == 413,
            "{what} -> undocumented {status} {v}"
        );
        prop_assert!(
            (400..500).contains(&status),
            "{what} was accepted: {status} {v}"
        );
        check_error(status, &v)?;
        let (code, field) = (
            v["error"]["code"].as_str().unwrap(),
            v["error"]["field"].as_str(),
        );
        match &case.expect {
            Expect::Exactly(s, c, f) => {
                prop_assert_eq!((status, code, field), (*s, *c, f.as_deref()), "{}", what);
            }
            // The manoeuvre schema cannot say which fields go with which `kind`, so a
            // generated body may be wrong twice over: a 422 naming some field.
            Expect::Field(s, _) if o.path.ends_with("/manoeuvres") => {
                prop_assert!(status == *s && field.is_some(), "{} -> {}", what, v);
            }
            Expect::Field(s, f) => {
                prop_assert_eq!((status, field), (*s, Some(f.as_str())), "{} -> {}", what, v);
            }
            Expect::Refused => {}
            Expect::UnknownShip => prop_assert!(
                (status, code) == (404, "unknown_ship") || status == 422,
                "{} -> {}",
                what,
                v
            ),
        }
        *counts
            .borrow_mut()
            .entry(format!("{status} {code}"))
            .or_default() += 1;
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    let after = rt.block_on(h.snapshot());
    assert_eq!(after, before, "a rejected request changed the session");
    println!(
        "{BAD_CASES} bad requests, none accepted, session unchanged: {:?}",
        counts.borrow()
    );

    // Good requests: each answered with a documented status, never a 5xx; a 4xx only
    // where the schema cannot say the whole rule (a rudder beyond this model's limit).
    let counts = std::cell::RefCell::new(std::collections::BTreeMap::<u16, u32>::new());
    let mut runner = TestRunner::new(Config {
        cases: GOOD_CASES,
        failure_persistence: None,
        ..Config::default()
    });
    let result = runner.run(&(0..ops.len(), 0.0f64..1.0), |(op, pick)| {
        let o = &ops[op];
        let mut body = good_object(&doc, &o.schema, pick);
        if o.path == "/api/v1/sim" {
            // Keep the clock running: a paused session publishes nothing.
            body.as_object_mut().unwrap().remove("paused");
            body.as_object_mut().unwrap().remove("tick_hz");
        }
        let (status, v) = rt.block_on(h.send(o, "hold", body.to_string().into_bytes()));
        let what = format!("{} {} {body}", o.method, o.path);
        prop_assert!(status < 500, "{what} -> {status} {v}");
        prop_assert!(
            o.responses.contains(&status),
            "{what} -> undocumented {status} {v}"
        );
        if status >= 400 {
            check_error(status, &v)?;
            prop_assert!([404, 409, 422].contains(&status), "{what} -> {status} {v}");
        }
        *counts.borrow_mut().entry(status).or_default() += 1;
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    let counts = counts.into_inner();
    println!("{GOOD_CASES} good requests by status: {counts:?}");
    assert!(
        counts.keys().any(|s| (200..300).contains(s)),
        "no good request was accepted"
    );
    rt.block_on(server.shutdown()).unwrap();
}
