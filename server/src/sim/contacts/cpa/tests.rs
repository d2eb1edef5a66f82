//! The CPA/TCPA table's tests: a hand calculation, and tables against a brute force over
//! every pair.

use super::*;

/// The whole table of a fleet at once.
fn table(work: CpaWork) -> Cpa {
    let mut work = work;
    work.advance(usize::MAX)
        .expect("one advance over every ship finishes")
}

#[test]
fn a_hand_calculation() {
    // Own ship at the origin heading north at 5 m/s; the other 4000 m north and
    // 3000 m east, heading west at 5 m/s. d = (4000, 3000), w = (−5, −5):
    // TCPA = −(−20000 − 15000)/50 = 700 s; d + w·700 = (500, −500): CPA = 707.107 m.
    let (cpa, tcpa) = cpa_tcpa([0.0, 0.0], [5.0, 0.0], [4000.0, 3000.0], [0.0, -5.0]);
    assert!((tcpa - 700.0).abs() < 1e-9, "{tcpa}");
    assert!((cpa - 500.0 * 2f64.sqrt()).abs() < 1e-9, "{cpa}");
    // Same velocity: TCPA 0, CPA the range.
    assert_eq!(
        cpa_tcpa([0.0, 0.0], [1.0, 1.0], [3.0, 4.0], [1.0, 1.0]),
        (5.0, 0.0)
    );
}

fn at(x: f64, y: f64, psi: f64, u: f64) -> ShipState {
    ShipState {
        x_m: x,
        y_m: y,
        psi_rad: psi,
        u_mps: u,
        ..Default::default()
    }
}

#[test]
fn only_pairs_in_range_and_sorted() {
    let states = [
        at(0.0, 0.0, 0.0, 5.0),
        at(4000.0, 3000.0, -std::f64::consts::FRAC_PI_2, 5.0),
        at(50_000.0, 0.0, 0.0, 5.0),
        at(-9000.0, 0.0, 0.0, 5.0),
    ];
    let ids = ["a", "b", "far", "astern"];
    let t = table(CpaWork::start(
        &ids,
        &states,
        &[false; 4],
        9260.0,
        40,
        (7, 1.0),
        None,
    ))
    .to_table();
    let a: Vec<_> = t.of("a").map(|e| e.other.as_str()).collect();
    assert_eq!(a, ["b", "astern"]);
    let ab = t.of("a").next().unwrap();
    assert!((ab.range_m - 5000.0).abs() < 1e-9);
    assert!((ab.tcpa_s - 700.0).abs() < 1e-6, "{}", ab.tcpa_s);
    assert_eq!(t.of("far").count(), 0);
    assert_eq!(t.of("b").count(), 1);
    // The ship astern at the same speed: range and CPA 9000, TCPA 0.
    let astern = t.of("astern").next().unwrap();
    assert_eq!((astern.cpa_m, astern.tcpa_s), (9000.0, 0.0));
    // Ordered by id, then CPA.
    let ids: Vec<_> = t.entries.iter().map(|e| e.id.as_str()).collect();
    assert_eq!(ids, ["a", "a", "astern", "b"]);
    assert_eq!((t.tick, t.max_targets), (7, 40));
}

/// Brute force: every other ship taking part within range, nearest `cap` by (range²,
/// index), as ids in id order.
fn nearest(
    states: &[ShipState],
    ids: &[&str],
    skip: &[bool],
    i: usize,
    range: f64,
    cap: usize,
) -> Vec<String> {
    let mut near: Vec<(f64, usize)> = (0..states.len())
        .filter(|&j| j != i && !skip[j] && !skip[i])
        .map(|j| {
            let (dx, dy) = (states[j].x_m - states[i].x_m, states[j].y_m - states[i].y_m);
            (dx * dx + dy * dy, j)
        })
        .filter(|&(d2, _)| d2 <= range * range)
        .collect();
    near.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    near.truncate(cap);
    let mut want: Vec<String> = near.iter().map(|&(_, j)| ids[j].to_owned()).collect();
    want.sort_unstable();
    want
}

fn targets_of(table: &Cpa, id: &str) -> Vec<String> {
    let mut got: Vec<String> = table
        .reply(id)
        .targets
        .into_iter()
        .map(|t| t.other)
        .collect();
    got.sort_unstable();
    got
}

