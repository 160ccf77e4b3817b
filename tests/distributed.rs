//! One distributed agent's loop on a manual clock: a neighbour is scripted message by message
//! (delivered as the loop sleeps), so every hold, resume, abort and overrun happens at an exact
//! tick and no test sleeps. The claims:
//!
//! - the guard drops each kind of bad message for its reason (the attacks of issue 20) and
//!   accepts a neighbour's honest ones;
//! - a neighbour silent for longer than the staleness limit makes the agent hold at the first
//!   tick past the limit, not a step later; it resumes at the first fresh state and aborts after
//!   `abort_after` held; while held the position does not move by a bit;
//! - a short overrun is caught up by running the missed steps back to back, a long one
//!   re-anchors the schedule (event "overrun") and loses no step;
//! - stop ends the run at the next tick, a neighbour never heard ends it as a start timeout;
//! - after the start, a run allocates the same whatever its length: the tick allocates nothing.

use coopdmp::distributed::{
    wire, AgentLoop, AgentSettings, EventKind, Guard, GuardConfig, Outcome, Reason, Shared,
};
use coopdmp::realtime::{Clock, ManualClock, ManualTime, SleepStrategy};
use coopdmp::LocalAgent;
use std::sync::Arc;

mod counting_alloc;
mod realtime_common;

const MS: u64 = 1_000_000;
/// The wall clock's reading at the manual clock's 0 (ns since the Unix epoch).
const EPOCH: i64 = 1_800_000_000 * 1_000_000_000;

fn msg(
    agent: u16,
    flags: u8,
    run: u64,
    seq: u64,
    t: i64,
    x: &[f64],
    v: &[f64],
    t_agent: f64,
) -> Vec<u8> {
    let h = wire::Header {
        agent,
        flags,
        n: x.len() as u16,
        run,
        seq,
        t_send_ns: t,
        t_agent,
    };
    wire::encode(&h, x, v).unwrap()
}

#[test]
fn the_guard_drops_each_kind_of_bad_message_for_its_reason() {
    let now = EPOCH;
    let mut g = Guard::new(GuardConfig {
        neighbours: vec![2, 0],
        n_dims: 2,
        run_tag: 7,
        dt: 0.001,
        staleness_limit: 0.05,
        clock_tolerance: 0.01,
        workspace_bound: 10.0,
        velocity_bound: 10.0,
    })
    .unwrap();
    let good = |seq: u64, t: i64| msg(2, 0, 7, seq, t, &[0.5, 0.0], &[0.0, 0.0], 0.0);
    let m = good(0, now);
    let with = |f: &dyn Fn(&mut Vec<u8>)| {
        let mut b = m.clone();
        f(&mut b);
        b
    };
    let nan = f64::NAN;
    let bad: Vec<(Reason, Vec<Vec<u8>>)> = vec![
        (
            Reason::Malformed,
            vec![
                vec![],
                b"CD".to_vec(),
                m[..m.len() - 8].to_vec(),
                with(&|b| b[0] = b'X'),
                with(&|b| b[2] = 1),
            ],
        ),
        (
            Reason::Dims,
            vec![
                msg(2, 0, 7, 0, now, &[], &[], 0.0),
                msg(2, 0, 7, 0, now, &[1.0; 3], &[0.0; 3], 0.0),
            ],
        ),
        (
            Reason::ForgedId,
            vec![
                msg(0, 0, 7, 0, now, &[0.5, 0.0], &[0.0, 0.0], 0.0),
                msg(1, 0, 7, 0, now, &[0.5, 0.0], &[0.0, 0.0], 0.0),
            ],
        ),
        (
            Reason::Run,
            vec![
                msg(2, 0, 8, 0, now, &[0.5, 0.0], &[0.0, 0.0], 0.0),
                msg(2, wire::FINISHED, 0, 0, now, &[0.5, 0.0], &[0.0, 0.0], 0.0),
            ],
        ),
        (
            Reason::Flags,
            vec![msg(2, 64, 7, 0, now, &[0.5, 0.0], &[0.0, 0.0], 0.0)],
        ),
        (
            Reason::Nonfinite,
            vec![
                msg(2, 0, 7, 0, now, &[nan, 0.0], &[0.0, 0.0], 0.0),
                msg(2, 0, 7, 0, now, &[0.5, 0.0], &[0.0, f64::INFINITY], 0.0),
                msg(2, 0, 7, 0, now, &[0.5, 0.0], &[0.0, 0.0], nan),
                msg(2, 0, 7, 0, now, &[0.5, 0.0], &[0.0, 0.0], -1.0),
            ],
        ),
        (
            Reason::PositionBound,
            vec![
                msg(2, 0, 7, 0, now, &[1e300, 0.0], &[0.0, 0.0], 0.0),
                msg(2, 0, 7, 0, now, &[0.0, -10.5], &[0.0, 0.0], 0.0),
            ],
        ),
        (
            Reason::VelocityBound,
            vec![msg(2, 0, 7, 0, now, &[0.5, 0.0], &[0.0, 1e300], 0.0)],
        ),
        (
            Reason::Future,
            vec![
                good(0, now + 3_600_000_000_000),
                good(0, now + 20 * MS as i64),
            ],
        ),
        (
            Reason::TooOld,
            vec![good(0, now - 60 * MS as i64), good(0, i64::MIN)],
        ),
        (
            Reason::SeqJump,
            vec![good(1 << 63, now), good(u64::MAX, now), good(53, now)],
        ),
    ];
    for (reason, bufs) in &bad {
        for buf in bufs {
            assert_eq!(g.check(0, buf, now).map(|_| ()), Err(*reason), "{reason:?}");
        }
    }
    // A good first message, then the sequence and stamp rules relative to it.
    let ms = MS as i64;
    let st = g.check(0, &good(0, now - ms), now).unwrap();
    assert_eq!(
        (st.header.agent, st.header.run, st.position),
        (2, 7, [0.5, 0.0, 0.0])
    );
    assert_eq!(
        g.check(0, &good(0, now - 2 * ms), now).map(|_| ()),
        Err(Reason::TimeBackwards)
    );
    // 10 ms later: at most 10 steps plus the catch-up slack.
    let later = now + 9 * ms;
    assert_eq!(
        g.check(0, &good(10 + 52 + 1, later), later).map(|_| ()),
        Err(Reason::SeqJump)
    );
    assert!(g.check(0, &good(10 + 52, later), later).is_ok());
    let t = now + 9 * ms + ms / 2;
    assert_eq!(
        g.check(0, &good(61, t), t).map(|_| ()),
        Err(Reason::SeqBackwards)
    );
    // Slot 1 is agent 0's key: an agent-2 message there is forged; a slot beyond is no one's.
    assert_eq!(
        g.check(1, &good(0, now), now).map(|_| ()),
        Err(Reason::ForgedId)
    );
    let own = msg(0, 0, 7, 0, now, &[0.5, 0.0], &[0.0, 0.0], 0.0);
    assert!(g.check(1, &own, now).is_ok());
    assert_eq!(g.check(2, &own, now).map(|_| ()), Err(Reason::ForgedId));
}

