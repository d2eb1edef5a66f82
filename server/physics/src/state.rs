//! The state a ship carries from step to step, the orders it is given, and the water and
//! air around it.

/// Kinematic and actuator state of one ship.
///
/// Earth axes: x north, y east, heading ψ clockwise from north. Body axes: x forward,
/// y starboard, z down. `u` and `v` are velocities *through the water* at the model's
/// origin (the CG for the paper's model, midship for the MMG standard model); the ground
/// velocity adds the current.
///
/// With the `serde` feature it serializes as its field names (`x_m`, `y_m`, `psi_rad`,
/// `u_mps`, `v_mps`, `r_radps`, `rudder_rad`, `rps`): the keys of the recorded
/// `create_ship` and `place_ship` events, which must never change.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ShipState {
    pub x_m: f64,
    pub y_m: f64,
    /// Heading, radians, not wrapped: a ship that has turned twice shows 4π, which keeps
    /// heading histories continuous for manoeuvre metrics. Wrap it for display.
    pub psi_rad: f64,
    pub u_mps: f64,
    pub v_mps: f64,
    pub r_radps: f64,
    /// Actual rudder angle, positive to starboard.
    pub rudder_rad: f64,
    /// Actual propeller revolutions per second, negative astern.
    pub rps: f64,
    /// The engine's phase in its reversal sequence, for a ship file with an `[engine]`
    /// table (docs/engine.md): part of the state because the next step depends on it.
    /// `None` for a ship without one, and for an engine ship that has not been stepped
    /// yet, which starts running in the direction of its revolutions. Serialized as
    /// `engine` only when present, so the recorded state of a ship without an engine
    /// keeps exactly its old keys.
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub engine: Option<crate::engine::EngineState>,
}

impl ShipState {
    pub fn is_finite(&self) -> bool {
        self.integrated().iter().all(|x| x.is_finite())
            && self.engine.is_none_or(|e| e.phase_s.is_finite())
    }

    /// The eight values the integrator advances (positions, heading, velocities, rudder,
    /// revolutions), in field order.
    pub fn integrated(&self) -> [f64; 8] {
        [
            self.x_m,
            self.y_m,
            self.psi_rad,
            self.u_mps,
            self.v_mps,
            self.r_radps,
            self.rudder_rad,
            self.rps,
        ]
    }

    /// The bits of [`ShipState::integrated`]: what "the same bits" means where two ways
    /// of stepping a ship are compared (the lane widths and copies, a lone ship against a
    /// fleet).
    pub fn bits(&self) -> [u64; 8] {
        self.integrated().map(f64::to_bits)
    }

    /// Speed through the water.
    pub fn speed_mps(&self) -> f64 {
        (self.u_mps * self.u_mps + self.v_mps * self.v_mps).sqrt()
    }
}

/// What the bridge has ordered. The actuators move toward these at their rated rates.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Controls {
    pub rudder_order_rad: f64,
    pub rps_order: f64,
}

/// The surroundings of one ship over one step (sampled from an
/// [`crate::environment::EnvironmentField`]).
///
/// The current is taken constant over a step, so the relative-velocity formulation
/// reduces to integrating the through-water velocities with the unchanged MMG equations
/// and adding the current to the position rate (docs/physics.md §7.2). The wind acts through
/// the apparent wind, the true wind less the ship's velocity over the ground.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Environment {
    /// Current velocity, the direction it sets toward, north component.
    pub current_north_mps: f64,
    pub current_east_mps: f64,
    /// True wind velocity, the direction it blows toward, north component.
    pub wind_north_mps: f64,
    pub wind_east_mps: f64,
}

/// A force from outside the ship's own hull, propeller, rudder and wind, in its body axes
/// at the model's origin, held for a whole step: the forces of confined water (a bank, a
/// passing ship) that the caller computes from where everything is. Zero leaves a ship's
/// step bit for bit as without it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ExternalForce {
    /// Surge force, N (forward positive).
    pub x_n: f64,
    /// Sway force, N (to starboard positive).
    pub y_n: f64,
    /// Yaw moment, N·m (bow to starboard positive).
    pub n_nm: f64,
}

impl ExternalForce {
    pub const ZERO: ExternalForce = ExternalForce {
        x_n: 0.0,
        y_n: 0.0,
        n_nm: 0.0,
    };

    /// Whether every component is zero (either sign).
    pub fn is_zero(&self) -> bool {
        self.x_n == 0.0 && self.y_n == 0.0 && self.n_nm == 0.0
    }

    /// The sum of two forces (e.g. ship–ship and bank), component by component.
    #[must_use]
    pub fn plus(self, other: ExternalForce) -> ExternalForce {
        ExternalForce {
            x_n: self.x_n + other.x_n,
            y_n: self.y_n + other.y_n,
            n_nm: self.n_nm + other.n_nm,
        }
    }
}

impl Environment {
    pub const CALM: Environment = Environment {
        current_north_mps: 0.0,
        current_east_mps: 0.0,
        wind_north_mps: 0.0,
        wind_east_mps: 0.0,
    };
}
