//! The UDP robot link on loopback, bounded in time (each test well under a second of loop):
//! the cooperative loop against the simulated robot server, both watchdogs, and every kind of
//! bad packet dropped and counted, never applied.

use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use coopdmp::realtime::packet::{self, Packet, MAX_SIZE};
use coopdmp::realtime::{
    run_loop, LoopConfig, MonotonicClock, Pacing, Robot, RobotCommand, RobotState, RunnerConfig,
    SimRobotConfig, SimRobotReport, SimRobotServer, UdpRobot,
};
use coopdmp::scene::SceneConfig;
use nalgebra::Vector3;

#[allow(dead_code)]
mod realtime_common;

fn loopback() -> SocketAddr {
    "127.0.0.1:0".parse().unwrap()
}

/// Starts a simulated robot for at most `duration` s; returns its address, the stop flag and
/// the thread that returns its report.
fn serve(
    duration: f64,
    watchdog: u32,
) -> (
    SocketAddr,
    &'static AtomicBool,
    std::thread::JoinHandle<SimRobotReport>,
) {
    serve_scene(duration, watchdog, SimRobotConfig::default().scene)
}

/// [`serve`] with the robot's scene.
fn serve_scene(
    duration: f64,
    watchdog: u32,
    scene: SceneConfig,
) -> (
    SocketAddr,
    &'static AtomicBool,
    std::thread::JoinHandle<SimRobotReport>,
) {
    let config = SimRobotConfig {
        watchdog,
        scene,
        ..SimRobotConfig::default()
    };
    let server = SimRobotServer::bind(loopback(), config).unwrap();
    let addr = server.local_addr().unwrap();
    let stop: &'static AtomicBool = Box::leak(Box::new(AtomicBool::new(false)));
    let handle = std::thread::spawn(move || server.run(duration, stop).unwrap());
    (addr, stop, handle)
}

/// The loop's defaults, ticked by the robot's state packets.
fn robot_clocked() -> LoopConfig {
    LoopConfig {
        runner: RunnerConfig {
            pacing: Pacing::External,
            ..RunnerConfig::default()
        },
        ..LoopConfig::default()
    }
}

#[test]
fn a_robot_clocked_team_drives_the_simulated_robot_and_its_watchdog_holds_after() {
    let (addr, stop, server) = serve(2.0, 20);
    let mut robot = UdpRobot::connect(addr, 2.0).unwrap();
    let mut planner = realtime_common::team();
    let config = robot_clocked();
    let report = run_loop(
        &mut planner,
        &mut robot,
        &mut MonotonicClock::new(),
        &config,
        300,
    )
    .unwrap();
    // The controller is silent now: the robot must report holding within its watchdog's 20
    // periods (bounded here by 1.5 s of a loaded machine).
    let waited = std::time::Instant::now();
    let mut state = RobotState::default();
    let mut held = false;
    while !held && waited.elapsed() < Duration::from_millis(1500) {
        robot.wait_state(10_000_000).unwrap();
        robot.read_state(&mut state).unwrap();
        held = state.holding;
    }
    stop.store(true, Ordering::Relaxed);
    assert!(held, "the robot never reported holding");
    let sim = server.join().unwrap();

    let fresh = report.records.fresh.iter().filter(|f| **f).count();
    assert!(fresh > 200, "only {fresh} of 300 ticks had a new state");
    assert_eq!(report.counters.malformed, 0);
    assert_eq!(report.counters.out_of_order, 0);
    // The robot's time stamps increase by its period, 1 ms.
    let t = &report.records.time;
    assert!(t.windows(2).all(|w| w[1] >= w[0]));
    assert!(sim.commands_applied > 200, "{:?}", sim.counters);
    assert_eq!(sim.counters.malformed, 0);
    assert!(!sim.round_trip_ns.is_empty());
    assert!(sim
        .round_trip_ns
        .iter()
        .all(|rt| *rt > 0 && *rt < 1_000_000_000));
    // After the controller stopped, the robot held: one trip, then holding periods (how many
    // depends on the load: a loaded machine skips periods).
    assert_eq!(sim.watchdog_trips, 1, "{:?}", sim.counters);
    assert!(sim.held_periods >= 1);
    // Round trips are stamped on arrival: most well inside the period.
    let mut rt = sim.round_trip_ns.clone();
    rt.sort_unstable();
    assert!(
        rt[rt.len() / 2] < 1_000_000,
        "median round trip {} ns",
        rt[rt.len() / 2]
    );
    // The team moved the grips: the last measured position is not the start.
    let last = &report.records.x[report.records.x.len() - 6..];
    assert!((last[0] + 0.25).abs() > 1e-6 || last[1].abs() > 1e-6);
}

