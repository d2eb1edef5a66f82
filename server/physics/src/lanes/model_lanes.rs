//! A model's constants in lanes, what the step reads of the ships of a lane group: their
//! family's hull and rudder constants, gear, windage, four-quadrant propeller and torque
//! envelope ([`crate::lanes::consts`]), and the constants of an engine running ahead.
//! Made once per model and width (splatted, [`crate::ShipModel::lanes`]) or gathered for a
//! group of several models; the formulas that read them are in [`crate::lanes::batch`].

use super::consts::{
    EnvelopeLanes, FourierLanes, GearLanes, HydroConsts, ModelConsts, PaperLanes, PropLanes,
    StandardLanes, WindLanes,
};
use super::shaft::EngineLanes;
use super::simd::LANES;
use crate::engine::EngineSpec;

/// The constants of four ships of one family.
#[derive(Debug, Clone, Copy)]
pub struct ModelLanes {
    pub gear: GearLanes,
    pub wind: WindLanes,
    pub hydro: HydroLanes,
    pub prop: PropLanes,
    pub fourier: FourierLanes,
    pub envelope: EnvelopeLanes,
    /// The engine's constants running ahead at its full torque limit, splatted once with
    /// the model ([`EngineLanes::running_ahead_constants`]): what
    /// [`EngineLanes::prepare`] gives the usual group, its set points aside, without
    /// folding them again every step. `None` without an engine, and for lanes gathered
    /// from several models (which prepare lane by lane).
    pub engine: Option<EngineLanes>,
}

#[derive(Debug, Clone, Copy)]
pub enum HydroLanes {
    Paper(PaperLanes),
    Standard(StandardLanes),
}

impl ModelLanes {
    /// All four lanes from one model.
    pub fn splat(m: &ModelConsts) -> Self {
        ModelLanes {
            gear: GearLanes::splat(&m.gear),
            wind: WindLanes::splat(&m.wind),
            hydro: match &m.hydro {
                HydroConsts::Paper(p) => HydroLanes::Paper(PaperLanes::splat(p)),
                HydroConsts::Standard(s) => HydroLanes::Standard(StandardLanes::splat(s)),
            },
            prop: PropLanes::splat(&m.prop),
            fourier: FourierLanes::splat(&m.fourier),
            envelope: EnvelopeLanes::splat(&m.envelope),
            engine: None,
        }
    }

    /// The same with the engine's steady constants ([`ModelLanes::engine`]) of `spec`.
    pub fn with_engine(mut self, spec: Option<&EngineSpec>) -> Self {
        self.engine = spec.map(EngineLanes::running_ahead_constants);
        self
    }

    /// Lane `i` from `m[i]`; the lanes must be of one family (the caller groups them).
    pub fn gather(m: [&ModelConsts; LANES]) -> Self {
        let mixed = || -> ! { panic!("a lane group mixes model families") };
        let hydro = match &m[0].hydro {
            HydroConsts::Paper(_) => {
                HydroLanes::Paper(PaperLanes::gather(&m.map(|m| match &m.hydro {
                    HydroConsts::Paper(p) => p,
                    HydroConsts::Standard(_) => mixed(),
                })))
            }
            HydroConsts::Standard(_) => {
                HydroLanes::Standard(StandardLanes::gather(&m.map(|m| match &m.hydro {
                    HydroConsts::Standard(s) => s,
                    HydroConsts::Paper(_) => mixed(),
                })))
            }
        };
        ModelLanes {
            gear: GearLanes::gather(&m.map(|m| &m.gear)),
            wind: WindLanes::gather(&m.map(|m| &m.wind)),
            hydro,
            prop: PropLanes::gather(&m.map(|m| &m.prop)),
            fourier: FourierLanes::gather(&m.map(|m| &m.fourier)),
            envelope: EnvelopeLanes::gather(&m.map(|m| &m.envelope)),
            engine: None,
        }
    }
}
