//! The one manoeuvre engine: a turning circle, zigzag or crash stop measured step by step,
//! driven by the offline [`Run`](super::run::Run) (CLI and report) and by the live
//! session's scripted manoeuvres alike.
//!
//! The engine owns what the manoeuvre decides and measures: the orders at its start and
//! at its events (a zigzag's reversals, the stop), where within a step an event falls (by
//! bisection, so the order is given at the event itself rather than at the next step
//! boundary), when the run is over (720° of turn, the fourth reversal, the stop, or 400
//! ship lengths at the approach speed), and the figures. It owns no ship: the driver hands
//! it the state, the controls and a function that integrates one step, and keeps the ship.
//! The two drivers differ in one thing only, which is theirs to decide: after an event
//! the offline run goes on from the event's instant (so its figures do not depend on the
//! step grid), while the live session finishes the step with the new order (the tick grid
//! is the session's).

use std::sync::Arc;

use serde::Serialize;

use super::approach::ApproachKeys;
use super::frame::{StartFrame, TurnCrossings};
use super::stopping::{self, StoppingResult};
use super::trace::Sample;
use super::turning::{self, TurningResult};
use super::zigzag::{self, Side, ZigzagResult};
use super::ManoeuvreError;
use crate::physics::{Controls, ShipModel, ShipState};

/// A turning circle is taken as steady after this heading change.
const STEADY_AFTER_DEG: f64 = 720.0;
/// A zigzag ends at this reversal: enough for both overshoots and one more swing.
const REVERSALS: usize = 4;
/// Every run gives up after the ship has covered this many lengths at its approach speed.
const MAX_LENGTHS: f64 = 400.0;
/// Bisection steps locating an event: the step length is found to dt·2⁻⁴⁰.
const EVENT_BISECTIONS: u32 = 40;

/// Which manoeuvre, with its orders (already checked against the ship's limits).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kind {
    /// Rudder to `rudder_deg` (signed, + starboard), revolutions held.
    Turning { rudder_deg: f64 },
    /// Rudder `rudder_deg` to the `first` side, reversed each time the heading has changed
    /// `heading_deg` toward the rudder.
    Zigzag {
        rudder_deg: f64,
        heading_deg: f64,
        first: Side,
    },
    /// Revolutions to `rps_astern`, rudder held, until the forward speed reaches zero.
    Stopping { rps_astern: f64 },
}

/// What the manoeuvre starts from: the approach revolutions and speed, and the approach's
/// keys for the figures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Start {
    pub rps: f64,
    /// The speed through the water at the start.
    pub speed_mps: f64,
    pub keys: ApproachKeys,
}

/// An order the engine gave, for the driver to record like any other.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Order {
    pub rudder_deg: Option<f64>,
    pub rps: Option<f64>,
}

/// How an [`Manoeuvre::advance`] ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Step {
    /// The whole step was taken.
    Full,
    /// The step was cut short `at_s` into it, on the event: call
    /// [`Manoeuvre::on_event`] for its orders.
    Event { at_s: f64 },
}

/// The figures of a finished manoeuvre: the CLI's `--json` object.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Outcome {
    Turning(TurningResult),
    Zigzag(ZigzagResult),
    Stopping(StoppingResult),
}

/// One manoeuvre in progress, measured in the frame of its start (origin at the ship, x
/// along its heading then, t = 0 at the start), which is the offline runs' frame.
#[derive(Debug, Clone)]
pub struct Manoeuvre {
    kind: Kind,
    model: Arc<ShipModel>,
    frame: StartFrame,
    origin: Sample,
    prev: Sample,
    distance_m: f64,
    approach_speed_mps: f64,
    rps: f64,
    approach: ApproachKeys,
    t_max: f64,
    /// The side the rudder is on (+1 starboard): a zigzag's present side, a turn's side.
    sign: f64,
    /// Zigzag: each reversal's (time, track distance), and the heading excess peak after
    /// each reversal (excess, time).
    reversals: Vec<(f64, f64)>,
    peaks: Vec<(f64, f64)>,
    turn: TurnCrossings,
    /// Crash stop: the engine's reversal.
    reversal: stopping::Reversal,
    outcome: Option<Result<Outcome, ManoeuvreError>>,
}

