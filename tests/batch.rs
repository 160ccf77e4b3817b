//! Batch rollouts (`coopdmp::batch`) against the one-by-one rollouts they replace: every item
//! shares nothing with the others, so its record must be the same bits whatever the number of
//! threads and however the items fall into blocks; a failing item must be reported with its
//! index while the others finish unchanged; a bad argument must leave every item untouched.

use coopdmp::batch::{rollout_each, rollout_many, Failure, Rollable, MAX_THREADS};
use coopdmp::dmp::{
    DiscreteDmp, DiscreteParams, DiscreteShape, Execution, PeriodicDmp, PeriodicParams,
    PeriodicShape, MAX_RECORD_VALUES,
};
use coopdmp::formation::Formation;
use coopdmp::team::{Cooperation, Team, TeamRollout};
use coopdmp::{Error, Result};

/// A 2-agent x 3-DoF team whose weights, goals, starts and gains all depend on `k`: a sweep
/// where no two items give the same record.
fn team(k: usize) -> Team<DiscreteShape> {
    let kf = k as f64;
    let goals = [1.0 + 0.1 * kf, 0.0, 0.2, 1.0 + 0.1 * kf, 0.5, 0.2];
    let formation = Formation::from_positions(&goals, 3, &[(0, 1)], 1.0).unwrap();
    let dmps: Vec<DiscreteDmp> = (0..2)
        .map(|i| {
            let mut d = DiscreteDmp::new(&DiscreteParams {
                n_dims: 3,
                n_basis: 15,
                ..DiscreteParams::default()
            })
            .unwrap();
            let w: Vec<f64> = (0..45)
                .map(|j| 10.0 * ((j + 7 * i) as f64 * 0.31 + kf).sin())
                .collect();
            d.set_weights(&w).unwrap();
            let g = &goals[3 * i..3 * i + 3];
            let s = [g[0] - 1.0, g[1] + 0.05 * kf, g[2] - 0.1];
            d.reset(Some(&s), Some(g), None).unwrap();
            d
        })
        .collect();
    let coop = Cooperation {
        kappa: 2.0 + kf,
        eta: 0.5 * kf,
        sync: 0.0,
    };
    Team::new(&dmps, formation, coop, Execution::default()).unwrap()
}

fn teams(m: usize) -> Vec<Team<DiscreteShape>> {
    (0..m).map(team).collect()
}

/// Bitwise equality of two records (`==` on f64 would let -0.0 pass for 0.0).
fn same_bits(a: &TeamRollout, b: &TeamRollout) -> bool {
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    (a.n_agents, a.n_dims) == (b.n_agents, b.n_dims)
        && [
            (&a.t, &b.t),
            (&a.x, &b.x),
            (&a.v, &b.v),
            (&a.a, &b.a),
            (&a.phase, &b.phase),
            (&a.coupling, &b.coupling),
            (&a.formation_error, &b.formation_error),
        ]
        .iter()
        .all(|(p, q)| bits(p) == bits(q))
}

#[test]
fn batch_records_are_the_bits_of_one_by_one_rollouts_for_any_thread_count() {
    // M = 11 is a multiple of none of 2, 3, 7: blocks of unequal sizes.
    let m = 11;
    let sequential: Vec<TeamRollout> = teams(m)
        .iter_mut()
        .map(|t| t.rollout(1e-3, 1500).unwrap())
        .collect();
    for w in 1..m {
        assert!(
            !same_bits(&sequential[0], &sequential[w]),
            "items {w} and 0 must differ for the test to see a mix-up"
        );
    }
    for threads in [Some(1), Some(2), Some(3), Some(7), Some(64), None] {
        let mut batch = teams(m);
        let out = rollout_many(&mut batch, 1e-3, 1500, threads).unwrap();
        assert_eq!(out.len(), m);
        for (i, o) in out.iter().enumerate() {
            let r = o.as_ref().unwrap();
            assert_eq!(r.len(), 1501);
            assert!(
                same_bits(r, &sequential[i]),
                "threads {threads:?}, item {i}"
            );
        }
        // The items are left at their end state, as one-by-one rollouts leave them.
        let mut reference = teams(m);
        for t in reference.iter_mut() {
            t.rollout(1e-3, 1500).unwrap();
        }
        for (a, b) in batch.iter().zip(&reference) {
            assert_eq!(a.steps(), 1500);
            assert_eq!(a.positions(), b.positions());
            assert_eq!(a.phases(), b.phases());
        }
    }
}