/// On a square lattice many candidates are exactly as far as each other, so the
/// `max_targets` nearest end inside a ring of equal ranges: the kept ones are those
/// with the lower fleet index, as the brute force picks them, for every own ship.
#[test]
fn ties_in_range_are_broken_by_fleet_index_for_every_ship() {
    let side = 15;
    let n = side * side;
    // Fleet indices shuffled over the lattice, so index order is not grid order.
    let states: Vec<ShipState> = (0..n)
        .map(|i| {
            let k = (i * 97) % n;
            let (r, c) = ((k / side) as f64, (k % side) as f64);
            at(r * 100.0, c * 100.0, i as f64 * 0.11, 2.0 + (i % 3) as f64)
        })
        .collect();
    let ids: Vec<String> = (0..n).map(|i| format!("t{i:03}")).collect();
    let refs: Vec<&str> = ids.iter().map(String::as_str).collect();
    let range = 350.0;
    // 4 at 100 m, 4 at 141 m, 4 at 200 m, 8 at 224 m: 10 cuts the 224 m ring.
    for cap in [1, 6, 10, 40] {
        let work = CpaWork::start(&refs, &states, &[false; 225], range, cap, (1, 1.0), None);
        let whole = table(work);
        for i in 0..n {
            let want = nearest(&states, &refs, &[false; 225], i, range, cap as usize);
            assert_eq!(
                targets_of(&whole, refs[i]),
                want,
                "ship {i}, max_targets {cap}"
            );
            let reply = whole.reply(refs[i]);
            assert!(reply.targets.windows(2).all(|w| {
                w[0].cpa_m < w[1].cpa_m || (w[0].cpa_m == w[1].cpa_m && w[0].other < w[1].other)
            }));
        }
    }
}

/// The next table starts each ship's look from the last one's farthest target: it is
/// the table made without the last, bit for bit, whether the ships have closed (the
/// hint holds), spread apart beyond the margin (fewer than `max_targets` within it:
/// the whole range is looked over) or changed places in the fleet.
#[test]
fn a_table_made_from_the_last_ones_reach_is_the_table_made_afresh() {
    let n = 900;
    let lattice = |spacing: f64, shift: usize| -> Vec<ShipState> {
        (0..n)
            .map(|i| {
                let k = (i + shift) % n;
                let (r, c) = ((k / 30) as f64, (k % 30) as f64);
                at(
                    r * spacing + c * 3.0,
                    c * spacing,
                    i as f64 * 0.37,
                    3.0 + (i % 5) as f64,
                )
            })
            .collect()
    };
    let ids: Vec<String> = (0..n).map(|i| format!("s{i:04}")).collect();
    let refs: Vec<&str> = ids.iter().map(String::as_str).collect();
    let (range, cap) = (3000.0, 12);
    let skip = vec![false; n];
    let first = table(CpaWork::start(
        &refs,
        &lattice(300.0, 0),
        &skip,
        range,
        cap,
        (1, 1.0),
        None,
    ));
    assert!(first.kept_d2.iter().filter(|d| d.is_finite()).count() > 800);
    for (spacing, shift) in [(290.0, 0), (300.0, 0), (700.0, 0), (300.0, 31)] {
        let states = lattice(spacing, shift);
        let hinted = table(CpaWork::start(
            &refs,
            &states,
            &skip,
            range,
            cap,
            (2, 2.0),
            Some(&first),
        ));
        let afresh = table(CpaWork::start(
            &refs,
            &states,
            &skip,
            range,
            cap,
            (2, 2.0),
            None,
        ));
        let json = |c: &Cpa| serde_json::to_string(&c.table(&|_, _| true)).unwrap();
        assert_eq!(
            json(&hinted),
            json(&afresh),
            "spacing {spacing}, shift {shift}"
        );
        assert_eq!(hinted.kept_d2.len(), afresh.kept_d2.len());
        for i in [0, 1, 450, 899] {
            let want = nearest(&states, &refs, &skip, i, range, cap as usize);
            assert_eq!(
                targets_of(&hinted, refs[i]),
                want,
                "ship {i}, spacing {spacing}"
            );
        }
    }
}

