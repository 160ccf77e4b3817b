//! The real-time runner's logic on a simulated clock: no test here sleeps, so every number is
//! exact and the same on a loaded machine. Deadlines are absolute (`start + k T`, no drift),
//! each catch-up policy schedules overruns as documented, the statistics equal hand-computed
//! values, and the watchdogs trip and recover after exactly `K` silent periods.
//!
//! The cooperative loop against the in-process scene must reproduce the offline closed loop
//! (`run_experiment`) bit for bit: it is the same order of reads, commands and planner steps.

use coopdmp::dmp::{Execution, Feedback};
use coopdmp::formation::Formation;
use coopdmp::realtime::{
    points, run_loop, CatchUp, Clock, Flow, FnTask, LoopConfig, ManualClock, ManualTime, Pacing,
    Robot, RobotCommand, RobotState, Runner, RunnerConfig, SceneRobot, SleepStrategy, Task, Tick,
    Watch, Watchdog,
};
use coopdmp::scene::{
    run_experiment, CouplingSource, DesiredSource, Experiment, Scene, SceneConfig, Timeline,
};
use coopdmp::team::{Cooperation, Team};
use coopdmp::Result;
use nalgebra::Vector3;

mod realtime_common;
use realtime_common::{discrete, team};

const MS: u64 = 1_000_000;

fn runner(catch_up: CatchUp, ticks: usize) -> Runner {
    let config = RunnerConfig {
        rate: 1000.0,
        sleep: SleepStrategy::Sleep,
        catch_up,
        pacing: Pacing::Host,
    };
    Runner::new(config, ticks).unwrap()
}

/// Runs `ticks` ticks whose work takes `compute(k)` ns; returns the release times.
fn run_with(
    runner: &mut Runner,
    clock: &mut ManualClock,
    ticks: usize,
    compute: impl Fn(usize) -> u64,
) -> Vec<u64> {
    let time: ManualTime = clock.time();
    let mut releases = Vec::new();
    let mut task = FnTask(|t: &Tick| {
        releases.push(t.release_ns);
        time.advance(compute(t.index));
        Ok(Flow::Continue)
    });
    runner.run(clock, ticks, &mut task).unwrap();
    releases
}

#[test]
fn releases_are_absolute_and_do_not_drift_with_compute_time() {
    let mut clock = ManualClock::new();
    clock.time().advance(12_345); // the epoch need not be 0
    let mut r = runner(CatchUp::Skip, 10_000);
    let releases = run_with(&mut r, &mut clock, 10_000, |k| {
        100_000 + (k as u64 % 7) * 90_000
    });
    for (k, rel) in releases.iter().enumerate() {
        assert_eq!(*rel, 12_345 + k as u64 * MS);
    }
    let s = r.timing().summary();
    assert_eq!((s.ticks, s.missed, s.skipped), (10_000, 0, 0));
    assert_eq!(s.lateness_us.max, 0.0);
    assert_eq!(s.period_error_us.max, 0.0);
    assert_eq!(s.compute_us.min, 100.0);
    assert_eq!(s.compute_us.max, 640.0);
}

#[test]
fn lateness_and_period_error_follow_the_wake_up_delays() {
    // Wake-ups 0, 10, 50 us late in turn: the first tick (released at the call) never waits.
    let mut clock = ManualClock::with_wake_delays(vec![10_000, 50_000, 0]);
    let mut r = runner(CatchUp::Skip, 7);
    run_with(&mut r, &mut clock, 7, |_| 1000);
    let t = r.timing();
    assert_eq!(t.lateness_ns, [0, 10_000, 50_000, 0, 10_000, 50_000, 0]);
    assert_eq!(
        t.period_error_ns,
        [0, 10_000, 40_000, -50_000, 10_000, 40_000, -50_000]
    );
    let s = t.summary();
    assert_eq!(s.lateness_us.max, 50.0);
    assert_eq!(s.lateness_us.mean, 120.0 / 7.0);
    assert_eq!(s.period_error_us.min, -50.0);
    assert_eq!(s.on_time_share, 1.0);
}