#[test]
fn a_second_batch_continues_from_where_the_first_left_each_item() {
    let mut batch = teams(5);
    rollout_many(&mut batch, 1e-3, 400, Some(2)).unwrap();
    let second = rollout_many(&mut batch, 1e-3, 600, Some(3)).unwrap();
    let mut reference = teams(5);
    for (i, t) in reference.iter_mut().enumerate() {
        t.rollout(1e-3, 400).unwrap();
        let r = t.rollout(1e-3, 600).unwrap();
        assert!(same_bits(second[i].as_ref().unwrap(), &r));
        assert_eq!(r.t[0], 0.4);
    }
}

#[test]
fn step_counts_per_item_give_records_of_those_lengths() {
    let steps = [0, 1, 250, 999, 7];
    let mut batch = teams(5);
    let out = rollout_each(&mut batch, 2e-3, &steps, 1, Some(2)).unwrap();
    for (i, o) in out.iter().enumerate() {
        let r = o.as_ref().unwrap();
        assert_eq!(r.len(), steps[i] + 1);
        assert!(same_bits(r, &team(i).rollout(2e-3, steps[i]).unwrap()));
    }
}

#[test]
fn single_dmps_and_periodic_teams_batch_the_same_way() {
    let dmp = |k: usize| {
        let mut d = PeriodicDmp::new(&PeriodicParams {
            n_dims: 2,
            n_basis: 10,
            ..PeriodicParams::default()
        })
        .unwrap();
        let w: Vec<f64> = (0..20).map(|j| (j as f64 * 0.7 + k as f64).cos()).collect();
        d.set_weights(&w).unwrap();
        d
    };
    let sequential: Vec<_> = (0..7).map(|k| dmp(k).rollout(1e-3, 800).unwrap()).collect();
    let mut batch: Vec<PeriodicDmp> = (0..7).map(dmp).collect();
    let out = rollout_many(&mut batch, 1e-3, 800, Some(3)).unwrap();
    for (o, s) in out.iter().zip(&sequential) {
        assert_eq!(o.as_ref().unwrap(), s);
    }

    let periodic_team = |k: usize| {
        let goals = [0.0, 0.0, 0.0, 0.6];
        let f = Formation::from_positions(&goals, 2, &[(0, 1)], 1.0).unwrap();
        let mut a = dmp(k);
        let mut b = dmp(k + 1);
        a.reset(Some(&goals[..2]), Some(&goals[..2]), None).unwrap();
        b.reset(Some(&goals[2..]), Some(&goals[2..]), None).unwrap();
        let coop = Cooperation {
            sync: 0.5 * k as f64,
            ..Cooperation::paper_periodic()
        };
        Team::<PeriodicShape>::new(&[a, b], f, coop, Execution::default()).unwrap()
    };
    let mut batch: Vec<_> = (0..5).map(periodic_team).collect();
    let out = rollout_many(&mut batch, 1e-3, 700, Some(2)).unwrap();
    for (k, o) in out.iter().enumerate() {
        let s = periodic_team(k).rollout(1e-3, 700).unwrap();
        assert!(same_bits(o.as_ref().unwrap(), &s));
    }
}

/// A team whose kappa, the largest `GAIN_RANGE` allows, throws its state beyond `MAX_STATE`
/// within a few steps.
fn diverging() -> Team<DiscreteShape> {
    let mut t = team(3);
    t.set_kappa(&[1e9; 6]).unwrap();
    t
}

#[test]
fn a_diverging_item_is_reported_with_its_index_and_the_others_still_finish() {
    let mut batch = teams(7);
    batch[4] = diverging();
    let out = rollout_many(&mut batch, 1e-3, 1000, Some(3)).unwrap();
    assert_eq!(out.len(), 7);
    for (i, o) in out.iter().enumerate() {
        if i == 4 {
            continue;
        }
        assert!(same_bits(
            o.as_ref().unwrap(),
            &team(i).rollout(1e-3, 1000).unwrap()
        ));
    }
    let Err(Failure {
        index,
        error,
        record,
    }) = &out[4]
    else {
        panic!(
            "item 4 must fail, got {:?}",
            out[4].as_ref().map(|r| r.len())
        );
    };
    assert_eq!(*index, 4);
    // The same error and the same partial record as the item's own rollout.
    let mut alone = diverging();
    let mut partial = TeamRollout::with_capacity(2, 3, 0);
    let own = alone.rollout_into(1e-3, 1000, &mut partial).unwrap_err();
    assert!(matches!(error, Error::Divergence { .. }), "{error}");
    assert_eq!(error, &own);
    assert!(same_bits(record, &partial));
    assert!(!record.is_empty());
}

