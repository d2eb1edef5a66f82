//! One output's sentences for one tick frame: which sentences are due, and the AIS
//! messages of own ship and of the traffic in range. Pure: the frame, the identities and
//! hulls in, strings out; the output's schedule is its only state.
//!
//! Everything is scheduled on simulated time: a paused session sends nothing, and a
//! session at ten times real time reports ten times as often, as the ships' own
//! sensors would. A group of sentences at `hz` goes out on the first tick of each
//! 1/`hz` slot of simulated time, so at most once per tick.
//!
//! AIS: own ship and every target in range whatever its status but `frozen` (a ship
//! held aground is still there, and says so with navigational status 6); see
//! [`nav_status`]. [`Encoder::static_reports`] gives the type 5 messages a listener
//! that has just connected gets at once, outside the schedule.

use std::collections::HashMap;

use client_proto::{ShipState, ShipStatus};

use super::ais::messages::{PositionReport, StaticReport};
use super::ais::schedule::{position_interval_s, STATIC_INTERVAL_S};
use super::ais::vdm::{self, Origin, SequenceIds};
use super::fields::Utc;
use super::identity::ShipIdentity;
use super::plan::{Plan, Sentence};
use super::{depth, gnss, motion, steering, wind};

/// What AIS type 5 says about a model's hull.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hull {
    pub length_overall_m: f64,
    pub beam_m: f64,
    pub draught_m: f64,
    /// C_B = ∇ / (L B T), for the squat under the echo sounder.
    pub block_coefficient: f64,
}

/// What the encoder needs besides the frame.
pub trait Lookup {
    fn identity(&self, ship_id: &str) -> ShipIdentity;
    fn hull(&self, model: &str) -> Option<Hull>;
    /// The chart's depth (tide included) at a position, if a chart in force gives one.
    fn charted_depth_m(&self, _north_m: f64, _east_m: f64) -> Option<f64> {
        None
    }
}

/// AIS ship type "tanker, all ships of this type" (M.1371 table 53): both built-in
/// models are tankers.
const SHIP_TYPE_TANKER: u8 = 80;

/// AIS navigational status (ITU-R M.1371-5, message 1, field 3) "under way using engine".
pub const NAV_UNDER_WAY_USING_ENGINE: u8 = 0;
/// AIS navigational status "aground".
pub const NAV_AGROUND: u8 = 6;
/// AIS navigational status "not defined" (the default).
pub const NAV_NOT_DEFINED: u8 = 15;

/// The navigational status a ship's type 1 report carries: 6 (aground) while the
/// session holds it aground, 15 (not defined) while its physics is frozen, else 0 (under
/// way using engine: the simulated ships have no anchor or moorings).
pub fn nav_status(status: ShipStatus) -> u8 {
    match status {
        ShipStatus::Ok => NAV_UNDER_WAY_USING_ENGINE,
        ShipStatus::Aground => NAV_AGROUND,
        ShipStatus::Frozen => NAV_NOT_DEFINED,
    }
}

/// Whether a ship other than own ship is sent as an AIS target: a frozen ship (its
/// physics produced a non-finite state) is not; one held aground is.
fn is_target(s: &ShipState) -> bool {
    s.status != ShipStatus::Frozen
}

#[derive(Debug, Clone, Copy)]
struct Reporting {
    next_position_s: f64,
    next_static_s: f64,
}

impl Reporting {
    fn now(t: f64) -> Self {
        Reporting {
            next_position_s: t,
            next_static_s: t,
        }
    }
}

/// An output's schedule.
#[derive(Debug)]
pub struct Encoder {
    plan: Plan,
    last_slot: [Option<i64>; 3],
    own: Option<Reporting>,
    targets: HashMap<String, Reporting>,
    ids: SequenceIds,
    next_channel_b: bool,
}

/// Sentences that must travel together (one message's fragments), in order.
pub type Bundle = Vec<String>;