impl Manoeuvre {
    /// Starts `kind` on the ship in state `s` at driver time `t`, from the approach
    /// `start`: sets its first order in `c` and returns it.
    pub fn begin(
        kind: Kind,
        model: Arc<ShipModel>,
        t: f64,
        s: &ShipState,
        c: &mut Controls,
        start: Start,
    ) -> (Manoeuvre, Order) {
        let (rps, approach_speed_mps) = (start.rps, start.speed_mps);
        let frame = StartFrame::at(t, s);
        let l = model.length_m();
        let (order, sign) = match kind {
            Kind::Turning { rudder_deg } => {
                c.rudder_order_rad = rudder_deg.to_radians();
                (rudder(rudder_deg), rudder_deg.signum())
            }
            Kind::Zigzag {
                rudder_deg, first, ..
            } => {
                let sign = first.sign();
                c.rudder_order_rad = sign * rudder_deg.to_radians();
                (rudder(sign * rudder_deg), sign)
            }
            Kind::Stopping { rps_astern } => {
                c.rps_order = rps_astern;
                (revolutions(rps_astern), 1.0)
            }
        };
        let origin = frame.sample(t, s, *c, 0.0);
        let engine = Manoeuvre {
            kind,
            model,
            frame,
            origin,
            prev: origin,
            distance_m: 0.0,
            approach_speed_mps,
            rps,
            approach: start.keys,
            t_max: MAX_LENGTHS * l / approach_speed_mps,
            sign,
            reversals: Vec::new(),
            peaks: Vec::new(),
            turn: TurnCrossings::default(),
            reversal: stopping::Reversal::default(),
            outcome: None,
        };
        (engine, order)
    }

    /// Whether the manoeuvre is still going (no outcome yet).
    pub fn running(&self) -> bool {
        self.outcome.is_none()
    }

    /// The figures, or why there are none, once the manoeuvre is over.
    pub fn outcome(&self) -> Option<&Result<Outcome, ManoeuvreError>> {
        self.outcome.as_ref()
    }

    /// Time since the start, heading change (degrees) and reversals so far.
    pub fn progress(&self) -> (f64, f64, u32) {
        (
            self.prev.t,
            self.prev.state.psi_rad.to_degrees(),
            self.reversals.len() as u32,
        )
    }

    /// The quantity whose rise through zero is the next event, if the manoeuvre has one.
    fn event(&self, st: &ShipState) -> Option<f64> {
        match self.kind {
            Kind::Turning { .. } => None,
            Kind::Zigzag { heading_deg, .. } => {
                Some(self.sign * (st.psi_rad - self.frame.psi0) - heading_deg.to_radians())
            }
            Kind::Stopping { .. } => Some(-st.u_mps),
        }
    }

    /// Integrates one step of `h` from `(t, s)` under `c` with `integrate(s, c, t, h)`,
    /// cut short on the event if it falls within the step, and takes the new sample.
    /// Returns the new state (the driver's to keep) and how the step ended.
    pub fn advance<E>(
        &mut self,
        s: &ShipState,
        c: &Controls,
        t: f64,
        h: f64,
        mut integrate: impl FnMut(&ShipState, &Controls, f64, f64) -> Result<ShipState, E>,
    ) -> Result<(ShipState, Step), E> {
        let next = integrate(s, c, t, h)?;
        let hit = matches!(
            (self.event(s), self.event(&next)),
            (Some(a), Some(b)) if a < 0.0 && b >= 0.0
        );
        if !hit {
            self.sample(&next, c, t + h);
            return Ok((next, Step::Full));
        }
        let (mut lo, mut hi) = (0.0, h);
        let mut landing = next;
        for _ in 0..EVENT_BISECTIONS {
            let mid = 0.5 * (lo + hi);
            let st = integrate(s, c, t, mid)?;
            if self.event(&st).is_some_and(|g| g >= 0.0) {
                hi = mid;
                landing = st;
            } else {
                lo = mid;
            }
        }
        self.sample(&landing, c, t + hi);
        Ok((landing, Step::Event { at_s: hi }))
    }

    /// Takes a sample the driver produced itself (the live session's rest of an event
    /// step) at driver time `t`.
    pub fn sample(&mut self, s: &ShipState, c: &Controls, t: f64) {
        if !self.running() {
            return;
        }
        let (dx, dy) = (s.x_m - self.frame.x0, s.y_m - self.frame.y0);
        let (px, py) = {
            // The previous sample in driver coordinates, from its frame coordinates
            // (`libm`: the same bits on every build, see `StartFrame::sample`).
            let (sin, cos) = (libm::sin(self.frame.psi0), libm::cos(self.frame.psi0));
            let (x, y) = (self.prev.state.x_m, self.prev.state.y_m);
            (x * cos - y * sin, x * sin + y * cos)
        };
        self.distance_m += ((dx - px).powi(2) + (dy - py).powi(2)).sqrt();
        let sample = self.frame.sample(t, s, *c, self.distance_m);
        match self.kind {
            Kind::Turning { .. } => {
                self.turn
                    .update(&self.origin, &self.prev, &sample, self.sign);
            }
            Kind::Zigzag { heading_deg, .. } => {
                if let Some(peak) = self.peaks.last_mut() {
                    // After a reversal the heading swings on toward the side the rudder
                    // has just left before it turns back: the overshoot is its extreme.
                    let excess = -self.sign * sample.state.psi_rad - heading_deg.to_radians();
                    if excess > peak.0 {
                        *peak = (excess, sample.t);
                    }
                }
            }
            Kind::Stopping { rps_astern } => {
                self.reversal.update(&self.prev, &sample, rps_astern);
            }
        }
        self.prev = sample;
    }

