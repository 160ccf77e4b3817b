//! Saved models replay bit for bit, and every malformed or foreign file is refused with the JSON
//! path of the offending field.

use coopdmp::dmp::lwpr::LwprParams;
use coopdmp::dmp::{
    Demo, DiscreteDmp, DiscreteParams, DiscreteShape, Execution, FitOptions, Formulation,
    PeriodicDmp, PeriodicFitOptions, PeriodicParams, PeriodicShape, Regression, Rollout,
    StreamOptions,
};
use coopdmp::formation::Formation;
use coopdmp::io::{self, TeamConfig};
use coopdmp::team::Cooperation;
use coopdmp::Error;
use std::f64::consts::PI;

fn demo_2d(samples: usize, offset: f64) -> (Vec<f64>, Vec<f64>) {
    let mut t = Vec::new();
    let mut y = Vec::new();
    for i in 0..samples {
        let u = i as f64 / (samples - 1) as f64;
        let mj = 10.0 * u.powi(3) - 15.0 * u.powi(4) + 6.0 * u.powi(5);
        t.push(2.0 * u);
        y.push(offset + 0.5 * mj + 0.08 * (PI * u).sin().powi(2) * (2.0 * PI * u).sin());
        y.push(-0.2 + 0.3 * mj + 0.1 * (PI * u).sin().powi(3));
    }
    (t, y)
}

fn fitted(regression: Regression, offset: f64) -> DiscreteDmp {
    let (t, y) = demo_2d(501, offset);
    let params = DiscreteParams {
        n_dims: 2,
        n_basis: 30,
        formulation: Formulation::Pastor2009,
        ..DiscreteParams::default()
    };
    let mut dmp = DiscreteDmp::new(&params).unwrap();
    let demo = Demo::new("demo", &t, &y, 2, None, None).unwrap();
    let opts = FitOptions {
        regression,
        tau_from_demo: true,
    };
    dmp.fit(&[demo], &opts).unwrap();
    dmp
}

fn streamed() -> DiscreteDmp {
    let (t, y) = demo_2d(2001, 0.1);
    let mut dmp = DiscreteDmp::new(&DiscreteParams {
        n_dims: 2,
        ..DiscreteParams::default()
    })
    .unwrap();
    let opts = StreamOptions {
        duration: Some(2.0),
        ..StreamOptions::default()
    };
    let mut st = dmp.begin_stream(&opts).unwrap();
    for i in 0..t.len() {
        st.sample(t[i], &y[2 * i..2 * i + 2], None, None).unwrap();
    }
    st.finish(&mut dmp).unwrap();
    dmp
}

fn periodic() -> PeriodicDmp {
    let t: Vec<f64> = (0..600).map(|i| i as f64 * 0.005).collect();
    let y: Vec<f64> = t
        .iter()
        .flat_map(|&t| [(2.0 * PI * t).sin() + 0.3, 0.2 * (4.0 * PI * t).cos()])
        .collect();
    let mut dmp = PeriodicDmp::new(&PeriodicParams {
        n_dims: 2,
        ..PeriodicParams::default()
    })
    .unwrap();
    let demo = Demo::new("demo", &t, &y, 2, None, None).unwrap();
    dmp.fit(
        &[demo],
        &PeriodicFitOptions {
            regression: Regression::default(),
            omega: Some(2.0 * PI),
        },
    )
    .unwrap();
    dmp.set_amplitude(&[1.2, 0.9]).unwrap();
    dmp
}

fn same_bits(a: &Rollout, b: &Rollout) {
    assert_eq!(a.len(), b.len());
    for (name, u, v) in [
        ("x", &a.x, &b.x),
        ("v", &a.v, &b.v),
        ("phase", &a.phase, &b.phase),
    ] {
        for (i, (p, q)) in u.iter().zip(v).enumerate() {
            assert_eq!(p.to_bits(), q.to_bits(), "{name}[{i}]: {p} vs {q}");
        }
    }
}