#[test]
fn several_failures_are_each_reported_in_input_order() {
    let mut batch = teams(6);
    for i in [0, 2, 5] {
        batch[i] = diverging();
    }
    let out = rollout_many(&mut batch, 1e-3, 100, Some(4)).unwrap();
    let failed: Vec<usize> = out
        .iter()
        .filter_map(|o| o.as_ref().err().map(|f| f.index))
        .collect();
    assert_eq!(failed, [0, 2, 5]);
}

/// A test double that panics at item `k`: the batch must catch it there.
struct Flaky {
    index: usize,
    panic_at: usize,
    rows: usize,
}

impl Rollable for Flaky {
    type Record = Vec<usize>;

    fn record_width(&self) -> usize {
        1
    }

    fn empty_record(&self, rows: usize) -> Vec<usize> {
        Vec::with_capacity(rows)
    }

    fn rollout_into(
        &mut self,
        _dt: f64,
        n_steps: usize,
        _record_every: usize,
        out: &mut Vec<usize>,
    ) -> Result<()> {
        for s in 0..=n_steps {
            if self.index == self.panic_at && s == 3 {
                panic!("flaky item {}", self.index);
            }
            out.push(s);
            self.rows += 1;
        }
        Ok(())
    }
}

#[test]
fn a_panic_in_one_item_is_that_items_internal_error_and_the_others_finish() {
    for threads in [1, 2, 5] {
        let mut items: Vec<Flaky> = (0..5)
            .map(|index| Flaky {
                index,
                panic_at: 3,
                rows: 0,
            })
            .collect();
        let out = rollout_many(&mut items, 1e-3, 9, Some(threads)).unwrap();
        for (i, o) in out.iter().enumerate() {
            if i == 3 {
                let f = o.as_ref().unwrap_err();
                assert_eq!(f.index, 3);
                assert_eq!(f.record, [0, 1, 2]);
                let Error::Internal { detail } = &f.error else {
                    panic!("expected Internal, got {}", f.error);
                };
                assert!(detail.contains("flaky item 3"), "{detail}");
            } else {
                assert_eq!(o.as_ref().unwrap(), &(0..10).collect::<Vec<_>>());
                assert_eq!(items[i].rows, 10);
            }
        }
    }
}

fn assert_invalid(result: Result<Vec<coopdmp::batch::Outcome<TeamRollout>>>, arg: &str) {
    match result {
        Err(Error::InvalidArgument { name, .. }) => assert_eq!(name, arg),
        Err(e) => panic!("expected an invalid {arg}, got {e}"),
        Ok(_) => panic!("expected an invalid {arg}, got a result"),
    }
}

#[test]
fn bad_arguments_are_refused_before_any_item_moves() {
    let mut batch = teams(3);
    for dt in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        assert_invalid(rollout_many(&mut batch, dt, 10, None), "dt");
    }
    assert_invalid(rollout_many(&mut batch, 1e-3, 10, Some(0)), "threads");
    assert_invalid(
        rollout_many(&mut batch, 1e-3, 10, Some(MAX_THREADS + 1)),
        "threads",
    );
    assert_invalid(
        rollout_each(&mut batch, 1e-3, &[10, 10], 1, None),
        "n_steps",
    );
    // Each item alone fits MAX_RECORD_VALUES, the batch together does not.
    let width = batch[0].record_width();
    let each = MAX_RECORD_VALUES / width / 2;
    assert!(coopdmp::dmp::check_record_size(each, width).is_ok());
    assert_invalid(rollout_many(&mut batch, 1e-3, each, None), "n_steps");
    assert_invalid(rollout_many(&mut batch, 1e-3, usize::MAX, None), "n_steps");
    for t in &batch {
        assert_eq!(t.steps(), 0);
        assert_eq!(t.time(), 0.0);
    }
}

