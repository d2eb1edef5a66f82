//! Wind, current and gusts: the physics' invariants (issue 6) and the instructor's
//! control of them over HTTP.

use std::sync::Arc;
use std::time::Duration;

use serde_json::{json, Value};
use wheelhouse::config::{InitialShip, ServerConfig};
use wheelhouse::manoeuvre::drive::turning;
use wheelhouse::manoeuvre::Conditions;
use wheelhouse::physics::gust::GustSettings;
use wheelhouse::physics::{
    rk4_step, Controls, EnvironmentField, EnvironmentSpec, ShipModel, ShipState, DEFAULT_DT_S,
};
use wheelhouse::server;
use wheelhouse::ships::ShipRegistry;
use wheelhouse_tests::{http_client, zenoh_client};

fn model(id: &str) -> Arc<ShipModel> {
    ShipRegistry::builtin().get(id).unwrap()
}

/// Integrates a ship for `seconds` in `field`, sampling it per step as the server does.
fn drift(
    m: &ShipModel,
    field: &EnvironmentField,
    mut s: ShipState,
    c: Controls,
    seconds: f64,
) -> ShipState {
    let steps = (seconds / DEFAULT_DT_S).round() as usize;
    for k in 0..steps {
        let t = k as f64 * DEFAULT_DT_S;
        let env = field.at(field.wind_at(t), s.x_m, s.y_m);
        s = rk4_step(m, &s, &c, &env, DEFAULT_DT_S).expect("finite");
    }
    s
}

#[test]
fn a_turning_circle_in_a_uniform_current_is_the_still_water_circle_carried_along() {
    let calm = Conditions::default();
    let current = Conditions {
        env: EnvironmentSpec {
            current_speed_mps: 0.5,
            current_toward_deg: 45.0,
            ..EnvironmentSpec::default()
        },
        ..Conditions::default()
    };
    let (_, still) = turning(model("kvlcc2-l7"), &calm, 35.0).unwrap();
    let (_, carried) = turning(model("kvlcc2-l7"), &current, 35.0).unwrap();
    let (cn, ce) = (
        0.5 * 45f64.to_radians().cos(),
        0.5 * 45f64.to_radians().sin(),
    );
    for (a, b) in still.samples.iter().zip(&carried.samples).step_by(97) {
        assert_eq!(a.t, b.t);
        // The centre (and every point) of the circle moves at the current's velocity.
        assert!(
            (b.state.x_m - a.state.x_m - cn * a.t).abs() < 1e-6,
            "t = {}",
            a.t
        );
        assert!(
            (b.state.y_m - a.state.y_m - ce * a.t).abs() < 1e-6,
            "t = {}",
            a.t
        );
        assert_eq!(a.state.psi_rad, b.state.psi_rad);
    }
}

#[test]
fn zero_wind_is_exactly_calm_water() {
    let calm = Conditions::default();
    let still_air = Conditions {
        env: EnvironmentSpec {
            wind_speed_mps: 0.0,
            wind_from_deg: 123.0,
            gust: Some(GustSettings::default()),
            ..EnvironmentSpec::default()
        },
        ..Conditions::default()
    };
    let (a, ra) = turning(model("esso-osaka-3m"), &calm, 35.0).unwrap();
    let (b, rb) = turning(model("esso-osaka-3m"), &still_air, 35.0).unwrap();
    assert_eq!(a, b);
    assert_eq!(ra.state, rb.state);
}

#[test]
fn a_beam_wind_pushes_a_stopped_ship_to_leeward_and_turns_it_as_the_coefficients_say() {
    for id in ["esso-osaka", "kvlcc2", "esso-osaka-3m", "kvlcc2-l7"] {
        let m = model(id);
        // 15 m/s at full scale, Froude-scaled for the models (as time is).
        let froude = (m.length_m() / 320.0).sqrt();
        let field = EnvironmentField::new(EnvironmentSpec {
            wind_speed_mps: 15.0 * froude,
            wind_from_deg: 90.0,
            ..EnvironmentSpec::default()
        });
        let s = drift(
            &m,
            &field,
            ShipState::default(),
            Controls::default(),
            120.0 * froude,
        );
        // From the east: the ship heading north drifts west (to port, leeward).
        assert!(s.y_m < 0.0 && s.v_mps < 0.0, "{id}: {s:?}");
        // The yaw moment's sign is −C_N for a wind from starboard; with the lateral area's
        // centroid aft of midship (all four ships), the bow turns toward the wind.
        let c = m.spec.windage.as_ref().unwrap().lateral_centroid_x_m;
        assert!(c < 0.0);
        let env = field.at(field.wind_at(0.0), 0.0, 0.0);
        let k = m.derivatives(&[0.0; 6], 0.0, 0.0, &env);
        assert!(k[5] > 0.0, "{id}: initial yaw acceleration {}", k[5]);
        // Before the hull's own drift forces build up, the heading follows the wind's
        // moment. (Later the drifting hull's moment takes over, which is physics too.)
        let early = drift(
            &m,
            &field,
            ShipState::default(),
            Controls::default(),
            20.0 * froude,
        );
        assert!(
            early.psi_rad > 0.0,
            "{id}: heading {}",
            early.psi_rad.to_degrees()
        );
    }
}

