//! Saved models replay bit for bit, and every malformed or foreign file is refused with the JSON
//! path of the offending field.

use coopdmp::agent::LocalAgent;
use coopdmp::dmp::lwpr::Lwpr;
use coopdmp::dmp::lwpr::LwprParams;
use coopdmp::dmp::{
    Demo, DiscreteDmp, DiscreteParams, DiscreteShape, Execution, FitOptions, Formulation,
    PeriodicDmp, PeriodicFitOptions, PeriodicParams, PeriodicShape, Regression, Rollout,
    StreamOptions,
};
use coopdmp::formation::Formation;
use coopdmp::io::{self, TeamConfig};
use coopdmp::team::{Cooperation, Team, TeamRollout};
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

/// A named change made to an object before it is saved.
type Edit<T> = (&'static str, Box<dyn Fn(&mut T)>);

fn team_bits(a: &TeamRollout, b: &TeamRollout) {
    assert_eq!(a.len(), b.len());
    for (name, u, v) in [
        ("t", &a.t, &b.t),
        ("x", &a.x, &b.x),
        ("v", &a.v, &b.v),
        ("a", &a.a, &b.a),
        ("phase", &a.phase, &b.phase),
        ("coupling", &a.coupling, &b.coupling),
    ] {
        assert_eq!(u.len(), v.len(), "{name}");
        for (i, (p, q)) in u.iter().zip(v).enumerate() {
            assert_eq!(p.to_bits(), q.to_bits(), "{name}[{i}]: {p} vs {q}");
        }
    }
}

/// Saves and loads `team`, then rolls both out: every recorded value equal bit for bit.
fn team_round_trip<S: coopdmp::dmp::Shape>(team: &mut Team<S>, steps: usize)
where
    Team<S>: io::Saved,
{
    let text = io::to_json(&*team);
    let mut back: Team<S> = io::from_json(&text).unwrap();
    assert_eq!(
        io::to_json(&back),
        text,
        "a loaded team writes the text it came from"
    );
    team_bits(
        &back.rollout(1e-3, steps).unwrap(),
        &team.rollout(1e-3, steps).unwrap(),
    );
}

#[test]
fn teams_replay_bit_for_bit_after_a_round_trip() {
    let mut team = team_config().build().unwrap();
    team_round_trip(&mut team, 2000);
    let p = TeamConfig::<PeriodicShape> {
        dmps: vec![periodic(), periodic()],
        formation: Formation::from_edges(2, 2, &[(0, 1, 0.2, 1.0)]).unwrap(),
        cooperation: Cooperation {
            sync: 0.5,
            ..Cooperation::paper_periodic()
        },
        execution: Execution::default(),
    };
    let mut team = p.build().unwrap();
    team.set_phases(&[0.0, 0.0, 0.7, 0.7]).unwrap();
    team_round_trip(&mut team, 2000);
}

/// Regression (issue 16, data loss): a save kept the configuration the team was built with, so
/// every change made since (gains per DoF, goals, the cooperation switch...) was lost and the
/// loaded team replayed another movement. Each setter, then a save: the same movement.
#[test]
fn a_saved_team_keeps_every_change_made_since_it_was_built() {
    let fresh = || team_config().build().unwrap();
    let edits: Vec<Edit<Team<DiscreteShape>>> = vec![
        (
            "set_kappa",
            Box::new(|t| t.set_kappa(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]).unwrap()),
        ),
        (
            "set_eta",
            Box::new(|t| t.set_eta(&[0.5, 0.0, 9.0, 1.0, 2.0, 30.0]).unwrap()),
        ),
        (
            "set_goals",
            Box::new(|t| t.set_goals(&[0.7, 0.1, 1.0, 0.2, 1.4, 0.0]).unwrap()),
        ),
        (
            "set_phases",
            Box::new(|t| t.set_phases(&[0.9, 0.8, 0.7, 0.6, 0.5, 0.4]).unwrap()),
        ),
        (
            "reset",
            Box::new(|t| {
                t.reset(
                    Some(&[0.1, -0.3, 0.4, -0.2, 1.0, 0.0]),
                    Some(&[0.6, 0.2, 1.0, 0.1, 1.5, 0.1]),
                )
                .unwrap()
            }),
        ),
        (
            "set_cooperation off",
            Box::new(|t| t.set_cooperation(false, 0.0).unwrap()),
        ),
        (
            "a ramp in progress",
            Box::new(|t| {
                t.step(1e-3, None).unwrap();
                t.set_cooperation(false, 0.5).unwrap();
                for _ in 0..100 {
                    t.step(1e-3, None).unwrap();
                }
            }),
        ),
        (
            "mid-run",
            Box::new(|t| {
                for _ in 0..700 {
                    t.step(1e-3, None).unwrap();
                }
            }),
        ),
        (
            "a measured step",
            Box::new(|t| {
                t.step(1e-3, Some(&[0.05, -0.15, 0.5, -0.2, 0.85, -0.25]))
                    .unwrap();
            }),
        ),
        (
            "another dt",
            Box::new(|t| {
                t.step(1e-3, None).unwrap();
                t.step(2.5e-4, None).unwrap();
            }),
        ),
    ];
    for (name, edit) in edits {
        let mut team = fresh();
        edit(&mut team);
        let untouched = fresh();
        assert_ne!(
            io::to_json(&team),
            io::to_json(&untouched),
            "{name} changes what is saved"
        );
        team_round_trip(&mut team, 1500);
    }
    // Execution settings of the team: feedback, RK4, shared phase.
    let mut c = team_config();
    c.execution = Execution {
        phase_mode: coopdmp::dmp::PhaseMode::Shared,
        feedback: coopdmp::dmp::Feedback {
            alpha_err: 2.0,
            gamma_err: 5.0,
        },
        step: coopdmp::integrate::StepConfig {
            scheme: coopdmp::integrate::Scheme::Rk4,
            substeps: 2,
        },
    };
    let mut team = c.build().unwrap();
    team.step(1e-3, Some(&[0.05, -0.15, 0.5, -0.2, 0.85, -0.25]))
        .unwrap();
    team_round_trip(&mut team, 800);
}