/// A manual clock that, before each sleep ends, delivers what the script sends up to the
/// deadline.
struct FeedClock<F: FnMut(u64)> {
    inner: ManualClock,
    feed: F,
}

impl<F: FnMut(u64)> Clock for FeedClock<F> {
    fn now(&mut self) -> u64 {
        self.inner.now()
    }
    fn sleep_until(&mut self, deadline: u64, strategy: SleepStrategy) {
        (self.feed)(deadline);
        self.inner.sleep_until(deadline, strategy);
    }
}

/// Neighbour 1 of agent 0, sending one running state a millisecond (at `k` ms, seq `k`,
/// arriving 0.2 ms later) while `sending(k)`; `flags(k)` are its flags.
fn neighbour(
    shared: Arc<Shared>,
    sending: impl Fn(u64) -> bool,
    flags: impl Fn(u64) -> u8,
) -> impl FnMut(u64) {
    let mut next = 0u64;
    move |deadline| {
        while next * MS + MS / 5 <= deadline {
            let k = next;
            next += 1;
            if !sending(k) {
                continue;
            }
            let t = EPOCH + (k * MS) as i64;
            let h = wire::Header {
                agent: 1,
                flags: flags(k),
                n: 2,
                run: 99,
                seq: k,
                t_send_ns: t,
                t_agent: 0.0,
            };
            // On the stack: the allocation test counts this thread.
            let mut b = [0; wire::MAX_MESSAGE];
            let len = wire::encode_into(&h, &[0.25, 0.0], &[0.0, 0.0], &mut b).unwrap();
            shared.receive(0, &b[..len], t + (MS / 5) as i64);
        }
    }
}

fn agent0() -> LocalAgent<coopdmp::dmp::DiscreteShape> {
    LocalAgent::from_team(&realtime_common::team(), 0).unwrap()
}

fn settings(steps: usize) -> AgentSettings {
    AgentSettings {
        steps,
        run_tag: 99,
        // 20.5 ms: the ages of the script are whole milliseconds, none on the limit.
        staleness_limit: 0.0205,
        abort_after: 0.1,
        start_timeout: 0.05,
        goal_tolerance: None,
        sleep: SleepStrategy::Sleep,
        ..AgentSettings::default()
    }
}

fn wall_of(time: ManualTime) -> impl FnMut() -> i64 {
    move || EPOCH + time.now() as i64
}

