//! The JSON HTTP API (axum) under `/api/v1`.