#[test]
fn a_saved_dmp_keeps_every_change_made_since_it_was_built() {
    let edits: Vec<Edit<DiscreteDmp>> = vec![
        ("set_goal", Box::new(|d| d.set_goal(&[0.9, -0.4]).unwrap())),
        ("set_tau", Box::new(|d| d.set_tau(3.7).unwrap())),
        (
            "set_weights",
            Box::new(|d| {
                let w: Vec<f64> = (0..60).map(|i| (i as f64 * 0.37).sin() * 40.0).collect();
                d.set_weights(&w).unwrap()
            }),
        ),
        (
            "reset with a velocity",
            Box::new(|d| {
                d.reset(Some(&[0.2, 0.1]), Some(&[0.7, 0.0]), Some(&[0.3, -0.1]))
                    .unwrap()
            }),
        ),
        (
            "a measured step",
            Box::new(|d| {
                let mut e = *d.execution();
                e.feedback.alpha_err = 3.0;
                e.feedback.gamma_err = 10.0;
                d.set_execution(e).unwrap();
                d.step(1e-3, Some(&[0.3, 0.0])).unwrap();
            }),
        ),
        (
            "another dt",
            Box::new(|d| {
                d.step(1e-3, None).unwrap();
                d.step(3e-4, None).unwrap();
            }),
        ),
    ];
    for (name, edit) in edits {
        let mut dmp = fitted(Regression::default(), 0.1);
        edit(&mut dmp);
        let text = io::to_json(&dmp);
        assert_ne!(
            text,
            io::to_json(&fitted(Regression::default(), 0.1)),
            "{name}"
        );
        let mut back: DiscreteDmp = io::from_json(&text).unwrap();
        let (a, b) = (
            back.rollout(1e-3, 1500).unwrap(),
            dmp.rollout(1e-3, 1500).unwrap(),
        );
        same_bits(&a, &b);
        assert_eq!(
            a.t.iter().map(|t| t.to_bits()).collect::<Vec<_>>(),
            b.t.iter().map(|t| t.to_bits()).collect::<Vec<_>>(),
            "{name}: times"
        );
        assert_eq!(
            a.a.iter().map(|t| t.to_bits()).collect::<Vec<_>>(),
            b.a.iter().map(|t| t.to_bits()).collect::<Vec<_>>(),
            "{name}: accelerations"
        );
    }
    let mut p = periodic();
    p.set_omega(3.3).unwrap();
    p.set_amplitude(&[0.4, 2.0]).unwrap();
    p.set_goal(&[0.1, -0.1]).unwrap();
    let mut back: PeriodicDmp = io::from_json(&io::to_json(&p)).unwrap();
    same_bits(
        &back.rollout(1e-3, 2000).unwrap(),
        &p.rollout(1e-3, 2000).unwrap(),
    );
}

fn agent_of(i: usize) -> LocalAgent<DiscreteShape> {
    let c = team_config();
    LocalAgent::from_formation(i, &c.dmps[i], &c.formation, c.cooperation, c.execution).unwrap()
}

