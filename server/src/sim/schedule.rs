//! Tick arithmetic: how many integrator steps make a tick, when each tick is due, and the
//! sim time of a tick.
//!
//! Sim time is always computed as `tick × steps × dt` rather than accumulated, so every
//! state lies exactly on the integrator's time grid however long the session runs, and
//! deadlines are offsets from one start instant, so a late tick never shifts the ones
//! after it: the loop catches up instead of drifting.

use std::time::{Duration, Instant};

/// The fixed relation between ticks, integrator steps and wall-clock deadlines.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TickSchedule {
    steps_per_tick: u32,
    dt_s: f64,
    period: Duration,
}

impl TickSchedule {
    /// A schedule of `tick_hz` ticks per second, each a whole number of `dt_s` steps.
    pub fn new(tick_hz: f64, dt_s: f64) -> Result<Self, String> {
        if !(tick_hz.is_finite() && tick_hz > 0.0 && tick_hz <= 1000.0) {
            return Err(format!("tick_hz = {tick_hz} must be in (0, 1000]"));
        }
        if !(dt_s.is_finite() && dt_s > 0.0 && dt_s <= 1.0) {
            return Err(format!("dt_s = {dt_s} must be in (0, 1]"));
        }
        let ratio = 1.0 / (tick_hz * dt_s);
        let steps = ratio.round();
        // A relative tolerance, so that 1/(10 × 0.05) = 1.9999999999999996 counts as 2.
        if steps < 1.0 || (ratio - steps).abs() > 1e-9 * steps || steps > u32::MAX as f64 {
            return Err(format!(
                "a tick (1/tick_hz = {} s) must be a whole number (≥ 1) of dt_s = {dt_s} s \
                 integrator steps, but it is {ratio:.6} steps",
                1.0 / tick_hz
            ));
        }
        let steps_per_tick = steps as u32;
        Ok(TickSchedule {
            steps_per_tick,
            dt_s,
            period: Duration::from_secs_f64(steps_per_tick as f64 * dt_s),
        })
    }

    pub fn steps_per_tick(&self) -> u32 {
        self.steps_per_tick
    }

    pub fn dt_s(&self) -> f64 {
        self.dt_s
    }

    /// Sim time advanced by one tick, seconds.
    pub fn tick_s(&self) -> f64 {
        self.steps_per_tick as f64 * self.dt_s
    }

    /// Wall-clock length of a tick.
    pub fn period(&self) -> Duration {
        self.period
    }

    /// Sim time at the end of `tick` (tick 0 is the initial state at 0 s).
    pub fn sim_time_s(&self, tick: u64) -> f64 {
        (tick as f64 * self.steps_per_tick as f64) * self.dt_s
    }

    /// When `tick` is due, for a session whose tick 0 was produced at `start`.
    pub fn deadline(&self, start: Instant, tick: u64) -> Instant {
        let nanos = self.period.as_nanos().saturating_mul(tick as u128);
        start + Duration::from_nanos(u64::try_from(nanos).unwrap_or(u64::MAX))
    }

    /// How late a tick that starts at `now` is, if later than scheduling jitter explains.
    ///
    /// A thread woken at its deadline always starts a little after it; only lateness
    /// beyond a tenth of a tick means the loop is falling behind.
    pub fn lateness(&self, deadline: Instant, now: Instant) -> Option<Duration> {
        let late = now.checked_duration_since(deadline)?;
        (late > self.period / 10).then_some(late)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_rate_is_two_steps() {
        let s = TickSchedule::new(10.0, 0.05).unwrap();
        assert_eq!(s.steps_per_tick(), 2);
        assert_eq!(s.period(), Duration::from_millis(100));
        assert!((s.tick_s() - 0.1).abs() < 1e-15);
    }

    #[test]
    fn other_whole_ratios() {
        assert_eq!(TickSchedule::new(20.0, 0.05).unwrap().steps_per_tick(), 1);
        assert_eq!(TickSchedule::new(1.0, 0.05).unwrap().steps_per_tick(), 20);
        assert_eq!(TickSchedule::new(4.0, 0.025).unwrap().steps_per_tick(), 10);
        assert_eq!(TickSchedule::new(50.0, 0.01).unwrap().steps_per_tick(), 2);
    }

    #[test]
    fn fractional_or_sub_step_ticks_are_refused() {
        assert!(TickSchedule::new(7.0, 0.05).is_err());
        assert!(TickSchedule::new(30.0, 0.05).is_err()); // shorter than one step
        assert!(TickSchedule::new(0.0, 0.05).is_err());
        assert!(TickSchedule::new(-1.0, 0.05).is_err());
        assert!(TickSchedule::new(f64::NAN, 0.05).is_err());
        assert!(TickSchedule::new(10.0, 0.0).is_err());
        assert!(TickSchedule::new(10.0, f64::INFINITY).is_err());
    }

    #[test]
    fn sim_time_lies_on_the_step_grid() {
        let s = TickSchedule::new(10.0, 0.05).unwrap();
        assert_eq!(s.sim_time_s(0), 0.0);
        // Exactly the time of the 2 × 36000th step, with no accumulated rounding.
        assert_eq!(s.sim_time_s(36_000), 72_000.0 * 0.05);
        assert_eq!(s.sim_time_s(3), 6.0 * 0.05);
    }

    #[test]
    fn deadlines_are_offsets_from_the_start() {
        let s = TickSchedule::new(10.0, 0.05).unwrap();
        let t0 = Instant::now();
        assert_eq!(s.deadline(t0, 0), t0);
        assert_eq!(s.deadline(t0, 25) - t0, Duration::from_millis(2500));
    }

    #[test]
    fn lateness_ignores_jitter() {
        let s = TickSchedule::new(10.0, 0.05).unwrap();
        let d = Instant::now();
        assert_eq!(s.lateness(d, d), None);
        assert_eq!(s.lateness(d + Duration::from_millis(5), d), None);
        assert_eq!(s.lateness(d, d + Duration::from_millis(5)), None);
        assert_eq!(
            s.lateness(d, d + Duration::from_millis(30)),
            Some(Duration::from_millis(30))
        );
    }
}
