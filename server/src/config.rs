//! The server configuration: `config/*.toml`, an embedded default, and command-line overrides.
//!
//! The default (`config/default.toml`) is compiled in, so the binary runs with no files.
//! A config file names only what it changes: every table and key it leaves out keeps its
//! default. Unknown keys are errors, and every error names the file, the line where
//! there is one, and the key, so a typo never silently leaves a default in force.

use std::path::{Path, PathBuf};

use anyhow::Context as _;
use client_proto::CreateShip;
use serde::Deserialize;

use crate::access::AccessSettings;
use crate::foxglove_live::FoxgloveSettings;
use crate::limits::LimitSettings;
use crate::physics::equilibrium::steady_surge_speed;
use crate::recorder::RecorderSettings;
use crate::ships::ShipRegistry;
use crate::sim::SessionSettings;
use crate::zenoh_io::ZenohSettings;

/// The embedded default configuration.
pub const DEFAULT_CONFIG: &str = include_str!("../../config/default.toml");

/// Where ship files are looked for when `ships_dir` is not set.
pub const DEFAULT_SHIPS_DIR: &str = "config/ships";

/// Everything a server needs to start.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ServerConfig {
    /// Extra ship definitions; `None`: [`DEFAULT_SHIPS_DIR`] if it exists.
    #[serde(default)]
    pub ships_dir: Option<PathBuf>,
    #[serde(default)]
    pub session: SessionSettings,
    #[serde(default)]
    pub http: HttpSettings,
    #[serde(default)]
    pub zenoh: ZenohSettings,
    #[serde(default)]
    pub recording: RecorderSettings,
    /// The live Foxglove WebSocket server (off by default).
    #[serde(default)]
    pub foxglove: FoxgloveSettings,
    /// The file this configuration was read from (`None`: the embedded default); the
    /// recording attaches it as the scenario.
    #[serde(skip)]
    pub source: Option<PathBuf>,
    /// Overload limits: order rate per client, HTTP connections, record directory size.
    #[serde(default)]
    pub limits: LimitSettings,
    /// Tokens and roles (`[[access.tokens]]`); none: everything open.
    #[serde(default)]
    pub access: AccessSettings,
    /// The ships of the first tick.
    #[serde(default = "default_fleet")]
    pub ships: Vec<InitialShip>,
    // NMEA 0183 / AIS outputs (issue 18, docs/nmea.md).
    /// `[[nmea]]`: the NMEA outputs started with the server.
    #[serde(default)]
    pub nmea: Vec<client_proto::NmeaOutputSpec>,
    /// `[ais]`: how AIS identities are derived.
    #[serde(default)]
    pub ais: crate::nmea::AisSettings,
}

/// The `[http]` table lives with the HTTP transport ([`crate::http::HttpSettings`]), as
/// `[zenoh]` does with its own.
pub use crate::http::{HttpSettings, DEFAULT_CHART_LIMIT_BYTES};

/// One entry of `[[ships]]`: the body of `POST /api/v1/ships`, or its model's approach
/// condition.
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialShip {
    pub id: Option<String>,
    pub model: String,
    pub lat_deg: Option<f64>,
    pub lon_deg: Option<f64>,
    pub heading_deg: Option<f64>,
    pub speed_mps: Option<f64>,
    pub rps: Option<f64>,
    /// Start at the model's approach revolutions and the steady speed they give.
    #[serde(default)]
    pub approach: bool,
    /// The bridge (an `access.tokens` name) whose helm this ship is.
    #[serde(default)]
    pub owner: Option<String>,
    /// The process (its `session.process_id`) that simulates this ship, in a session
    /// spread over several; absent: `session.shard` decides, or this process.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub process: Option<String>,
    /// AIS identity (docs/nmea.md); omitted: derived from the id.
    #[serde(default)]
    pub mmsi: Option<u32>,
    #[serde(default)]
    pub name: Option<String>,
    #[serde(default)]
    pub call_sign: Option<String>,
}