impl Encoder {
    pub fn new(plan: Plan) -> Self {
        Encoder {
            plan,
            last_slot: [None; 3],
            own: None,
            targets: HashMap::new(),
            ids: SequenceIds::default(),
            next_channel_b: false,
        }
    }

    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// The sentences due at simulated time `sim_time_s` (UTC `utc_ms`) for `states`.
    pub fn encode(
        &mut self,
        sim_time_s: f64,
        utc_ms: i64,
        states: &[ShipState],
        lookup: &dyn Lookup,
    ) -> Vec<Bundle> {
        let mut out = Vec::new();
        let Some(own) = states.iter().find(|s| s.id == self.plan.ship) else {
            return out;
        };
        let utc = Utc::from_unix_ms(utc_ms);
        let mut due = [false; 3];
        for (g, hz) in self.plan.rates_hz.iter().enumerate() {
            let slot = libm::floor(sim_time_s * hz + 1e-6) as i64;
            due[g] = self.last_slot[g] != Some(slot);
            if due[g] {
                self.last_slot[g] = Some(slot);
            }
        }
        for s in self.plan.sentences.clone() {
            if !due[s.group() as usize] {
                continue;
            }
            let talker = self.plan.talker(s).to_owned();
            let t = talker.as_str();
            let mut push = |x: Option<String>| out.extend(x.map(|x| vec![x]));
            match s {
                Sentence::Rmc => push(gnss::rmc(t, own, &utc)),
                Sentence::Gga => push(gnss::gga(t, own, &utc)),
                Sentence::Vtg => push(gnss::vtg(t, own)),
                Sentence::Zda => push(gnss::zda(t, &utc)),
                Sentence::Hdt => push(motion::hdt(t, own)),
                Sentence::Rot => push(motion::rot(t, own)),
                Sentence::Vbw => push(motion::vbw(t, own)),
                Sentence::Vhw => push(motion::vhw(t, own)),
                Sentence::Rsa => push(steering::rsa(t, own)),
                Sentence::Rpm => push(steering::rpm(t, own)),
                Sentence::Ror => push(steering::ror(t, own)),
                Sentence::Htd => push(steering::htd(t, own)),
                Sentence::Mwv => {
                    push(wind::mwv_relative(t, own));
                    push(wind::mwv_true(t, own));
                }
                Sentence::Dpt => push(lookup.hull(&own.model).and_then(|hull| {
                    let here = lookup.charted_depth_m(own.x_m, own.y_m);
                    depth::dpt(t, own, hull.draught_m, hull.block_coefficient, here)
                })),
            }
        }
        if self.plan.ais {
            self.ais(sim_time_s, &utc, own, states, lookup, &mut out);
        }
        out
    }

    fn ais(
        &mut self,
        t: f64,
        utc: &Utc,
        own: &ShipState,
        states: &[ShipState],
        lookup: &dyn Lookup,
        out: &mut Vec<Bundle>,
    ) {
        let mut own_reporting = self.own.unwrap_or(Reporting::now(t));
        self.report(t, utc, own, Origin::Own, &mut own_reporting, lookup, out);
        self.own = Some(own_reporting);
        let range = self.plan.ais_range_m;
        let in_range = targets_in_range(own, states, range);
        // A target that left (or was removed) is new again when it comes back: its
        // static data goes out at once.
        self.targets
            .retain(|id, _| in_range.iter().any(|s| &s.id == id));
        for target in in_range {
            let mut r = *self
                .targets
                .entry(target.id.clone())
                .or_insert(Reporting::now(t));
            self.report(t, utc, target, Origin::Received, &mut r, lookup, out);
            self.targets.insert(target.id.clone(), r);
        }
    }

