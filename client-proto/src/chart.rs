//! The chart in force and the ships' closest points of approach, as the API answers them
//! (`PUT /api/v1/chart`, `GET /api/v1/ships/{id}/cpa`).

use serde::{Deserialize, Serialize};

/// What a chart holds, counted: the answer to an upload and the `detail` of the
/// session's `chart` event.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct ChartSummary {
    /// The chart's `name` property, if it has one.
    pub name: Option<String>,
    /// Every feature.
    pub features: usize,
    pub land: usize,
    pub depth_areas: usize,
    pub soundings: usize,
    pub banks: usize,
    /// Tidal height above chart datum added to every charted depth.
    pub tide_m: f64,
    /// Length of the GeoJSON text.
    pub bytes: usize,
}

/// The reply to `PUT /api/v1/chart`: the tick from which the chart is in force.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct ChartReply {
    pub tick: u64,
    #[serde(flatten)]
    pub summary: ChartSummary,
}

/// The reply to `GET /api/v1/ships/{id}/cpa`: the ship's CPA/TCPA table, computed once
/// a sim second.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct CpaReply {
    pub id: String,
    /// The tick and sim time the table was computed at.
    pub tick: u64,
    pub sim_time_s: f64,
    /// Ships farther than this are not in the table.
    pub range_m: f64,
    /// At most this many targets per ship, the nearest by range (an ARPA's tracking
    /// capacity; `[session.contacts] cpa_max_targets`). 0 in recordings made before
    /// the cap existed.
    #[serde(default)]
    pub max_targets: u32,
    /// The other ships within range (the nearest `max_targets`), closest CPA first.
    pub targets: Vec<CpaTarget>,
}

/// One other ship in a CPA table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct CpaTarget {
    pub other: String,
    /// Present range between the reference points.
    pub range_m: f64,
    /// Distance at the closest point of approach.
    pub cpa_m: f64,
    /// Time to the closest point of approach (negative: it is past).
    pub tcpa_s: f64,
}

/// One second's CPA/TCPA of every ship to its nearest `max_targets` others within range
/// (a pair can appear twice, once from each ship), ordered by ship id, then by CPA: what
/// the recorder writes on `/session/cpa` and the stations' stream sends as its `cpa`
/// event. The server builds it from its compact table, field for field in this order.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct CpaTable {
    pub tick: u64,
    pub sim_time_s: f64,
    /// Pairs farther apart than this are not listed.
    pub range_m: f64,
    /// At most this many entries per ship, the nearest by range. 0 in recordings made
    /// before the cap existed.
    #[serde(default)]
    pub max_targets: u32,
    pub entries: Vec<CpaEntry>,
}

/// One pair of a [`CpaTable`] as seen from one ship.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct CpaEntry {
    /// Own ship.
    pub id: String,
    /// The other ship.
    pub other: String,
    /// Distance now, metres.
    pub range_m: f64,
    /// Distance at the closest point of approach, metres.
    pub cpa_m: f64,
    /// Time to the closest point of approach, seconds (negative: it is past).
    pub tcpa_s: f64,
}

impl CpaTable {
    /// Ship `id`'s entries (the table is ordered by id).
    pub fn of<'a>(&'a self, id: &'a str) -> impl Iterator<Item = &'a CpaEntry> + 'a {
        let from = self.entries.partition_point(|e| e.id.as_str() < id);
        self.entries[from..].iter().take_while(move |e| e.id == id)
    }

    /// Ship `id`'s part of the table, as `GET /api/v1/ships/{id}/cpa` and the Zenoh key
    /// `{prefix}/ships/{id}/cpa` give it.
    pub fn reply(&self, id: &str) -> CpaReply {
        CpaReply {
            id: id.to_owned(),
            tick: self.tick,
            sim_time_s: self.sim_time_s,
            range_m: self.range_m,
            max_targets: self.max_targets,
            targets: self
                .of(id)
                .map(|e| CpaTarget {
                    other: e.other.clone(),
                    range_m: e.range_m,
                    cpa_m: e.cpa_m,
                    tcpa_s: e.tcpa_s,
                })
                .collect(),
        }
    }
}

/// What the chart in force says at a ship's position.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "snake_case")]
pub enum Sounding {
    /// Inside a depth area: `depth_m` is its depth.
    Charted,
    /// On land.
    Land,
    /// Water of unknown depth (outside the chart's depth areas).
    Uncharted,
    /// The session has no chart: open sea.
    NoChart,
}

/// The reply to `GET /api/v1/ships/{id}/depth`: the water under a ship as the groundings
/// and the NMEA echo sounder see it, from its last published state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct DepthReply {
    pub id: String,
    /// The tick of the state it was computed from.
    pub tick: u64,
    pub sounding: Sounding,
    /// Charted depth at the ship's position, tide included (`charted` only).
    pub depth_m: Option<f64>,
    pub draught_m: f64,
    /// Barrass's open-water squat at the ship's speed through the water.
    pub squat_m: f64,
    /// Under-keel clearance, depth − draught − squat (`charted` only); below zero the
    /// ship grounds.
    pub ukc_m: Option<f64>,
    /// Depth over draught, h/T (`charted` only).
    pub depth_to_draught: Option<f64>,
}