/// Steps a saved and a loaded agent with the same neighbour positions: the same bits.
fn agent_round_trip(agent: &mut LocalAgent<DiscreteShape>) {
    let text = io::to_json(&*agent);
    let mut back: LocalAgent<DiscreteShape> = io::from_json(&text).unwrap();
    assert_eq!(io::to_json(&back), text);
    let bits = |a: &LocalAgent<DiscreteShape>| {
        let mut v: Vec<u64> = a.state().iter().map(|x| x.to_bits()).collect();
        v.extend(
            a.velocity()
                .iter()
                .chain(a.acceleration())
                .chain(a.coupling())
                .map(|x| x.to_bits()),
        );
        v.push(a.time().to_bits());
        v.push(a.steps() as u64);
        v
    };
    // Before the first step only the state: LocalAgent::set_goal and set_phase leave the
    // reported acceleration of the old goal or phase until the next step, where the loaded agent
    // reports the one at its state (the step itself uses neither).
    let state = |a: &LocalAgent<DiscreteShape>| {
        let mut v: Vec<u64> = a
            .state()
            .iter()
            .chain(a.coupling())
            .map(|x| x.to_bits())
            .collect();
        v.extend([a.time().to_bits(), a.steps() as u64, a.held_steps() as u64]);
        v
    };
    assert_eq!(state(&back), state(agent));
    for k in 0..600 {
        let u = k as f64 * 1e-3;
        let nb = [0.4 + u, -0.1, 0.9 - u, 0.2 * u];
        agent.step(1e-3, None, &nb).unwrap();
        back.step(1e-3, None, &nb).unwrap();
        assert_eq!(bits(&back), bits(agent), "step {k}");
    }
}

#[test]
fn a_saved_agent_keeps_every_change_made_since_it_was_built() {
    let edits: Vec<Edit<LocalAgent<DiscreteShape>>> = vec![
        ("as built", Box::new(|_| {})),
        ("set_kappa", Box::new(|a| a.set_kappa(&[2.0, 7.0]).unwrap())),
        ("set_eta", Box::new(|a| a.set_eta(&[0.0, 20.0]).unwrap())),
        ("set_goal", Box::new(|a| a.set_goal(&[1.2, 0.3]).unwrap())),
        (
            "set_phase",
            Box::new(|a| a.set_phase(&[0.5, 0.25]).unwrap()),
        ),
        (
            "a measured step",
            Box::new(|a| {
                a.step(1e-3, Some(&[0.47, -0.19]), &[0.1, -0.1, 0.8, 0.0])
                    .unwrap()
            }),
        ),
        (
            "held",
            Box::new(|a| {
                a.step(1e-3, None, &[0.1, -0.1, 0.8, 0.0]).unwrap();
                a.hold();
                a.step(1e-3, None, &[0.1, -0.1, 0.8, 0.0]).unwrap();
            }),
        ),
        (
            "resumed",
            Box::new(|a| {
                a.hold();
                a.step(1e-3, None, &[0.1, -0.1, 0.8, 0.0]).unwrap();
                a.resume();
            }),
        ),
    ];
    for (name, edit) in edits {
        let mut agent = agent_of(1);
        edit(&mut agent);
        eprintln!("{name}");
        agent_round_trip(&mut agent);
    }
}

#[test]
fn lwpr_models_and_records_round_trip_exactly() {
    let mut m = Lwpr::new(LwprParams::default(), 4).unwrap();
    for i in 0..400 {
        let x = i as f64 / 399.0;
        m.update(x, (6.0 * x).sin()).unwrap();
    }
    let mut back: Lwpr = io::from_json(&io::to_json(&m)).unwrap();
    assert_eq!(back, m);
    for i in 0..300 {
        let x = 1.2 * i as f64 / 299.0 - 0.1;
        let (p, q) = (m.predict(x), back.predict(x));
        assert_eq!(
            (p.0.to_bits(), p.1.to_bits()),
            (q.0.to_bits(), q.1.to_bits())
        );
        m.update(x, x.cos()).unwrap();
        back.update(x, x.cos()).unwrap();
    }
    assert_eq!(back, m);
    let r = fitted(Regression::default(), 0.1)
        .rollout(1e-3, 50)
        .unwrap();
    let rb: Rollout = io::from_json(&io::to_json(&r)).unwrap();
    same_bits(&rb, &r);
    let tr = team_config().build().unwrap().rollout(1e-3, 40).unwrap();
    let tb: TeamRollout = io::from_json(&io::to_json(&tr)).unwrap();
    team_bits(&tb, &tr);
}