/// Tick 5 takes 3.5 ms, every other tick 0.1 ms.
fn overrun(k: usize) -> u64 {
    if k == 5 {
        3_500_000
    } else {
        100_000
    }
}

#[test]
fn burst_runs_every_late_slot_back_to_back() {
    let mut clock = ManualClock::new();
    let mut r = runner(CatchUp::Burst, 12);
    let releases = run_with(&mut r, &mut clock, 12, overrun);
    assert_eq!(releases, (0..12).map(|k| k * MS).collect::<Vec<_>>());
    let t = r.timing();
    // Tick 5 ends at 8.5 ms; 6, 7, 8 start at 8.5, 8.6, 8.7 ms; 9 is on time again.
    assert_eq!(
        &t.lateness_ns[5..10],
        &[0, 2_500_000, 1_600_000, 700_000, 0]
    );
    let s = t.summary();
    assert_eq!((s.missed, s.skipped, s.longest_miss_run), (3, 0, 3));
    assert_eq!(s.on_time_share, 9.0 / 12.0);
}

#[test]
fn burst_within_a_bound_catches_up_a_short_overrun_and_reanchors_after_a_long_one() {
    // Within the bound it is Burst, tick for tick.
    let mut clock = ManualClock::new();
    let mut r = runner(CatchUp::BurstWithin { late_ns: 3 * MS }, 12);
    let releases = run_with(&mut r, &mut clock, 12, overrun);
    assert_eq!(releases, (0..12).map(|k| k * MS).collect::<Vec<_>>());
    assert_eq!(
        &r.timing().lateness_ns[5..10],
        &[0, 2_500_000, 1_600_000, 700_000, 0]
    );
    // Tick 6 wakes 2.5 ms late, beyond a 2 ms bound: it runs at once (its lateness recorded as
    // it was), flagged, and the grid continues a period after its wake-up; no slot is skipped.
    let mut clock = ManualClock::new();
    let time = clock.time();
    let mut r = runner(CatchUp::BurstWithin { late_ns: 2 * MS }, 10);
    let mut seen = Vec::new();
    let mut task = FnTask(|t: &Tick| {
        seen.push((t.release_ns, t.wake_ns, t.reanchored));
        time.advance(overrun(t.index));
        Ok(Flow::Continue)
    });
    r.run(&mut clock, 10, &mut task).unwrap();
    let mut expected: Vec<(u64, u64, bool)> = (0..6).map(|k| (k * MS, k * MS, false)).collect();
    expected.push((6 * MS, 8_500_000, true));
    expected.extend((0..3).map(|k| (9_500_000 + k * MS, 9_500_000 + k * MS, false)));
    assert_eq!(seen, expected);
    assert_eq!(r.timing().lateness_ns[6], 2_500_000);
    assert_eq!(r.timing().summary().skipped, 0);
}

#[test]
fn skip_waits_for_the_next_slot_on_the_grid_and_counts_the_skipped_ones() {
    let mut clock = ManualClock::new();
    let mut r = runner(CatchUp::Skip, 12);
    let releases = run_with(&mut r, &mut clock, 12, overrun);
    // 12 periods: slots 6, 7, 8 skipped, so 9 ticks ran and the run ended on time.
    let expected: Vec<u64> = (0..6).chain(9..12).map(|k| k * MS).collect();
    assert_eq!(releases, expected);
    let s = r.timing().summary();
    assert_eq!(
        (s.ticks, s.missed, s.skipped, s.longest_miss_run),
        (9, 4, 3, 1)
    );
    assert_eq!(s.on_time_share, 8.0 / 12.0);
    // A skip that would pass the end of the run is cut at the end.
    let mut r = runner(CatchUp::Skip, 7);
    let releases = run_with(&mut r, &mut ManualClock::new(), 7, overrun);
    assert_eq!(releases.len(), 6);
    assert_eq!(r.timing().skipped, 1);
}