#[test]
fn an_empty_batch_is_an_empty_result() {
    let mut none: Vec<Team<DiscreteShape>> = Vec::new();
    assert!(rollout_many(&mut none, 1e-3, 10, Some(4))
        .unwrap()
        .is_empty());
}

#[test]
fn borrowed_items_batch_like_owned_ones() {
    // `&mut R` is Rollable too: a sweep over teams owned elsewhere, without moving them.
    let mut owned = teams(4);
    let mut refs: Vec<&mut Team<DiscreteShape>> = owned.iter_mut().collect();
    let out = rollout_many(&mut refs, 1e-3, 300, Some(3)).unwrap();
    for (i, o) in out.iter().enumerate() {
        assert!(same_bits(
            o.as_ref().unwrap(),
            &team(i).rollout(1e-3, 300).unwrap()
        ));
    }
    assert!(owned.iter().all(|t| t.steps() == 300));
}

/// The rows `0, k, 2k, ...` and the last of a full record: what `record_every = k` must keep.
fn thinned(full: &TeamRollout, k: usize) -> TeamRollout {
    let rows = full.len();
    let keep: Vec<usize> = (0..rows).filter(|r| r % k == 0 || r + 1 == rows).collect();
    let w = full.n_agents * full.n_dims;
    let pick = |v: &[f64]| -> Vec<f64> {
        keep.iter()
            .flat_map(|&r| v[r * w..(r + 1) * w].iter().copied())
            .collect()
    };
    TeamRollout {
        n_agents: full.n_agents,
        n_dims: full.n_dims,
        t: keep.iter().map(|&r| full.t[r]).collect(),
        x: pick(&full.x),
        v: pick(&full.v),
        a: pick(&full.a),
        phase: pick(&full.phase),
        coupling: pick(&full.coupling),
        formation_error: keep.iter().map(|&r| full.formation_error[r]).collect(),
    }
}

#[test]
fn record_every_keeps_the_full_records_rows_0_k_2k_and_the_last_bit_for_bit() {
    use coopdmp::dmp::recorded_rows;
    for (n_steps, k) in [
        (1000usize, 10usize),
        (1003, 10),
        (7, 3),
        (5, 1),
        (4, 9),
        (0, 4),
    ] {
        let full = team(3).rollout(1e-3, n_steps).unwrap();
        let thin = team(3).rollout_every(1e-3, n_steps, k).unwrap();
        assert_eq!(
            thin.len(),
            recorded_rows(n_steps, k),
            "{n_steps} steps every {k}"
        );
        assert!(
            same_bits(&thin, &thinned(&full, k)),
            "{n_steps} steps every {k}"
        );
        // The thinned record is exactly as large as its rows: no capacity beyond them.
        assert_eq!(thin.x.capacity(), thin.x.len());
        // The team is left in the same state either way.
        let (mut a, mut b) = (team(3), team(3));
        a.rollout(1e-3, n_steps).unwrap();
        b.rollout_every(1e-3, n_steps, k).unwrap();
        assert_eq!(a.positions(), b.positions());
    }
    // Measured coupling: one step per row of the measurement.
    let measured: Vec<f64> = team(4).rollout(1e-3, 600).unwrap().x[6..]
        .iter()
        .map(|v| v + 0.01)
        .collect();
    let mut full = TeamRollout::default();
    team(4)
        .rollout_measured_into(1e-3, &measured, &mut full)
        .unwrap();
    let mut thin = TeamRollout::default();
    team(4)
        .rollout_measured_into_every(1e-3, &measured, 7, &mut thin)
        .unwrap();
    assert!(same_bits(&thin, &thinned(&full, 7)));
    // A DMP alone.
    let mut d = DiscreteDmp::new(&DiscreteParams::default()).unwrap();
    d.set_weights(&vec![3.0; d.n_dims() * d.n_basis()]).unwrap();
    let mut e = d.clone();
    let full = d.rollout(1e-3, 1001).unwrap();
    let thin = e.rollout_every(1e-3, 1001, 25).unwrap();
    let keep: Vec<usize> = (0..full.len())
        .filter(|r| r % 25 == 0 || r + 1 == full.len())
        .collect();
    assert_eq!(thin.t, keep.iter().map(|&r| full.t[r]).collect::<Vec<_>>());
    let n = d.n_dims();
    let xs: Vec<f64> = keep
        .iter()
        .flat_map(|&r| full.x[r * n..(r + 1) * n].to_vec())
        .collect();
    assert_eq!(thin.x, xs);
}

