//! A compiled ship model: the data of a [`ShipSpec`] turned into the constants the force
//! formulas need, and the derivative function the integrator calls.

use super::actuators::Actuators;
use super::kinematics::{Helm, Motion};
use super::paper::{Forces, PaperModel};
use super::spec::{Family, ShipSpec, SpecError};
use super::standard::StandardModel;
use super::state::Environment;
use super::wind::WindModel;

#[derive(Debug, Clone, PartialEq)]
enum Hydro {
    Paper(PaperModel),
    Standard(StandardModel),
}

/// One ship type, ready to integrate. Many ships share one model.
#[derive(Debug, Clone, PartialEq)]
pub struct ShipModel {
    pub spec: ShipSpec,
    pub actuators: Actuators,
    hydro: Hydro,
    wind: Option<WindModel>,
}

/// Index of each component in the integrated vector `[x, y, ψ, u, v, r]`.
pub const STATE_LEN: usize = 6;

impl ShipModel {
    pub fn new(spec: ShipSpec) -> Result<Self, SpecError> {
        spec.validate()?;
        let hydro = match &spec.hydro {
            Family::Paper(c) => {
                Hydro::Paper(PaperModel::new(&spec.particulars, c, &spec.low_speed))
            }
            Family::MmgStandard(c) => {
                Hydro::Standard(StandardModel::new(&spec.particulars, c, &spec.low_speed))
            }
        };
        let wind = spec
            .windage
            .as_ref()
            .map(|w| WindModel::new(w, spec.particulars.beam_m));
        Ok(ShipModel {
            actuators: Actuators::from_limits(&spec.limits),
            spec,
            hydro,
            wind,
        })
    }

    pub fn id(&self) -> &str {
        &self.spec.id
    }

    pub fn length_m(&self) -> f64 {
        self.spec.particulars.length_m
    }

    /// `paper` or `mmg-standard`.
    pub fn family(&self) -> &'static str {
        match self.hydro {
            Hydro::Paper(_) => "paper",
            Hydro::Standard(_) => "mmg-standard",
        }
    }

    /// Which point of the ship the state's position and velocities refer to.
    pub fn reference_point(&self) -> &'static str {
        match self.hydro {
            Hydro::Paper(_) => "centre of gravity",
            Hydro::Standard(_) => "midship",
        }
    }

    /// The wind's force on the ship (`None` without windage or wind): the apparent wind is
    /// the true wind less the ship's velocity over the ground, in body axes.
    #[inline]
    pub fn wind_forces(
        &self,
        u: f64,
        v: f64,
        sin_psi: f64,
        cos_psi: f64,
        env: &Environment,
    ) -> Option<Forces> {
        let wind = self.wind.as_ref()?;
        if env.wind_north_mps == 0.0 && env.wind_east_mps == 0.0 {
            return None;
        }
        let air_n = env.wind_north_mps - env.current_north_mps;
        let air_e = env.wind_east_mps - env.current_east_mps;
        let w_x = air_n * cos_psi + air_e * sin_psi - u;
        let w_y = -air_n * sin_psi + air_e * cos_psi - v;
        let f = wind.forces(w_x, w_y);
        Some(Forces {
            x: f.x,
            y: f.y,
            n: f.n,
        })
    }

    /// Hydrodynamic forces (X, Y, N) for through-water velocities and actuator positions.
    pub fn forces(&self, u: f64, v: f64, r: f64, delta: f64, n: f64) -> Forces {
        match &self.hydro {
            Hydro::Paper(m) => m.forces(u, v, r, delta, n),
            Hydro::Standard(m) => m.forces(u, v, r, delta, n),
        }
    }

    /// d/dt of `[x, y, ψ, u, v, r]` for rudder angle `delta` and revolutions `n`.
    pub fn derivatives(
        &self,
        s: &[f64; STATE_LEN],
        delta: f64,
        n: f64,
        env: &Environment,
    ) -> [f64; STATE_LEN] {
        self.derivatives_at(s, libm::sincos(s[2]), &Helm::new(delta), n, env)
    }

    /// [`Self::derivatives`] with the heading's sine and cosine and the rudder's given,
    /// which the integrator computes more cheaply than one call per stage.
    #[inline]
    pub fn derivatives_at(
        &self,
        s: &[f64; STATE_LEN],
        (sin_psi, cos_psi): (f64, f64),
        helm: &Helm,
        n: f64,
        env: &Environment,
    ) -> [f64; STATE_LEN] {
        let [_, _, _, u, v, r] = *s;
        let motion = Motion::new(u, v, r);
        let external = self.wind_forces(u, v, sin_psi, cos_psi, env);
        let acc = match &self.hydro {
            Hydro::Paper(m) => m.accelerations(&motion, helm, n, external.as_ref()),
            Hydro::Standard(m) => m.accelerations(&motion, helm, n, external.as_ref()),
        };
        [
            u * cos_psi - v * sin_psi + env.current_north_mps,
            u * sin_psi + v * cos_psi + env.current_east_mps,
            r,
            acc[0],
            acc[1],
            acc[2],
        ]
    }
}
