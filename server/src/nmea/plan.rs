//! What an output sends, resolved from its [`NmeaOutputSpec`] with every default filled
//! in and every value checked; the error names the field.
//!
//! Sentences come in three rate groups: GNSS (RMC, GGA, VTG, ZDA; default 1 Hz),
//! heading and rudder (HDT, ROT, RSA, ROR; default 10 Hz, as radar and ARPA stabilisation
//! want it) and the rest (VBW, VHW, RPM, MWV, HTD; default 1 Hz). Rates are per second
//! of simulated time, and never faster than the tick: at most one of each sentence per
//! tick.

use std::collections::BTreeMap;
use std::net::{IpAddr, Ipv4Addr, SocketAddr};

use client_proto::NmeaOutputSpec;

/// A sentence an output can send.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Sentence {
    Rmc,
    Gga,
    Vtg,
    Zda,
    Hdt,
    Rot,
    Vbw,
    Vhw,
    Rsa,
    Rpm,
    /// Both MWV sentences: relative and true wind.
    Mwv,
    Ror,
    Htd,
    /// Depth under the keel, where the chart gives a depth.
    Dpt,
}

/// How often a sentence goes out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Group {
    Gnss = 0,
    Heading = 1,
    Other = 2,
}

impl Sentence {
    pub const ALL: [Sentence; 14] = [
        Sentence::Rmc,
        Sentence::Gga,
        Sentence::Vtg,
        Sentence::Zda,
        Sentence::Hdt,
        Sentence::Rot,
        Sentence::Vbw,
        Sentence::Vhw,
        Sentence::Rsa,
        Sentence::Rpm,
        Sentence::Mwv,
        Sentence::Ror,
        Sentence::Htd,
        Sentence::Dpt,
    ];

    /// The default set: everything but the rudder order and autopilot sentences.
    pub fn default_set() -> Vec<Sentence> {
        Self::ALL
            .into_iter()
            .filter(|s| !matches!(s, Sentence::Ror | Sentence::Htd))
            .collect()
    }

    pub fn formatter(self) -> &'static str {
        match self {
            Sentence::Rmc => "RMC",
            Sentence::Gga => "GGA",
            Sentence::Vtg => "VTG",
            Sentence::Zda => "ZDA",
            Sentence::Hdt => "HDT",
            Sentence::Rot => "ROT",
            Sentence::Vbw => "VBW",
            Sentence::Vhw => "VHW",
            Sentence::Rsa => "RSA",
            Sentence::Rpm => "RPM",
            Sentence::Mwv => "MWV",
            Sentence::Ror => "ROR",
            Sentence::Htd => "HTD",
            Sentence::Dpt => "DPT",
        }
    }

    pub fn default_talker(self) -> &'static str {
        match self {
            Sentence::Rmc | Sentence::Gga | Sentence::Vtg | Sentence::Zda => "GP",
            Sentence::Hdt | Sentence::Rot => "HE",
            Sentence::Vbw | Sentence::Vhw => "VD",
            Sentence::Rsa | Sentence::Ror | Sentence::Htd => "AG",
            Sentence::Rpm => "ER",
            Sentence::Mwv => "WI",
            Sentence::Dpt => "SD",
        }
    }

    pub fn group(self) -> Group {
        match self {
            Sentence::Rmc | Sentence::Gga | Sentence::Vtg | Sentence::Zda => Group::Gnss,
            Sentence::Hdt | Sentence::Rot | Sentence::Rsa | Sentence::Ror => Group::Heading,
            _ => Group::Other,
        }
    }

    fn parse(name: &str) -> Option<Sentence> {
        let name = name.trim().to_ascii_uppercase();
        Self::ALL.into_iter().find(|s| s.formatter() == name)
    }
}

/// An output's resolved settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    pub ship: String,
    pub udp: Option<SocketAddr>,
    pub tcp_listen: Option<SocketAddr>,
    pub sentences: Vec<Sentence>,
    pub talkers: BTreeMap<Sentence, String>,
    /// Indexed by [`Group`].
    pub rates_hz: [f64; 3],
    pub ais: bool,
    pub ais_range_m: f64,
    pub ais_interval_s: Option<f64>,
    pub allow_remote: bool,
}

