//! The session's side of the wire: the `client-proto` messages the transports decode,
//! turned into the physics' own types, and back.
//!
//! Transports speak only wire types; the physics knows none of them. What joins the two
//! lives here, once, so an HTTP put and a Zenoh put of the same environment become the
//! same physics input, and what `GET /api/v1/models` says about a model (its steady
//! approach speed included) is computed by the simulation, not by a transport.

use client_proto::{CurrentGrid, Environment, Gust, ModelInfo, Telegraph, TelegraphStep};

use crate::error::ApiError;
use crate::physics::engine::TelegraphPosition;
use crate::physics::equilibrium::steady_surge_speed;
use crate::physics::{EnvironmentSpec, ShipModel};

/// Largest current grid side accepted (the wire schema says the same).
pub const MAX_GRID_SIDE: u32 = 1000;

/// The physics environment of a wire one; a grid too large to hold is refused here,
/// every other value by [`EnvironmentSpec::validate`].
pub fn environment_spec(env: &Environment) -> Result<EnvironmentSpec, ApiError> {
    let current_grid = match &env.current_grid {
        None => None,
        Some(grid) => {
            for (field, side) in [("rows", grid.rows), ("cols", grid.cols)] {
                if side > MAX_GRID_SIDE {
                    return Err(ApiError::new(
                        422,
                        "out_of_range",
                        format!("{field} = {side} is more than {MAX_GRID_SIDE} grid points"),
                        Some(&format!("current_grid.{field}")),
                    ));
                }
            }
            Some(crate::physics::current::CurrentGrid {
                origin_north_m: grid.origin_north_m,
                origin_east_m: grid.origin_east_m,
                spacing_m: grid.spacing_m,
                rows: grid.rows as usize,
                cols: grid.cols as usize,
                north_mps: grid.north_mps.clone(),
                east_mps: grid.east_mps.clone(),
            })
        }
    };
    Ok(EnvironmentSpec {
        wind_speed_mps: env.wind_speed_mps,
        wind_from_deg: env.wind_from_deg,
        gust: env
            .gust
            .as_ref()
            .map(|g| crate::physics::gust::GustSettings {
                seed: g.seed,
                drag_coefficient: g.drag_coefficient,
                components: g.components as usize,
                max_frequency_hz: g.max_frequency_hz,
            }),
        current_speed_mps: env.current_speed_mps,
        current_toward_deg: env.current_toward_deg,
        current_grid,
    })
}

/// The wire form of the environment in force.
pub fn environment_wire(spec: &EnvironmentSpec) -> Environment {
    Environment {
        wind_speed_mps: spec.wind_speed_mps,
        wind_from_deg: spec.wind_from_deg,
        gust: spec.gust.as_ref().map(|g| Gust {
            seed: g.seed,
            drag_coefficient: g.drag_coefficient,
            components: u32::try_from(g.components).unwrap_or(u32::MAX),
            max_frequency_hz: g.max_frequency_hz,
        }),
        current_speed_mps: spec.current_speed_mps,
        current_toward_deg: spec.current_toward_deg,
        current_grid: spec.current_grid.as_ref().map(|g| CurrentGrid {
            origin_north_m: g.origin_north_m,
            origin_east_m: g.origin_east_m,
            spacing_m: g.spacing_m,
            rows: u32::try_from(g.rows).unwrap_or(u32::MAX),
            cols: u32::try_from(g.cols).unwrap_or(u32::MAX),
            north_mps: g.north_mps.clone(),
            east_mps: g.east_mps.clone(),
        }),
    }
}

/// A model as `GET /api/v1/models` lists it, with its approach speed (the steady speed
/// at its approach revolutions).
pub fn model_info(model: &ShipModel) -> ModelInfo {
    let spec = &model.spec;
    ModelInfo {
        id: spec.id.clone(),
        name: spec.name.clone(),
        family: model.family().to_owned(),
        length_m: spec.particulars.length_m,
        length_overall_m: spec
            .particulars
            .length_overall_m
            .unwrap_or(spec.particulars.length_m),
        beam_m: spec.particulars.beam_m,
        draught_m: spec.particulars.draught_m,
        block_coefficient: crate::sim::contacts::block_coefficient(model),
        approach_speed_mps: steady_surge_speed(model, spec.approach.rps),
        approach_rps: spec.approach.rps,
        max_rudder_deg: spec.limits.max_rudder_deg,
        rudder_rate_degps: spec.limits.rudder_rate_degps,
        rps_max_ahead: spec.limits.rps_max_ahead,
        rps_max_astern: spec.limits.rps_max_astern,
        telegraph: match model.engine() {
            None => Vec::new(),
            Some(engine) => Telegraph::ALL
                .into_iter()
                .map(|position| TelegraphStep {
                    position,
                    rps: engine.telegraph.rps(physics_position(position)),
                })
                .collect(),
        },
    }
}

/// The physics' telegraph position of a wire one (the same ten names).
fn physics_position(t: Telegraph) -> TelegraphPosition {
    TelegraphPosition::from_name(t.as_str())
        .expect("client-proto and the physics name the same ten positions")
}

/// The revolutions a telegraph order stands for on `model`'s engine; a model without
/// an engine telegraph (the model scales) refuses it, naming the field.
pub fn telegraph_rps(model: &ShipModel, t: Telegraph) -> Result<f64, ApiError> {
    let engine = model.engine().ok_or_else(|| {
        ApiError::new(
            422,
            "invalid_field",
            format!(
                "model {} has no engine telegraph (its ship file has no [engine.telegraph]): \
                 order `rps` instead",
                model.id()
            ),
            Some("telegraph"),
        )
    })?;
    Ok(engine.telegraph.rps(physics_position(t)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn environments_convert_both_ways_and_keep_their_json() {
        let wire: Environment = serde_json::from_str(
            r#"{"wind_speed_mps": 12, "wind_from_deg": 45, "gust": {"seed": 7},
                "current_speed_mps": 0.5, "current_toward_deg": 90,
                "current_grid": {"origin_north_m": 0, "origin_east_m": 0, "spacing_m": 100,
                  "rows": 2, "cols": 2, "north_mps": [0, 0, 0, 1], "east_mps": [1, 1, 1, 1]}}"#,
        )
        .unwrap();
        let spec = environment_spec(&wire).unwrap();
        assert_eq!(spec.gust.as_ref().unwrap().seed, 7);
        assert_eq!(spec.gust.as_ref().unwrap().components, 2000);
        assert_eq!(environment_wire(&spec), wire);
        // The physics type and the wire type write the same JSON (old recordings read).
        assert_eq!(
            serde_json::to_value(&spec).unwrap(),
            serde_json::to_value(&wire).unwrap()
        );
        assert_eq!(
            environment_wire(&EnvironmentSpec::default()),
            Environment::default()
        );
    }

    #[test]
    fn an_oversized_grid_is_refused_by_name() {
        let wire = Environment {
            current_grid: Some(CurrentGrid {
                origin_north_m: 0.0,
                origin_east_m: 0.0,
                spacing_m: 1.0,
                rows: 2,
                cols: 1001,
                north_mps: vec![],
                east_mps: vec![],
            }),
            ..Environment::default()
        };
        let e = environment_spec(&wire).unwrap_err();
        assert_eq!(e.body.error.field.as_deref(), Some("current_grid.cols"));
    }
}
