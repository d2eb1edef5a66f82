//! A reversing slow-speed diesel on a torque-limited shaft, as data plus functions (issue
//! 20, item 2; `docs/engine.md`).
//!
//! The shaft obeys 2πI ṅ = Q_engine − Q_prop − Q_friction, with Q_prop from the
//! four-quadrant propeller ([`crate::four_quadrant`]). A diesel only gives torque in the
//! direction it is running and at most its MCR torque, so a reversed propeller that needs
//! several times its bollard torque while the ship still has way on holds the revolutions
//! down: what the shaft reaches is the engine's business, not the telegraph's.
//!
//! The engine is in one [`Phase`] at a time, changed only between integration steps by
//! [`EngineState::update`] (so every RK4 stage of a step sees the same phase and the step
//! stays a smooth function of the state):
//!
//! - `Running(dir)`: fuel on. A governor asks for the torque that would bring the
//!   revolutions to the set point with the time constant `governor_time_constant_s` —
//!   the load plus 2πI(n_set − n)/T — held within [0, Q_max] ahead or [−Q_max,astern, 0]
//!   astern, so while the engine is not torque-limited the revolutions follow the same
//!   first-order lag as the actuator model of [`crate::actuators`]. Above the manoeuvring
//!   full ahead the rise is rate-limited by the load programme.
//! - `FuelCut`: fuel off, the shaft windmills (a stop order, or the first step of a
//!   reversal).
//! - `Air(dir)`: starting air admitted with the camshaft set to `dir`: first as a brake
//!   against the windmilling shaft, then to turn it in the new direction. Allowed once the
//!   reversing gear has had `reversing_s` since the fuel was cut and the shaft has slowed
//!   below `brake_air_fraction` of MCR revolutions; ends in `Running(dir)` when the shaft
//!   turns the new way at `firing_fraction` of MCR revolutions. After a start on air the
//!   torque limit loads up from `start_torque_fraction` over `load_up_after_start_s`
//!   (the turbocharger, and so the fuel limiter, needs time).
//!
//! Everything is arithmetic on `f64`: deterministic, no transcendental functions at all.

use serde::{Deserialize, Serialize};

/// Direction the engine runs (or its camshaft is set for).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Dir {
    Ahead,
    Astern,
}

impl Dir {
    pub fn sign(self) -> f64 {
        match self {
            Dir::Ahead => 1.0,
            Dir::Astern => -1.0,
        }
    }

    /// The direction of revolutions `n`, none for zero.
    pub fn of(n: f64) -> Option<Dir> {
        if n > 0.0 {
            Some(Dir::Ahead)
        } else if n < 0.0 {
            Some(Dir::Astern)
        } else {
            None
        }
    }
}

/// The positions of the engine telegraph, named as in the helm order (`{"telegraph": ...}`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TelegraphPosition {
    NavigationFullAhead,
    FullAhead,
    HalfAhead,
    SlowAhead,
    DeadSlowAhead,
    Stop,
    DeadSlowAstern,
    SlowAstern,
    HalfAstern,
    FullAstern,
}

impl TelegraphPosition {
    /// Every position, ahead to astern.
    pub const ALL: [TelegraphPosition; 10] = [
        TelegraphPosition::NavigationFullAhead,
        TelegraphPosition::FullAhead,
        TelegraphPosition::HalfAhead,
        TelegraphPosition::SlowAhead,
        TelegraphPosition::DeadSlowAhead,
        TelegraphPosition::Stop,
        TelegraphPosition::DeadSlowAstern,
        TelegraphPosition::SlowAstern,
        TelegraphPosition::HalfAstern,
        TelegraphPosition::FullAstern,
    ];

    /// The wire name (`half_ahead`, ...).
    pub fn name(self) -> &'static str {
        match self {
            TelegraphPosition::NavigationFullAhead => "navigation_full_ahead",
            TelegraphPosition::FullAhead => "full_ahead",
            TelegraphPosition::HalfAhead => "half_ahead",
            TelegraphPosition::SlowAhead => "slow_ahead",
            TelegraphPosition::DeadSlowAhead => "dead_slow_ahead",
            TelegraphPosition::Stop => "stop",
            TelegraphPosition::DeadSlowAstern => "dead_slow_astern",
            TelegraphPosition::SlowAstern => "slow_astern",
            TelegraphPosition::HalfAstern => "half_astern",
            TelegraphPosition::FullAstern => "full_astern",
        }
    }

    pub fn from_name(name: &str) -> Option<TelegraphPosition> {
        Self::ALL.into_iter().find(|p| p.name() == name)
    }
}