#[test]
fn discrete_dmps_replay_bit_for_bit_after_a_round_trip() {
    let lwpr = Regression::Lwpr(LwprParams::default());
    for mut dmp in [
        fitted(Regression::default(), 0.1),
        fitted(Regression::Lwr, 0.1),
        fitted(lwpr, 0.1),
        streamed(),
    ] {
        let text = io::to_json(&dmp);
        let mut back: DiscreteDmp = io::from_json(&text).unwrap();
        assert_eq!(back.shape(), dmp.shape());
        // The state right after the fit (with the demonstration's initial velocity) is kept.
        same_bits(
            &back.rollout(1e-3, 2500).unwrap(),
            &dmp.rollout(1e-3, 2500).unwrap(),
        );
        // ... and mid-movement too: save at step 2500, both continue alike.
        let mid: DiscreteDmp = io::from_json(&io::to_json(&dmp)).unwrap();
        let mut mid = mid;
        same_bits(
            &mid.rollout(1e-3, 300).unwrap(),
            &dmp.rollout(1e-3, 300).unwrap(),
        );
        // Writing a loaded object gives the text it was loaded from.
        let again: DiscreteDmp = io::from_json(&text).unwrap();
        assert_eq!(io::to_json(&again), text);
    }
}

#[test]
fn a_loaded_lwpr_model_keeps_learning_where_it_stopped() {
    let dmp = streamed();
    let back: DiscreteDmp = io::from_json(&io::to_json(&dmp)).unwrap();
    let (coopdmp::dmp::ForcingModel::Lwpr(a), coopdmp::dmp::ForcingModel::Lwpr(b)) =
        (dmp.shape().forcing_model(), back.shape().forcing_model())
    else {
        panic!("not LWPR")
    };
    let (mut a, mut b) = (a.model(0).clone(), b.model(0).clone());
    for i in 0..500 {
        let x = i as f64 / 499.0;
        a.update(x, x.sin()).unwrap();
        b.update(x, x.sin()).unwrap();
    }
    assert_eq!(a, b);
}

#[test]
fn periodic_dmps_replay_bit_for_bit_after_a_round_trip() {
    let mut dmp = periodic();
    let mut back: PeriodicDmp = io::from_json(&io::to_json(&dmp)).unwrap();
    assert_eq!(back.omega().to_bits(), dmp.omega().to_bits());
    same_bits(
        &back.rollout(1e-3, 3000).unwrap(),
        &dmp.rollout(1e-3, 3000).unwrap(),
    );
}

fn triangle() -> Formation {
    Formation::from_edges(
        3,
        2,
        &[(0, 1, 0.4, 1.0), (1, 2, 0.5, 0.7), (0, 2, 0.3, 1.3)],
    )
    .unwrap()
}

#[test]
fn formations_round_trip_exactly() {
    let f = triangle();
    let back: Formation = io::from_json(&io::to_json(&f)).unwrap();
    assert_eq!(back, f);
    let x = [0.0, 0.1, 0.5, 0.0, 0.2, 0.35];
    let (mut c1, mut c2) = (vec![0.0; 6], vec![0.0; 6]);
    f.coupling_into(&x, &mut c1).unwrap();
    back.coupling_into(&x, &mut c2).unwrap();
    assert_eq!(c1, c2);
}

fn team_config() -> TeamConfig<DiscreteShape> {
    let lwpr = Regression::Lwpr(LwprParams::default());
    TeamConfig {
        dmps: vec![
            fitted(Regression::default(), 0.0),
            fitted(lwpr, 0.45),
            fitted(Regression::Lwr, 0.9),
        ],
        formation: Formation::from_edges(
            3,
            2,
            &[(0, 1, 0.45, 1.0), (1, 2, 0.45, 1.0), (0, 2, 0.9, 1.0)],
        )
        .unwrap(),
        cooperation: Cooperation::paper_discrete(),
        execution: Execution::default(),
    }
}