/// A setting that cannot be used: the field and why.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanError {
    /// `invalid_field`, or `not_loopback` for an address beyond loopback without
    /// `allow_remote`.
    pub code: &'static str,
    pub field: String,
    pub message: String,
}

fn bad(field: &str, message: impl Into<String>) -> PlanError {
    PlanError {
        code: "invalid_field",
        field: field.to_owned(),
        message: message.into(),
    }
}

/// `HOST:PORT` with an IP address or `localhost` (IPv4 loopback: an explicit family, so
/// a receiver bound to 127.0.0.1 is reached).
pub fn parse_address(field: &str, text: &str) -> Result<SocketAddr, PlanError> {
    if let Some(port) = text.strip_prefix("localhost:") {
        let port: u16 = port
            .parse()
            .map_err(|_| bad(field, format!("{text:?}: the port is not a number 0-65535")))?;
        return Ok(SocketAddr::new(IpAddr::V4(Ipv4Addr::LOCALHOST), port));
    }
    text.parse().map_err(|_| {
        bad(
            field,
            format!("{text:?} is not HOST:PORT (an IP address, or localhost, and a port)"),
        )
    })
}

const NM_M: f64 = 1852.0;

impl Plan {
    /// Resolves `spec`; addresses beyond loopback need `allow_remote`.
    pub fn resolve(spec: &NmeaOutputSpec) -> Result<Plan, PlanError> {
        if !client_proto::is_valid_ship_id(&spec.ship) {
            return Err(bad("ship", format!("{:?} is not a ship id", spec.ship)));
        }
        let allow_remote = spec.allow_remote.unwrap_or(false);
        let check_scope = |field: &str, addr: SocketAddr| {
            if !addr.ip().is_loopback() && !allow_remote {
                return Err(PlanError {
                    code: "not_loopback",
                    ..bad(
                        field,
                        format!(
                            "{addr} is beyond loopback; set allow_remote = true to send \
                             the ship's data there"
                        ),
                    )
                });
            }
            Ok(addr)
        };
        let udp = match &spec.udp {
            Some(text) => {
                let addr = parse_address("udp", text)?;
                if addr.port() == 0 || addr.ip().is_unspecified() {
                    return Err(bad(
                        "udp",
                        format!("{addr}: a datagram needs a host and a port"),
                    ));
                }
                Some(check_scope("udp", addr)?)
            }
            None => None,
        };
        let tcp_listen = match &spec.tcp_listen {
            Some(text) => Some(check_scope(
                "tcp_listen",
                parse_address("tcp_listen", text)?,
            )?),
            None => None,
        };
        if udp.is_none() && tcp_listen.is_none() {
            return Err(bad("udp", "an output needs `udp`, `tcp_listen` or both"));
        }
        let sentences = match &spec.sentences {
            None => Sentence::default_set(),
            Some(names) => {
                let mut out = Vec::new();
                for name in names {
                    let s = Sentence::parse(name).ok_or_else(|| {
                        bad(
                            "sentences",
                            format!(
                                "{name:?} is not a sentence this server sends (known: {})",
                                Sentence::ALL.map(Sentence::formatter).join(", ")
                            ),
                        )
                    })?;
                    if !out.contains(&s) {
                        out.push(s);
                    }
                }
                out
            }
        };
        let mut talkers: BTreeMap<Sentence, String> = sentences
            .iter()
            .map(|s| (*s, s.default_talker().to_owned()))
            .collect();
        for (name, talker) in spec.talkers.iter().flatten() {
            let s = Sentence::parse(name).ok_or_else(|| {
                bad(
                    "talkers",
                    format!("{name:?} is not a sentence this server sends"),
                )
            })?;
            if talker.len() != 2 || !talker.bytes().all(|b| b.is_ascii_uppercase()) {
                return Err(bad(
                    "talkers",
                    format!("{name}: talker id {talker:?} must be two upper-case letters"),
                ));
            }
            talkers.insert(s, talker.clone());
        }
        let rate = |field: &str, value: Option<f64>, default: f64| {
            let v = value.unwrap_or(default);
            if !(v.is_finite() && v > 0.0 && v <= 50.0) {
                return Err(bad(
                    field,
                    format!("{v}: must be above 0 and at most 50 Hz"),
                ));
            }
            Ok(v)
        };
        let rates_hz = [
            rate("gnss_hz", spec.gnss_hz, 1.0)?,
            rate("heading_hz", spec.heading_hz, 10.0)?,
            rate("other_hz", spec.other_hz, 1.0)?,
        ];
        let range_nm = spec.ais_range_nm.unwrap_or(20.0);
        if !(range_nm.is_finite() && range_nm > 0.0 && range_nm <= 1000.0) {
            return Err(bad(
                "ais_range_nm",
                format!("{range_nm}: must be above 0 and at most 1000"),
            ));
        }
        if let Some(i) = spec.ais_interval_s {
            if !(i.is_finite() && (0.1..=3600.0).contains(&i)) {
                return Err(bad("ais_interval_s", format!("{i}: must be 0.1 to 3600 s")));
            }
        }
        Ok(Plan {
            ship: spec.ship.clone(),
            udp,
            tcp_listen,
            sentences,
            talkers,
            rates_hz,
            ais: spec.ais.unwrap_or(true),
            ais_range_m: range_nm * NM_M,
            ais_interval_s: spec.ais_interval_s,
            allow_remote,
        })
    }