/// Version 1 files (written by coopdmp 0.1.0, `tests/data/v1`) still load, and replay what that
/// version replayed, bit for bit.
#[test]
fn version_1_files_still_load_and_replay_as_they_did() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/v1");
    let read = |name: &str| std::fs::read_to_string(format!("{dir}/{name}")).unwrap();
    let reference: serde_json::Value = serde_json::from_str(&read("rollouts_x.json")).unwrap();
    let flat = |key: &str| -> Vec<u64> {
        fn walk(v: &serde_json::Value, out: &mut Vec<u64>) {
            match v {
                serde_json::Value::Array(a) => a.iter().for_each(|x| walk(x, out)),
                other => out.push(other.as_f64().unwrap().to_bits()),
            }
        }
        let mut out = Vec::new();
        walk(&reference[key], &mut out);
        out
    };
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    for name in [
        "discrete_dmp_lwpr",
        "periodic_dmp",
        "discrete_team",
        "periodic_team",
    ] {
        assert_eq!(io::version_of(&read(&format!("{name}.json"))).unwrap(), 1);
    }
    let mut d: DiscreteDmp = io::from_json(&read("discrete_dmp_lwpr.json")).unwrap();
    assert_eq!(
        bits(&d.rollout(1e-3, 300).unwrap().x),
        flat("discrete_dmp_lwpr")
    );
    let mut p: PeriodicDmp = io::from_json(&read("periodic_dmp.json")).unwrap();
    assert_eq!(bits(&p.rollout(1e-3, 300).unwrap().x), flat("periodic_dmp"));
    let f: Formation = io::from_json(&read("formation.json")).unwrap();
    assert_eq!(f.n_agents(), 3);
    let mut t: Team<DiscreteShape> = io::from_json(&read("discrete_team.json")).unwrap();
    assert_eq!(t.kappa(), &[5.0; 6]);
    assert_eq!(
        bits(&t.rollout(1e-3, 300).unwrap().x),
        flat("discrete_team")
    );
    let mut t: Team<PeriodicShape> = io::from_json(&read("periodic_team.json")).unwrap();
    assert_eq!(
        bits(&t.rollout(1e-3, 300).unwrap().x),
        flat("periodic_team")
    );
    // Saved again, they are version 2 files of the same objects.
    let again: Team<PeriodicShape> = io::from_json(&io::to_json(&t)).unwrap();
    assert_eq!(io::to_json(&again), io::to_json(&t));
    // The kinds new in version 2 need version 2.
    let mut lw: serde_json::Value =
        serde_json::from_str(&io::to_json(&Lwpr::new(LwprParams::default(), 0).unwrap())).unwrap();
    lw["version"] = 1.into();
    assert_eq!(
        field_of(io::from_json::<Lwpr>(&lw.to_string()).unwrap_err()),
        "version"
    );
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
        broken::<DiscreteDmp>(&text, |v| v["version"] = 3.into()),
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
    let t = io::to_json(&team_config().build().unwrap());
    assert_eq!(
        broken::<Team<DiscreteShape>>(&t, |v| {
            v["dmps"].as_array_mut().unwrap().pop();
        }),
        "dmps"
    );
    assert_eq!(
        broken::<Team<DiscreteShape>>(&t, |v| v["cooperation"]["eta"][1][0] = (-1.0).into()),
        "cooperation.eta[1][0]"
    );
    assert_eq!(
        broken::<Team<DiscreteShape>>(&t, |v| v["dmps"][2]["goal"][0] = "x".into()),
        "dmps[2].goal[0]"
    );
    assert_eq!(
        broken::<Team<DiscreteShape>>(&t, |v| v["cooperation"]["sync"] = 1.0.into()),
        "cooperation.sync"
    );
    // Loaded values pass the setters' checks (issue 15): states within MAX_STATE, time >= 0,
    // a clock that reads the saved time, a switch that the team can be in, LWPR inverse
    // covariances positive definite.
    assert_eq!(
        broken::<DiscreteDmp>(&text, |v| v["state"]["x"][1] = 1e308.into()),
        "state.x[1]"
    );
    assert_eq!(
        broken::<DiscreteDmp>(&text, |v| v["goal"][0] = 1e13.into()),
        "goal[0]"
    );
    assert_eq!(
        broken::<DiscreteDmp>(&text, |v| v["state"]["time"] = (-1e308).into()),
        "state.time"
    );
    assert_eq!(
        broken::<DiscreteDmp>(&text, |v| v["state"]["time"] = 3.0.into()),
        "state.clock"
    );
    assert_eq!(
        broken::<DiscreteDmp>(&text, |v| v["forcing"]["models"][0]["fields"][1]["p"] =
            serde_json::json!([1.0, 2.0, 2.0, 1.0])),
        "forcing.models[0].fields[1].p"
    );
    assert_eq!(
        broken::<Team<DiscreteShape>>(&t, |v| v["cooperation"]["switch"]["scale"] = 1.5.into()),
        "cooperation.switch.scale"
    );
    assert_eq!(
        broken::<Team<DiscreteShape>>(&t, |v| v["cooperation"]["switch"]["target"] = 0.5.into()),
        "cooperation.switch.target"
    );
    assert_eq!(
        broken::<Team<DiscreteShape>>(&t, |v| v["cooperation"]["kappa"][2][1] = (-2.0).into()),
        "cooperation.kappa[2][1]"
    );
    assert_eq!(
        broken::<Team<DiscreteShape>>(&t, |v| v["dmps"][1]["state"]["steps"] = 4.into()),
        "dmps[1].state"
    );
    assert_eq!(
        broken::<Team<DiscreteShape>>(&t, |v| v["dmps"][2]["execution"]["step"]["scheme"] =
            "rk4".into()),
        "dmps[2].execution"
    );
    assert_eq!(
        broken::<Team<DiscreteShape>>(&t, |v| v["coupling"][0][0] = serde_json::Value::Null),
        "coupling[0][0]"
    );
    let a = io::to_json(&agent_of(0));
    assert_eq!(
        broken::<LocalAgent<DiscreteShape>>(&a, |v| v["edges"][0]["distance"] = 0.0.into()),
        "edges[0].distance"
    );
    assert_eq!(
        broken::<LocalAgent<DiscreteShape>>(&a, |v| v["held_steps"] = 5.into()),
        "held_steps"
    );
    assert_eq!(
        broken::<LocalAgent<DiscreteShape>>(&a, |v| v["cooperation"]["eta"][1] = (-1.0).into()),
        "cooperation.eta[1]"
    );
}