impl InitialShip {
    /// The create request this entry stands for.
    pub fn to_request(&self, registry: &ShipRegistry) -> Result<CreateShip, String> {
        let mut req = CreateShip {
            id: self.id.clone(),
            model: self.model.clone(),
            lat_deg: self.lat_deg,
            lon_deg: self.lon_deg,
            heading_deg: self.heading_deg,
            speed_mps: self.speed_mps,
            rps: self.rps,
            mmsi: self.mmsi,
            name: self.name.clone(),
            call_sign: self.call_sign.clone(),
        };
        crate::nmea::identity::check_fields(
            self.mmsi,
            self.name.as_deref(),
            self.call_sign.as_deref(),
        )
        .map_err(|(field, reason)| format!("{field}: {reason}"))?;
        if self.approach {
            if self.speed_mps.is_some() || self.rps.is_some() {
                return Err("approach: `approach = true` sets speed_mps and rps; \
                            give one or the other"
                    .into());
            }
            let model = registry.get(&self.model).ok_or_else(|| {
                format!(
                    "model: no ship model {:?} (known: {})",
                    self.model,
                    registry.ids().collect::<Vec<_>>().join(", ")
                )
            })?;
            let rps = model.spec.approach.rps;
            req.rps = Some(rps);
            req.speed_mps = Some(steady_surge_speed(&model, rps));
        }
        Ok(req)
    }
}

fn default_fleet() -> Vec<InitialShip> {
    #[derive(Deserialize)]
    struct Fleet {
        ships: Vec<InitialShip>,
    }
    let fleet: Fleet = toml::from_str(DEFAULT_CONFIG).expect("the embedded config has [[ships]]");
    fleet.ships
}

impl Default for ServerConfig {
    fn default() -> Self {
        parse(DEFAULT_CONFIG, "<default config>").expect("the embedded config is valid")
    }
}

/// A configuration that cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{source_name}: {message}")]
pub struct ConfigError {
    /// The file (with the line, where known).
    pub source_name: String,
    /// The key and what is wrong with it.
    pub message: String,
}

/// Parses configuration text; `source_name` names it in errors.
pub fn parse(text: &str, source_name: &str) -> Result<ServerConfig, ConfigError> {
    let deserializer = toml::Deserializer::parse(text).map_err(|e| {
        let mut error = toml_error(&e, text, source_name, "");
        error.message = crate::ships::syntax_message(&e, text);
        error
    })?;
    serde_path_to_error::deserialize(deserializer).map_err(|e| {
        let path = e.path().to_string();
        toml_error(e.inner(), text, source_name, &path)
    })
}

fn toml_error(e: &toml::de::Error, text: &str, source_name: &str, path: &str) -> ConfigError {
    let source_name = match e.span() {
        Some(span) => {
            let line = text[..span.start.min(text.len())].matches('\n').count() + 1;
            format!("{source_name}:{line}")
        }
        None => source_name.to_owned(),
    };
    let message = match path {
        "" | "." => e.message().to_owned(),
        key => format!("{key}: {}", e.message()),
    };
    ConfigError {
        source_name,
        message,
    }
}

/// The configuration in `path`, or the embedded default.
pub fn load(path: Option<&Path>) -> anyhow::Result<ServerConfig> {
    match path {
        None => Ok(ServerConfig::default()),
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("cannot read the config file {}", path.display()))?;
            let mut config = parse(&text, &path.display().to_string())?;
            config.source = Some(path.to_owned());
            Ok(config)
        }
    }
}

impl ServerConfig {
    /// The ship models: the built-ins plus `ships_dir`.
    pub fn registry(&self) -> anyhow::Result<ShipRegistry> {
        let dir = match &self.ships_dir {
            Some(dir) => dir.clone(),
            None if Path::new(DEFAULT_SHIPS_DIR).is_dir() => PathBuf::from(DEFAULT_SHIPS_DIR),
            None => return Ok(ShipRegistry::builtin()),
        };
        ShipRegistry::with_dir(&dir).context("ships_dir")
    }

    /// (ship id, bridge) of every initial ship with an owner.
    pub fn owners(&self) -> anyhow::Result<Vec<(String, String)>> {
        self.ships
            .iter()
            .enumerate()
            .filter_map(|(i, s)| s.owner.as_ref().map(|o| (i, s, o)))
            .map(|(i, s, owner)| match &s.id {
                Some(id) => Ok((id.clone(), owner.clone())),
                None => Err(anyhow::anyhow!(
                    "ships[{i}].owner: a ship with an owner needs an id"
                )),
            })
            .collect()
    }