#[test]
fn restart_shifts_the_grid_to_the_end_of_the_late_tick() {
    let mut clock = ManualClock::new();
    let mut r = runner(CatchUp::Restart, 9);
    let releases = run_with(&mut r, &mut clock, 9, overrun);
    let expected: Vec<u64> = (0..6)
        .map(|k| k * MS)
        .chain((0..3).map(|k| 8_500_000 + k * MS))
        .collect();
    assert_eq!(releases, expected);
    let s = r.timing().summary();
    assert_eq!((s.missed, s.skipped), (1, 0));
}

#[test]
fn a_tick_that_stops_or_fails_ends_the_run_with_its_ticks_recorded() {
    let mut clock = ManualClock::new();
    let mut r = runner(CatchUp::Skip, 10);
    let mut stop = FnTask(|t: &Tick| {
        Ok(if t.index == 3 {
            Flow::Stop
        } else {
            Flow::Continue
        })
    });
    r.run(&mut clock, 10, &mut stop).unwrap();
    assert_eq!(r.timing().len(), 4);
    let mut fail = FnTask(|t: &Tick| {
        if t.index == 2 {
            Err(coopdmp::Error::invalid("x", "y", "z"))
        } else {
            Ok(Flow::Continue)
        }
    });
    assert!(r.run(&mut clock, 10, &mut fail).is_err());
    assert_eq!(r.timing().len(), 3);
}

#[test]
fn bad_runner_settings_are_refused_by_name() {
    for rate in [0.0, -1.0, f64::NAN, f64::INFINITY, 0.5, 2e6] {
        let err = Runner::new(
            RunnerConfig {
                rate,
                ..RunnerConfig::default()
            },
            1,
        )
        .unwrap_err();
        assert!(err.to_string().starts_with("rate:"), "{err}");
    }
    let spin = RunnerConfig {
        sleep: SleepStrategy::SleepThenSpin { spin_ns: 2 * MS },
        ..RunnerConfig::default()
    };
    assert!(Runner::new(spin, 1)
        .unwrap_err()
        .to_string()
        .starts_with("spin:"));
    assert!(CatchUp::from_name("later").is_err());
}

/// Releases from outside: arrivals at scripted gaps, the robot's clock.
struct Arrivals {
    time: ManualTime,
    gaps: Vec<u64>,
    k: usize,
}

impl Task<ManualClock> for Arrivals {
    fn wait_release(&mut self, clock: &mut ManualClock) -> Result<u64> {
        self.time.advance(self.gaps[self.k % self.gaps.len()]);
        self.k += 1;
        Ok(clock.now())
    }
    fn tick(&mut self, _: &Tick) -> Result<Flow> {
        self.time.advance(200_000);
        Ok(Flow::Continue)
    }
}

#[test]
fn externally_paced_ticks_measure_the_arrival_spacing() {
    let mut clock = ManualClock::new();
    let config = RunnerConfig {
        pacing: Pacing::External,
        ..RunnerConfig::default()
    };
    let mut r = Runner::new(config, 4).unwrap();
    // A gap counts from the end of the previous tick (200 us of work).
    let mut task = Arrivals {
        time: clock.time(),
        gaps: vec![800_000, 850_000, 750_000, 900_000],
        k: 0,
    };
    r.run(&mut clock, 4, &mut task).unwrap();
    assert_eq!(r.timing().period_error_ns, [0, 50_000, -50_000, 100_000]);
    assert_eq!(r.timing().lateness_ns, [0; 4]);
}

#[test]
fn the_watchdog_trips_after_k_silent_periods_and_recovers_on_valid_input() {
    let mut w = Watchdog::new(3);
    assert!(w.holding(), "nothing has come yet");
    assert_eq!(w.period(true), Watch::Fresh);
    let seen: Vec<Watch> = (0..5).map(|_| w.period(false)).collect();
    use Watch::*;
    assert_eq!(seen, [Coasting, Coasting, Holding, Holding, Holding]);
    assert_eq!((w.trips(), w.held_periods()), (1, 3));
    assert_eq!(w.period(true), Fresh);
    assert!(!w.holding());
    w.period(false);
    w.period(false);
    assert_eq!(w.period(false), Holding);
    assert_eq!(w.trips(), 2);
}

