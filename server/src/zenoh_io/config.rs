//! The Zenoh session configuration, built from the server's `[zenoh]` settings.
//!
//! Zenoh's defaults are not safe for a training room or a CI machine: multicast scouting is
//! on (224.0.0.224), gossip is on and a peer listens on every interface. This is the one
//! place a `zenoh::Config` is made, and it always sets the endpoints explicitly, turns
//! discovery off unless asked, and allows TCP only.

use anyhow::{bail, Context};

use super::ZenohSettings;

pub fn zenoh_config(settings: &ZenohSettings) -> anyhow::Result<zenoh::Config> {
    if !matches!(settings.mode.as_str(), "peer" | "client" | "router") {
        bail!(
            "zenoh mode {:?} is not one of peer, client, router",
            settings.mode
        );
    }
    let mut config = zenoh::Config::default();
    let mut set = |key: &str, value: String| {
        config
            .insert_json5(key, &value)
            .map_err(anyhow::Error::from_boxed)
            .with_context(|| format!("zenoh config {key} = {value}"))
    };
    set("mode", json(&settings.mode))?;
    set("listen/endpoints", json(&settings.listen))?;
    set("connect/endpoints", json(&settings.connect))?;
    set(
        "scouting/multicast/enabled",
        json(&settings.multicast_scouting),
    )?;
    set("scouting/gossip/enabled", json(&settings.gossip_scouting))?;
    set("transport/link/protocols", json(&["tcp"]))?;
    Ok(config)
}

fn json<T: serde::Serialize + ?Sized>(value: &T) -> String {
    serde_json::to_string(value).expect("settings values serialise")
}

#[cfg(test)]
mod tests {
    use serde_json::Value;

    use super::*;

    fn get(config: &zenoh::Config, key: &str) -> Value {
        serde_json::from_str(&config.get_json(key).unwrap()).unwrap()
    }

    fn endpoints(config: &zenoh::Config, key: &str) -> Vec<String> {
        // Endpoints may come back as a plain list or as a per-mode object.
        match get(config, key) {
            Value::Array(list) => list
                .into_iter()
                .map(|v| v.as_str().unwrap().to_owned())
                .collect(),
            Value::Object(per_mode) => per_mode
                .values()
                .flat_map(|v| v.as_array().unwrap().clone())
                .map(|v| v.as_str().unwrap().to_owned())
                .collect(),
            other => panic!("unexpected endpoints {other}"),
        }
    }

    #[test]
    fn default_config_is_loopback_only_without_discovery() {
        let config = zenoh_config(&ZenohSettings::default()).unwrap();
        assert_eq!(get(&config, "mode"), "peer");
        assert_eq!(get(&config, "scouting/multicast/enabled"), false);
        assert_eq!(get(&config, "scouting/gossip/enabled"), false);
        assert_eq!(
            get(&config, "transport/link/protocols"),
            serde_json::json!(["tcp"])
        );
        let listen = endpoints(&config, "listen/endpoints");
        assert_eq!(listen, ["tcp/127.0.0.1:7447"]);
        assert!(endpoints(&config, "connect/endpoints").is_empty());
        for endpoint in listen {
            assert!(endpoint.starts_with("tcp/127.0.0.1:"), "{endpoint}");
        }
    }

    #[test]
    fn settings_are_carried_over() {
        let settings = ZenohSettings {
            mode: "client".into(),
            listen: vec![],
            connect: vec!["tcp/127.0.0.1:17000".into()],
            multicast_scouting: true,
            ..ZenohSettings::default()
        };
        let config = zenoh_config(&settings).unwrap();
        assert_eq!(get(&config, "mode"), "client");
        assert_eq!(get(&config, "scouting/multicast/enabled"), true);
        assert_eq!(
            endpoints(&config, "connect/endpoints"),
            ["tcp/127.0.0.1:17000"]
        );
    }

    #[test]
    fn bad_values_are_refused() {
        let bad_mode = ZenohSettings {
            mode: "server".into(),
            ..ZenohSettings::default()
        };
        assert!(zenoh_config(&bad_mode).is_err());
        let bad_endpoint = ZenohSettings {
            listen: vec!["not an endpoint".into()],
            ..ZenohSettings::default()
        };
        assert!(zenoh_config(&bad_endpoint).is_err());
    }
}
