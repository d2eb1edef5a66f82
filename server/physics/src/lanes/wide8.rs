//! The lane code compiled a second time at eight lanes, for the 512-bit registers of
//! AVX-512: a fleet steps eight ships at a time where the CPU has them
//! ([`crate::lanes::cpu`]).
//!
//! These are the same source files as the four-lane code, included again by path with
//! `width8.rs` for `width4.rs`: the width is the only difference, so the operations of a
//! lane, and therefore its bits, are the same in either copy (lanes never mix, see
//! [`crate::lanes::simd`]). The constant records are shared; their lane forms are the
//! same generic types at the other width ([`consts`]). What the fleet does not call at
//! this width (the single-ship step's helpers) is compiled but unused here.
#![allow(dead_code)]
// Each file below is also a module of `crate::lanes`: loading it twice is the point.
#![allow(clippy::duplicate_mod)]

#[path = "width8.rs"]
mod width;

#[path = "lane.rs"]
pub mod lane;

#[path = "simd.rs"]
pub mod simd;

#[path = "lane_math.rs"]
pub mod lane_math;

#[path = "shaft.rs"]
pub mod shaft;

#[path = "batch.rs"]
pub mod batch;

#[path = "batch_step.rs"]
pub mod batch_step;

#[path = "group.rs"]
pub(crate) mod group;

pub use super::cpu;

/// The shared constant records and their lane forms at eight lanes.
pub mod consts {
    pub use crate::lanes::consts::{
        flag, FourierConsts, GearConsts, HydroConsts, LaneVec, ModelConsts, PaperConsts,
        PropConsts, StandardConsts, WindConsts, FOURIER_TERMS,
    };

    use super::lane::F;
    pub type GearLanes = crate::lanes::consts::GearLanes<F>;
    pub type PaperLanes = crate::lanes::consts::PaperLanes<F>;
    pub type StandardLanes = crate::lanes::consts::StandardLanes<F>;
    pub type WindLanes = crate::lanes::consts::WindLanes<F>;
    pub type PropLanes = crate::lanes::consts::PropLanes<F>;
    pub type FourierLanes = crate::lanes::consts::FourierLanes<F>;
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use crate::lanes::fleet::Sampler;
    use crate::{Controls, Environment, ExternalForce, ShipModel, ShipSpec, ShipState};

    /// 21 ships of the four presets, interleaved (groups gather mixed models, the last
    /// group of each family is padded), every fourth with an external force, one whose
    /// orders blow it up, rudders and engines ordered at staggered times and held long
    /// enough that some lanes of a group settle while others still move: stepped eight to
    /// a group (the AVX-512 copy where the CPU has it,
    /// else the eight-lane portable copy) and four to a group (AVX2 or portable), the same
    /// bits and the same frozen ships after every call.
    #[test]
    fn eight_lanes_and_four_lanes_give_the_same_bits() {
        println!(
            "eight-lane copy: {}",
            if super::width::runs_vector() {
                "AVX-512"
            } else {
                "portable (this CPU has no AVX-512, so the AVX-512 copy was not run)"
            }
        );
        let presets = [
            include_str!("../../../../config/ships/esso-osaka-3m.toml"),
            include_str!("../../../../config/ships/kvlcc2-l7.toml"),
            include_str!("../../../../config/ships/esso-osaka.toml"),
            include_str!("../../../../config/ships/kvlcc2.toml"),
        ]
        .map(|t| {
            let spec: ShipSpec = toml::from_str(t).expect("preset parses");
            Arc::new(ShipModel::new(spec).expect("valid"))
        });
        const N: usize = 21;
        let models: Vec<Arc<ShipModel>> = (0..N).map(|i| presets[i % 4].clone()).collect();
        let start: Vec<ShipState> = (0..N)
            .map(|i| ShipState {
                psi_rad: 0.37 * i as f64,
                u_mps: (0.3 + 0.05 * (i % 5) as f64) * models[i].length_m().sqrt(),
                rps: models[i].spec.approach.rps * [1.0, 0.6, -0.4][i % 3],
                ..ShipState::default()
            })
            .collect();
        let external: Vec<ExternalForce> = (0..N)
            .map(|i| {
                if i % 4 == 1 {
                    ExternalForce {
                        x_n: 2.0e4 * i as f64,
                        y_n: -3.0e4,
                        n_nm: 1.5e6,
                    }
                } else {
                    ExternalForce::ZERO
                }
            })
            .collect();
        let env = Sampler::Uniform(Environment {
            current_north_mps: 0.3,
            current_east_mps: -0.2,
            wind_north_mps: -8.0,
            wind_east_mps: 5.0,
        });
        let (mut s8, mut s4) = (start.clone(), start);
        let (mut f8, mut f4) = (vec![false; N], vec![false; N]);
        for call in 0..240 {
            let controls: Vec<Controls> = (0..N)
                .map(|i| Controls {
                    rudder_order_rad: f64::to_radians(
                        [35.0, -20.0, 10.0, 0.0][((call + 7 * i) / 60 + i) % 4],
                    ),
                    rps_order: if call == 200 && i == 9 {
                        f64::NAN
                    } else {
                        models[i].spec.approach.rps
                            * [1.0, -0.8, 0.3, 0.0][((call + 11 * i) / 90 + i) % 4]
                    },
                })
                .collect();
            let (mut n8, mut n4) = (Vec::new(), Vec::new());
            let dt = crate::DEFAULT_DT_S;
            let skip = [];
            super::group::step_chunk(
                &models, &mut s8, &controls, &mut f8, &skip, &external, &env, dt, 5, 0, &mut n8,
            );
            crate::lanes::group::step_chunk(
                &models, &mut s4, &controls, &mut f4, &skip, &external, &env, dt, 5, 0, &mut n4,
            );
            n8.sort_unstable();
            n4.sort_unstable();
            assert_eq!(n8, n4, "call {call}: newly frozen");
            assert_eq!(f8, f4, "call {call}: frozen");
            for i in 0..N {
                let bits = |s: &ShipState| {
                    [
                        s.x_m,
                        s.y_m,
                        s.psi_rad,
                        s.u_mps,
                        s.v_mps,
                        s.r_radps,
                        s.rudder_rad,
                        s.rps,
                    ]
                    .map(f64::to_bits)
                };
                assert_eq!(bits(&s8[i]), bits(&s4[i]), "call {call}, ship {i}");
                assert_eq!(s8[i].engine, s4[i].engine, "call {call}, ship {i}'s engine");
            }
        }
        assert_eq!(
            f8.iter().filter(|&&f| f).count(),
            1,
            "the NaN order froze ship 9"
        );
        assert!(f8[9]);
    }
}
