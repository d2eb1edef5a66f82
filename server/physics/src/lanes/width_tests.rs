//! The fleet's lane widths against each other: the sixteen-lane copy
//! ([`crate::lanes::wide16`], AVX-512), the eight-lane copy ([`crate::lanes::wide8`],
//! AVX2) and the four-lane code ([`crate::lanes`], portable where the process is held to
//! it) step the same ships to the same bits. Where the CPU lacks a copy's features the
//! portable form of that width runs, and the test prints which ran.

use std::sync::Arc;

use crate::lanes::fleet::Sampler;
use crate::{Controls, Environment, ExternalForce, ShipModel, ShipSpec, ShipState};

/// 41 ships of the four presets, interleaved (groups gather mixed models; each family has
/// a full sixteen-lane group and a padded one), every fourth with an external force, one
/// whose orders blow it up, rudders and engines ordered at staggered times and held long
/// enough that some lanes of a group settle while others still move: stepped sixteen,
/// eight and four to a group, the same bits and the same frozen ships after every call.
#[test]
fn sixteen_eight_and_four_lanes_give_the_same_bits() {
    println!(
        "sixteen-lane copy: {}",
        if super::cpu::cpu_has_avx512() {
            "AVX-512"
        } else {
            "portable (this CPU has no AVX-512, so the AVX-512 copy was not run)"
        }
    );
    println!(
        "eight-lane copy: {}",
        if super::cpu::cpu_has_avx2() {
            "AVX2"
        } else {
            "portable (this CPU has no AVX2, so the AVX2 copy was not run)"
        }
    );
    println!(
        "four-lane copy: {}",
        if super::cpu::runs_avx2() {
            "AVX2"
        } else {
            "portable"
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
    const N: usize = 41;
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
    let (mut s16, mut s8, mut s4) = (start.clone(), start.clone(), start);
    let (mut f16, mut f8, mut f4) = (vec![false; N], vec![false; N], vec![false; N]);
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
        let (mut n16, mut n8, mut n4) = (Vec::new(), Vec::new(), Vec::new());
        let dt = crate::DEFAULT_DT_S;
        let skip = [];
        super::wide16::group::step_chunk(
            &models, &mut s16, &controls, &mut f16, &skip, &external, &env, dt, 5, 0, &mut n16,
        );
        super::wide8::group::step_chunk(
            &models, &mut s8, &controls, &mut f8, &skip, &external, &env, dt, 5, 0, &mut n8,
        );
        super::group::step_chunk(
            &models, &mut s4, &controls, &mut f4, &skip, &external, &env, dt, 5, 0, &mut n4,
        );
        n16.sort_unstable();
        n8.sort_unstable();
        n4.sort_unstable();
        assert_eq!(n16, n4, "call {call}: newly frozen, 16 against 4 lanes");
        assert_eq!(n8, n4, "call {call}: newly frozen, 8 against 4 lanes");
        assert_eq!(f16, f4, "call {call}: frozen, 16 against 4 lanes");
        assert_eq!(f8, f4, "call {call}: frozen, 8 against 4 lanes");
        for i in 0..N {
            let bits = ShipState::bits;
            assert_eq!(
                bits(&s16[i]),
                bits(&s4[i]),
                "call {call}, ship {i}, 16 lanes"
            );
            assert_eq!(bits(&s8[i]), bits(&s4[i]), "call {call}, ship {i}, 8 lanes");
            assert_eq!(
                s16[i].engine, s4[i].engine,
                "call {call}, ship {i}'s engine"
            );
            assert_eq!(s8[i].engine, s4[i].engine, "call {call}, ship {i}'s engine");
        }
    }
    assert_eq!(
        f4.iter().filter(|&&f| f).count(),
        1,
        "the NaN order froze ship 9"
    );
    assert!(f4[9]);
}