fn names(shared: &Shared) -> Vec<&'static str> {
    shared
        .drain_events()
        .iter()
        .map(|e| e.kind.name())
        .collect()
}

#[test]
fn a_silent_neighbour_makes_the_agent_hold_at_the_limit_then_resume_then_abort() {
    let mut run = AgentLoop::new(agent0(), settings(400)).unwrap();
    let shared = run.shared();
    let inner = ManualClock::new();
    let mut wall = wall_of(inner.time());
    // Silent from 100 to 150 ms, and for good from 200 ms.
    let feed = neighbour(
        shared.clone(),
        |k| k < 100 || (150..200).contains(&k),
        |_| 0,
    );
    let mut clock = FeedClock { inner, feed };
    assert_eq!(run.run(&mut clock, &mut wall), Outcome::Aborted);
    let events = shared.drain_events();
    let kinds: Vec<_> = events.iter().map(|e| e.kind.name()).collect();
    assert_eq!(kinds, ["start", "hold", "resume", "hold", "abort", "end"]);
    // The start: at 1 ms (the first message arrived at 0.2 ms); tick i runs at (i + 1) ms and
    // sees the message sent 1 ms before, seq i.
    let r = shared.records();
    assert_eq!(r.seq[5], 5);
    assert_eq!(r.ages[5], 1e-3);
    // The last message before the first silence was sent at 99 ms: at 120 ms (tick 119) its age
    // is 21 ms > 20.5 ms, the first tick past the limit.
    let EventKind::Hold { stale } = &events[1].kind else {
        panic!()
    };
    assert_eq!(
        (stale[0].neighbour, stale[0].waiting, stale[0].stopped),
        (1, false, false)
    );
    assert!((stale[0].age - 0.021).abs() < 1e-12, "{}", stale[0].age);
    let first_held = r.held.iter().position(|&h| h).unwrap();
    assert_eq!(first_held, 119);
    assert!(!r.held[..119].iter().any(|&h| h));
    // Fresh again at 151 ms (the 150 ms message): tick 150 resumes.
    assert!(r.held[119..150].iter().all(|&h| h) && !r.held[150]);
    // Held means held: not a bit of motion.
    let x = |k: usize| &r.x[2 * k..2 * k + 2];
    assert!((119..150).all(|k| x(k) == x(119)));
    assert_ne!(x(151), x(150));
    // Silent from 200 ms: the hold at 220 ms (tick 219); held for more than 100 ms at 321 ms,
    // tick 320 aborts before it records.
    assert_eq!(r.held.iter().skip(150).position(|&h| h), Some(219 - 150));
    let EventKind::Abort { held_for, stale } = &events[4].kind else {
        panic!()
    };
    assert!(
        (held_for - 0.101).abs() < 1e-12 && stale == &[1],
        "{held_for} {stale:?}"
    );
    assert_eq!(r.rows, 320);
    assert_eq!(shared.ticks(), 320);
    // Published: two WAITING states, one per tick, three STOPPED.
    assert_eq!(shared.outbox_counters().written, 2 + 320 + 3);
    let EventKind::End {
        outcome, received, ..
    } = &events[5].kind
    else {
        panic!()
    };
    assert_eq!((*outcome, received[0]), ("aborted", 150));
}

#[test]
fn a_short_overrun_is_caught_up_and_a_long_one_reanchors_without_losing_a_step() {
    // Wait 30 (tick 30's) wakes 5 ms late, wait 60 15 ms late; the catch-up bound is
    // min(50 periods, limit / 2) = 10.25 ms. Wait 0 is the start's, tick 0's release is the
    // start itself (no wait), and the ticks of a burst do not wait: wait 60 is tick 65's.
    let mut delays = vec![0; 1000];
    delays[30] = 5 * MS;
    delays[60] = 15 * MS;
    let mut run = AgentLoop::new(agent0(), settings(100)).unwrap();
    let shared = run.shared();
    let inner = ManualClock::with_wake_delays(delays);
    let mut wall = wall_of(inner.time());
    let feed = neighbour(shared.clone(), |_| true, |_| 0);
    let mut clock = FeedClock { inner, feed };
    // The neighbour never finishes: the run lingers, then ends complete.
    assert_eq!(run.run(&mut clock, &mut wall), Outcome::Complete);
    let r = shared.records();
    assert_eq!(r.rows, 100);
    let late_ms: Vec<f64> = r.lateness.iter().map(|l| (l * 1e3).round()).collect();
    // 5 ms late, then back to back: 4, 3, 2, 1 ms late, then on time again.
    assert_eq!(&late_ms[30..36], &[5.0, 4.0, 3.0, 2.0, 1.0, 0.0]);
    // 15 ms late: re-anchored, the next ones on time on the moved grid.
    assert_eq!(&late_ms[64..67], &[0.0, 15.0, 0.0]);
    assert_eq!(late_ms.iter().filter(|&&l| l > 0.0).count(), 6);
    let events = shared.drain_events();
    let overruns: Vec<f64> = events
        .iter()
        .filter_map(|e| match e.kind {
            EventKind::Overrun { late } => Some(late),
            _ => None,
        })
        .collect();
    assert_eq!(overruns, [0.015]);
    assert!(!r.held.iter().any(|&h| h));
}