/// Revolutions (rps, negative astern) of each telegraph position; a ship file's
/// `[engine.telegraph]` table. `stop` is always 0 and has no entry.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Telegraph {
    pub navigation_full_ahead: f64,
    pub full_ahead: f64,
    pub half_ahead: f64,
    pub slow_ahead: f64,
    pub dead_slow_ahead: f64,
    pub dead_slow_astern: f64,
    pub slow_astern: f64,
    pub half_astern: f64,
    pub full_astern: f64,
}

impl Telegraph {
    pub fn rps(&self, p: TelegraphPosition) -> f64 {
        match p {
            TelegraphPosition::NavigationFullAhead => self.navigation_full_ahead,
            TelegraphPosition::FullAhead => self.full_ahead,
            TelegraphPosition::HalfAhead => self.half_ahead,
            TelegraphPosition::SlowAhead => self.slow_ahead,
            TelegraphPosition::DeadSlowAhead => self.dead_slow_ahead,
            TelegraphPosition::Stop => 0.0,
            TelegraphPosition::DeadSlowAstern => self.dead_slow_astern,
            TelegraphPosition::SlowAstern => self.slow_astern,
            TelegraphPosition::HalfAstern => self.half_astern,
            TelegraphPosition::FullAstern => self.full_astern,
        }
    }
}

/// The reversal sequence's times and thresholds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Reversal {
    /// From fuel cut until the camshaft / reversing servos are set the other way, s.
    pub reversing_s: f64,
    /// Brake air is admitted once |n| is below this fraction of MCR revolutions.
    pub brake_air_fraction: f64,
    /// Torque of the starting air, as a fraction of MCR torque.
    pub air_torque_fraction: f64,
    /// Fuel is admitted when the shaft turns the new way at this fraction of MCR revolutions.
    pub firing_fraction: f64,
    /// After a start on air the fuel limiter (scavenge air still low) lets the torque
    /// rise linearly from `start_torque_fraction` of its limit to the full limit over
    /// this time, s.
    pub load_up_after_start_s: f64,
    pub start_torque_fraction: f64,
}

/// A slow-speed two-stroke diesel directly coupled to a fixed-pitch propeller; a ship
/// file's `[engine]` table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EngineSpec {
    /// Where the numbers come from, for the reader of the file.
    #[serde(default)]
    pub source: String,
    /// Revolutions at maximum continuous rating, rps.
    pub mcr_rps: f64,
    /// Power at MCR, kW.
    pub mcr_power_kw: f64,
    /// The most astern revolutions the engine reaches, as a fraction of MCR revolutions.
    pub astern_limit_fraction: f64,
    /// Torque available astern, as a fraction of MCR torque.
    pub astern_torque_fraction: f64,
    /// Torque the governor may give ahead, as a fraction of MCR torque: the engine
    /// builders' overload line, 110 % of MCR for at most an hour in twelve (docs/engine.md
    /// §2); 1 without it.
    #[serde(default = "one")]
    pub overload_torque_fraction: f64,
    /// Polar moment of inertia of engine, shafting, propeller and entrained water, kg·m².
    pub shaft_inertia_kgm2: f64,
    /// Friction and pumping torque at MCR revolutions (linear in n), fraction of MCR torque.
    pub friction_torque_fraction: f64,
    /// Governor: time constant of the revolutions toward their set point when not limited.
    pub governor_time_constant_s: f64,
    /// Load programme: fastest rise of the revolutions above `telegraph.full_ahead`, rps/s.
    pub load_up_rps_per_s: f64,
    pub reversal: Reversal,
    pub telegraph: Telegraph,
}

fn one() -> f64 {
    1.0
}

/// What is wrong with an engine definition, naming the key.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("engine.{key}: {reason}")]
pub struct EngineSpecError {
    pub key: &'static str,
    pub reason: String,
}

impl EngineSpec {
    /// MCR torque, N·m.
    pub fn mcr_torque_nm(&self) -> f64 {
        self.mcr_power_kw * 1000.0 / (2.0 * std::f64::consts::PI * self.mcr_rps)
    }

    /// The most astern revolutions, rps (negative).
    pub fn astern_limit_rps(&self) -> f64 {
        -self.astern_limit_fraction * self.mcr_rps
    }

    /// A revolutions order within what the engine can be set to.
    pub fn set_point(&self, order_rps: f64) -> f64 {
        order_rps.clamp(self.astern_limit_rps(), self.mcr_rps)
    }