#[test]
fn the_loop_against_the_scene_is_the_offline_closed_loop_bit_for_bit() {
    let ticks = 400;
    for coupling in [CouplingSource::Measured, CouplingSource::Planned] {
        let (offline, _) = run_experiment(
            SceneConfig::default(),
            Timeline::default(),
            team(),
            coupling,
            ticks as f64 * 1e-3,
        )
        .unwrap();
        let mut robot = SceneRobot::new(SceneConfig::default(), Timeline::default()).unwrap();
        let mut planner = team();
        let config = LoopConfig {
            coupling,
            ..LoopConfig::default()
        };
        let report = run_loop(
            &mut planner,
            &mut robot,
            &mut ManualClock::new(),
            &config,
            ticks,
        )
        .unwrap();
        let online = robot.scene().records();
        assert_eq!(online.len(), ticks);
        for k in 0..2 {
            assert_eq!(online.position(k), offline.position(k));
            assert_eq!(online.desired_position(k), offline.desired_position(k));
            assert_eq!(online.grip_force(k), offline.grip_force(k));
        }
        // The loop's own records are the scene's, row for row.
        for i in [0, 1, ticks - 1] {
            let row = online.get(i).unwrap();
            assert_eq!(report.records.time[i], row.t);
            assert_eq!(report.records.x[6 * i + 3], row.x[1].x);
            assert_eq!(report.records.xd[6 * i + 4], row.xd[1].y);
        }
        assert!(report.records.fresh.iter().all(|f| *f));
        assert_eq!((report.watchdog_trips, report.held_periods), (0, 0));
    }
}

/// A robot that answers with states for `live` reads, then goes silent, then comes back.
struct Flaky {
    state: RobotState,
    reads: usize,
    silent: std::ops::Range<usize>,
    commands: Vec<RobotCommand>,
}

impl Robot for Flaky {
    fn end_effectors(&self) -> usize {
        2
    }
    fn read_state(&mut self, state: &mut RobotState) -> Result<bool> {
        let k = self.reads;
        self.reads += 1;
        let fresh = !self.silent.contains(&k);
        if fresh {
            self.state.seq += 1;
            self.state.time = k as f64 * 1e-3;
            self.state.x[0][0] = -0.25 + 1e-4 * k as f64;
        }
        *state = self.state;
        Ok(fresh)
    }
    fn write_command(&mut self, command: &RobotCommand) -> Result<()> {
        self.commands.push(*command);
        Ok(())
    }
}

#[test]
fn the_controller_holds_the_last_measured_position_when_states_stop() {
    let mut robot = Flaky {
        state: RobotState {
            count: 2,
            x: points(&[[-0.25, 0.0, 0.0], [0.25, 0.0, 0.0]]),
            ..RobotState::default()
        },
        reads: 0,
        silent: 10..40,
        commands: Vec::new(),
    };
    let mut planner = team();
    let config = LoopConfig {
        watchdog: 5,
        ..LoopConfig::default()
    };
    let report = run_loop(
        &mut planner,
        &mut robot,
        &mut ManualClock::new(),
        &config,
        60,
    )
    .unwrap();
    let holding = &report.records.holding;
    // Reads 10..14 coast on the last state, 14..40 hold, 40 on is fresh again.
    assert!(holding[..14].iter().all(|h| !h));
    assert!(holding[14..40].iter().all(|h| *h));
    assert!(holding[40..].iter().all(|h| !h));
    assert_eq!((report.watchdog_trips, report.held_periods), (1, 26));
    let last_x = -0.25 + 1e-4 * 9.0;
    for c in &robot.commands[14..40] {
        assert_eq!(c.x[0][0], last_x);
        assert_eq!((c.v, c.a), (points(&[]), points(&[])));
        assert_eq!(c.count, 2);
        assert_eq!(c.state_seq, 10);
    }
    // The planner advanced only outside the hold: 60 ticks minus 26 held.
    assert_eq!(planner.steps(), 60 - 26);
    // Every command is newer than the one before.
    assert!(robot.commands.windows(2).all(|w| w[1].seq == w[0].seq + 1));
}