    /// The type 5 (static and voyage data) messages of own ship and of every target in
    /// range now, for a listener that has just connected (its first contact with each of
    /// them), without moving the regular schedule. Empty when AIS is off or own ship is
    /// not in `states`.
    pub fn static_reports(&mut self, states: &[ShipState], lookup: &dyn Lookup) -> Vec<Bundle> {
        let mut out = Vec::new();
        if !self.plan.ais {
            return out;
        }
        let Some(own) = states.iter().find(|s| s.id == self.plan.ship) else {
            return out;
        };
        out.push(self.static_bundle(own, Origin::Own, lookup));
        for target in targets_in_range(own, states, self.plan.ais_range_m) {
            out.push(self.static_bundle(target, Origin::Received, lookup));
        }
        out
    }

    /// One ship's type 5 message, as `!AIVDM`/`!AIVDO` fragments.
    fn static_bundle(&mut self, ship: &ShipState, origin: Origin, lookup: &dyn Lookup) -> Bundle {
        let identity = lookup.identity(&ship.id);
        let hull = lookup.hull(&ship.model);
        let (loa, beam, draught) = hull.map_or((0.0, 0.0, 0.0), |h| {
            (h.length_overall_m, h.beam_m, h.draught_m)
        });
        let report = StaticReport {
            mmsi: identity.mmsi,
            imo: 0,
            call_sign: identity.call_sign,
            name: identity.name,
            ship_type: SHIP_TYPE_TANKER,
            // The position reference is the model's origin, midships on the centreline.
            to_bow_m: loa / 2.0,
            to_stern_m: loa / 2.0,
            to_port_m: beam / 2.0,
            to_starboard_m: beam / 2.0,
            draught_m: draught,
            destination: String::new(),
        };
        let channel = self.channel();
        vdm::sentences("AI", origin, channel, &report.encode(), &mut self.ids)
    }

    #[allow(clippy::too_many_arguments)]
    fn report(
        &mut self,
        t: f64,
        utc: &Utc,
        ship: &ShipState,
        origin: Origin,
        r: &mut Reporting,
        lookup: &dyn Lookup,
        out: &mut Vec<Bundle>,
    ) {
        if t + 1e-6 >= r.next_static_s {
            let bundle = self.static_bundle(ship, origin, lookup);
            out.push(bundle);
            r.next_static_s = t + STATIC_INTERVAL_S;
        }
        if t + 1e-6 >= r.next_position_s {
            let rot = ship.r_degps * 60.0;
            let report = PositionReport {
                mmsi: lookup.identity(&ship.id).mmsi,
                nav_status: nav_status(ship.status),
                rot_deg_per_min: Some(rot),
                sog_kn: ship.sog_kn,
                high_accuracy: true,
                lon_deg: ship.lon_deg,
                lat_deg: ship.lat_deg,
                cog_deg: ship.cog_deg,
                heading_deg: ship.heading_deg,
                utc_second: utc.second,
            };
            let channel = self.channel();
            out.push(vdm::sentences(
                "AI",
                origin,
                channel,
                &report.encode(),
                &mut self.ids,
            ));
            r.next_position_s = match self.plan.ais_interval_s {
                // A fixed interval keeps to its grid (reports on whole multiples), so
                // a 1 s interval lines up with the 1 Hz GNSS sentences.
                Some(i) => (libm::floor(t / i + 1e-6) + 1.0) * i,
                None => t + position_interval_s(ship.sog_kn, rot),
            };
        }
    }

    fn channel(&mut self) -> char {
        self.next_channel_b = !self.next_channel_b;
        if self.next_channel_b {
            'A'
        } else {
            'B'
        }
    }
}