    pub fn validate(&self) -> Result<(), EngineSpecError> {
        let err = |key, reason: String| Err(EngineSpecError { key, reason });
        let positive = [
            ("mcr_rps", self.mcr_rps),
            ("mcr_power_kw", self.mcr_power_kw),
            ("shaft_inertia_kgm2", self.shaft_inertia_kgm2),
            ("governor_time_constant_s", self.governor_time_constant_s),
            ("load_up_rps_per_s", self.load_up_rps_per_s),
            (
                "reversal.air_torque_fraction",
                self.reversal.air_torque_fraction,
            ),
            ("reversal.firing_fraction", self.reversal.firing_fraction),
            (
                "reversal.brake_air_fraction",
                self.reversal.brake_air_fraction,
            ),
            (
                "reversal.load_up_after_start_s",
                self.reversal.load_up_after_start_s,
            ),
        ];
        for (key, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return err(key, format!("must be a positive number, got {v}"));
            }
        }
        let fractions = [
            ("astern_limit_fraction", self.astern_limit_fraction),
            ("astern_torque_fraction", self.astern_torque_fraction),
            ("friction_torque_fraction", self.friction_torque_fraction),
            (
                "reversal.brake_air_fraction",
                self.reversal.brake_air_fraction,
            ),
            ("reversal.firing_fraction", self.reversal.firing_fraction),
            (
                "reversal.start_torque_fraction",
                self.reversal.start_torque_fraction,
            ),
        ];
        for (key, v) in fractions {
            if !(v.is_finite() && (0.0..=1.0).contains(&v)) {
                return err(key, format!("must be between 0 and 1, got {v}"));
            }
        }
        let o = self.overload_torque_fraction;
        if !(o.is_finite() && (1.0..=1.5).contains(&o)) {
            return err(
                "overload_torque_fraction",
                format!("must be between 1 and 1.5, got {o}"),
            );
        }
        if !(self.reversal.reversing_s.is_finite() && self.reversal.reversing_s >= 0.0) {
            return err("reversal.reversing_s", "must be a number ≥ 0".into());
        }
        let t = &self.telegraph;
        let ahead = [
            ("telegraph.navigation_full_ahead", t.navigation_full_ahead),
            ("telegraph.full_ahead", t.full_ahead),
            ("telegraph.half_ahead", t.half_ahead),
            ("telegraph.slow_ahead", t.slow_ahead),
            ("telegraph.dead_slow_ahead", t.dead_slow_ahead),
            ("telegraph.stop", 0.0),
            ("telegraph.dead_slow_astern", t.dead_slow_astern),
            ("telegraph.slow_astern", t.slow_astern),
            ("telegraph.half_astern", t.half_astern),
            ("telegraph.full_astern", t.full_astern),
        ];
        for (i, &(key, n)) in ahead.iter().enumerate() {
            // Each position on its own side of stop first: the key named is the wrong one.
            let (side, ok) = match i {
                0..=4 => ("ahead (> 0)", n > 0.0),
                5 => continue,
                _ => ("astern (< 0)", n < 0.0),
            };
            if !(n.is_finite() && ok) {
                return err(key, format!("must be a number {side}, got {n}"));
            }
        }
        for pair in ahead.windows(2) {
            // The lower position is the field; the message names both.
            let ((upper, hi), (key, lo)) = (pair[0], pair[1]);
            if hi <= lo {
                return err(
                    key,
                    format!(
                        "positions must fall from navigation full ahead to full astern, \
                         got {upper} = {hi} then {key} = {lo}"
                    ),
                );
            }
        }
        if t.navigation_full_ahead > self.mcr_rps {
            return err(
                "telegraph.navigation_full_ahead",
                format!("must not exceed mcr_rps {}", self.mcr_rps),
            );
        }
        if t.full_astern < self.astern_limit_rps() * (1.0 + 1e-12) {
            return err(
                "telegraph.full_astern",
                format!(
                    "must not exceed the astern limit {} (-astern_limit_fraction {} × mcr_rps {})",
                    self.astern_limit_rps(),
                    self.astern_limit_fraction,
                    self.mcr_rps
                ),
            );
        }
        Ok(())
    }
}

/// The engine's phase in its reversal sequence.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    Running(Dir),
    FuelCut,
    Air(Dir),
}

/// The engine's discrete state, carried from step to step beside the revolutions.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EngineState {
    pub phase: Phase,
    /// How the camshaft is set.
    pub cam: Dir,
    /// Time in the current phase, s.
    pub phase_s: f64,
    /// The engine was last started on air (its torque limit is still loading up while
    /// `phase_s` < `reversal.load_up_after_start_s`).
    pub started_on_air: bool,
}

impl EngineState {
    /// Running in the direction of `n` (ahead at rest).
    pub fn running(n: f64) -> Self {
        let dir = Dir::of(n).unwrap_or(Dir::Ahead);
        EngineState {
            phase: Phase::Running(dir),
            cam: dir,
            phase_s: 0.0,
            started_on_air: false,
        }
    }