#[test]
fn a_planner_of_the_wrong_size_is_refused() {
    let dmps = [
        discrete(&[0.0, 0.0], &[1.0, 0.0], 0.0),
        discrete(&[1.0, 0.0], &[2.0, 0.0], 0.0),
        discrete(&[0.0, 1.0], &[1.0, 1.0], 0.0),
    ];
    let f = Formation::minimally_rigid(&[0.0, 0.0, 1.0, 0.0, 0.0, 1.0], 2, 1.0).unwrap();
    let mut three = Team::new(
        &dmps,
        f,
        Cooperation::paper_discrete(),
        Execution::default(),
    )
    .unwrap();
    // Three agents, or one DMP, against the pair of end-effectors.
    fn refused(planner: &mut impl DesiredSource) {
        let mut robot = SceneRobot::new(SceneConfig::default(), Timeline::default()).unwrap();
        let err = run_loop(
            planner,
            &mut robot,
            &mut ManualClock::new(),
            &LoopConfig::default(),
            1,
        )
        .unwrap_err();
        assert!(
            err.to_string().starts_with("team: expected 2 agents"),
            "{err}"
        );
    }
    refused(&mut three);
    refused(&mut feedback_dmp());
}

#[test]
fn a_force_command_accelerates_a_free_point_mass_by_f_over_m() {
    // No beam, no gravity: the scene's impedance law with zero tracking error commands exactly
    // M x_d'' = F, so each grip accelerates at F / m (m = 10 kg): v(t) = F t / m.
    let start = SceneConfig::default().start;
    let mut robot = SceneRobot::new(SceneConfig::without_beam(start), Timeline::default()).unwrap();
    let mut state = RobotState::default();
    let command = RobotCommand {
        kind: coopdmp::realtime::CommandKind::Force,
        count: 2,
        force: points(&[[2.0, 0.0, 0.0], [0.0, -5.0, 1.0]]),
        ..RobotCommand::default()
    };
    for _ in 0..100 {
        robot.write_command(&command).unwrap();
    }
    assert!(robot.read_state(&mut state).unwrap());
    let t = 0.1;
    for k in 0..2 {
        for d in 0..3 {
            let expected = command.force[k][d] * t / 10.0;
            assert!(
                (state.v[k][d] - expected).abs() < 1e-9,
                "v[{k}][{d}] = {}",
                state.v[k][d]
            );
        }
    }
    assert_eq!(state.time, 0.1);
    // A NaN is refused before anything is stepped.
    let mut bad = command;
    bad.force[1][2] = f64::NAN;
    assert!(robot
        .write_command(&bad)
        .unwrap_err()
        .to_string()
        .starts_with("command:"));
    assert_eq!(robot.scene().steps(), 100);
}

/// One DMP with the tracking feedback of eqs (13)-(14) on: the measured position matters.
fn feedback_dmp() -> coopdmp::dmp::DiscreteDmp {
    let mut dmp = discrete(&[-0.25, 0.0], &[0.05, 0.2], 0.3);
    let mut exec = *dmp.execution();
    exec.feedback = Feedback {
        alpha_err: 5.0,
        gamma_err: 1e3,
    };
    dmp.set_execution(exec).unwrap();
    dmp
}

fn one_end_effector() -> SceneConfig {
    SceneConfig::without_beam(vec![Vector3::new(-0.25, 0.0, 0.0)])
}

