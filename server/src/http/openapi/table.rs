//! Every operation the API serves, as a table: method, path, id, summary, request body
//! and the responses each status gives. A unit test holds it equal to the router's routes.

use client_proto::{
    ChartReply, CpaReply, CreateShip, DepthReply, Environment, EnvironmentReply, FleetSummary,
    Health, HelmAck, HelmCommand, ManoeuvreSpec, ManoeuvreStatus, ModelInfo, NmeaOutput,
    NmeaOutputSpec, PlaceReply, PlaceShip, ShipState, SimStatus, SimUpdate, StationsInfo,
};
use serde_json::json;

use super::operation::{error, Geo, Op, Own, Shared, Stream};
use super::schemas::Schemas;

/// Every operation the API serves.
pub(super) fn operations(s: &mut Schemas) -> Vec<Op> {
    let op = |method, path, id, summary| Op {
        method,
        path,
        id,
        summary,
        description: None,
        params: Vec::new(),
        endless: false,
        body: None,
        replies: Vec::new(),
    };
    vec![
        Op {
            replies: vec![
                (
                    200,
                    Own("The server is running.", Some(s.response::<Health>())),
                ),
                (
                    503,
                    Own("The tick loop has stopped.", Some(s.response::<Health>())),
                ),
            ],
            ..op(
                "GET",
                "/health",
                "health",
                "Liveness, version, uptime and tick-loop counters.",
            )
        },
        Op {
            replies: vec![(
                200,
                Own(
                    "Every model.",
                    Some(json!({"type": "array", "items": s.response::<ModelInfo>()})),
                ),
            )],
            ..op(
                "GET",
                "/api/v1/models",
                "listModels",
                "The ship models ships can be created from.",
            )
        },
        Op {
            replies: vec![(
                200,
                Own(
                    "The states of the latest tick.",
                    Some(json!({"type": "array", "items": s.response::<ShipState>()})),
                ),
            )],
            ..op(
                "GET",
                "/api/v1/ships",
                "listShips",
                "The latest state of every ship, ordered by id.",
            )
        },
        Op {
            body: Some(s.request::<CreateShip>()),
            replies: vec![
                (
                    201,
                    Own(
                        "Created: the ship's first state.",
                        Some(s.response::<ShipState>()),
                    ),
                ),
                (
                    404,
                    Own("`unknown_model`: no such model (field `model`).", error(s)),
                ),
                (
                    409,
                    Own(
                        "`duplicate_id`: a ship with this id exists (field `id`); `fleet_full`: \
                         the session holds its maximum of ships.",
                        error(s),
                    ),
                ),
                (
                    422,
                    Own(
                        "`invalid_field` (wrong type, unknown or missing field), `invalid_id` \
                         (field `id`), `out_of_range` (`speed_mps` beyond 1.5 × the model's \
                         full-ahead speed, `rps` beyond its engine's range), `invalid_body`.",
                        error(s),
                    ),
                ),
            ],
            ..op(
                "POST",
                "/api/v1/ships",
                "createShip",
                "Create a ship. It appears, unstepped, in the next tick; the reply comes once \
                 it has.",
            )
        },
        Op {
            replies: vec![
                (
                    200,
                    Own(
                        "The state of the latest tick.",
                        Some(s.response::<ShipState>()),
                    ),
                ),
                (404, Shared("UnknownShip")),
            ],
            ..op(
                "GET",
                "/api/v1/ships/{id}",
                "getShip",
                "The latest state of one ship.",
            )
        },
        Op {
            body: Some(s.request::<PlaceShip>()),
            replies: vec![
                (
                    200,
                    Own(
                        "Accepted; the tick it applies at and the state there.",
                        Some(s.response::<PlaceReply>()),
                    ),
                ),
                (404, Shared("UnknownShip")),
                (409, Shared("OwnedElsewhere")),
                (
                    422,
                    Own(
                        "`out_of_range` (`speed_mps` beyond 1.5 × the model's full-ahead speed, \
                         `rps` beyond its engine's range), `invalid_field`, `empty_order` \
                         (nothing given).",
                        error(s),
                    ),
                ),
            ],
            ..op(
                "PUT",
                "/api/v1/ships/{id}",
                "placeShip",
                "Place, turn or re-speed a ship (instructor), from the next tick; recorded as \
                 a `place_ship` session event.",
            )
        },
        Op {
            replies: vec![
                (204, Own("Removed.", None)),
                (404, Shared("UnknownShip")),
                (409, Shared("OwnedElsewhere")),
            ],
            ..op(
                "DELETE",
                "/api/v1/ships/{id}",
                "deleteShip",
                "Remove a ship at the next tick; the reply comes once it is gone.",
            )
        },
        Op {
            description: Some(
                "With `heading_deg` (and no `rudder_deg`) the heading-hold autopilot is \
                 engaged on that heading. In a session spread over several processes, an \
                 order for a ship another process owns is forwarded to it over Zenoh and its \
                 answer (this status and body, or 503 `owner_unreachable`) is returned.",
            ),
            body: Some(s.request::<HelmCommand>()),
            replies: vec![
                (202, Own("Accepted.", Some(s.response::<HelmAck>()))),
                (404, Shared("UnknownShip")),
                (
                    409,
                    Own(
                        "`ship_frozen`: the ship's physics failed and it takes no more orders.",
                        error(s),
                    ),
                ),
                (
                    422,
                    Own(
                        "`out_of_range` (`rudder_deg` beyond the ship's maximum, `rps` beyond \
                         its engine's range), `empty_order` (nothing given), `invalid_field` \
                         (`rudder_deg` together with `heading_deg`, a wrong type or unknown \
                         field).",
                        error(s),
                    ),
                ),
                (429, Shared("RateLimited")),
            ],
            ..op(
                "POST",
                "/api/v1/ships/{id}/helm",
                "helmOrder",
                "Give a helm order or engage the autopilot; it applies at the start of the \
                 tick named in the reply. Omitted fields leave that order unchanged.",
            )
        },
        Op {
            body: Some(s.request::<ManoeuvreSpec>()),
            replies: vec![
                (
                    201,
                    Own(
                        "Started (from the next tick).",
                        Some(s.response::<ManoeuvreStatus>()),
                    ),
                ),
                (404, Shared("UnknownShip")),
                (409, Shared("OwnedElsewhere")),
                (
                    422,
                    Own(
                        "`out_of_range` (`rudder_deg` beyond the ship's maximum, `rps` beyond \
                         its full ahead, `rps_astern` beyond its full astern; field named), \
                         `invalid_field`.",
                        error(s),
                    ),
                ),
                (429, Shared("RateLimited")),
            ],
            ..op(
                "POST",
                "/api/v1/ships/{id}/manoeuvres",
                "startManoeuvre",
                "Run a scripted IMO manoeuvre on the live ship, in sim time (the ship's bridge \
                 or the instructor). A helm order for the ship cancels it.",
            )
        },
        Op {
            replies: vec![
                (
                    200,
                    Own("Its status.", Some(s.response::<ManoeuvreStatus>())),
                ),
                (404, Own("`unknown_manoeuvre`, `unknown_ship`.", error(s))),
            ],
            ..op(
                "GET",
                "/api/v1/ships/{id}/manoeuvres/{mid}",
                "getManoeuvre",
                "A manoeuvre's progress and, when done, its metrics.",
            )
        },
        Op {
            replies: vec![
                (
                    200,
                    Own(
                        "Its status, `cancelled` unless it had already ended.",
                        Some(s.response::<ManoeuvreStatus>()),
                    ),
                ),
                (404, Own("`unknown_manoeuvre`, `unknown_ship`.", error(s))),
            ],
            ..op(
                "DELETE",
                "/api/v1/ships/{id}/manoeuvres/{mid}",
                "cancelManoeuvre",
                "Cancel a manoeuvre (the ship keeps its present orders).",
            )
        },
        Op {
            replies: vec![(200, Own("The clock.", Some(s.response::<SimStatus>())))],
            ..op("GET", "/api/v1/sim", "getSim", "The session clock.")
        },
        Op {
            body: Some(s.request::<SimUpdate>()),
            replies: vec![
                (
                    200,
                    Own(
                        "The whole new clock, with the effective (rounded) time scale.",
                        Some(s.response::<SimStatus>()),
                    ),
                ),
                (
                    422,
                    Own(
                        "`out_of_range` (`tick_hz` that is not a whole number of integrator \
                         steps per tick, or too slow for the time scale), `invalid_field`.",
                        error(s),
                    ),
                ),
            ],
            ..op(
                "PUT",
                "/api/v1/sim",
                "setSim",
                "Pause, resume, time scale, tick rate (instructor; any subset), from the next \
                 tick; recorded as `pause`/`resume`/`time_scale` session events.",
            )
        },
        Op {
            replies: vec![(
                200,
                Own(
                    "The environment in force and the tick from which it applies.",
                    Some(s.response::<EnvironmentReply>()),
                ),
            )],
            ..op(
                "GET",
                "/api/v1/environment",
                "getEnvironment",
                "The wind, gusts and current in force.",
            )
        },
        Op {
            body: Some(s.request::<Environment>()),
            replies: vec![
                (
                    200,
                    Own(
                        "The environment in force and the tick from which it applies.",
                        Some(s.response::<EnvironmentReply>()),
                    ),
                ),
                (
                    422,
                    Own(
                        "`out_of_range` (a current grid whose `north_mps`/`east_mps` do not \
                         hold `rows × cols` values; `field` names it), `invalid_field`.",
                        error(s),
                    ),
                ),
            ],
            ..op(
                "PUT",
                "/api/v1/environment",
                "setEnvironment",
                "Replace the environment (instructor). Omitted keys take their calm \
                 defaults; it applies from the tick in the reply and is recorded.",
            )
        },
        Op {
            description: Some(
                "Events: `state` (an array of ship states), `sim` (the clock when it \
                 changes), `event` (ship and session events), `fleet` (with `summary=1`), \
                 `lagged`. Endless: clients and fuzzers must not wait for its end. Any role \
                 may watch. See docs/stations.md.",
            ),
            params: vec![
                json!({
                    "name": "ships", "in": "query", "required": false,
                    "description": "Comma-separated ship ids (default: every ship).",
                    "schema": {"type": "string"}
                }),
                json!({
                    "name": "hz", "in": "query", "required": false,
                    "description": "State events per second, above 0 and at most the tick \
                        rate (default 5).",
                    "schema": {"type": "number", "exclusiveMinimum": 0, "default": 5}
                }),
                json!({
                    "name": "summary", "in": "query", "required": false,
                    "description": "1: also the `fleet` summary at most once a second \
                        (without `ships`, instead of the states).",
                    "schema": {"type": "string", "enum": ["0", "1", "true", "false"]}
                }),
            ],
            endless: true,
            replies: vec![
                (
                    200,
                    Stream("An endless event stream (`text/event-stream`)."),
                ),
                (
                    422,
                    Own(
                        "`out_of_range` (`field`: `hz`, `ships` or `summary`), \
                         `unknown_field` (an unknown query key).",
                        error(s),
                    ),
                ),
            ],
            ..op(
                "GET",
                "/api/v1/stream",
                "stream",
                "The session live as Server-Sent Events.",
            )
        },
        Op {
            replies: vec![(
                200,
                Own("The fleet summary.", Some(s.response::<FleetSummary>())),
            )],
            ..op(
                "GET",
                "/api/v1/fleet",
                "fleet",
                "Every ship as `[id, lat_deg, lon_deg, heading_deg, sog_kn]`, rebuilt at \
                 most once a second: the chart of a large fleet.",
            )
        },
        Op {
            replies: vec![(
                200,
                Own(
                    "The stations' assignments.",
                    Some(s.response::<StationsInfo>()),
                ),
            )],
            ..op(
                "GET",
                "/api/v1/stations",
                "stations",
                "For the start page: whether tokens are required, and each bridge token's \
                 name with the ships it steers (never a token).",
            )
        },
        Op {
            replies: vec![(
                200,
                Own(
                    "Every output.",
                    Some(json!({"type": "array", "items": s.response::<NmeaOutput>()})),
                ),
            )],
            ..op(
                "GET",
                "/api/v1/nmea",
                "listNmeaOutputs",
                "The NMEA 0183 / AIS outputs running now.",
            )
        },
        Op {
            body: Some(s.request::<NmeaOutputSpec>()),
            replies: vec![
                (
                    201,
                    Own(
                        "Started; `Location` names the output's URL.",
                        Some(s.response::<NmeaOutput>()),
                    ),
                ),
                (
                    404,
                    Own(
                        "`unknown_ship`: no such ship in this process (field `ship`).",
                        error(s),
                    ),
                ),
                (
                    409,
                    Own(
                        "`address_in_use`: the `tcp_listen` (or `udp`) address cannot be used.",
                        error(s),
                    ),
                ),
                (
                    422,
                    Own(
                        "`invalid_field` (the field named), `not_loopback`: an address beyond \
                         loopback without `allow_remote`.",
                        error(s),
                    ),
                ),
            ],
            ..op(
                "POST",
                "/api/v1/nmea",
                "createNmeaOutput",
                "Start an NMEA 0183 / AIS output for a ship (instructor). Its sockets are \
                 bound before the reply.",
            )
        },
        Op {
            replies: vec![
                (204, Own("Stopped.", None)),
                (
                    404,
                    Own("`not_found`: no such output (field `id`).", error(s)),
                ),
            ],
            ..op(
                "DELETE",
                "/api/v1/nmea/{id}",
                "deleteNmeaOutput",
                "Stop an NMEA output (instructor): its TCP listener and clients close.",
            )
        },
        Op {
            replies: vec![
                (
                    200,
                    Geo("The chart in force: its GeoJSON text as it was loaded or uploaded."),
                ),
                (
                    404,
                    Own("`no_chart`: the session sails the open sea.", error(s)),
                ),
            ],
            ..op(
                "GET",
                "/api/v1/chart",
                "getChart",
                "The chart in force (land, depth areas, soundings, banks).",
            )
        },
        Op {
            body: Some(json!({
                "type": "object",
                "description": "A GeoJSON FeatureCollection whose features carry `kind` \
                    (`land`, `depth_area`, `sounding`, `bank`) and `depth_m` (see \
                    `docs/charts.md`). Its limit is `[http] chart_limit_bytes`."
            })),
            replies: vec![
                (
                    200,
                    Own(
                        "In force from `tick`; the chart's contents counted.",
                        Some(s.response::<ChartReply>()),
                    ),
                ),
                (
                    400,
                    Own("`invalid_json`: the body is not UTF-8 text.", error(s)),
                ),
                (
                    413,
                    Own(
                        "`body_too_large`: the chart exceeds `http.chart_limit_bytes`.",
                        error(s),
                    ),
                ),
                (
                    422,
                    Own(
                        "`invalid_chart`: the field names the feature and the key \
                         (`features[3].geometry`) and the message the reason.",
                        error(s),
                    ),
                ),
            ],
            ..op(
                "PUT",
                "/api/v1/chart",
                "setChart",
                "Upload a chart (instructor); it is in force from the next tick and \
                 recorded.",
            )
        },
        Op {
            replies: vec![
                (
                    200,
                    Own("The ship's CPA/TCPA table.", Some(s.response::<CpaReply>())),
                ),
                (404, Shared("UnknownShip")),
            ],
            ..op(
                "GET",
                "/api/v1/ships/{id}/cpa",
                "getCpa",
                "The closest point of approach and its time to every other ship within \
                 range, computed once a sim second.",
            )
        },
        Op {
            replies: vec![
                (
                    200,
                    Own(
                        "The water under the ship: charted depth, draught, squat and \
                         under-keel clearance.",
                        Some(s.response::<DepthReply>()),
                    ),
                ),
                (404, Shared("UnknownShip")),
            ],
            ..op(
                "GET",
                "/api/v1/ships/{id}/depth",
                "getDepth",
                "The chart's depth at the ship's last published position, its squat \
                 (Barrass, open water) and its under-keel clearance, as groundings compute \
                 them.",
            )
        },
        Op {
            replies: vec![(
                200,
                Own(
                    "This OpenAPI 3.1 document.",
                    Some(json!({"type": "object"})),
                ),
            )],
            ..op("GET", "/api/v1/openapi.json", "openapi", "This document.")
        },
        Op {
            replies: vec![
                (
                    200,
                    Own(
                        "The JSON Schema (2020-12) of the message, self-contained.",
                        Some(json!({"type": "object"})),
                    ),
                ),
                (
                    404,
                    Own("`unknown_schema` (the message names it).", error(s)),
                ),
            ],
            ..op(
                "GET",
                "/api/v1/schemas/{name}",
                "getSchema",
                "The JSON Schema of a message of the Zenoh and HTTP transports, so a bridge \
                 in another language can generate its types.",
            )
        },
    ]
}
