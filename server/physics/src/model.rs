//! A compiled ship model: the data of a [`ShipSpec`] turned into the constants the force
//! formulas need, and the derivative function.
//!
//! [`ShipModel::forces`] and [`ShipModel::derivatives`] run the batched code
//! ([`crate::lanes::batch`]) with the ship in every lane, as the integrator does, so that the
//! equilibrium search and the tests see the numbers the simulation integrates. The scalar
//! formulation survives as [`ShipModel::scalar_derivatives_at`], the oracle of the tests
//! and the baseline of the benchmark.

use std::sync::OnceLock;

use super::actuators::Actuators;
use super::forces::Forces;
use super::four_quadrant::{set_by_id, FourQuadrantPropeller, TorqueEnvelope};
use super::kinematics::{Helm, Motion};
use super::lanes::batch::{self, EnvLanes, HelmLanes, ModelLanes, MotionLanes, StageInputs};
use super::lanes::consts::{
    EnvelopeConsts, FourierConsts, HydroConsts, ModelConsts, PropConsts, WindConsts,
};
use super::lanes::simd::splat;
use super::paper::PaperModel;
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
#[derive(Debug, Clone)]
pub struct ShipModel {
    pub spec: ShipSpec,
    pub actuators: Actuators,
    hydro: Hydro,
    wind: Option<WindModel>,
    /// The propeller over all four quadrants, for a ship file with `[propeller]`.
    four_quadrant: Option<FourQuadrantPropeller>,
    /// The batched code's constants, and the same broadcast to four lanes for the
    /// single-ship path.
    consts: ModelConsts,
    lanes: ModelLanes,
    /// Broadcast to eight lanes, for a fleet stepped by the AVX2 copy
    /// ([`crate::lanes::wide8`]), and to sixteen for the AVX-512 copy
    /// ([`crate::lanes::wide16`]): made on first use, so a process makes only the width
    /// its CPU steps with (a fleet at sixteen lanes holds ~35 KB a model).
    lanes8: OnceLock<Box<crate::lanes::wide8::batch::ModelLanes>>,
    lanes16: OnceLock<Box<crate::lanes::wide16::batch::ModelLanes>>,
}