#[test]
fn team_configurations_rebuild_teams_that_run_bit_for_bit() {
    let config = team_config();
    let back: TeamConfig<DiscreteShape> = io::from_json(&io::to_json(&config)).unwrap();
    let (mut a, mut b) = (config.build().unwrap(), back.build().unwrap());
    let (ra, rb) = (
        a.rollout(1e-3, 2000).unwrap(),
        b.rollout(1e-3, 2000).unwrap(),
    );
    assert_eq!(ra.x.len(), rb.x.len());
    assert!(ra
        .x
        .iter()
        .zip(&rb.x)
        .all(|(p, q)| p.to_bits() == q.to_bits()));
    assert!(ra
        .coupling
        .iter()
        .zip(&rb.coupling)
        .all(|(p, q)| p.to_bits() == q.to_bits()));

    let p = TeamConfig::<PeriodicShape> {
        dmps: vec![periodic(), periodic()],
        formation: Formation::from_edges(2, 2, &[(0, 1, 0.2, 1.0)]).unwrap(),
        cooperation: Cooperation {
            sync: 0.5,
            ..Cooperation::paper_periodic()
        },
        execution: Execution::default(),
    };
    let back: TeamConfig<PeriodicShape> = io::from_json(&io::to_json(&p)).unwrap();
    let (mut a, mut b) = (p.build().unwrap(), back.build().unwrap());
    let (ra, rb) = (
        a.rollout(1e-3, 2000).unwrap(),
        b.rollout(1e-3, 2000).unwrap(),
    );
    assert!(ra
        .x
        .iter()
        .zip(&rb.x)
        .all(|(p, q)| p.to_bits() == q.to_bits()));
}

fn field_of(e: Error) -> String {
    match e {
        Error::Config { field, .. } => field,
        other => panic!("not a config error: {other}"),
    }
}

/// Parses, edits with `edit`, and loads as `T`, returning the failing field.
fn broken<T: io::Saved + std::fmt::Debug>(
    text: &str,
    edit: impl FnOnce(&mut serde_json::Value),
) -> String {
    let mut v: serde_json::Value = serde_json::from_str(text).unwrap();
    edit(&mut v);
    field_of(io::from_json::<T>(&v.to_string()).unwrap_err())
}