/// The ships other than `own` that are AIS targets within `range_m` of it.
fn targets_in_range<'a>(
    own: &ShipState,
    states: &'a [ShipState],
    range_m: f64,
) -> Vec<&'a ShipState> {
    states
        .iter()
        .filter(|s| s.id != own.id && is_target(s))
        .filter(|s| libm::hypot(s.x_m - own.x_m, s.y_m - own.y_m) <= range_m)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nmea::framing::verify;
    use crate::nmea::identity::derived_mmsi;
    use client_proto::NmeaOutputSpec;

    struct Fixed;
    impl Lookup for Fixed {
        fn identity(&self, id: &str) -> ShipIdentity {
            ShipIdentity {
                mmsi: derived_mmsi(431, id),
                name: id.to_ascii_uppercase(),
                call_sign: String::new(),
            }
        }
        fn hull(&self, _: &str) -> Option<Hull> {
            Some(Hull {
                length_overall_m: 320.0,
                beam_m: 58.0,
                draught_m: 20.8,
                block_coefficient: 0.81,
            })
        }
    }

    fn ship(id: &str, x_m: f64, sog_kn: f64) -> ShipState {
        ShipState {
            x_m,
            sog_kn,
            lat_deg: 35.2,
            lon_deg: 139.76,
            ..ShipState::at_rest(id, "kvlcc2")
        }
    }

    fn encoder(spec: NmeaOutputSpec) -> Encoder {
        Encoder::new(Plan::resolve(&spec).unwrap())
    }

    fn spec() -> NmeaOutputSpec {
        NmeaOutputSpec {
            ship: "own".into(),
            udp: Some("127.0.0.1:10110".into()),
            ..Default::default()
        }
    }

    /// The payload bits of one message (its fragments' payloads joined), as '0'/'1'.
    fn bits(bundle: &Bundle) -> String {
        bundle
            .iter()
            .flat_map(|s| s.split(',').nth(5).unwrap().chars())
            .map(|c| {
                let mut v = c as u8 - 48;
                if v > 40 {
                    v -= 8;
                }
                format!("{v:06b}")
            })
            .collect()
    }

    /// The unsigned field of `len` bits at bit `at`.
    fn field(bits: &str, at: usize, len: usize) -> u64 {
        u64::from_str_radix(&bits[at..at + len], 2).unwrap()
    }

    /// The messages of type `msg_type` in `bundles` whose MMSI is `id`'s, as bits.
    fn messages(bundles: &[Bundle], msg_type: u64, id: &str) -> Vec<String> {
        let mmsi = u64::from(derived_mmsi(431, id));
        bundles
            .iter()
            .filter(|b| b[0].starts_with("!AIVD"))
            .map(bits)
            .filter(|b| field(b, 0, 6) == msg_type && field(b, 8, 30) == mmsi)
            .collect()
    }

    fn count(bundles: &[Bundle], what: &str) -> usize {
        bundles
            .iter()
            .flatten()
            .filter(|s| s.contains(what))
            .count()
    }

    #[test]
    fn default_rates_over_ten_seconds_at_ten_hertz() {
        let mut e = encoder(spec());
        let states = vec![ship("own", 0.0, 12.0), ship("near", 1000.0, 12.0)];
        let mut all = Vec::new();
        for tick in 0..100 {
            let t = tick as f64 * 0.1;
            all.extend(e.encode(t, 1_000_000 + tick * 100, &states, &Fixed));
        }
        for s in all.iter().flatten() {
            verify(s).unwrap();
            assert!(s.len() <= 82, "{s}");
        }
        assert_eq!(count(&all, "GPRMC"), 10);
        assert_eq!(count(&all, "GPZDA"), 10);
        assert_eq!(count(&all, "HEHDT"), 100);
        assert_eq!(count(&all, "AGRSA"), 100);
        assert_eq!(count(&all, "WIMWV"), 20);
        // 12 kn, steady: a position report every 10 s, static data at first contact.
        assert_eq!(count(&all, "!AIVDM,1,1"), 1);
        assert_eq!(count(&all, "!AIVDM,2,1"), 1);
        assert_eq!(count(&all, "!AIVDO,1,1"), 1);
        assert_eq!(count(&all, "!AIVDO,2,"), 2);
    }

    #[test]
    fn ais_intervals_follow_speed_and_turning_and_range() {
        let mut e = encoder(spec());
        let fast = ship("fast", 1000.0, 18.0);
        let turning = ShipState {
            r_degps: 0.5,
            ..ship("turning", 2000.0, 10.0)
        };
        let far = ship("far", 40_000.0, 10.0);
        let states = vec![ship("own", 0.0, 0.0), fast, turning, far];
        let mut all = Vec::new();
        for tick in 0..600 {
            all.extend(e.encode(tick as f64 * 0.1, 0, &states, &Fixed));
        }
        let positions = |id: &str| {
            let mmsi = derived_mmsi(431, id);
            all.iter()
                .filter(|b| b.len() == 1 && b[0].starts_with("!AIVDM"))
                .filter(|b| field(&bits(b), 8, 30) == u64::from(mmsi))
                .count()
        };
        assert_eq!(positions("fast"), 10); // 60 s / 6 s
        assert_eq!(positions("turning"), 18); // 60 s / 3⅓ s
        assert_eq!(positions("far"), 0);
    }

    #[test]
    fn a_target_that_leaves_and_returns_sends_its_static_data_again() {
        let mut e = encoder(spec());
        let own = ship("own", 0.0, 0.0);
        let statics = |b: &[Bundle]| count(b, "!AIVDM,2,1");
        assert_eq!(
            statics(&e.encode(0.0, 0, &[own.clone(), ship("t", 100.0, 5.0)], &Fixed)),
            1
        );
        assert_eq!(
            statics(&e.encode(0.1, 0, &[own.clone(), ship("t", 100.0, 5.0)], &Fixed)),
            0
        );
        e.encode(0.2, 0, &[own.clone(), ship("t", 50_000.0, 5.0)], &Fixed);
        assert_eq!(
            statics(&e.encode(0.3, 0, &[own, ship("t", 100.0, 5.0)], &Fixed)),
            1
        );
    }

    #[test]
    fn no_own_ship_no_sentences_and_options_are_honoured() {
        let mut e = encoder(NmeaOutputSpec {
            sentences: Some(vec!["hdt".into(), "ROR".into(), "HTD".into()]),
            ais: Some(false),
            ..spec()
        });
        assert!(e
            .encode(0.0, 0, &[ship("other", 0.0, 1.0)], &Fixed)
            .is_empty());
        let out = e.encode(0.1, 0, &[ship("own", 0.0, 1.0)], &Fixed);
        assert_eq!(count(&out, "HEHDT"), 1);
        assert_eq!(count(&out, "AGROR"), 1);
        assert_eq!(count(&out, "AGHTD"), 1);
        assert_eq!(out.len(), 3);
    }

    #[test]
    fn a_ship_held_aground_is_still_a_target_and_reports_status_6() {
        let mut e = encoder(spec());
        let aground = |s: ShipState| ShipState {
            status: ShipStatus::Aground,
            ..s
        };
        let frozen = ShipState {
            status: ShipStatus::Frozen,
            ..ship("frozen", 300.0, 0.0)
        };
        let states = vec![
            aground(ship("own", 0.0, 0.0)),
            aground(ship("stuck", 100.0, 0.0)),
            ship("moving", 200.0, 5.0),
            frozen,
        ];
        let out = e.encode(0.0, 0, &states, &Fixed);
        // Type 1, field 3 (bits 38..42): the navigational status.
        let status = |id: &str| {
            let reports = messages(&out, 1, id);
            assert_eq!(reports.len(), 1, "{id}: {out:?}");
            field(&reports[0], 38, 4)
        };
        assert_eq!(status("own"), 6);
        assert_eq!(status("stuck"), 6);
        assert_eq!(status("moving"), 0);
        assert_eq!(messages(&out, 5, "stuck").len(), 1);
        // A frozen ship's state is not a ship's: it is no target.
        assert!(messages(&out, 1, "frozen").is_empty());
        assert!(messages(&out, 5, "frozen").is_empty());
        // Own ship is VDO, the targets VDM.
        assert!(out
            .iter()
            .any(|b| b[0].starts_with("!AIVDO")
                && bits(b)[8..38] == messages(&out, 1, "own")[0][8..38]));
        // Still reported while it stays aground: the next position report at 10 s.
        let later: Vec<Bundle> = (1..=100)
            .flat_map(|k| e.encode(k as f64 * 0.1, 0, &states, &Fixed))
            .collect();
        assert_eq!(messages(&later, 1, "stuck").len(), 1);
        assert_eq!(nav_status(ShipStatus::Ok), 0);
        assert_eq!(nav_status(ShipStatus::Frozen), 15);
    }

    #[test]
    fn type5_dimensions_are_the_length_overall() {
        struct Loa;
        impl Lookup for Loa {
            fn identity(&self, id: &str) -> ShipIdentity {
                Fixed.identity(id)
            }
            fn hull(&self, _: &str) -> Option<Hull> {
                Some(Hull {
                    length_overall_m: 333.0,
                    beam_m: 58.0,
                    draught_m: 20.8,
                    block_coefficient: 0.81,
                })
            }
        }
        let mut e = encoder(spec());
        let out = e.encode(
            0.0,
            0,
            &[ship("own", 0.0, 0.0), ship("t", 500.0, 5.0)],
            &Loa,
        );
        for id in ["own", "t"] {
            let m = messages(&out, 5, id);
            assert_eq!(m.len(), 1);
            let b = &m[0];
            assert_eq!(b.len(), 426); // 424 bits and 2 fill bits
                                      // Dimension to bow, stern (9 bits each), port, starboard (6 each) from bit 240.
            let dims = [
                field(b, 240, 9),
                field(b, 249, 9),
                field(b, 258, 6),
                field(b, 264, 6),
            ];
            assert_eq!(dims, [167, 167, 29, 29], "{id}"); // 333 m: 166.5 each, rounded up
            assert_eq!(field(b, 294, 8), 208); // draught 20.8 m in 0.1 m
        }
    }

    #[test]
    fn static_reports_give_a_new_listener_every_ships_type5_at_once() {
        let mut e = encoder(spec());
        let states = vec![
            ship("own", 0.0, 12.0),
            ship("near", 1000.0, 12.0),
            ship("far", 60_000.0, 12.0),
        ];
        let statics = |b: &[Bundle]| count(b, "!AIVDO,2,1,") + count(b, "!AIVDM,2,1,");
        // The regular schedule: the type 5s go out at first contact, then not for 6 min.
        let first = e.encode(0.0, 0, &states, &Fixed);
        assert_eq!(statics(&first), 2);
        let later = e.encode(30.0, 0, &states, &Fixed);
        assert_eq!(statics(&later), 0);
        // A listener connecting now gets own ship's and the target in range's.
        let greeting = e.static_reports(&states, &Fixed);
        assert_eq!(greeting.len(), 2);
        assert!(greeting[0][0].starts_with("!AIVDO,2,1,"));
        assert!(greeting[1][0].starts_with("!AIVDM,2,1,"));
        assert_eq!(messages(&greeting, 5, "own").len(), 1);
        assert_eq!(messages(&greeting, 5, "near").len(), 1);
        for s in greeting.iter().flatten() {
            verify(s).unwrap();
        }
        // ... without moving the schedule.
        assert_eq!(statics(&e.encode(30.1, 0, &states, &Fixed)), 0);
        assert_eq!(statics(&e.encode(360.0, 0, &states, &Fixed)), 2);
        // Nothing without AIS, or without own ship.
        let mut quiet = encoder(NmeaOutputSpec {
            ais: Some(false),
            ..spec()
        });
        assert!(quiet.static_reports(&states, &Fixed).is_empty());
        assert!(e.static_reports(&states[1..], &Fixed).is_empty());
    }
}