/// Everything else in a model is computed from its spec.
impl PartialEq for ShipModel {
    fn eq(&self, other: &Self) -> bool {
        self.spec == other.spec
    }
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
        let actuators = Actuators::from_limits(&spec.limits);
        let four_quadrant = match &spec.propeller {
            None => None,
            Some(p) => {
                let set = set_by_id(&p.four_quadrant).ok_or_else(|| SpecError {
                    key: "propeller.four_quadrant".into(),
                    reason: "unknown set".into(),
                })?;
                let (k, t) = match &spec.hydro {
                    Family::Paper(c) => ([c.c1, c.c2, c.c3], c.t),
                    Family::MmgStandard(c) => ([c.k_0, c.k_1, c.k_2], c.t_p),
                };
                let pp = &spec.particulars;
                let fq = FourQuadrantPropeller::new(
                    set,
                    k,
                    pp.water_density_kgpm3,
                    t,
                    pp.propeller_diameter_m,
                    None,
                )
                .map_err(|e| SpecError {
                    key: "propeller.four_quadrant".into(),
                    reason: e.to_string(),
                })?;
                let side = p
                    .reversed_side_force
                    .as_ref()
                    .map(|sf| crate::side_force::ReversedSideForce::new(sf, pp));
                Some(fq.with_side_force(side))
            }
        };
        let consts = ModelConsts {
            prop: four_quadrant
                .as_ref()
                .map_or(PropConsts::default(), |p| p.lane_consts()),
            fourier: four_quadrant
                .as_ref()
                .map_or(FourierConsts::default(), |p| FourierConsts::of(p.series)),
            envelope: EnvelopeConsts::of(
                four_quadrant.as_ref().and_then(TorqueEnvelope::of).as_ref(),
            ),
            gear: actuators.lane_consts(),
            wind: wind
                .as_ref()
                .map_or(WindConsts::default(), |w| w.lane_consts()),
            hydro: match &hydro {
                Hydro::Paper(m) => HydroConsts::Paper(m.lane_consts()),
                Hydro::Standard(m) => HydroConsts::Standard(m.lane_consts()),
            },
        };
        let lanes = ModelLanes::splat(&consts).with_engine(spec.engine.as_ref());
        Ok(ShipModel {
            actuators,
            spec,
            hydro,
            wind,
            four_quadrant,
            lanes,
            lanes8: OnceLock::new(),
            lanes16: OnceLock::new(),
            consts,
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

    /// The propeller over all four quadrants, if the ship file has one.
    pub fn four_quadrant(&self) -> Option<&FourQuadrantPropeller> {
        self.four_quadrant.as_ref()
    }

    /// The engine, if the ship file has one.
    pub fn engine(&self) -> Option<&crate::engine::EngineSpec> {
        self.spec.engine.as_ref()
    }

    /// The revolutions of a crash stop's "full astern": the telegraph's for a ship with an
    /// engine, else the most astern order its limits accept.
    pub fn full_astern_rps(&self) -> f64 {
        self.engine()
            .map_or(self.spec.limits.rps_max_astern, |e| e.telegraph.full_astern)
    }

    /// The batched code's constants of this model.
    pub(crate) fn consts(&self) -> &ModelConsts {
        &self.consts
    }

    /// The same broadcast to four lanes (public for the benchmarks, which drive the
    /// lane step directly).
    pub fn lanes(&self) -> &ModelLanes {
        &self.lanes
    }

    /// The same broadcast to eight lanes (made on the first call).
    pub fn lanes8(&self) -> &crate::lanes::wide8::batch::ModelLanes {
        self.lanes8.get_or_init(|| {
            Box::new(
                crate::lanes::wide8::batch::ModelLanes::splat(&self.consts)
                    .with_engine(self.spec.engine.as_ref()),
            )
        })
    }

    /// The same broadcast to sixteen lanes (made on the first call).
    pub fn lanes16(&self) -> &crate::lanes::wide16::batch::ModelLanes {
        self.lanes16.get_or_init(|| {
            Box::new(
                crate::lanes::wide16::batch::ModelLanes::splat(&self.consts)
                    .with_engine(self.spec.engine.as_ref()),
            )
        })
    }

    /// Scalar reference: the wind's force on the ship (`None` without windage or wind):
    /// the apparent wind is the true wind less the ship's velocity over the ground, in
    /// body axes.
    #[inline]
    pub fn scalar_wind_forces(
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

    /// Hydrodynamic forces (X, Y, N) for through-water velocities and actuator positions
    /// (the batched code, the ship in every lane).
    pub fn forces(&self, u: f64, v: f64, r: f64, delta: f64, n: f64) -> Forces {
        let (f, _) = batch::forces_and_torque(
            &self.lanes.hydro,
            self.four_quadrant
                .as_ref()
                .map(|_| (&self.lanes.prop, &self.lanes.fourier, &self.lanes.envelope)),
            &MotionLanes::new(splat(u), splat(v), splat(r)),
            &HelmLanes::new(splat(delta)),
            splat(n),
            None,
        );
        Forces {
            x: f.x.as_array()[0],
            y: f.y.as_array()[0],
            n: f.n.as_array()[0],
        }
    }

    /// Scalar reference of [`Self::forces`].
    pub fn scalar_forces(&self, u: f64, v: f64, r: f64, delta: f64, n: f64) -> Forces {
        let (m, helm) = (Motion::new(u, v, r), Helm::new(delta));
        let fq = self.four_quadrant.as_ref();
        match &self.hydro {
            Hydro::Paper(p) => p.forces_and_torque(&m, &helm, n, fq).0,
            Hydro::Standard(s) => s.forces_and_torque(&m, &helm, n, fq).0,
        }
    }

    /// d/dt of `[x, y, ψ, u, v, r]` for rudder angle `delta` and revolutions `n` (the
    /// batched code, the ship in every lane).
    pub fn derivatives(
        &self,
        s: &[f64; STATE_LEN],
        delta: f64,
        n: f64,
        env: &Environment,
    ) -> [f64; STATE_LEN] {
        let y = s.map(splat);
        let (sin_psi, cos_psi) = y[2].sin_cos();
        let k = StageInputs {
            sin_psi,
            cos_psi,
            helm: HelmLanes::new(splat(delta)),
            n: splat(n),
        };
        batch::derivatives(&self.lanes, &y, &k, &EnvLanes::splat(env)).map(|d| d.as_array()[0])
    }

    /// Scalar reference of [`Self::derivatives`], with the heading's sine and cosine and
    /// the rudder's given.
    #[inline]
    pub fn scalar_derivatives_at(
        &self,
        s: &[f64; STATE_LEN],
        heading: (f64, f64),
        helm: &Helm,
        n: f64,
        env: &Environment,
    ) -> [f64; STATE_LEN] {
        self.scalar_derivatives_with_torque(s, heading, helm, n, env)
            .0
    }

    /// [`Self::scalar_derivatives_at`] and the propeller's torque (0 without a
    /// four-quadrant propeller), from which the reference integrates the shaft.
    #[inline]
    pub fn scalar_derivatives_with_torque(
        &self,
        s: &[f64; STATE_LEN],
        (sin_psi, cos_psi): (f64, f64),
        helm: &Helm,
        n: f64,
        env: &Environment,
    ) -> ([f64; STATE_LEN], f64) {
        let [_, _, _, u, v, r] = *s;
        let motion = Motion::new(u, v, r);
        let external = self.scalar_wind_forces(u, v, sin_psi, cos_psi, env);
        let fq = self.four_quadrant.as_ref();
        let (acc, torque) = match &self.hydro {
            Hydro::Paper(m) => m.accelerations_with(&motion, helm, n, external.as_ref(), fq),
            Hydro::Standard(m) => m.accelerations_with(&motion, helm, n, external.as_ref(), fq),
        };
        (
            [
                u * cos_psi - v * sin_psi + env.current_north_mps,
                u * sin_psi + v * cos_psi + env.current_east_mps,
                r,
                acc[0],
                acc[1],
                acc[2],
            ],
            torque,
        )
    }
}
