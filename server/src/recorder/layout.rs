//! Which MCAP channel each message goes on, and each channel's sequence numbers.
//!
//! MCAP channel ids are 16-bit and every channel costs a message-index record in every chunk,
//! so only the first `per_ship_channel_limit` ships get channels of their own
//! (`/ships/{id}/state|helm|location`). Ships beyond the limit share the fleet channels
//! (`/fleet/state`, `/fleet/geojson`, `/fleet/helm`). A ship keeps its route for the whole
//! recording, even when it is removed and created again, so the channel count is bounded.

use std::collections::{BTreeMap, HashMap};
use std::io::{Seek, Write};

use mcap::{McapResult, Writer};

use super::schemas;

/// The fleet-wide topics besides the fleet and session-helm channels.
pub mod topics {
    /// `foxglove.FrameTransforms`: world → `ship/{id}` for every ship, once per tick.
    pub const TF: &str = "/tf";
    /// `foxglove.SceneUpdate`: the hull outlines.
    pub const SCENE: &str = "/scene";
    /// `foxglove.Log`: session and ship events, one line each.
    pub const LOG: &str = "/session/log";
    /// `wheelhouse.SessionEvent`: instructor and session actions.
    pub const ACTIONS: &str = "/session/actions";
    /// `wheelhouse.EnvironmentRecord`: the environment at tick 0 and at every change.
    pub const ENVIRONMENT: &str = "/session/environment";
    /// `wheelhouse.ShipEvent`: rejected orders, freezes, removals, groundings, collisions.
    pub const EVENTS: &str = "/session/events";
    /// `foxglove.GeoJSON`: the chart, at the start and at every change (issue 21).
    pub const CHART: &str = "/chart";
    /// `wheelhouse.CpaTable`: CPA/TCPA of every pair in range, each second (issue 21).
    pub const CPA: &str = "/session/cpa";
}

/// The schema id of every message kind, added once when the file is created.
#[derive(Debug, Clone, Copy)]
pub struct SchemaIds {
    pub ship_state: u16,
    pub helm_record: u16,
    pub ship_event: u16,
    pub fleet_state: u16,
    pub location_fix: u16,
    pub geojson: u16,
    pub frame_transforms: u16,
    pub scene_update: u16,
    pub log: u16,
    pub session_event: u16,
    pub environment: u16,
    pub cpa_table: u16,
    /// Whether `fleet_state` is protobuf (its channel's messages are too).
    pub fleet_protobuf: bool,
}

impl SchemaIds {
    /// With `fleet_protobuf`, `wheelhouse.FleetState` is the protobuf descriptor set of
    /// `client_proto::fleet_proto`, else its JSON schema.
    pub fn add<W: Write + Seek>(writer: &mut Writer<W>, fleet_protobuf: bool) -> McapResult<Self> {
        use schemas::*;
        let fleet_state = if fleet_protobuf {
            let set = client_proto::fleet_proto::file_descriptor_set();
            writer.add_schema(FLEET_STATE, PROTOBUF, &set)?
        } else {
            writer.add_schema(FLEET_STATE, ENCODING, fleet_state_json().as_bytes())?
        };
        Ok(SchemaIds {
            fleet_protobuf,
            ship_state: writer.add_schema(SHIP_STATE, ENCODING, ship_state_json().as_bytes())?,
            helm_record: writer.add_schema(HELM_RECORD, ENCODING, helm_record_json().as_bytes())?,
            ship_event: writer.add_schema(SHIP_EVENT, ENCODING, ship_event_json().as_bytes())?,
            fleet_state,
            location_fix: writer.add_schema(
                LOCATION_FIX,
                ENCODING,
                LOCATION_FIX_JSON.as_bytes(),
            )?,
            geojson: writer.add_schema(GEOJSON, ENCODING, GEOJSON_JSON.as_bytes())?,
            frame_transforms: writer.add_schema(
                FRAME_TRANSFORMS,
                ENCODING,
                FRAME_TRANSFORMS_JSON.as_bytes(),
            )?,
            scene_update: writer.add_schema(
                SCENE_UPDATE,
                ENCODING,
                SCENE_UPDATE_JSON.as_bytes(),
            )?,
            log: writer.add_schema(LOG, ENCODING, LOG_JSON.as_bytes())?,
            session_event: writer.add_schema(
                SESSION_EVENT,
                ENCODING,
                session_event_json().as_bytes(),
            )?,
            environment: writer.add_schema(
                ENVIRONMENT_RECORD,
                ENCODING,
                environment_record_json().as_bytes(),
            )?,
            cpa_table: writer.add_schema(CPA_TABLE, ENCODING, cpa_table_json().as_bytes())?,
        })
    }
}

/// A ship's own channels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ShipChannels {
    pub state: u16,
    pub helm: u16,
    pub location: u16,
}