    /// The create requests of the initial fleet.
    /// The configured ships this process owns (by `process`, then by `session.shard`), as
    /// create requests.
    pub fn initial_ships(&self, registry: &ShipRegistry) -> anyhow::Result<Vec<CreateShip>> {
        let session = &self.session;
        self.ships
            .iter()
            .enumerate()
            .filter(|(i, ship)| match (&ship.process, session.shard) {
                (Some(process), _) => *process == session.process_id,
                (None, Some(shard)) => shard.owns(*i),
                (None, None) => true,
            })
            .map(|(i, ship)| {
                ship.to_request(registry)
                    .map_err(|m| anyhow::anyhow!("ships[{i}].{m}"))
            })
            .collect()
    }

    /// Checks what can be checked without starting anything: the session settings, the
    /// HTTP settings, the ship models and the initial fleet.
    pub fn check(&self) -> anyhow::Result<()> {
        self.session
            .validate()
            .map_err(|e| anyhow::anyhow!("session.{e}"))?;
        if self.http.chart_limit_bytes == 0 {
            anyhow::bail!("http.chart_limit_bytes: must be at least 1");
        }
        if self.http.body_limit_bytes == 0 {
            anyhow::bail!("http.body_limit_bytes: must be at least 1");
        }
        crate::http::validate_web_settings(&self.http).map_err(|e| anyhow::anyhow!("http.{e}"))?;
        crate::recorder::fleet_protobuf_named(&self.recording.fleet_encoding)
            .map_err(|e| anyhow::anyhow!("recording.fleet_encoding: {e}"))?;
        crate::recorder::compression_named(&self.recording.compression)
            .map_err(|e| anyhow::anyhow!("recording.compression: {e}"))?;
        self.limits
            .validate()
            .map_err(|e| anyhow::anyhow!("limits.{e}"))?;
        crate::access::Access::new(&self.access, &self.owners()?)?;
        let registry = self.registry()?;
        let initial = self.initial_ships(&registry)?;
        self.check_nmea(&initial)?;
        crate::sim::Simulation::new(&self.session, std::sync::Arc::new(registry), &initial)?;
        Ok(())
    }

