//! The Zenoh session configuration, built from the server's `[zenoh]` settings.
//!
//! Zenoh's defaults are not safe for a training room or a CI machine: multicast scouting is
//! on (224.0.0.224), gossip is on and a peer listens on every interface. This is the one
//! place a `zenoh::Config` is made, and it always sets the endpoints explicitly, turns
//! discovery off unless asked, and allows TCP only.
//!
//! A user's own Zenoh file (`config_file`, e.g. an `access_control` section) is the base,
//! and the settings are applied on top: they win for every key they set, so a file can add
//! rules but never open multicast scouting or another interface behind the TOML's back.
//! User/password authentication (`user`, `password`, `dictionary_file`) goes to zenoh's
//! `transport/auth/usrpwd`; it is checked here, before zenoh reads it, so that a mistake
//! names our key and the line rather than failing inside the session's handshake.

use std::path::Path;

use anyhow::{bail, Context};

use super::ZenohSettings;

pub fn zenoh_config(settings: &ZenohSettings) -> anyhow::Result<zenoh::Config> {
    if !matches!(settings.mode.as_str(), "peer" | "client" | "router") {
        bail!(
            "zenoh mode {:?} is not one of peer, client, router",
            settings.mode
        );
    }
    let mut config = match &settings.config_file {
        Some(path) => zenoh::Config::from_file(path)
            .map_err(anyhow::Error::from_boxed)
            .with_context(|| format!("zenoh.config_file: cannot load {}", path.display()))?,
        None => zenoh::Config::default(),
    };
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
    if !(1..=16).contains(&settings.tx_queue_batches) {
        bail!(
            "zenoh.tx_queue_batches: {} is not between 1 and 16",
            settings.tx_queue_batches
        );
    }
    set(
        "transport/link/tx/queue/size/data",
        json(&settings.tx_queue_batches),
    )?;
    if settings.wait_before_drop_ms > 1000 {
        bail!(
            "zenoh.wait_before_drop_ms: {} is not between 0 and 1000",
            settings.wait_before_drop_ms
        );
    }
    // Zenoh's unit is the microsecond.
    set(
        "transport/link/tx/queue/congestion_control/drop/wait_before_drop",
        json(&(u64::from(settings.wait_before_drop_ms) * 1000)),
    )?;
    match (&settings.user, &settings.password) {
        (Some(user), Some(password)) => {
            if user.is_empty() || user.contains(':') || password.is_empty() {
                bail!("zenoh.user, zenoh.password: must not be empty (nor the user contain ':')");
            }
            set("transport/auth/usrpwd/user", json(user))?;
            set("transport/auth/usrpwd/password", json(password))?;
        }
        (None, None) => {}
        _ => bail!("zenoh.user, zenoh.password: give both or neither"),
    }
    if let Some(path) = &settings.dictionary_file {
        check_dictionary(path)?;
        let path = path
            .to_str()
            .context("zenoh.dictionary_file: the path must be UTF-8")?;
        set("transport/auth/usrpwd/dictionary_file", json(path))?;
    }
    refuse_lockout(&config, settings)?;
    Ok(config)
}

/// Zenoh's format: one `user:password` a line, blank lines ignored.
fn check_dictionary(path: &Path) -> anyhow::Result<()> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("zenoh.dictionary_file: cannot read {}", path.display()))?;
    let mut users = 0;
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        match line.split_once(':') {
            Some((user, password)) if !user.trim().is_empty() && !password.trim().is_empty() => {
                users += 1
            }
            _ => bail!(
                "zenoh.dictionary_file: {}:{}: expected `user:password`",
                path.display(),
                i + 1
            ),
        }
    }
    if users == 0 {
        bail!(
            "zenoh.dictionary_file: {} lists no `user:password`",
            path.display()
        );
    }
    Ok(())
}