#[test]
fn a_single_dmp_against_one_end_effector_is_the_offline_closed_loop_bit_for_bit() {
    let ticks = 300;
    let scene = Scene::new(one_end_effector(), Timeline::default()).unwrap();
    let mut offline = Experiment::new(scene, feedback_dmp()).unwrap();
    offline.run(ticks).unwrap();
    let mut robot = SceneRobot::new(one_end_effector(), Timeline::default()).unwrap();
    assert_eq!(robot.end_effectors(), 1);
    let mut planner = feedback_dmp();
    let report = run_loop(
        &mut planner,
        &mut robot,
        &mut ManualClock::new(),
        &LoopConfig::default(),
        ticks,
    )
    .unwrap();
    let (online, expected) = (robot.scene().records(), offline.scene().records());
    assert_eq!(online.len(), ticks);
    assert_eq!(online.position(0), expected.position(0));
    assert_eq!(online.desired_position(0), expected.desired_position(0));
    assert_eq!(planner.position(), offline.source().position());
    assert_eq!(report.records.end_effectors, 1);
    assert_eq!(report.records.x.len(), 3 * ticks);
    // The feedback saw the measured positions: the open-loop DMP ends elsewhere.
    let mut open = feedback_dmp();
    for _ in 0..ticks {
        open.step(1e-3, None).unwrap();
    }
    assert_ne!(open.position(), planner.position());
}

#[test]
fn a_team_of_three_against_three_end_effectors_is_the_offline_closed_loop_bit_for_bit() {
    let starts = [[-0.25, 0.0], [0.25, 0.0], [0.0, 0.4]];
    let goals = [[-0.05, 0.3], [0.45, 0.3], [0.2, 0.7]];
    let dmps: Vec<_> = (0..3)
        .map(|i| discrete(&starts[i], &goals[i], i as f64))
        .collect();
    let flat: Vec<f64> = starts.iter().flatten().copied().collect();
    let team = || {
        let f = Formation::minimally_rigid(&flat, 2, 1.0).unwrap();
        Team::new(
            &dmps,
            f,
            Cooperation::paper_discrete(),
            Execution::default(),
        )
        .unwrap()
    };
    let config = SceneConfig::without_beam(
        starts
            .iter()
            .map(|s| Vector3::new(s[0], s[1], 0.0))
            .collect::<Vec<_>>(),
    );
    let ticks = 200;
    let (offline, _) = run_experiment(
        config.clone(),
        Timeline::default(),
        team(),
        CouplingSource::Measured,
        ticks as f64 * 1e-3,
    )
    .unwrap();
    let mut robot = SceneRobot::new(config, Timeline::default()).unwrap();
    let report = run_loop(
        &mut team(),
        &mut robot,
        &mut ManualClock::new(),
        &LoopConfig::default(),
        ticks,
    )
    .unwrap();
    let online = robot.scene().records();
    for k in 0..3 {
        assert_eq!(online.position(k), offline.position(k));
        assert_eq!(online.desired_position(k), offline.desired_position(k));
    }
    // Row i, end-effector 2, axis y.
    let i = ticks - 1;
    assert_eq!(
        report.records.x[9 * i + 3 * 2 + 1],
        online.get(i).unwrap().x[2].y
    );
}

#[test]
fn a_command_or_robot_of_another_count_is_refused_by_name() {
    let mut one = SceneRobot::new(one_end_effector(), Timeline::default()).unwrap();
    let pair = RobotCommand {
        count: 2,
        ..RobotCommand::default()
    };
    let err = one.write_command(&pair).unwrap_err();
    assert!(err.to_string().starts_with("command.count:"), "{err}");
    assert_eq!(one.scene().steps(), 0);
    // More end-effectors than a link carries.
    let many: Vec<_> = (0..=coopdmp::realtime::MAX_END_EFFECTORS)
        .map(|k| Vector3::new(k as f64, 0.0, 0.0))
        .collect();
    let err = SceneRobot::new(SceneConfig::without_beam(many), Timeline::default())
        .err()
        .unwrap();
    assert!(err.to_string().starts_with("config.start:"), "{err}");
}