#[test]
fn wind_from_every_direction_keeps_a_ship_at_rest_finite() {
    let m = model("kvlcc2");
    for k in 0..24 {
        let field = EnvironmentField::new(EnvironmentSpec {
            wind_speed_mps: 30.0,
            wind_from_deg: 15.0 * k as f64,
            gust: Some(GustSettings {
                components: 100,
                ..GustSettings::default()
            }),
            ..EnvironmentSpec::default()
        });
        let s = drift(&m, &field, ShipState::default(), Controls::default(), 60.0);
        assert!(s.is_finite(), "{s:?}");
        assert!(s.speed_mps() > 0.0);
    }
}

#[test]
fn a_gusty_run_is_reproducible_from_its_seed() {
    let spec = |seed| EnvironmentSpec {
        wind_speed_mps: 12.0,
        wind_from_deg: 30.0,
        gust: Some(GustSettings {
            seed,
            components: 200,
            ..GustSettings::default()
        }),
        ..EnvironmentSpec::default()
    };
    let m = model("esso-osaka");
    let c = Controls {
        rudder_order_rad: 0.1,
        rps_order: 0.9,
    };
    let start = ShipState {
        u_mps: 3.0,
        rps: 0.9,
        ..ShipState::default()
    };
    let a = drift(&m, &EnvironmentField::new(spec(7)), start, c, 100.0);
    let b = drift(&m, &EnvironmentField::new(spec(7)), start, c, 100.0);
    let other = drift(&m, &EnvironmentField::new(spec(8)), start, c, 100.0);
    assert_eq!(a, b);
    assert_ne!(a, other);
}