    /// `[ais]` and every `[[nmea]]` output: settings valid, own ship in this process's
    /// fleet (issue 18).
    pub fn check_nmea(&self, initial: &[CreateShip]) -> anyhow::Result<()> {
        self.ais.check().map_err(|e| anyhow::anyhow!(e))?;
        for (i, spec) in self.nmea.iter().enumerate() {
            let plan = crate::nmea::plan::Plan::resolve(spec)
                .map_err(|e| anyhow::anyhow!("nmea[{i}].{}: {}", e.field, e.message))?;
            if !initial
                .iter()
                .any(|s| s.id.as_deref() == Some(plan.ship.as_str()))
            {
                anyhow::bail!(
                    "nmea[{i}].ship: no ship {:?} among this process's initial ships",
                    plan.ship
                );
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_embedded_default_is_complete_and_matches_the_code_defaults() {
        let c = ServerConfig::default();
        assert_eq!(c.session, SessionSettings::default());
        assert_eq!(c.http, HttpSettings::default());
        assert_eq!(c.zenoh, ZenohSettings::default());
        assert_eq!(c.recording, RecorderSettings::default());
        assert_eq!(c.foxglove, FoxgloveSettings::default());
        assert_eq!(c.limits, LimitSettings::default());
        assert_eq!(c.ships_dir, None);
        let ids: Vec<_> = c.ships.iter().map(|s| s.model.as_str()).collect();
        assert_eq!(ids, ["kvlcc2", "esso-osaka"]);
        c.check().unwrap();
    }

    #[test]
    fn the_default_binds_loopback_only() {
        let c = ServerConfig::default();
        assert!(c.http.listen.ip().is_loopback());
        assert!(c.zenoh.listen.iter().all(|e| e.contains("127.0.0.1")));
        assert!(!c.zenoh.multicast_scouting);
    }

    #[test]
    fn a_partial_file_keeps_the_other_defaults() {
        let c = parse("[http]\nlisten = \"127.0.0.1:0\"\n", "x.toml").unwrap();
        assert_eq!(c.http.listen.port(), 0);
        assert_eq!(c.http.body_limit_bytes, 65536);
        assert_eq!(c.session, SessionSettings::default());
        assert_eq!(c.ships.len(), 2);
        let c = parse("ships = []\n[session]\ntick_hz = 20.0\n", "x.toml").unwrap();
        assert!(c.ships.is_empty());
        assert_eq!(c.session.tick_hz, 20.0);
    }

    #[test]
    fn errors_name_the_file_line_and_key() {
        let e = parse("[session]\ntick_hz = 10.0\ntick_hx = 3\n", "my.toml").unwrap_err();
        assert_eq!(e.source_name, "my.toml:3");
        assert!(e.message.contains("tick_hx"), "{e}");
        let e = parse("[session]\ntick_hz = \"fast\"\n", "my.toml").unwrap_err();
        assert!(e.message.starts_with("session.tick_hz:"), "{e}");
        assert_eq!(e.source_name, "my.toml:2");
        let e = parse("[http]\nlisten = \"nowhere\"\n", "my.toml").unwrap_err();
        assert!(e.message.starts_with("http.listen:"), "{e}");
        let e = parse("[[ships]]\nmodel = \"kvlcc2\"\nsped = 1\n", "my.toml").unwrap_err();
        assert!(e.to_string().contains("sped"), "{e}");
        assert!(parse("not toml at all", "my.toml").is_err());
    }

    #[test]
    fn semantic_errors_name_the_key() {
        let mut c = ServerConfig::default();
        c.session.tick_hz = 7.0;
        let e = c.check().unwrap_err().to_string();
        assert!(e.starts_with("session.tick_hz:"), "{e}");

        let mut c = ServerConfig::default();
        c.ships[1].heading_deg = Some(400.0);
        let e = c.check().unwrap_err().to_string();
        assert!(e.starts_with("ships[1].heading_deg:"), "{e}");

        let mut c = ServerConfig::default();
        c.ships[0].rps = Some(1.0);
        let e = c.check().unwrap_err().to_string();
        assert!(e.starts_with("ships[0].approach:"), "{e}");

        let mut c = ServerConfig::default();
        c.ships[0].model = "nope".into();
        let e = c.check().unwrap_err().to_string();
        assert!(e.starts_with("ships[0].model:"), "{e}");

        let mut c = ServerConfig::default();
        c.limits.orders_per_s = -5.0;
        let e = c.check().unwrap_err().to_string();
        assert!(e.starts_with("limits.orders_per_s:"), "{e}");
        let e = parse("[limits]\norders_per_sec = 3\n", "my.toml").unwrap_err();
        assert_eq!(e.source_name, "my.toml:2");
        assert!(e.message.contains("orders_per_sec"), "{e}");

        let c = ServerConfig {
            ships_dir: Some("/nonexistent/ships".into()),
            ..Default::default()
        };
        let e = format!("{:#}", c.check().unwrap_err());
        assert!(e.starts_with("ships_dir:"), "{e}");
    }

    #[test]
    fn the_default_fleet_starts_at_the_approach_condition() {
        let c = ServerConfig::default();
        let reg = c.registry().unwrap();
        let ships = c.initial_ships(&reg).unwrap();
        let kvlcc2 = reg.get("kvlcc2").unwrap();
        assert_eq!(ships[0].rps, Some(kvlcc2.spec.approach.rps));
        assert!(ships[0].speed_mps.unwrap() > 5.0);
        // A few km apart.
        let plane = c.session.plane();
        let (_, e0) = plane.to_local(ships[0].lat_deg.unwrap(), ships[0].lon_deg.unwrap());
        let (_, e1) = plane.to_local(ships[1].lat_deg.unwrap(), ships[1].lon_deg.unwrap());
        assert!((2000.0..5000.0).contains(&(e1 - e0)), "{}", e1 - e0);
    }
}
