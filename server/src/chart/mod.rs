//! Charts: land, depth areas, soundings and banks as GeoJSON data (issue 21).
//!
//! - `model`: the GeoJSON text read into features (`kind`, `depth_m`, rings), every
//!   refusal naming the feature's index and the field ([`ChartError`]).
//! - `local`: the features carried into the session's metric plane, with the same
//!   [`SessionPlane`] the ships' positions use.
//! - `index`: the spatial index the contacts ask at every tick: is this point on land,
//!   what is the charted depth here, does this hull outline reach land.
//! - `cells`: a coarse grid in front of the index, answering at once where no edge is
//!   near (most of the sea).
//!
//! A chart changes nothing about a ship by itself: the session's contacts
//! ([`crate::sim::contacts`]) read it. Every lookup is made with `+ − × ÷` and
//! comparisons only (ray crossing), so a chart's verdicts are the same bits on every
//! build and a recording with a grounding re-simulates exactly.

mod cells;
mod index;
mod local;
mod model;

use std::sync::Arc;

pub use cells::Sounding;
pub use index::{ChartIndex, Depth};
pub use model::{ChartDoc, ChartError, Feature, FeatureKind, Geometry};

use crate::sim::geo::SessionPlane;

/// A chart as the session holds it: the text it came from (recorded and served as
/// given), the parsed features, and the index in the session's plane.
#[derive(Debug)]
pub struct Chart {
    /// The GeoJSON text, exactly as loaded or uploaded.
    pub text: Arc<str>,
    pub doc: ChartDoc,
    pub index: ChartIndex,
}

impl Chart {
    /// Parses and validates `text` and indexes it in `plane`.
    pub fn parse(text: &str, plane: &SessionPlane) -> Result<Chart, ChartError> {
        let doc = ChartDoc::parse(text)?;
        let index = ChartIndex::build(&local::to_local(&doc, plane));
        Ok(Chart {
            text: Arc::from(text),
            doc,
            index,
        })
    }

    /// Reads a chart file (a scenario's `chart = "..."`).
    pub fn load(path: &std::path::Path, plane: &SessionPlane) -> anyhow::Result<Chart> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| anyhow::anyhow!("cannot read the chart {}: {e}", path.display()))?;
        Chart::parse(&text, plane).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))
    }

    /// A one-line summary for logs and the `chart` session event.
    pub fn summary(&self) -> client_proto::ChartSummary {
        let count = |k: FeatureKind| self.doc.features.iter().filter(|f| f.kind == k).count();
        client_proto::ChartSummary {
            name: self.doc.name.clone(),
            features: self.doc.features.len(),
            land: count(FeatureKind::Land),
            depth_areas: count(FeatureKind::DepthArea),
            soundings: count(FeatureKind::Sounding),
            banks: count(FeatureKind::Bank),
            tide_m: self.doc.tide_m,
            bytes: self.text.len(),
        }
    }
}