#[test]
fn foreign_truncated_and_malformed_files_name_the_field() {
    let dmp = fitted(Regression::Lwpr(LwprParams::default()), 0.1);
    let text = io::to_json(&dmp);
    // Header.
    assert_eq!(
        broken::<DiscreteDmp>(&text, |v| v["version"] = 2.into()),
        "version"
    );
    assert_eq!(
        broken::<DiscreteDmp>(&text, |v| v["version"] = "1".into()),
        "version"
    );
    assert_eq!(
        broken::<DiscreteDmp>(&text, |v| v["format"] = "pickle".into()),
        "format"
    );
    assert_eq!(
        broken::<DiscreteDmp>(&text, |v| {
            v.as_object_mut().unwrap().remove("version");
        }),
        "version"
    );
    assert_eq!(
        field_of(io::from_json::<PeriodicDmp>(&text).unwrap_err()),
        "kind"
    );
    assert_eq!(
        field_of(io::from_json::<Formation>(&text).unwrap_err()),
        "kind"
    );
    assert_eq!(io::kind_of(&text).unwrap(), "discrete_dmp");
    // Truncated and not JSON at all.
    for bad in [&text[..text.len() / 2], "", "[1, 2]", "null"] {
        assert_eq!(
            field_of(io::from_json::<DiscreteDmp>(bad).unwrap_err()),
            "(document)",
            "{bad:?}"
        );
    }
    // Fields: wrong type, missing, unknown, non-finite (JSON null), out of range.
    assert_eq!(
        broken::<DiscreteDmp>(&text, |v| v["transformation"]["alpha"] = "25".into()),
        "transformation.alpha"
    );
    assert_eq!(
        broken::<DiscreteDmp>(&text, |v| v["transformation"]["tau"] = (-1.0).into()),
        "transformation.tau"
    );
    assert_eq!(
        broken::<DiscreteDmp>(&text, |v| {
            v.as_object_mut().unwrap().remove("goal");
        }),
        "goal"
    );
    assert_eq!(
        broken::<DiscreteDmp>(&text, |v| v["colour"] = "red".into()),
        "colour"
    );
    assert_eq!(
        broken::<DiscreteDmp>(&text, |v| v["goal"][1] = serde_json::Value::Null),
        "goal[1]"
    );
    assert_eq!(
        broken::<DiscreteDmp>(&text, |v| v["goal"] = serde_json::json!([1.0])),
        "goal"
    );
    assert_eq!(
        broken::<DiscreteDmp>(&text, |v| v["n_dims"] = 0.into()),
        "n_dims"
    );
    assert_eq!(
        broken::<DiscreteDmp>(&text, |v| v["formulation"] = "fancy".into()),
        "formulation"
    );
    assert_eq!(
        broken::<DiscreteDmp>(&text, |v| v["execution"]["step"]["scheme"] =
            "leapfrog".into()),
        "execution.step.scheme"
    );
    assert_eq!(
        broken::<DiscreteDmp>(&text, |v| v["execution"]["step"]["substeps"] = 0.into()),
        "execution.step.substeps"
    );
    assert_eq!(
        broken::<DiscreteDmp>(&text, |v| v["basis"]["s_min"] = 1.5.into()),
        "basis.s_min"
    );
    assert_eq!(
        broken::<DiscreteDmp>(&text, |v| v["state"]["phase"][0] = 0.0.into()),
        "state.phase[0]"
    );
    assert_eq!(
        broken::<DiscreteDmp>(&text, |v| v["forcing"]["model"] = "gp".into()),
        "forcing.model"
    );
    assert_eq!(
        broken::<DiscreteDmp>(&text, |v| v["forcing"]["models"][1]["fields"][0]["m"] =
            (-3.0).into()),
        "forcing.models[1].fields[0].m"
    );
    assert_eq!(
        broken::<DiscreteDmp>(&text, |v| v["forcing"]["models"][0]["fields"][2]["c"] =
            (-1.0).into()),
        "forcing.models[0].fields[2].c"
    );
    assert_eq!(
        broken::<DiscreteDmp>(&text, |v| v["forcing"]["models"][0]["params"]["w_gen"] =
            3.0.into()),
        "forcing.models[0].params.w_gen"
    );
    assert_eq!(
        broken::<DiscreteDmp>(&text, |v| v["forcing"]["models"][0]["fields"][0]["beta"] =
            serde_json::json!([1.0])),
        "forcing.models[0].fields[0].beta"
    );
    let rbf = io::to_json(&fitted(Regression::default(), 0.1));
    assert_eq!(
        broken::<DiscreteDmp>(&rbf, |v| v["forcing"]["weights"][1][3] =
            serde_json::Value::Null),
        "forcing.weights[1][3]"
    );
    // Formations and teams.
    let f = io::to_json(&triangle());
    assert_eq!(
        broken::<Formation>(&f, |v| v["edges"][1]["gain"] = (-1.0).into()),
        "edges[1].gain"
    );
    assert_eq!(
        broken::<Formation>(&f, |v| v["edges"][2]["j"] = 7.into()),
        "edges[2]"
    );
    assert_eq!(
        broken::<Formation>(&f, |v| v["n_dims"] = 5.into()),
        "n_dims"
    );
    let t = io::to_json(&team_config());
    assert_eq!(
        broken::<TeamConfig<DiscreteShape>>(&t, |v| {
            v["dmps"].as_array_mut().unwrap().pop();
        }),
        "dmps"
    );
    assert_eq!(
        broken::<TeamConfig<DiscreteShape>>(&t, |v| v["cooperation"]["eta"] = (-1.0).into()),
        "cooperation.eta"
    );
    assert_eq!(
        broken::<TeamConfig<DiscreteShape>>(&t, |v| v["dmps"][2]["goal"][0] = "x".into()),
        "dmps[2].goal[0]"
    );
    assert_eq!(
        broken::<TeamConfig<DiscreteShape>>(&t, |v| v["cooperation"]["sync"] = 1.0.into()),
        "cooperation.sync"
    );
}
