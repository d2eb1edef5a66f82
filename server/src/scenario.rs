//! Training scenarios: `config/scenarios/*.toml`, loaded with `wheelhouse serve --scenario F`.
//!
//! A scenario is what an instructor prepares for one exercise: the session origin and
//! tick rate, the surroundings, the ships (models, positions, headings, speeds and which
//! bridge owns each) and the tokens of the people taking part. It is laid over the
//! server's configuration, replacing its fleet and its tokens, so the same scenario runs
//! on any server set-up (ports, recording) unchanged.

use std::path::Path;

use anyhow::Context as _;
use serde::Deserialize;

use crate::access::AccessSettings;
use crate::config::{InitialShip, ServerConfig};
use crate::physics::EnvironmentSpec;

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    pub name: String,
    #[serde(default)]
    pub description: String,
    #[serde(default)]
    pub session: ScenarioSession,
    pub ships: Vec<InitialShip>,
    #[serde(default)]
    pub access: AccessSettings,
}

/// What a scenario may set of `[session]`.
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ScenarioSession {
    pub origin_lat_deg: Option<f64>,
    pub origin_lon_deg: Option<f64>,
    pub tick_hz: Option<f64>,
    pub environment: Option<EnvironmentSpec>,
}

impl Scenario {
    /// Parses scenario text; `source_name` names it in errors.
    pub fn parse(text: &str, source_name: &str) -> anyhow::Result<Scenario> {
        let de = toml::Deserializer::parse(text)
            .map_err(|e| anyhow::anyhow!("{source_name}: {}", e.message()))?;
        serde_path_to_error::deserialize(de).map_err(|e| {
            let path = e.path().to_string();
            anyhow::anyhow!("{source_name}: {path}: {}", e.inner().message())
        })
    }

    pub fn load(path: &Path) -> anyhow::Result<Scenario> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read the scenario {}", path.display()))?;
        Scenario::parse(&text, &path.display().to_string())
    }

    /// `config` with this scenario's session settings, fleet and tokens.
    pub fn apply(self, config: &mut ServerConfig) {
        let s = self.session;
        if let Some(v) = s.origin_lat_deg {
            config.session.origin_lat_deg = v;
        }
        if let Some(v) = s.origin_lon_deg {
            config.session.origin_lon_deg = v;
        }
        if let Some(v) = s.tick_hz {
            config.session.tick_hz = v;
        }
        if let Some(env) = s.environment {
            config.session.environment = env;
        }
        config.ships = self.ships;
        config.access = self.access;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shipped_scenarios_are_valid() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../config/scenarios");
        let mut seen = 0;
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "toml") {
                let scenario = Scenario::load(&path).unwrap();
                let ships = scenario.ships.len();
                let mut config = ServerConfig::default();
                scenario.apply(&mut config);
                config
                    .check()
                    .unwrap_or_else(|e| panic!("{}: {e:#}", path.display()));
                assert!(ships >= 2, "{}", path.display());
                seen += 1;
            }
        }
        assert!(seen >= 2);
    }

    #[test]
    fn unknown_keys_are_named() {
        let e = Scenario::parse("name = \"x\"\nships = []\n[session]\ntick = 1\n", "s.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("tick"), "{e}");
    }
}