    /// Advances the sequence by one step of `dt` seconds, given the order and the
    /// revolutions at the step's start. Call once per step, before integrating it.
    ///
    /// Inlined for the usual step, an engine running on in the direction of its order,
    /// where only the time in the phase moves (what the sequence gives there);
    /// every other step takes the sequence. A fleet makes this call once a ship a step,
    /// and out of line it was a tenth of the fleet step's time (perf, docs/performance.md
    /// session 22).
    #[inline]
    pub fn update(&mut self, spec: &EngineSpec, order_rps: f64, n: f64, dt: f64) {
        let set = spec.set_point(order_rps);
        if let Phase::Running(d) = self.phase {
            if Dir::of(set) == Some(d) {
                self.phase_s += dt;
                return;
            }
        }
        self.change(spec, set, n, dt);
    }

    /// [`Self::update`] with the set point `set`, by the sequence.
    fn change(&mut self, spec: &EngineSpec, set: f64, n: f64, dt: f64) {
        let next = self.next_phase(spec, set, n);
        if next == self.phase {
            self.phase_s += dt;
        } else {
            if let Phase::Running(d) | Phase::Air(d) = next {
                self.cam = d;
            }
            if let Phase::Running(_) = next {
                self.started_on_air = matches!(self.phase, Phase::Air(_));
            }
            self.phase = next;
            self.phase_s = 0.0;
        }
    }

    fn next_phase(&self, spec: &EngineSpec, set: f64, n: f64) -> Phase {
        let wanted = Dir::of(set);
        let r = &spec.reversal;
        let turning = |d: Dir| n * d.sign() >= r.firing_fraction * spec.mcr_rps;
        match (self.phase, wanted) {
            (Phase::Running(d), Some(w)) if d == w => self.phase,
            (Phase::Running(_), _) => Phase::FuelCut,
            (_, None) => Phase::FuelCut,
            (_, Some(w)) if self.cam == w && turning(w) => Phase::Running(w),
            (Phase::Air(d), Some(w)) if d == w => self.phase,
            (_, Some(w)) => {
                let cam_ready = self.cam == w
                    || (self.phase == Phase::FuelCut && self.phase_s >= r.reversing_s);
                if cam_ready && n.abs() <= r.brake_air_fraction * spec.mcr_rps {
                    Phase::Air(w)
                } else {
                    Phase::FuelCut
                }
            }
        }
    }
}

/// The fraction of its torque limit the engine may give now: the fuel limiter's ramp
/// after a start on air, 1 otherwise.
#[inline]
pub fn torque_limit_fraction(spec: &EngineSpec, state: &EngineState) -> f64 {
    let r = &spec.reversal;
    if state.started_on_air && state.phase_s < r.load_up_after_start_s {
        r.start_torque_fraction
            + (1.0 - r.start_torque_fraction) * (state.phase_s / r.load_up_after_start_s)
    } else {
        1.0
    }
}

/// The engine's torque (N·m, positive ahead) with the phase held, for set point `set`
/// (already [`EngineSpec::set_point`]), revolutions `n` and the propeller's torque `q_prop`.
pub fn engine_torque(spec: &EngineSpec, state: &EngineState, set: f64, n: f64, q_prop: f64) -> f64 {
    let q_mcr = spec.mcr_torque_nm();
    match state.phase {
        Phase::FuelCut => 0.0,
        Phase::Air(d) => d.sign() * spec.reversal.air_torque_fraction * q_mcr,
        Phase::Running(d) => {
            let mut accel = (set - n) / spec.governor_time_constant_s;
            if d == Dir::Ahead && n >= spec.telegraph.full_ahead {
                accel = accel.min(spec.load_up_rps_per_s);
            }
            // Brake torque: the engine's own friction is inside it while it fires.
            let wanted = q_prop + 2.0 * std::f64::consts::PI * spec.shaft_inertia_kgm2 * accel;
            let limit = torque_limit_fraction(spec, state) * q_mcr;
            match d {
                Dir::Ahead => wanted.clamp(0.0, spec.overload_torque_fraction * limit),
                Dir::Astern => wanted.clamp(-spec.astern_torque_fraction * limit, 0.0),
            }
        }
    }
}

/// Friction and compression losses of the engine turned without fuel, opposing the
/// rotation, N·m (while it fires they are inside its brake torque).
#[inline]
pub fn friction_torque(spec: &EngineSpec, state: &EngineState, n: f64) -> f64 {
    match state.phase {
        Phase::Running(_) => 0.0,
        Phase::FuelCut | Phase::Air(_) => {
            spec.friction_torque_fraction * spec.mcr_torque_nm() * (n / spec.mcr_rps)
        }
    }
}

/// ṅ, rps/s: (Q_engine − Q_prop − Q_friction)/(2πI).
pub fn shaft_acceleration(
    spec: &EngineSpec,
    state: &EngineState,
    set: f64,
    n: f64,
    q_prop: f64,
) -> f64 {
    let q = engine_torque(spec, state, set, n, q_prop) - q_prop - friction_torque(spec, state, n);
    q / (2.0 * std::f64::consts::PI * spec.shaft_inertia_kgm2)
}

#[cfg(test)]
mod tests;