#[test]
fn bad_commands_are_dropped_and_counted_never_applied() {
    let (addr, stop, server) = serve(2.0, 1000);
    let socket = UdpSocket::bind(loopback()).unwrap();
    socket
        .set_read_timeout(Some(Duration::from_secs(1)))
        .unwrap();
    let mut buf = [0u8; MAX_SIZE];
    let n = packet::encode_hello(&mut buf);
    socket.send_to(&buf[..n], addr).unwrap();
    let recv_state = |buf: &mut [u8; MAX_SIZE]| -> RobotState {
        loop {
            let (n, _) = socket.recv_from(buf).unwrap();
            if let Ok(Packet::State(s)) = packet::decode(&buf[..n]) {
                return s;
            }
        }
    };
    let state = recv_state(&mut buf);
    let mut good = RobotCommand::hold(state.x, state.count);
    good.seq = 10;
    good.state_seq = state.seq;
    let send = |c: &RobotCommand, mangle: &dyn Fn(&mut [u8], usize) -> usize| {
        let mut b = [0u8; MAX_SIZE];
        let n = packet::encode_command(c, &mut b);
        let n = mangle(&mut b, n);
        socket.send_to(&b[..n], addr).unwrap();
    };
    let keep = |_: &mut [u8], n: usize| n;
    send(&good, &keep); // accepted
    send(&good, &keep); // same seq: out of order
    let mut older = good;
    older.seq = 9;
    send(&older, &keep); // lower seq: out of order
    let mut nan = good;
    nan.seq = 11;
    nan.x[0][0] = f64::NAN;
    send(&nan, &keep); // malformed (non-finite)
    send(&good, &|_, n| n - 8); // malformed (size)
    let mut one = good;
    one.seq = 11;
    one.count = 1;
    send(&one, &keep); // malformed: a command for another end-effector count
    send(&good, &|b, n| {
        b[2] = 99;
        n
    }); // malformed (version)
    let mut future = good;
    future.seq = 12;
    future.state_seq = state.seq + 10_000;
    send(&future, &keep); // stale: answers a state not sent
    std::thread::sleep(Duration::from_millis(30));
    let later = recv_state(&mut buf);
    let mut old = good;
    old.seq = 13;
    old.state_seq = 0; // far more than max_command_age periods old
    if later.seq > 10 {
        send(&old, &keep); // stale
    }
    std::thread::sleep(Duration::from_millis(30));
    stop.store(true, Ordering::Relaxed);
    let sim = server.join().unwrap();
    assert_eq!(sim.counters.accepted, 1, "{:?}", sim.counters);
    assert_eq!(sim.counters.out_of_order, 2);
    assert_eq!(sim.counters.malformed, 4);
    assert_eq!(sim.counters.stale, 1 + (later.seq > 10) as u64);
    // The robot stayed finite and where it was told to hold.
    let last = recv_state(&mut buf);
    assert!(last.x.iter().flatten().all(|c| c.is_finite()));
}