    /// The event has happened (the last [`advance`](Self::advance) returned
    /// [`Step::Event`]): reverses the rudder, or ends the run. Sets the orders in `c`.
    pub fn on_event(&mut self, c: &mut Controls) -> Vec<Order> {
        match self.kind {
            Kind::Zigzag { rudder_deg, .. } => {
                self.reversals.push((self.prev.t, self.distance_m));
                self.sign = -self.sign;
                self.peaks.push((f64::NEG_INFINITY, self.prev.t));
                if self.reversals.len() >= REVERSALS {
                    return self.finish(c);
                }
                c.rudder_order_rad = self.sign * rudder_deg.to_radians();
                vec![rudder(self.sign * rudder_deg)]
            }
            Kind::Stopping { .. } => self.finish(c),
            Kind::Turning { .. } => Vec::new(),
        }
    }

    /// Ends a turning circle at 720°, or any run at its time limit.
    pub fn check_end(&mut self, c: &mut Controls) -> Vec<Order> {
        if !self.running() {
            return Vec::new();
        }
        if let Kind::Turning { .. } = self.kind {
            if self.sign * self.prev.state.psi_rad >= STEADY_AFTER_DEG.to_radians() {
                return self.finish(c);
            }
        }
        if self.prev.t >= self.t_max {
            return self.finish(c);
        }
        Vec::new()
    }

    /// Measures the run and leaves the ship as a bridge would want it: rudder amidships
    /// after a turn or zigzag, engine stopped after a crash stop.
    fn finish(&mut self, c: &mut Controls) -> Vec<Order> {
        self.outcome = Some(self.measure());
        match self.kind {
            Kind::Stopping { .. } => {
                c.rps_order = 0.0;
                vec![revolutions(0.0)]
            }
            _ => {
                c.rudder_order_rad = 0.0;
                vec![rudder(0.0)]
            }
        }
    }

    fn measure(&self) -> Result<Outcome, ManoeuvreError> {
        let (model, end, v) = (&*self.model, &self.prev, self.approach_speed_mps);
        let keys = self.approach;
        Ok(match self.kind {
            Kind::Turning { rudder_deg } => {
                let (Some(at_90), Some(at_180)) = (self.turn.at_90, self.turn.at_180) else {
                    return Err(ManoeuvreError::NotReached(format!(
                        "the heading did not change by 180° within {:.0} s",
                        self.t_max
                    )));
                };
                let crossings = turning::Crossings { at_90, at_180, end };
                Outcome::Turning(turning::result(
                    model, rudder_deg, crossings, v, self.rps, keys,
                ))
            }
            Kind::Zigzag {
                rudder_deg,
                heading_deg,
                first,
            } => {
                if self.reversals.len() < 3 {
                    return Err(ManoeuvreError::NotReached(format!(
                        "only {} rudder reversals within {:.0} s",
                        self.reversals.len(),
                        self.t_max
                    )));
                }
                let swings = zigzag::Swings {
                    reversals: &self.reversals,
                    peaks: &self.peaks,
                };
                Outcome::Zigzag(zigzag::result(
                    model,
                    (rudder_deg, heading_deg, first),
                    swings,
                    v,
                    self.rps,
                    keys,
                ))
            }
            Kind::Stopping { rps_astern } => {
                if end.state.u_mps > 0.0 {
                    return Err(ManoeuvreError::NotReached(format!(
                        "the ship had not stopped after {:.0} s",
                        self.t_max
                    )));
                }
                Outcome::Stopping(stopping::result(
                    model,
                    rps_astern,
                    end,
                    &self.reversal,
                    v,
                    self.rps,
                    keys,
                ))
            }
        })
    }
}

fn rudder(deg: f64) -> Order {
    Order {
        rudder_deg: Some(deg),
        rps: None,
    }
}

fn revolutions(rps: f64) -> Order {
    Order {
        rudder_deg: None,
        rps: Some(rps),
    }
}
