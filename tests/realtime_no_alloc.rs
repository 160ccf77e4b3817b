//! No heap allocation per tick in the real-time loop: a counting global allocator counts this
//! thread's allocations. The runner with its timing record allocates nothing while it runs; the
//! whole cooperative loop (team, watchdog, records, a robot that itself does not allocate)
//! makes the same number of allocations for 10 ticks as for 5000, all of them before the first.

use coopdmp::realtime::{
    points, run_loop, Flow, FnTask, LoopConfig, ManualClock, Robot, RobotCommand, RobotState,
    Runner, RunnerConfig, Tick,
};
use coopdmp::Result;

#[allow(dead_code)]
mod realtime_common;

mod counting_alloc;
use counting_alloc::allocations;

/// A robot in memory that follows its commands exactly.
struct Echo(RobotState);

impl Robot for Echo {
    fn end_effectors(&self) -> usize {
        self.0.count
    }
    fn read_state(&mut self, state: &mut RobotState) -> Result<bool> {
        *state = self.0;
        Ok(true)
    }
    fn write_command(&mut self, command: &RobotCommand) -> Result<()> {
        self.0.seq += 1;
        self.0.time += 1e-3;
        self.0.x = command.x;
        Ok(())
    }
}

#[test]
fn the_runner_allocates_nothing_per_tick() {
    let mut runner = Runner::new(RunnerConfig::default(), 5000).unwrap();
    let mut clock = ManualClock::new();
    let time = clock.time();
    let mut task = FnTask(|_: &Tick| {
        time.advance(250_000);
        Ok(Flow::Continue)
    });
    let n = allocations(|| runner.run(&mut clock, 5000, &mut task).unwrap());
    assert_eq!(n, 0);
    assert_eq!(runner.timing().len(), 5000);
}

#[test]
fn the_cooperative_loop_allocates_only_before_its_first_tick() {
    let count = |ticks: usize| {
        let mut planner = realtime_common::team();
        let mut robot = Echo(RobotState {
            count: 2,
            x: points(&[[-0.25, 0.0, 0.0], [0.25, 0.0, 0.0]]),
            ..RobotState::default()
        });
        let config = LoopConfig::default();
        let mut report = None;
        let n = allocations(|| {
            report = Some(
                run_loop(
                    &mut planner,
                    &mut robot,
                    &mut ManualClock::new(),
                    &config,
                    ticks,
                )
                .unwrap(),
            );
        });
        assert_eq!(report.unwrap().records.len(), ticks);
        n
    };
    let (short, long) = (count(10), count(5000));
    assert_eq!(short, long, "allocations grow with the tick count");
}
