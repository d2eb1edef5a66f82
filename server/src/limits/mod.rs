//! Overload limits every transport shares: the `[limits]` table and the rate limiter.
//!
//! A server on a training network must not be taken down by one client: a bridge that
//! floods helm orders, a script that opens connections in a loop, a record directory
//! that fills the disk run after run. The limits live here, apart from any transport, so
//! HTTP and Zenoh refuse the same excess with the same error (429 `rate_limited`, the
//! shared JSON error body), and the tick loop never sees it.

mod rate;

use serde::{Deserialize, Serialize};

pub use rate::{ClientKey, RateLimiter};

/// The `[limits]` table of the server configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LimitSettings {
    /// Sustained helm orders (and manoeuvre starts) per second per client identity; 0: no
    /// limit. A client is its token's name, or without tokens its HTTP connection or
    /// Zenoh session.
    pub orders_per_s: f64,
    /// Orders a client may send at once before the sustained rate applies.
    pub burst: u32,
    /// Open HTTP connections at once; a connection beyond it is answered with 503
    /// `too_many_connections` and closed. 0: no limit.
    pub max_http_connections: usize,
    /// The record directory's total size, MiB: the oldest recordings are removed first
    /// (each removal logged) to stay under it; the current one is never removed. 0: no cap.
    pub record_dir_max_mb: u64,
}

impl Default for LimitSettings {
    fn default() -> Self {
        LimitSettings {
            orders_per_s: 20.0,
            burst: 40,
            max_http_connections: 256,
            record_dir_max_mb: 10240,
        }
    }
}

impl LimitSettings {
    /// Checks the values, naming the key at fault.
    pub fn validate(&self) -> Result<(), String> {
        if !(self.orders_per_s.is_finite() && self.orders_per_s >= 0.0) {
            return Err(format!(
                "orders_per_s: {} must be a finite number ≥ 0 (0: no limit)",
                self.orders_per_s
            ));
        }
        if self.orders_per_s > 0.0 && self.burst == 0 {
            return Err("burst: must be at least 1 when orders_per_s is set".into());
        }
        Ok(())
    }

    /// The record directory cap in bytes (`None`: no cap).
    pub fn record_dir_max_bytes(&self) -> Option<u64> {
        (self.record_dir_max_mb > 0).then(|| self.record_dir_max_mb.saturating_mul(1 << 20))
    }

    /// The rate limiter these settings describe.
    pub fn rate_limiter(&self) -> RateLimiter {
        RateLimiter::new(self.orders_per_s, self.burst)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_values_name_their_key() {
        let bad = |f: fn(&mut LimitSettings)| {
            let mut s = LimitSettings::default();
            f(&mut s);
            s.validate().unwrap_err()
        };
        assert!(bad(|s| s.orders_per_s = -1.0).starts_with("orders_per_s:"));
        assert!(bad(|s| s.orders_per_s = f64::NAN).starts_with("orders_per_s:"));
        assert!(bad(|s| s.burst = 0).starts_with("burst:"));
        assert!(LimitSettings::default().validate().is_ok());
        let off = LimitSettings {
            orders_per_s: 0.0,
            burst: 0,
            ..Default::default()
        };
        assert!(off.validate().is_ok());
        assert_eq!(
            LimitSettings::default().record_dir_max_bytes(),
            Some(10240 << 20)
        );
    }
}