#[test]
fn a_current_grid_sets_each_ship_its_own_drift() {
    // A tidal stream along a north–south channel: 1 m/s north on its axis (east = 0),
    // slack 200 m either side.
    let grid: wheelhouse::physics::current::CurrentGrid = serde_json::from_value(json!({
        "origin_north_m": -1000.0, "origin_east_m": -200.0, "spacing_m": 200.0,
        "rows": 2, "cols": 3,
        "north_mps": [0.0, 1.0, 0.0, 0.0, 1.0, 0.0],
        "east_mps": [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    }))
    .unwrap();
    let field = EnvironmentField::new(EnvironmentSpec {
        current_grid: Some(grid),
        ..EnvironmentSpec::default()
    });
    let m = model("kvlcc2");
    let on_axis = drift(&m, &field, ShipState::default(), Controls::default(), 10.0);
    let beside = drift(
        &m,
        &field,
        ShipState {
            y_m: 200.0,
            ..ShipState::default()
        },
        Controls::default(),
        10.0,
    );
    assert!((on_axis.x_m - 10.0).abs() < 1e-9, "{on_axis:?}");
    assert_eq!(beside.x_m, 0.0);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_instructor_sets_the_environment_over_http() {
    let mut config = ServerConfig::default();
    config.http.listen = "127.0.0.1:0".parse().unwrap();
    config.zenoh.enabled = false;
    config.recording.enabled = false;
    config.session.tick_hz = 20.0;
    config.ships = vec![InitialShip {
        id: Some("drifter".into()),
        model: "kvlcc2".into(),
        ..InitialShip::default()
    }];
    let server = server::start(config).await.unwrap();
    let base = format!("http://{}", server.http_addr);
    let client = http_client(Duration::from_secs(30));

    let got: Value = client
        .get(format!("{base}/api/v1/environment"))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(got["wind_speed_mps"], 0.0);

    for (body, field) in [
        (json!({"wind_speed_mps": -1}), "wind_speed_mps"),
        (json!({"wind_from_deg": 360}), "wind_from_deg"),
        (
            json!({"current_speed_mps": 1, "current_toward_deg": "east"}),
            "current_toward_deg",
        ),
        (json!({"gale": true}), "gale"),
    ] {
        let resp = client
            .put(format!("{base}/api/v1/environment"))
            .body(body.to_string())
            .send()
            .await
            .unwrap();
        assert_eq!(resp.status(), 422, "{body}");
        let err: Value = resp.json().await.unwrap();
        assert_eq!(err["error"]["field"], field, "{err}");
    }
    let resp = client
        .put(format!("{base}/api/v1/environment"))
        .body(json!({"current_speed_mps": 2.0, "current_toward_deg": 90.0}).to_string())
        .send()
        .await
        .unwrap();
    assert_eq!(resp.status(), 200);
    let set: Value = resp.json().await.unwrap();
    let from_tick = set["tick"].as_u64().unwrap();
    // The stopped ship is carried east at 2 m/s: its speed over the ground shows it,
    // its speed through the water does not.
    let deadline = std::time::Instant::now() + Duration::from_secs(30);
    loop {
        let s: Value = client
            .get(format!("{base}/api/v1/ships/drifter"))
            .send()
            .await
            .unwrap()
            .json()
            .await
            .unwrap();
        if s["tick"].as_u64().unwrap() > from_tick + 2 {
            assert!(
                (s["sog_kn"].as_f64().unwrap() - 2.0 / 0.514_444).abs() < 1e-3,
                "{s}"
            );
            assert!((s["cog_deg"].as_f64().unwrap() - 90.0).abs() < 1e-6, "{s}");
            assert_eq!(s["speed_mps"], 0.0);
            assert!(s["y_m"].as_f64().unwrap() > 0.0);
            break;
        }
        assert!(
            std::time::Instant::now() < deadline,
            "no tick after the change"
        );
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    let got: Value = client
        .get(format!("{base}/api/v1/environment"))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(got["current_speed_mps"], 2.0);

    // A wind from the east on the drifting ship: it feels the wind plus its own drift
    // toward it, 12 m/s from starboard (it heads north).
    let resp = client
        .put(format!("{base}/api/v1/environment"))
        .body(
            json!({"current_speed_mps": 2.0, "current_toward_deg": 90.0,
                   "wind_speed_mps": 10.0, "wind_from_deg": 90.0})
            .to_string(),
        )
        .send()
        .await
        .unwrap();
    assert_eq!(resp.status(), 200);
    let from_tick = resp.json::<Value>().await.unwrap()["tick"]
        .as_u64()
        .unwrap();
    loop {
        let s: Value = client
            .get(format!("{base}/api/v1/ships/drifter"))
            .send()
            .await
            .unwrap()
            .json()
            .await
            .unwrap();
        if s["tick"].as_u64().unwrap() >= from_tick {
            let speed = s["apparent_wind_speed_mps"].as_f64().unwrap();
            let angle = s["apparent_wind_angle_deg"].as_f64().unwrap();
            assert!(
                (speed - 12.0).abs() < 0.1 && (angle - 90.0).abs() < 1.0,
                "{s}"
            );
            break;
        }
        assert!(
            std::time::Instant::now() < deadline,
            "no tick after the change"
        );
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    server.shutdown().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_environment_is_set_and_read_over_zenoh_too() {
    let endpoint = format!("tcp/127.0.0.1:{}", wheelhouse_tests::free_port());
    let mut config = ServerConfig::default();
    config.http.listen = "127.0.0.1:0".parse().unwrap();
    config.zenoh.listen = vec![endpoint.clone()];
    config.recording.enabled = false;
    config.ships = Vec::new();
    let server = server::start(config).await.unwrap();
    let base = format!("http://{}", server.http_addr);
    let client = zenoh_client(&endpoint).await;
    // Acknowledged: a get with the new environment as payload.
    let replies = client
        .get("wheelhouse/environment")
        .payload(json!({"wind_speed_mps": 8.0, "wind_from_deg": 45.0}).to_string())
        .timeout(Duration::from_secs(10))
        .await
        .unwrap();
    let reply = replies.recv_async().await.expect("a reply");
    let ack: Value = serde_json::from_slice(&reply.result().unwrap().payload().to_bytes()).unwrap();
    assert_eq!(ack["wind_speed_mps"], 8.0);
    assert!(ack["tick"].is_u64());
    // A bad one: the HTTP error body, naming the field.
    let replies = client
        .get("wheelhouse/environment")
        .payload(r#"{"wind_from_deg": 400}"#)
        .timeout(Duration::from_secs(10))
        .await
        .unwrap();
    let reply = replies.recv_async().await.expect("a reply");
    let err: Value =
        serde_json::from_slice(&reply.result().unwrap_err().payload().to_bytes()).unwrap();
    assert_eq!(err["error"]["field"], "wind_from_deg");
    // Fire and forget, then read it back over HTTP once applied.
    client
        .put(
            "wheelhouse/environment",
            json!({"current_speed_mps": 1.5}).to_string(),
        )
        .await
        .unwrap();
    let http = reqwest::Client::new();
    let deadline = std::time::Instant::now() + Duration::from_secs(30);
    loop {
        let got: Value = http
            .get(format!("{base}/api/v1/environment"))
            .send()
            .await
            .unwrap()
            .json()
            .await
            .unwrap();
        if got["current_speed_mps"] == 1.5 {
            assert_eq!(
                got["wind_speed_mps"], 0.0,
                "a put replaces the whole environment"
            );
            break;
        }
        assert!(
            std::time::Instant::now() < deadline,
            "the put never applied: {got}"
        );
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    // And a get without a payload reads what is in force.
    let replies = client
        .get("wheelhouse/environment")
        .timeout(Duration::from_secs(10))
        .await
        .unwrap();
    let now: Value = serde_json::from_slice(
        &replies
            .recv_async()
            .await
            .unwrap()
            .result()
            .unwrap()
            .payload()
            .to_bytes(),
    )
    .unwrap();
    assert_eq!(now["current_speed_mps"], 1.5);
    client.close().await.unwrap();
    server.shutdown().await.unwrap();
}