/// Own credentials without a dictionary make zenoh demand authentication from every
/// incoming session while accepting nobody: a server that silently refuses everyone.
fn refuse_lockout(config: &zenoh::Config, settings: &ZenohSettings) -> anyhow::Result<()> {
    let is_set = |key: &str| {
        config
            .get_json(key)
            .map(|v| v.trim() != "null")
            .unwrap_or(false)
    };
    if settings.mode != "client"
        && !settings.listen.is_empty()
        && is_set("transport/auth/usrpwd/user")
        && !is_set("transport/auth/usrpwd/dictionary_file")
    {
        bail!(
            "zenoh.user: with a user but no zenoh.dictionary_file, every session connecting \
             to {:?} would be refused; give the dictionary of accepted users too",
            settings.listen
        );
    }
    Ok(())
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
        for batches in [0, 17] {
            let bad_queue = ZenohSettings {
                tx_queue_batches: batches,
                ..ZenohSettings::default()
            };
            let error = format!("{:#}", zenoh_config(&bad_queue).unwrap_err());
            assert!(error.contains("zenoh.tx_queue_batches"), "{error}");
        }
        let bad_wait = ZenohSettings {
            wait_before_drop_ms: 1001,
            ..ZenohSettings::default()
        };
        let error = format!("{:#}", zenoh_config(&bad_wait).unwrap_err());
        assert!(error.contains("zenoh.wait_before_drop_ms"), "{error}");
        let config = zenoh_config(&ZenohSettings::default()).unwrap();
        assert_eq!(get(&config, "transport/link/tx/queue/size/data"), 16);
        assert_eq!(
            get(
                &config,
                "transport/link/tx/queue/congestion_control/drop/wait_before_drop"
            ),
            10_000
        );
    }

    /// A file of its own for each test (they run in parallel), removed when dropped.
    struct TempFile(std::path::PathBuf);

    impl TempFile {
        fn new(name: &str, text: &str) -> TempFile {
            let path = std::env::temp_dir().join(format!(
                "wheelhouse-zenoh-config-{}-{name}",
                std::process::id()
            ));
            std::fs::write(&path, text).unwrap();
            TempFile(path)
        }
    }

    impl Drop for TempFile {
        fn drop(&mut self) {
            let _ = std::fs::remove_file(&self.0);
        }
    }

    fn error(settings: &ZenohSettings) -> String {
        format!("{:#}", zenoh_config(settings).unwrap_err())
    }

    #[test]
    fn a_config_file_is_the_base_and_the_settings_win() {
        let file = TempFile::new(
            "base.json5",
            r#"{
                mode: "client",
                listen: { endpoints: ["tcp/0.0.0.0:7000"] },
                scouting: { multicast: { enabled: true } },
                access_control: { enabled: true, default_permission: "allow" },
            }"#,
        );
        let settings = ZenohSettings {
            config_file: Some(file.0.clone()),
            ..ZenohSettings::default()
        };
        let config = zenoh_config(&settings).unwrap();
        assert_eq!(get(&config, "mode"), "peer");
        assert_eq!(get(&config, "scouting/multicast/enabled"), false);
        assert_eq!(
            endpoints(&config, "listen/endpoints"),
            ["tcp/127.0.0.1:7447"]
        );
        // What the settings do not cover comes from the file.
        assert_eq!(get(&config, "access_control/enabled"), true);
        assert_eq!(get(&config, "access_control/default_permission"), "allow");
    }

    #[test]
    fn user_password_authentication_is_carried_over() {
        let users = TempFile::new("users.txt", "bridge1:secret-1\n\n observer : secret-2\n");
        let settings = ZenohSettings {
            user: Some("server".into()),
            password: Some("server-secret".into()),
            dictionary_file: Some(users.0.clone()),
            ..ZenohSettings::default()
        };
        let config = zenoh_config(&settings).unwrap();
        assert_eq!(get(&config, "transport/auth/usrpwd/user"), "server");
        assert_eq!(
            get(&config, "transport/auth/usrpwd/password"),
            "server-secret"
        );
        assert_eq!(
            get(&config, "transport/auth/usrpwd/dictionary_file"),
            users.0.to_str().unwrap()
        );
        // None of it by default.
        let config = zenoh_config(&ZenohSettings::default()).unwrap();
        assert_eq!(get(&config, "transport/auth/usrpwd/user"), Value::Null);
        assert_eq!(
            get(&config, "transport/auth/usrpwd/dictionary_file"),
            Value::Null
        );
    }

    #[test]
    fn bad_authentication_settings_name_the_key() {
        let half = ZenohSettings {
            user: Some("server".into()),
            ..ZenohSettings::default()
        };
        assert!(
            error(&half).starts_with("zenoh.user, zenoh.password"),
            "{}",
            error(&half)
        );
        let bad = TempFile::new("bad-users.txt", "bridge1:secret-1\nobserver\n");
        let bad_line = ZenohSettings {
            dictionary_file: Some(bad.0.clone()),
            ..ZenohSettings::default()
        };
        let message = error(&bad_line);
        assert!(
            message.starts_with("zenoh.dictionary_file: ") && message.contains("bad-users.txt:2:"),
            "{message}"
        );
        let missing = ZenohSettings {
            dictionary_file: Some("/nonexistent/users.txt".into()),
            ..ZenohSettings::default()
        };
        assert!(error(&missing).starts_with("zenoh.dictionary_file: cannot read"));
        let empty = TempFile::new("empty-users.txt", "\n");
        let empty = ZenohSettings {
            dictionary_file: Some(empty.0.clone()),
            ..ZenohSettings::default()
        };
        assert!(error(&empty).contains("lists no"), "{}", error(&empty));
        // Own credentials and nobody accepted: every incoming session would be refused.
        let lockout = ZenohSettings {
            user: Some("server".into()),
            password: Some("server-secret".into()),
            ..ZenohSettings::default()
        };
        assert!(
            error(&lockout).starts_with("zenoh.user: "),
            "{}",
            error(&lockout)
        );
        // A client only connects out, so its credentials alone are right.
        let client = ZenohSettings {
            mode: "client".into(),
            listen: vec![],
            connect: vec!["tcp/127.0.0.1:17000".into()],
            ..lockout
        };
        assert!(zenoh_config(&client).is_ok());
    }

    #[test]
    fn a_config_file_that_cannot_be_loaded_is_named() {
        let missing = ZenohSettings {
            config_file: Some("/nonexistent/zenoh.json5".into()),
            ..ZenohSettings::default()
        };
        assert!(
            error(&missing).starts_with("zenoh.config_file: cannot load /nonexistent/zenoh.json5")
        );
        let broken = TempFile::new("broken.json5", "{ mode: ");
        let broken = ZenohSettings {
            config_file: Some(broken.0.clone()),
            ..ZenohSettings::default()
        };
        assert!(
            error(&broken).starts_with("zenoh.config_file: "),
            "{}",
            error(&broken)
        );
    }
}