/// The shared channels of the ships beyond the limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FleetChannels {
    pub state: u16,
    pub geojson: u16,
    pub helm: u16,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Route {
    Own(ShipChannels),
    Fleet(FleetChannels),
}

pub struct Layout {
    schemas: SchemaIds,
    per_ship_limit: usize,
    routes: HashMap<String, Route>,
    /// The routes of the last frame's states, by index: a fleet keeps its order from tick
    /// to tick, so one comparison of the id finds nearly every ship's route without
    /// hashing it (the hash was a tenth of the recorder's thread at 20 000 ships).
    by_index: Vec<(String, Route)>,
    ships_with_own_channels: usize,
    fleet: Option<FleetChannels>,
    session_events: Option<u16>,
    session_helm: Option<u16>,
    /// The other fleet-wide channels (`/tf`, `/scene`, `/session/...`), by topic.
    shared: HashMap<&'static str, u16>,
    /// Next sequence number of each channel, indexed by channel id.
    sequences: Vec<u32>,
}

impl Layout {
    pub fn new(schemas: SchemaIds, per_ship_limit: usize) -> Self {
        Layout {
            schemas,
            per_ship_limit,
            routes: HashMap::new(),
            by_index: Vec::new(),
            ships_with_own_channels: 0,
            fleet: None,
            session_events: None,
            session_helm: None,
            shared: HashMap::new(),
            sequences: Vec::new(),
        }
    }

    /// The route of ship `id`, giving it channels the first time it is seen.
    pub fn route<W: Write + Seek>(
        &mut self,
        writer: &mut Writer<W>,
        id: &str,
    ) -> McapResult<Route> {
        if let Some(route) = self.routes.get(id) {
            return Ok(*route);
        }
        let route = if self.ships_with_own_channels < self.per_ship_limit {
            self.ships_with_own_channels += 1;
            Route::Own(self.add_ship_channels(writer, id)?)
        } else {
            Route::Fleet(self.fleet(writer)?)
        };
        self.routes.insert(id.to_owned(), route);
        Ok(route)
    }

    /// [`Self::route`] of ship `id`, the `index`th state of its frame. `same_names`: the
    /// frame holds the same ships in the same order as the last one routed in full
    /// ([`TickFrame::same_names`](crate::sim::frame::TickFrame::same_names)), so the route
    /// kept for the index is the ship's without its id being compared.
    pub fn route_at<W: Write + Seek>(
        &mut self,
        writer: &mut Writer<W>,
        index: usize,
        id: &str,
        same_names: bool,
    ) -> McapResult<Route> {
        if let Some((cached, route)) = self.by_index.get(index) {
            if same_names || cached == id {
                debug_assert_eq!(cached, id, "same names, same ship at each index");
                return Ok(*route);
            }
        }
        let route = self.route(writer, id)?;
        match self.by_index.get_mut(index) {
            Some(slot) => {
                slot.0.clear();
                slot.0.push_str(id);
                slot.1 = route;
            }
            None => self.by_index.push((id.to_owned(), route)),
        }
        Ok(route)
    }

    /// The route of ship `id` if it has been seen, without giving it channels: orders and
    /// events can name ships that never existed.
    pub fn known_route(&self, id: &str) -> Option<Route> {
        self.routes.get(id).copied()
    }

    /// `/session/events`: every ship event of the session.
    pub fn session_events<W: Write + Seek>(&mut self, writer: &mut Writer<W>) -> McapResult<u16> {
        if let Some(id) = self.session_events {
            return Ok(id);
        }
        let id = add(writer, self.schemas.ship_event, topics::EVENTS, None)?;
        self.session_events = Some(id);
        Ok(id)
    }

    /// `/session/helm`: orders for ships the recording has never seen (rejected ones).
    pub fn session_helm<W: Write + Seek>(&mut self, writer: &mut Writer<W>) -> McapResult<u16> {
        if let Some(id) = self.session_helm {
            return Ok(id);
        }
        let id = add(writer, self.schemas.helm_record, "/session/helm", None)?;
        self.session_helm = Some(id);
        Ok(id)
    }

    /// A fleet-wide channel, added the first time it is used.
    pub fn shared<W: Write + Seek>(
        &mut self,
        writer: &mut Writer<W>,
        topic: &'static str,
        schema: fn(&SchemaIds) -> u16,
    ) -> McapResult<u16> {
        if let Some(&id) = self.shared.get(topic) {
            return Ok(id);
        }
        let id = add(writer, schema(&self.schemas), topic, None)?;
        self.shared.insert(topic, id);
        Ok(id)
    }

    /// The sequence number of the next message on `channel`: 0, 1, 2, ... per channel.
    pub fn next_sequence(&mut self, channel: u16) -> u32 {
        let index = usize::from(channel);
        if self.sequences.len() <= index {
            self.sequences.resize(index + 1, 0);
        }
        let sequence = self.sequences[index];
        self.sequences[index] = sequence.wrapping_add(1);
        sequence
    }