/// Regression (issue 15): serde_json keeps the last of two equal keys, so a file with `"tau"`
/// twice loaded whichever came last. The reader refuses the second, naming its path.
#[test]
fn duplicate_json_keys_are_refused_naming_the_key() {
    let text = io::to_json(&fitted(Regression::Lwr, 0.0));
    let dup = text.replacen("\"tau\": ", "\"tau\": 1.0, \"tau\": ", 1);
    let err = io::from_json::<DiscreteDmp>(&dup).unwrap_err();
    assert_eq!(
        err.to_string(),
        "transformation.tau: expected each key once in an object, got a duplicate key"
    );
    let dup = text.replacen("{", "{\"goal\": [0, 0], ", 1);
    assert_eq!(
        field_of(io::from_json::<DiscreteDmp>(&dup).unwrap_err()),
        "goal"
    );
}

/// The checksum written on save detects an edit that every field check accepts; a file
/// without it (version 1, or edited on purpose) still loads.
#[test]
fn an_edited_file_fails_its_checksum_and_one_without_checksum_loads() {
    let dmp = fitted(Regression::Lwr, 0.0);
    let text = io::to_json(&dmp);
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert!(v["checksum"].as_str().unwrap().starts_with("fnv1a64:"));
    v["goal"][0] = (v["goal"][0].as_f64().unwrap() + 0.25).into();
    assert_eq!(
        field_of(io::from_json::<DiscreteDmp>(&v.to_string()).unwrap_err()),
        "checksum"
    );
    v.as_object_mut().unwrap().remove("checksum");
    let edited: DiscreteDmp = io::from_json(&v.to_string()).unwrap();
    assert_eq!(edited.goal()[0], dmp.goal()[0] + 0.25);
    // Compact or pretty, the same content has the same checksum.
    let compact: serde_json::Value = serde_json::from_str(&text).unwrap();
    let back: DiscreteDmp = io::from_json(&compact.to_string()).unwrap();
    assert_eq!(io::to_json(&back), text);
}

#[test]
fn a_document_over_the_size_limit_is_refused_before_parsing() {
    let text = io::to_json(&fitted(Regression::Lwr, 0.0));
    let err = io::from_json_limited::<DiscreteDmp>(&text, text.len() - 1).unwrap_err();
    assert_eq!(field_of(err), "(document)");
    assert!(io::from_json_limited::<DiscreteDmp>(&text, text.len()).is_ok());
    // Not even valid JSON past the limit: the size is checked first.
    let huge = "x".repeat(io::MAX_DOCUMENT_BYTES + 1);
    let err = io::from_json::<DiscreteDmp>(&huge).unwrap_err().to_string();
    assert!(err.contains("at most 67108864 bytes"), "{err}");
}