#[test]
fn a_table_written_over_an_old_one_is_the_table_made_afresh() {
    let n = 400;
    let fleet = |spacing: f64, turn: f64| -> Vec<ShipState> {
        (0..n)
            .map(|i| {
                let (r, c) = ((i / 20) as f64, (i % 20) as f64);
                at(
                    r * spacing,
                    c * spacing,
                    turn + i as f64 * 0.11,
                    4.0 + (i % 3) as f64,
                )
            })
            .collect()
    };
    let ids: Vec<String> = (0..n).map(|i| format!("w{:03}", (i * 7) % n)).collect();
    let refs: Vec<&str> = ids.iter().map(String::as_str).collect();
    let skip: Vec<bool> = (0..n).map(|i| i % 37 == 0).collect();
    let (range, cap) = (2500.0, 9);
    let start = |states: &[ShipState], tick: u64| {
        CpaWork::start(&refs, states, &skip, range, cap, (tick, tick as f64), None)
    };
    // The old table is larger than the new (closer ships, more targets) and then smaller.
    let mut old = table(start(&fleet(150.0, 0.0), 1));
    for (k, spacing) in [1400.0, 100.0, 2000.0].into_iter().enumerate() {
        let states = fleet(spacing, k as f64);
        let tick = 2 + k as u64;
        let old_len = old.len();
        // Given the old table at the start, or after some ships' targets were made.
        let mut work = start(&states, tick);
        if k == 1 {
            assert!(work.advance(150).is_none());
        }
        work.adopt(old);
        assert!(work.adopted());
        let over = table(work);
        let afresh = table(start(&states, tick));
        let json = |c: &Cpa| serde_json::to_string(&c.table(&|_, _| true)).unwrap();
        assert_eq!(json(&over), json(&afresh), "spacing {spacing}");
        assert_ne!(over.len(), old_len, "the fleet changed its table's size");
        assert_eq!(over.kept_d2.len(), afresh.kept_d2.len());
        assert!(over
            .kept_d2
            .iter()
            .zip(&afresh.kept_d2)
            .all(|(a, b)| a.to_bits() == b.to_bits()));
        assert_eq!(over.by_id, afresh.by_id, "spacing {spacing}");
        for id in &refs {
            assert_eq!(over.reply(id), afresh.reply(id), "{id}, spacing {spacing}");
        }
        old = over;
    }
}

/// A dense fleet: each ship keeps its nearest `max_targets`, the same ones a brute
/// force over every pair picks; the reply and the table agree; the work spread over
/// ticks gives the table made at once, bit for bit.
#[test]
fn the_nearest_targets_of_a_dense_fleet_in_slices() {
    let n = 900;
    let states: Vec<ShipState> = (0..n)
        .map(|i| {
            let (r, c) = ((i / 30) as f64, (i % 30) as f64);
            at(
                r * 310.0 + c * 7.0,
                c * 290.0,
                i as f64 * 0.37,
                3.0 + (i % 5) as f64,
            )
        })
        .collect();
    let ids: Vec<String> = (0..n)
        .map(|i| format!("s{:04}", (i * 7919) % 10_000))
        .collect();
    let refs: Vec<&str> = ids.iter().map(String::as_str).collect();
    let mut skip = vec![false; n];
    skip[17] = true;
    let range = 2000.0;
    let whole = table(CpaWork::start(
        &refs,
        &states,
        &skip,
        range,
        12,
        (3, 4.0),
        None,
    ));
    let mut work = CpaWork::start(&refs, &states, &skip, range, 12, (3, 4.0), None);
    let mut calls = 1;
    let sliced = loop {
        match work.advance(100) {
            Some(t) => break t,
            None => calls += 1,
        }
    };
    assert_eq!(calls, 9);
    let whole_json = serde_json::to_string(&whole.table(&|_, _| true)).unwrap();
    assert_eq!(
        whole_json,
        serde_json::to_string(&sliced.table(&|_, _| true)).unwrap()
    );
    // The view serialises exactly as the wire type does.
    let wire = whole.to_table();
    assert_eq!(whole_json, serde_json::to_string(&wire).unwrap());
    assert!(wire.entries.len() > 12 * 800, "{}", wire.entries.len());
    for i in [0usize, 17, 450, 899] {
        let want = nearest(&states, &refs, &skip, i, range, 12);
        assert_eq!(targets_of(&whole, refs[i]), want, "ship {i}");
        let reply = whole.reply(refs[i]);
        assert!(reply.targets.windows(2).all(|w| w[0].cpa_m <= w[1].cpa_m));
        let from_table: Vec<&str> = wire.of(refs[i]).map(|e| e.other.as_str()).collect();
        let in_reply: Vec<&str> = reply.targets.iter().map(|t| t.other.as_str()).collect();
        assert_eq!(from_table, in_reply);
    }
    assert!(whole.reply(refs[17]).targets.is_empty());
    assert!(whole.reply("nobody").targets.is_empty());
    // A filtered view lists only the ships it picks.
    let one = serde_json::to_value(whole.table(&|_, id| id == refs[3])).unwrap();
    let entries = one["entries"].as_array().unwrap();
    assert_eq!(entries.len(), 12);
    assert!(entries.iter().all(|e| e["id"] == refs[3]));
}