    pub fn talker(&self, s: Sentence) -> &str {
        self.talkers
            .get(&s)
            .map_or(s.default_talker(), String::as_str)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> NmeaOutputSpec {
        NmeaOutputSpec {
            ship: "inbound".into(),
            udp: Some("127.0.0.1:10110".into()),
            ..Default::default()
        }
    }

    #[test]
    fn defaults() {
        let p = Plan::resolve(&spec()).unwrap();
        assert_eq!(p.sentences.len(), 12);
        assert!(!p.sentences.contains(&Sentence::Ror));
        assert!(p.sentences.contains(&Sentence::Dpt));
        assert_eq!(p.talker(Sentence::Dpt), "SD");
        assert_eq!(p.rates_hz, [1.0, 10.0, 1.0]);
        assert_eq!(p.talker(Sentence::Hdt), "HE");
        assert_eq!(p.talker(Sentence::Rsa), "AG");
        assert!(p.ais && p.ais_range_m == 20.0 * 1852.0);
    }

    #[test]
    fn errors_name_the_field() {
        let field = |s: NmeaOutputSpec| Plan::resolve(&s).unwrap_err().field;
        assert_eq!(
            field(NmeaOutputSpec {
                udp: Some("192.0.2.1:10110".into()),
                ..spec()
            }),
            "udp"
        );
        assert_eq!(
            field(NmeaOutputSpec {
                tcp_listen: Some("0.0.0.0:10110".into()),
                ..spec()
            }),
            "tcp_listen"
        );
        assert_eq!(
            field(NmeaOutputSpec {
                udp: Some("nowhere".into()),
                ..spec()
            }),
            "udp"
        );
        assert_eq!(
            field(NmeaOutputSpec {
                udp: None,
                ..spec()
            }),
            "udp"
        );
        assert_eq!(
            field(NmeaOutputSpec {
                sentences: Some(vec!["XDR".into()]),
                ..spec()
            }),
            "sentences"
        );
        assert_eq!(
            field(NmeaOutputSpec {
                gnss_hz: Some(0.0),
                ..spec()
            }),
            "gnss_hz"
        );
        let mut t = BTreeMap::new();
        t.insert("HDT".to_owned(), "hc".to_owned());
        assert_eq!(
            field(NmeaOutputSpec {
                talkers: Some(t),
                ..spec()
            }),
            "talkers"
        );
        assert!(Plan::resolve(&NmeaOutputSpec {
            udp: Some("192.0.2.1:10110".into()),
            allow_remote: Some(true),
            ..spec()
        })
        .is_ok());
        assert_eq!(
            Plan::resolve(&NmeaOutputSpec {
                udp: Some("localhost:9".into()),
                ..spec()
            })
            .unwrap()
            .udp
            .unwrap()
            .to_string(),
            "127.0.0.1:9"
        );
    }
}