#[test]
fn a_batch_recording_every_kth_step_gives_each_items_own_thinned_record() {
    let full: Vec<TeamRollout> = teams(5)
        .iter_mut()
        .map(|t| t.rollout(1e-3, 800).unwrap())
        .collect();
    let mut batch = teams(5);
    let out = rollout_each(&mut batch, 1e-3, &[800; 5], 9, Some(2)).unwrap();
    for (i, o) in out.into_iter().enumerate() {
        assert!(same_bits(&o.unwrap(), &thinned(&full[i], 9)), "item {i}");
    }
}

#[test]
fn record_every_zero_is_refused_before_any_step() {
    let mut t = team(1);
    let before = t.positions().to_vec();
    for r in [
        t.rollout_every(1e-3, 10, 0).map(|_| ()),
        rollout_each(&mut [team(1)], 1e-3, &[10], 0, None).map(|_| ()),
    ] {
        match r {
            Err(Error::InvalidArgument { name, .. }) => assert_eq!(name, "record_every"),
            other => panic!("expected record_every refused, got {other:?}"),
        }
    }
    assert_eq!(t.positions(), &before[..]);
    assert_eq!(t.steps(), 0);
}

#[test]
fn a_stop_flag_ends_every_item_early_and_without_it_the_bits_are_the_same() {
    use coopdmp::batch::{rollout_each_controlled, STOP_CHECK_STEPS};
    use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
    let steps = vec![3 * STOP_CHECK_STEPS + 17; 4];
    // Never stopped: the chunked rollout gives the bits of the one-call rollout.
    let mut a = teams(4);
    let mut b = teams(4);
    let whole = rollout_each(&mut a, 1e-3, &steps, 1, Some(2)).unwrap();
    let never = AtomicBool::new(false);
    let chunked = rollout_each_controlled(
        &mut b,
        1e-3,
        &steps,
        1,
        Some(2),
        &AtomicUsize::new(0),
        &never,
    )
    .unwrap();
    for (w, c) in whole.iter().zip(&chunked) {
        assert!(same_bits(w.as_ref().unwrap(), c.as_ref().unwrap()));
    }
    // Stopped before the start: every item fails as interrupted after 0 steps, with its first
    // row only, and stays where it was.
    let mut c = teams(4);
    let stop = AtomicBool::new(true);
    let out = rollout_each_controlled(
        &mut c,
        1e-3,
        &steps,
        1,
        Some(2),
        &AtomicUsize::new(0),
        &stop,
    )
    .unwrap();
    for (k, o) in out.iter().enumerate() {
        let f = o.as_ref().unwrap_err();
        assert_eq!(f.index, k);
        assert_eq!(f.error, Error::Interrupted { steps_done: 0 });
        assert_eq!(f.record.len(), 1);
        assert_eq!(c[k].time(), 0.0);
    }
    // Stopped by another thread part way through a long batch: each item ends at a chunk
    // boundary, its rows so far kept.
    let mut d = teams(2);
    let long = vec![50_000_000; 2];
    let stop = AtomicBool::new(false);
    let out = std::thread::scope(|s| {
        s.spawn(|| {
            std::thread::sleep(std::time::Duration::from_millis(50));
            stop.store(true, Ordering::Relaxed);
        });
        rollout_each_controlled(
            &mut d,
            1e-4,
            &long,
            1000,
            Some(2),
            &AtomicUsize::new(0),
            &stop,
        )
    })
    .unwrap();
    for (k, o) in out.iter().enumerate() {
        let f = o.as_ref().unwrap_err();
        let Error::Interrupted { steps_done } = f.error else {
            panic!("item {k}: {:?}", f.error)
        };
        assert!(steps_done > 0 && steps_done < long[k], "{steps_done}");
        assert_eq!(steps_done % STOP_CHECK_STEPS, 0);
        assert!((d[k].time() - steps_done as f64 * 1e-4).abs() < 1e-9);
        assert_eq!(f.record.len(), 1 + steps_done / 1000);
    }
}