#[test]
fn stop_ends_the_run_at_the_next_tick_and_silence_ends_it_as_a_start_timeout() {
    let mut run = AgentLoop::new(agent0(), settings(400)).unwrap();
    let shared = run.shared();
    let inner = ManualClock::new();
    let mut wall = wall_of(inner.time());
    let mut feed = neighbour(shared.clone(), |_| true, |_| 0);
    let stop = shared.clone();
    let mut clock = FeedClock {
        inner,
        feed: move |d| {
            feed(d);
            if d >= 50 * MS {
                stop.stop();
            }
        },
    };
    assert_eq!(run.run(&mut clock, &mut wall), Outcome::Stopped);
    // Asked before the 50 ms tick (tick 49) woke: it stops without a step.
    assert_eq!(shared.records().rows, 49);
    assert_eq!(names(&shared), ["start", "stopped", "end"]);

    let mut run = AgentLoop::new(agent0(), settings(400)).unwrap();
    let shared = run.shared();
    let inner = ManualClock::new();
    let mut wall = wall_of(inner.time());
    let mut clock = FeedClock {
        inner,
        feed: |_| {},
    };
    assert_eq!(
        run.run(&mut clock, &mut wall),
        Outcome::StartTimeout { missing: vec![1] }
    );
    assert_eq!(names(&shared), ["start_timeout"]);
    assert_eq!(shared.records().rows, 0);
    // It waited 50 ms, publishing WAITING (not READY) every period.
    assert_eq!(shared.outbox_counters().written, 52);
}

#[test]
fn a_waiting_or_stopped_neighbour_makes_the_agent_hold() {
    // The neighbour is READY but never starts (WAITING throughout): after one staleness limit
    // from the start the agent holds rather than move alone.
    let mut run = AgentLoop::new(agent0(), settings(100)).unwrap();
    let shared = run.shared();
    let inner = ManualClock::new();
    let mut wall = wall_of(inner.time());
    let feed = neighbour(shared.clone(), |_| true, |_| wire::WAITING | wire::READY);
    let mut clock = FeedClock { inner, feed };
    assert_eq!(run.run(&mut clock, &mut wall), Outcome::Held);
    let r = shared.records();
    let first = r.held.iter().position(|&h| h).unwrap();
    // The start is at 1 ms; 20.5 ms later, the tick at 22 ms (tick 21) is the first past it.
    assert_eq!(first, 21);
    let events = shared.drain_events();
    let EventKind::Hold { stale } = &events[1].kind else {
        panic!()
    };
    assert!(stale[0].waiting && !stale[0].stopped);
    // STOPPED from 30 ms: held at once, whatever the age.
    let mut run = AgentLoop::new(agent0(), settings(100)).unwrap();
    let shared = run.shared();
    let inner = ManualClock::new();
    let mut wall = wall_of(inner.time());
    let feed = neighbour(
        shared.clone(),
        |_| true,
        |k| if k >= 30 { wire::STOPPED } else { 0 },
    );
    let mut clock = FeedClock { inner, feed };
    assert_eq!(run.run(&mut clock, &mut wall), Outcome::Held);
    // The 30 ms message is seen at 31 ms, tick 30.
    assert_eq!(shared.records().held.iter().position(|&h| h), Some(30));
}

fn allocations_of_a_run(steps: usize) -> usize {
    let mut run = AgentLoop::new(agent0(), settings(steps)).unwrap();
    let shared = run.shared();
    let inner = ManualClock::new();
    let mut wall = wall_of(inner.time());
    let feed = neighbour(shared.clone(), |_| true, |_| 0);
    let mut clock = FeedClock { inner, feed };
    let mut outcome = None;
    let n = counting_alloc::allocations(|| outcome = Some(run.run(&mut clock, &mut wall)));
    assert_eq!(outcome, Some(Outcome::Complete));
    assert_eq!(shared.records().rows, steps);
    n
}

#[test]
fn the_tick_allocates_nothing() {
    // The events of a run allocate (the start's neighbour list, the end's counters), the ticks
    // do not: ten times the ticks, the same allocations (messages received in the same thread
    // included: the guard, the inbox and the receipts allocate nothing either).
    let short = allocations_of_a_run(200);
    assert_eq!(allocations_of_a_run(2000), short);
    assert!(short <= 4, "{short}");
}
