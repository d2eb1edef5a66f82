//! The server configuration: `config/*.toml`, an embedded default, and command-line overrides.