    fn add_ship_channels<W: Write + Seek>(
        &mut self,
        writer: &mut Writer<W>,
        id: &str,
    ) -> McapResult<ShipChannels> {
        let s = self.schemas;
        Ok(ShipChannels {
            state: add(
                writer,
                s.ship_state,
                &format!("/ships/{id}/state"),
                Some(id),
            )?,
            helm: add(
                writer,
                s.helm_record,
                &format!("/ships/{id}/helm"),
                Some(id),
            )?,
            location: add(
                writer,
                s.location_fix,
                &format!("/ships/{id}/location"),
                Some(id),
            )?,
        })
    }

    fn fleet<W: Write + Seek>(&mut self, writer: &mut Writer<W>) -> McapResult<FleetChannels> {
        if let Some(fleet) = self.fleet {
            return Ok(fleet);
        }
        let s = self.schemas;
        let fleet = FleetChannels {
            state: add_encoded(
                writer,
                s.fleet_state,
                "/fleet/state",
                None,
                if s.fleet_protobuf {
                    schemas::PROTOBUF
                } else {
                    schemas::MESSAGE_ENCODING
                },
            )?,
            geojson: add(writer, s.geojson, "/fleet/geojson", None)?,
            helm: add(writer, s.helm_record, "/fleet/helm", None)?,
        };
        self.fleet = Some(fleet);
        Ok(fleet)
    }
}

fn add<W: Write + Seek>(
    writer: &mut Writer<W>,
    schema: u16,
    topic: &str,
    ship_id: Option<&str>,
) -> McapResult<u16> {
    add_encoded(writer, schema, topic, ship_id, schemas::MESSAGE_ENCODING)
}

fn add_encoded<W: Write + Seek>(
    writer: &mut Writer<W>,
    schema: u16,
    topic: &str,
    ship_id: Option<&str>,
    encoding: &str,
) -> McapResult<u16> {
    let metadata: BTreeMap<String, String> = ship_id
        .map(|id| ("ship_id".to_owned(), id.to_owned()))
        .into_iter()
        .collect();
    writer.add_channel(schema, topic, encoding, &metadata)
}

#[cfg(test)]
mod tests {
    use std::io::Cursor;

    use super::*;

    #[test]
    fn ships_beyond_the_limit_share_the_fleet_channels() {
        let mut writer = Writer::new(Cursor::new(Vec::new())).unwrap();
        let schemas = SchemaIds::add(&mut writer, true).unwrap();
        let mut layout = Layout::new(schemas, 2);
        let a = layout.route(&mut writer, "a").unwrap();
        let b = layout.route(&mut writer, "b").unwrap();
        let c = layout.route(&mut writer, "c").unwrap();
        let d = layout.route(&mut writer, "d").unwrap();
        assert!(matches!(a, Route::Own(_)));
        assert!(matches!(b, Route::Own(_)));
        assert_ne!(a, b);
        assert!(matches!(c, Route::Fleet(_)));
        assert_eq!(c, d);
        assert_eq!(layout.route(&mut writer, "a").unwrap(), a);
        assert_eq!(layout.known_route("e"), None);
    }

    /// The routes by index are the routes by id, whatever the frame's order does: the
    /// same order (told it is the same names, or not told), ships removed, added,
    /// shuffled.
    #[test]
    fn routes_by_index_follow_the_ids() {
        let mut writer = Writer::new(Cursor::new(Vec::new())).unwrap();
        let schemas = SchemaIds::add(&mut writer, true).unwrap();
        let mut layout = Layout::new(schemas, 2);
        let frames: [(&[&str], bool); 6] = [
            (&["a", "b", "c"], false),
            (&["a", "b", "c"], true),
            (&["a", "b", "c"], false),
            (&["b", "c"], false),
            (&["c", "d", "a", "b"], false),
            (&["a"], false),
        ];
        for (ids, same_names) in frames {
            for (i, id) in ids.iter().enumerate() {
                let by_index = layout.route_at(&mut writer, i, id, same_names).unwrap();
                assert_eq!(Some(by_index), layout.known_route(id), "{id} at {i}");
            }
        }
        assert!(matches!(layout.known_route("a"), Some(Route::Own(_))));
        assert!(matches!(layout.known_route("c"), Some(Route::Fleet(_))));
    }

    #[test]
    fn sequences_count_per_channel() {
        let mut writer = Writer::new(Cursor::new(Vec::new())).unwrap();
        let schemas = SchemaIds::add(&mut writer, true).unwrap();
        let mut layout = Layout::new(schemas, 10);
        assert_eq!(layout.next_sequence(3), 0);
        assert_eq!(layout.next_sequence(3), 1);
        assert_eq!(layout.next_sequence(1), 0);
        assert_eq!(layout.next_sequence(3), 2);
    }
}