#[test]
fn the_controller_drops_bad_states_and_keeps_the_newest() {
    // A fake robot: we send the states ourselves.
    let fake = UdpSocket::bind(loopback()).unwrap();
    fake.set_read_timeout(Some(Duration::from_secs(1))).unwrap();
    let addr = fake.local_addr().unwrap();
    let client = std::thread::spawn(move || {
        let mut robot = UdpRobot::connect(addr, 2.0).unwrap();
        let mut s = RobotState::default();
        // Wait until the test has sent its batch (the marker state seq 100).
        for _ in 0..200 {
            robot.wait_state(10_000_000).unwrap();
            robot.read_state(&mut s).unwrap();
            if s.seq == 100 {
                break;
            }
        }
        (s, robot.counters())
    });
    let mut buf = [0u8; MAX_SIZE];
    let (_, from) = fake.recv_from(&mut buf).unwrap(); // the hello
    let send = |seq: u64, time: f64, mangle: bool| {
        let state = RobotState {
            seq,
            time,
            count: 2,
            ..RobotState::default()
        };
        let mut b = [0u8; MAX_SIZE];
        let n = packet::encode_state(&state, &mut b);
        if mangle {
            b[HEADER_X] = 0xff;
            b[HEADER_X + 6] = 0xf0;
            b[HEADER_X + 7] = 0x7f; // NaN bits in x[0][0]
        }
        fake.send_to(&b[..n], from).unwrap();
    };
    send(5, 0.005, false); // accepted (connect takes it)
    std::thread::sleep(Duration::from_millis(20));
    send(4, 0.004, false); // out of order
    send(6, 0.006, true); // malformed
    fake.send_to(b"hello robot", from).unwrap(); // malformed
    let three = RobotState {
        seq: 7,
        count: 3,
        ..RobotState::default()
    };
    let n = packet::encode_state(&three, &mut buf);
    fake.send_to(&buf[..n], from).unwrap(); // malformed: not the robot's count
    send(99, 0.099, false); // superseded by 100 in the same read: stale (if read together)
    send(100, 0.1, false);
    let (last, counters) = client.join().unwrap();
    assert_eq!((last.seq, last.time), (100, 0.1));
    assert_eq!(counters.out_of_order, 1, "{counters:?}");
    assert_eq!(counters.malformed, 3, "{counters:?}");
    assert_eq!(counters.accepted, 3, "{counters:?}");
}

/// Byte offset of x[0][0] in a state packet.
const HEADER_X: usize = 32;

#[test]
fn bad_server_settings_are_refused_by_name() {
    let bad = |c: SimRobotConfig| {
        SimRobotServer::bind(loopback(), c)
            .err()
            .unwrap()
            .to_string()
    };
    assert!(bad(SimRobotConfig {
        watchdog: 0,
        ..SimRobotConfig::default()
    })
    .starts_with("watchdog:"));
    assert!(bad(SimRobotConfig {
        rate: f64::NAN,
        ..SimRobotConfig::default()
    })
    .starts_with("rate:"));
    assert!(bad(SimRobotConfig {
        max_command_age: 0,
        ..SimRobotConfig::default()
    })
    .starts_with("max_command_age:"));
    // Nobody listening: connect gives up after its timeout, naming the server.
    let silent = UdpSocket::bind(loopback()).unwrap();
    let err = UdpRobot::connect(silent.local_addr().unwrap(), 0.05)
        .err()
        .unwrap();
    assert!(err.to_string().starts_with("server:"), "{err}");
}

#[test]
fn a_single_dmp_drives_a_one_armed_simulated_robot() {
    let scene = SceneConfig::without_beam(vec![Vector3::new(-0.25, 0.0, 0.0)]);
    let (addr, stop, server) = serve_scene(2.0, 20, scene);
    let mut robot = UdpRobot::connect(addr, 2.0).unwrap();
    assert_eq!(robot.end_effectors(), 1);
    // A pair's team is refused by the robot's count, before any tick.
    let err = run_loop(
        &mut realtime_common::team(),
        &mut robot,
        &mut MonotonicClock::new(),
        &LoopConfig::default(),
        10,
    )
    .unwrap_err();
    assert!(
        err.to_string().starts_with("team: expected 1 agents"),
        "{err}"
    );
    let mut planner = realtime_common::discrete(&[-0.25, 0.0], &[0.05, 0.3], 0.0);
    let config = robot_clocked();
    let report = run_loop(
        &mut planner,
        &mut robot,
        &mut MonotonicClock::new(),
        &config,
        300,
    )
    .unwrap();
    stop.store(true, Ordering::Relaxed);
    let sim = server.join().unwrap();
    assert_eq!(report.records.end_effectors, 1);
    assert_eq!(report.records.x.len(), 3 * 300);
    assert_eq!(report.counters.malformed, 0);
    assert_eq!(sim.counters.malformed, 0, "{:?}", sim.counters);
    assert!(sim.commands_applied > 200, "{:?}", sim.counters);
    // The arm followed the DMP toward its goal (0.05, 0.3): it left the start.
    let last = &report.records.x[3 * 299..];
    assert!(last[0] > -0.25 + 1e-4 && last[1] > 1e-4, "{last:?}");
}
