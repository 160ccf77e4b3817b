//! `RealtimeLoop`, `SceneRobot`, `UdpRobot`, `SimRobot`: conversion around [`crate::realtime`],
//! no loop logic. The loop runs in a Rust thread of its own with the GIL released; no Python
//! code is called between its first and last tick.

use std::net::{SocketAddr, ToSocketAddrs};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use super::conv;
use super::dmp::{DiscreteDMP, PeriodicDMP};
use super::errors::invalid;
use super::team::{with_team, AnyTeam, CooperativeTeam};
use crate::realtime::{
    check_count, run_loop, CatchUp, Distribution, LinkCounters, LoopConfig, LoopReport,
    MonotonicClock, Outcome, Pacing, RealtimeRequest, RealtimeStatus, RunnerConfig,
    SceneRobot as CoreScene, SimRobotConfig, SimRobotReport, SimRobotServer, SleepStrategy,
    Summary, Timing, UdpRobot as CoreUdp,
};
use crate::scene::{ArmConfig, Robot as Model, SceneConfig, Timeline};
use crate::team::CouplingSource;
use nalgebra::Vector3;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyRuntimeWarning;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The scene of a robot description: N point masses (1 to `MAX_END_EFFECTORS`) or two arms,
/// with or without the beam (`None`: the beam when there are two end-effectors).
fn scene_config(
    start: Option<&Bound<'_, PyAny>>,
    beam: Option<bool>,
    robot: &str,
    gravity: Option<&Bound<'_, PyAny>>,
) -> PyResult<SceneConfig> {
    let mut config = match robot {
        "point" => SceneConfig::default(),
        "lwr" => SceneConfig::for_robot(Model::Arm(ArmConfig::default())),
        other => {
            return Err(invalid(
                "robot",
                "one of 'point', 'lwr'",
                format!("'{other}'"),
            ))
        }
    };
    if let Some(s) = start {
        let (v, rows, _) = conv::matrix(s, "start", None, Some(3))?;
        check_count("start", rows)?;
        config.start = v.chunks_exact(3).map(Vector3::from_column_slice).collect();
    }
    if let Some(g) = gravity {
        let g = conv::vector(g, "gravity", 3)?;
        config.gravity = Vector3::new(g[0], g[1], g[2]);
    }
    match beam.unwrap_or(config.start.len() == 2) {
        true if config.start.len() != 2 => {
            return Err(invalid(
                "beam",
                "False or None for other than two end-effectors (the beam has two grips)",
                format!("True with {} end-effectors", config.start.len()),
            ))
        }
        true => {
            if let Some(b) = &mut config.beam {
                b.length = (config.start[1] - config.start[0]).norm();
            }
        }
        false => config.beam = None,
    }
    config.validate()?;
    Ok(config)
}

pub(super) fn sleep_strategy(sleep: &str, spin_us: f64) -> PyResult<SleepStrategy> {
    match sleep {
        "sleep" => Ok(SleepStrategy::Sleep),
        "spin" => Ok(SleepStrategy::Spin),
        "sleep_spin" => {
            let spin = crate::error::check::non_negative("spin_us", spin_us)?;
            Ok(SleepStrategy::SleepThenSpin {
                spin_ns: (spin * 1e3).round() as u64,
            })
        }
        other => Err(invalid(
            "sleep",
            "one of 'sleep', 'sleep_spin', 'spin'",
            format!("'{other}'"),
        )),
    }
}

fn ticks_for(duration: f64, rate: f64) -> PyResult<usize> {
    let d = crate::error::check::positive("duration", duration)?;
    let ticks = (d * rate).round();
    // 1e8 ticks = 28 hours at 1 kHz, 2.4 GB of timing and records: beyond any test bench.
    if !(1.0..=1e8).contains(&ticks) {
        return Err(invalid(
            "duration",
            "between one tick and 1e8 ticks (duration * rate)",
            format!("{d} s at {rate} Hz"),
        ));
    }
    Ok(ticks as usize)
}

fn address(host: &str, port: u16, name: &str) -> PyResult<SocketAddr> {
    (host, port)
        .to_socket_addrs()
        .ok()
        .and_then(|mut a| a.next())
        .ok_or_else(|| invalid(name, "a resolvable host", format!("'{host}'")))
}

pub(super) fn request(
    priority: Option<i32>,
    cpu: Option<usize>,
    lock_memory: bool,
) -> PyResult<RealtimeRequest> {
    if let Some(p) = priority {
        if !(1..=99).contains(&p) {
            return Err(invalid("priority", "a SCHED_FIFO priority in 1..=99", p));
        }
    }
    Ok(RealtimeRequest {
        priority,
        cpu,
        lock_memory,
    })
}

/// Shows what the operating system refused, once per call site (Python's warning filter).
fn warn_refusals(py: Python<'_>, status: &RealtimeStatus) -> PyResult<()> {
    let refusals = status.refusals();
    if !refusals.is_empty() {
        let msg =
            std::ffi::CString::new(format!("coopdmp real-time loop: {}", refusals.join("; ")))
                .unwrap_or_default();
        PyErr::warn(py, &py.get_type::<PyRuntimeWarning>(), &msg, 1)?;
    }
    Ok(())
}

/// The rapier scene in process as the robot of a :class:`RealtimeLoop`: N point masses
/// (``robot="point"``, N = 1 to 8, one per row of ``start``) or two 7-DoF arms (``"lwr"``)
/// under the impedance law (eq 11), the two carrying the beam or free, stepped once per tick
/// with ``dt = 1 / rate``. One end-effector is the robot of a single DMP; N that of a team of N.
///
/// Parameters
/// ----------
/// start : array_like, shape (N, 3), optional
///     End-effector positions (m), 1 <= N <= 8; default (-0.25, 0, 0) and (0.25, 0, 0). With a
///     beam, its length is their distance.
/// beam : bool or None
///     Whether two grips carry the beam; default (None): the beam for N = 2, free otherwise.
///     True with N other than 2 is refused.
/// robot : {"point", "lwr"}
///     The model (arms: N = 2).
/// gravity : array_like, shape (3,), optional
///     Gravity (m/s^2); default none.
///
/// Raises
/// ------
/// InvalidArgumentError
///     For a bad shape or value, naming the argument.
#[pyclass(frozen, module = "coopdmp._core", name = "SceneRobot")]
pub struct PySceneRobot {
    config: SceneConfig,
}

#[pymethods]
impl PySceneRobot {
    #[new]
    #[pyo3(signature = (start=None, *, beam=None, robot="point", gravity=None))]
    fn new(
        start: Option<&Bound<'_, PyAny>>,
        beam: Option<bool>,
        robot: &str,
        gravity: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        Ok(Self {
            config: scene_config(start, beam, robot, gravity)?,
        })
    }

    /// Number of end-effectors N.
    #[getter]
    fn end_effectors(&self) -> usize {
        self.config.n_agents()
    }

    fn __repr__(&self) -> String {
        format!(
            "SceneRobot(end_effectors={}, robot={}, beam={})",
            self.config.n_agents(),
            match self.config.robot {
                Model::Point => "'point'",
                Model::Arm(_) => "'lwr'",
            },
            if self.config.beam.is_some() {
                "True"
            } else {
                "False"
            }
        )
    }
}

/// A robot in another process over UDP (the :mod:`coopdmp` packet format, e.g. a
/// :class:`SimRobot` or ``coopdmp sim-robot``). A loop connects at the start of each run.
///
/// Parameters
/// ----------
/// port : int
///     The robot's UDP port.
/// host : str
///     The robot's host; default loopback.
/// connect_timeout : float
///     How long a run waits for the robot's first state (s), > 0. Its first state also gives
///     the robot's end-effector count, which the loop's planner must match.
///
/// Raises
/// ------
/// InvalidArgumentError
///     For a host that does not resolve or a non-positive ``connect_timeout``.
#[pyclass(frozen, module = "coopdmp._core", name = "UdpRobot")]
pub struct PyUdpRobot {
    server: SocketAddr,
    connect_timeout: f64,
}

#[pymethods]
impl PyUdpRobot {
    #[new]
    #[pyo3(signature = (port, *, host="127.0.0.1", connect_timeout=1.0))]
    fn new(
        port: u16,
        host: &str,
        #[pyo3(from_py_with = crate::py::conv::real::connect_timeout)] connect_timeout: f64,
    ) -> PyResult<Self> {
        crate::error::check::positive("connect_timeout", connect_timeout)?;
        Ok(Self {
            server: address(host, port, "host")?,
            connect_timeout,
        })
    }

    fn __repr__(&self) -> String {
        format!("UdpRobot({})", self.server)
    }
}

/// What a loop drives: a team, or one DMP (the planner of a one-armed robot).
enum Planner {
    Team(Py<CooperativeTeam>),
    Discrete(Py<DiscreteDMP>),
    Periodic(Py<PeriodicDMP>),
}

impl Planner {
    fn from_py(obj: &Bound<'_, PyAny>) -> PyResult<Self> {
        if let Ok(t) = obj.cast::<CooperativeTeam>() {
            Ok(Self::Team(t.clone().unbind()))
        } else if let Ok(d) = obj.cast::<DiscreteDMP>() {
            Ok(Self::Discrete(d.clone().unbind()))
        } else if let Ok(d) = obj.cast::<PeriodicDMP>() {
            Ok(Self::Periodic(d.clone().unbind()))
        } else {
            Err(invalid(
                "team",
                "a CooperativeTeam (one agent per end-effector), a DiscreteDMP or a PeriodicDMP \
                 (one end-effector)",
                conv::type_name(obj),
            ))
        }
    }
}

enum RobotSpec {
    Scene(Box<SceneConfig>),
    Udp(SocketAddr, f64),
}

/// A cooperative team, or a single DMP, against a robot at a fixed rate, in a Rust thread with
/// the GIL released.
///
/// Each tick reads the robot's state, sends the planner's desired state for now and advances
/// the planner by one period with the measured positions: a team's coupling (eqs 15-17;
/// ``coupling="planned"`` couples the desired positions instead), a single DMP's tracking
/// feedback and phase slowing (eqs 13-14, active with nonzero ``alpha_err`` / ``gamma_err``;
/// ``coupling="planned"`` runs it open loop). No Python code runs inside the loop.
///
/// Parameters
/// ----------
/// team : CooperativeTeam, DiscreteDMP or PeriodicDMP
///     The planner, advanced in place by a run: a team with one agent per end-effector of the
///     robot, or one DMP for a robot with one end-effector; 1-3 dims (the first world axes).
/// robot : SceneRobot or UdpRobot
///     The robot.
/// rate : float
///     Loop rate (Hz), 1 to 1e6. Typical: 1000.
/// clocked_by : {"host", "robot"}
///     ``"host"``: absolute deadlines on the monotonic clock; ``"robot"``: a tick per state packet
///     (a UDP robot; waits at most one period for each).
/// sleep : {"sleep_spin", "sleep", "spin"}
///     How to wait for a deadline; ``sleep_spin`` spins the last ``spin_us`` microseconds.
/// spin_us : float
///     Spin window (us), >= 0 and at most one period. Typical: 100.
/// catch_up : {"skip", "burst", "restart"}
///     After an overrun: skip passed slots, run them back to back, or restart the grid.
/// watchdog : int
///     Ticks without a new state before the loop holds the last measured position (>= 1).
/// coupling : {"measured", "planned"}
///     Where the team's coupling (a DMP's feedback) comes from.
/// priority, cpu, lock_memory
///     Best effort ``SCHED_FIFO`` priority (1-99), CPU pinning and ``mlockall``; a refusal is
///     warned about (``RuntimeWarning``) and the loop runs anyway.
///
/// Raises
/// ------
/// InvalidArgumentError
///     For a bad argument, naming it.
#[pyclass(module = "coopdmp._core")]
pub struct RealtimeLoop {
    planner: Planner,
    robot: RobotSpec,
    config: LoopConfig,
}

#[pymethods]
impl RealtimeLoop {
    #[new]
    #[pyo3(signature = (team, robot, rate=1000.0, *, clocked_by="host", sleep="sleep_spin",
        spin_us=100.0, catch_up="skip", watchdog=20, coupling="measured", priority=None, cpu=None,
        lock_memory=false))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        team: &Bound<'_, PyAny>,
        robot: &Bound<'_, PyAny>,
        #[pyo3(from_py_with = crate::py::conv::real::rate)] rate: f64,
        clocked_by: &str,
        sleep: &str,
        #[pyo3(from_py_with = crate::py::conv::real::spin_us)] spin_us: f64,
        catch_up: &str,
        watchdog: u32,
        coupling: &str,
        priority: Option<i32>,
        cpu: Option<usize>,
        lock_memory: bool,
    ) -> PyResult<Self> {
        let planner = Planner::from_py(team)?;
        let robot = if let Ok(s) = robot.cast::<PySceneRobot>() {
            RobotSpec::Scene(Box::new(s.get().config.clone()))
        } else if let Ok(u) = robot.cast::<PyUdpRobot>() {
            RobotSpec::Udp(u.get().server, u.get().connect_timeout)
        } else {
            return Err(invalid(
                "robot",
                "a SceneRobot or UdpRobot",
                conv::type_name(robot),
            ));
        };
        let pacing = match clocked_by {
            "host" => Pacing::Host,
            "robot" => Pacing::External,
            other => {
                return Err(invalid(
                    "clocked_by",
                    "one of 'host', 'robot'",
                    format!("'{other}'"),
                ))
            }
        };
        if pacing == Pacing::External && matches!(robot, RobotSpec::Scene(_)) {
            return Err(invalid(
                "clocked_by",
                "'host' for a SceneRobot (it has no clock of its own)",
                "'robot'",
            ));
        }
        if watchdog == 0 {
            return Err(invalid("watchdog", "an integer >= 1 (ticks)", 0));
        }
        let coupling = match coupling {
            "measured" => CouplingSource::Measured,
            "planned" => CouplingSource::Planned,
            other => {
                return Err(invalid(
                    "coupling",
                    "one of 'measured', 'planned'",
                    format!("'{other}'"),
                ))
            }
        };
        let runner = RunnerConfig {
            rate,
            sleep: sleep_strategy(sleep, spin_us)?,
            catch_up: CatchUp::from_name(catch_up)?,
            pacing,
        };
        // Checks rate and the spin window against the period now, not at the first run.
        crate::realtime::Runner::new(runner, 0)?;
        Ok(Self {
            planner,
            robot,
            config: LoopConfig {
                runner,
                watchdog,
                coupling,
                realtime: request(priority, cpu, lock_memory)?,
            },
        })
    }

    /// Runs for ``duration`` seconds (``round(duration * rate)`` ticks) and returns a
    /// :class:`LoopResult`. The planner (team or DMP) is advanced in place.
    ///
    /// Parameters
    /// ----------
    /// duration : float
    ///     Run time (s), > 0; ``round(duration * rate)`` ticks, at most 1e8.
    ///
    /// Returns
    /// -------
    /// LoopResult
    ///     The per-tick records and timing statistics.
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     For a bad duration, a planner with another agent count than the robot's
    ///     end-effectors, or a UDP robot that sends no state within its ``connect_timeout``.
    /// DivergenceError
    ///     If the team or the scene diverged.
    fn run(
        &self,
        py: Python<'_>,
        #[pyo3(from_py_with = crate::py::conv::real::duration)] duration: f64,
    ) -> PyResult<LoopResult> {
        let ticks = ticks_for(duration, self.config.runner.rate)?;
        let config = self.config;
        let scene = match &self.robot {
            RobotSpec::Scene(c) => Some(c.clone()),
            RobotSpec::Udp(..) => None,
        };
        let udp = match &self.robot {
            RobotSpec::Udp(a, t) => Some((*a, *t)),
            RobotSpec::Scene(_) => None,
        };
        let period = config.runner.period_ns()? as f64 * 1e-9;
        let report = match &self.planner {
            Planner::Team(t) => {
                let mut team = conv::borrow_mut(t.bind(py), "team")?;
                let inner = &mut team.inner;
                py.detach(
                    || with_team!(inner, t => run_detached(t, scene, udp, period, ticks, &config)),
                )?
            }
            Planner::Discrete(d) => {
                let mut dmp = conv::borrow_mut(d.bind(py), "team")?;
                let inner = &mut dmp.inner;
                py.detach(|| run_detached(inner, scene, udp, period, ticks, &config))?
            }
            Planner::Periodic(d) => {
                let mut dmp = conv::borrow_mut(d.bind(py), "team")?;
                let inner = &mut dmp.inner;
                py.detach(|| run_detached(inner, scene, udp, period, ticks, &config))?
            }
        };
        warn_refusals(py, &report.realtime)?;
        loop_result(py, report)
    }

    fn __repr__(&self) -> String {
        format!(
            "RealtimeLoop(planner={}, rate={}, clocked_by='{}')",
            match self.planner {
                Planner::Team(_) => "CooperativeTeam",
                Planner::Discrete(_) => "DiscreteDMP",
                Planner::Periodic(_) => "PeriodicDMP",
            },
            self.config.runner.rate,
            match self.config.runner.pacing {
                Pacing::Host => "host",
                Pacing::External => "robot",
            }
        )
    }
}

/// Runs `planner` against the robot of `scene` or `udp` in a scoped thread of its own (the
/// loop's real-time settings apply to that thread only). Called with the GIL released.
fn run_detached<S: crate::scene::DesiredSource + Send>(
    planner: &mut S,
    mut scene: Option<Box<SceneConfig>>,
    udp: Option<(SocketAddr, f64)>,
    period: f64,
    ticks: usize,
    config: &LoopConfig,
) -> crate::Result<LoopReport> {
    std::thread::scope(|s| {
        s.spawn(|| -> crate::Result<LoopReport> {
            let mut clock = MonotonicClock::new();
            match (scene.take(), udp) {
                (Some(mut c), _) => {
                    c.dt = period;
                    c.capacity = ticks;
                    let mut robot = CoreScene::new(*c, Timeline::default())?;
                    run_loop(planner, &mut robot, &mut clock, config, ticks)
                }
                (None, Some((addr, timeout))) => {
                    let mut robot = CoreUdp::connect(addr, timeout)?;
                    run_loop(planner, &mut robot, &mut clock, config, ticks)
                }
                (None, None) => Err(crate::Error::Internal {
                    detail: "a loop without a robot".into(),
                }),
            }
        })
        .join()
        .unwrap_or_else(|_| {
            Err(crate::Error::Internal {
                detail: "the real-time loop's thread panicked".into(),
            })
        })
    })
}

/// What a :class:`RealtimeLoop` run saw. Arrays per tick: ``t`` (robot time stamp, s),
/// ``x`` and ``xd`` (measured and commanded positions, (T, N, 3), m, N end-effectors), ``fresh``, ``holding``,
/// ``robot_holding`` (bool), ``round_trip_us`` (the robot's last round trip, 0 in process),
/// ``lateness_us``, ``period_error_us``, ``compute_us``. ``summary``: a dict of the timing
/// statistics (``lateness_us``, ``period_error_us``, ``compute_us`` each with ``min``,
/// ``mean``, ``std``, ``p50``, ``p99``, ``p999``, ``max``; ``missed``, ``longest_miss_run``,
/// ``on_time_share``, ``page_faults_minor``/``_major``, the link's packet counters and the
/// watchdog's trips). ``realtime``: what the operating system granted.
#[pyclass(frozen, module = "coopdmp._core")]
pub struct LoopResult {
    /// Robot time stamp of each tick (s), shape (T,).
    #[pyo3(get)]
    t: Py<PyAny>,
    /// Measured positions (m), shape (T, N, 3) for N end-effectors.
    #[pyo3(get)]
    x: Py<PyAny>,
    /// Commanded (desired) positions (m), shape (T, N, 3).
    #[pyo3(get)]
    xd: Py<PyAny>,
    /// Whether a fresh measurement arrived for the tick, shape (T,), bool.
    #[pyo3(get)]
    fresh: Py<PyAny>,
    /// Whether the loop held the team (no fresh measurement), shape (T,), bool.
    #[pyo3(get)]
    holding: Py<PyAny>,
    /// Whether the robot held its last command (watchdog), shape (T,), bool.
    #[pyo3(get)]
    robot_holding: Py<PyAny>,
    /// The robot's last command round trip (us), shape (T,); 0 in process.
    #[pyo3(get)]
    round_trip_us: Py<PyAny>,
    /// Lateness of each tick after its deadline (us), shape (T,).
    #[pyo3(get)]
    lateness_us: Py<PyAny>,
    /// Tick period minus the nominal period (us), shape (T,).
    #[pyo3(get)]
    period_error_us: Py<PyAny>,
    /// Compute time of each tick (us), shape (T,).
    #[pyo3(get)]
    compute_us: Py<PyAny>,
    /// Timing statistics (see the class docstring), a dict.
    #[pyo3(get)]
    summary: Py<PyDict>,
    /// What the operating system granted per real-time setting, a dict of str.
    #[pyo3(get)]
    realtime: Py<PyDict>,
}

/// The entries of :meth:`LoopResult.to_dict`, in field order.
const LOOP_FIELDS: [&str; 12] = [
    "t",
    "x",
    "xd",
    "fresh",
    "holding",
    "robot_holding",
    "round_trip_us",
    "lateness_us",
    "period_error_us",
    "compute_us",
    "summary",
    "realtime",
];

#[pymethods]
impl LoopResult {
    fn __len__(&self, py: Python<'_>) -> PyResult<usize> {
        self.t.bind(py).len()
    }

    /// ``LoopResult(ticks=T)``: the length, not the arrays.
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!("LoopResult(ticks={})", self.__len__(py)?))
    }

    /// Every field keyed by name (the per-tick arrays, ``summary`` and ``realtime``; the same
    /// objects, not copies).
    ///
    /// Returns
    /// -------
    /// dict
    ///     ``t``, ``x``, ``xd``, ``fresh``, ``holding``, ``robot_holding``, ``round_trip_us``,
    ///     ``lateness_us``, ``period_error_us``, ``compute_us``, ``summary``, ``realtime``.
    fn to_dict<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(slf.py());
        for name in LOOP_FIELDS {
            d.set_item(name, slf.getattr(name)?)?;
        }
        Ok(d)
    }

    /// A result from the dict :meth:`to_dict` returns (copies of its entries): how ``pickle``
    /// and ``copy`` rebuild one (``coopdmp.io``). Raises InvalidArgumentError for a missing
    /// entry or a ``summary``/``realtime`` that is not a dict.
    #[staticmethod]
    fn _from_dict(d: &Bound<'_, PyDict>) -> PyResult<Self> {
        let get = |k: &str| -> PyResult<Py<PyAny>> {
            let v = d
                .get_item(k)?
                .ok_or_else(|| invalid("result", format!("a '{k}' entry"), "none"))?;
            Ok(v.call_method0("copy")?.unbind())
        };
        let dict = |k: &str| -> PyResult<Py<PyDict>> {
            get(k)?
                .into_bound(d.py())
                .cast_into::<PyDict>()
                .map(Bound::unbind)
                .map_err(|_| invalid(k, "a dict", "another type"))
        };
        Ok(LoopResult {
            t: get("t")?,
            x: get("x")?,
            xd: get("xd")?,
            fresh: get("fresh")?,
            holding: get("holding")?,
            robot_holding: get("robot_holding")?,
            round_trip_us: get("round_trip_us")?,
            lateness_us: get("lateness_us")?,
            period_error_us: get("period_error_us")?,
            compute_us: get("compute_us")?,
            summary: dict("summary")?,
            realtime: dict("realtime")?,
        })
    }
}

fn bools(py: Python<'_>, v: &[bool]) -> Py<PyAny> {
    PyArray1::from_iter(py, v.iter().copied())
        .into_any()
        .unbind()
}

fn micros(py: Python<'_>, v: impl Iterator<Item = f64>) -> Py<PyAny> {
    PyArray1::from_iter(py, v.map(|ns| ns * 1e-3))
        .into_any()
        .unbind()
}

fn distribution<'py>(py: Python<'py>, d: &Distribution) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    for (k, v) in [
        ("min", d.min),
        ("mean", d.mean),
        ("std", d.std),
        ("p50", d.p50),
        ("p99", d.p99),
        ("p999", d.p999),
        ("max", d.max),
    ] {
        out.set_item(k, v)?;
    }
    Ok(out)
}

pub(super) fn summary_dict<'py>(py: Python<'py>, s: &Summary) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    out.set_item("ticks", s.ticks)?;
    out.set_item("lateness_us", distribution(py, &s.lateness_us)?)?;
    out.set_item("period_error_us", distribution(py, &s.period_error_us)?)?;
    out.set_item("compute_us", distribution(py, &s.compute_us)?)?;
    out.set_item("missed", s.missed)?;
    out.set_item("skipped", s.skipped)?;
    out.set_item("longest_miss_run", s.longest_miss_run)?;
    out.set_item("on_time_share", s.on_time_share)?;
    out.set_item("page_faults_minor", s.page_faults.minor)?;
    out.set_item("page_faults_major", s.page_faults.major)?;
    Ok(out)
}

fn counters_into(out: &Bound<'_, PyDict>, prefix: &str, c: &LinkCounters) -> PyResult<()> {
    for (k, v) in [
        ("accepted", c.accepted),
        ("malformed", c.malformed),
        ("out_of_order", c.out_of_order),
        ("stale", c.stale),
        ("io_errors", c.io_errors),
    ] {
        out.set_item(format!("{prefix}{k}"), v)?;
    }
    Ok(())
}

fn round_trips<'py>(py: Python<'py>, rt: &[u64]) -> PyResult<Bound<'py, PyDict>> {
    let us: Vec<f64> = rt.iter().map(|&v| v as f64 * 1e-3).collect();
    distribution(py, &Distribution::of(&us))
}

pub(super) fn status_dict<'py>(
    py: Python<'py>,
    s: &RealtimeStatus,
) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    for (k, o) in [
        ("priority", &s.priority),
        ("cpu", &s.cpu),
        ("lock_memory", &s.lock_memory),
    ] {
        let v = match o {
            Outcome::NotRequested => "not requested".to_string(),
            Outcome::Applied => "applied".to_string(),
            Outcome::Refused(why) => format!("refused: {why}"),
        };
        out.set_item(k, v)?;
    }
    Ok(out)
}

fn timing_arrays(py: Python<'_>, t: &Timing) -> [Py<PyAny>; 3] {
    [
        micros(py, t.lateness_ns.iter().map(|&v| v as f64)),
        micros(py, t.period_error_ns.iter().map(|&v| v as f64)),
        micros(py, t.compute_ns.iter().map(|&v| v as f64)),
    ]
}

fn loop_result(py: Python<'_>, r: LoopReport) -> PyResult<LoopResult> {
    let rows = r.records.len();
    let summary = summary_dict(py, &r.timing.summary())?;
    counters_into(&summary, "packets_", &r.counters)?;
    summary.set_item("watchdog_trips", r.watchdog_trips)?;
    summary.set_item("held_ticks", r.held_periods)?;
    let measured: Vec<u64> = r
        .records
        .round_trip_ns
        .iter()
        .zip(&r.records.fresh)
        .filter(|(rt, fresh)| **fresh && **rt > 0)
        .map(|(rt, _)| *rt)
        .collect();
    summary.set_item("round_trip_us", round_trips(py, &measured)?)?;
    let [lateness, period_error, compute] = timing_arrays(py, &r.timing);
    let ends = r.records.end_effectors;
    let pairs = |v: Vec<f64>| -> PyResult<Py<PyAny>> {
        Ok(PyArray1::from_vec(py, v)
            .reshape([rows, ends, 3])?
            .into_any()
            .unbind())
    };
    Ok(LoopResult {
        t: PyArray1::from_vec(py, r.records.time).into_any().unbind(),
        x: pairs(r.records.x)?,
        xd: pairs(r.records.xd)?,
        fresh: bools(py, &r.records.fresh),
        holding: bools(py, &r.records.holding),
        robot_holding: bools(py, &r.records.robot_holding),
        round_trip_us: micros(py, r.records.round_trip_ns.iter().map(|&v| v as f64)),
        lateness_us: lateness,
        period_error_us: period_error,
        compute_us: compute,
        summary: summary.unbind(),
        realtime: status_dict(py, &r.realtime)?.unbind(),
    })
}

/// The simulated robot of the UDP link: the rapier scene at ``rate`` Hz in a Rust thread,
/// sending a state packet every period to the controller that announced itself and applying
/// the newest valid command; after ``watchdog`` periods without one it holds where the silence
/// began.
///
/// Parameters
/// ----------
/// port : int
///     UDP port to listen on; 0 picks a free one (read :attr:`port`).
/// host : str
///     Address to listen on; default loopback.
/// rate : float
///     Robot rate (Hz). Typical: 1000.
/// watchdog : int
///     Periods without a valid command before holding (>= 1).
/// max_command_age : int
///     Commands answering a state older than this many periods are stale (1-255).
/// duration : float
///     The longest the robot runs (s): its timing arrays are preallocated for it.
/// start, beam, robot, gravity
///     The scene, as for :class:`SceneRobot`.
/// sleep, spin_us, priority, cpu, lock_memory
///     As for :class:`RealtimeLoop`, for the robot's thread.
#[pyclass(module = "coopdmp._core")]
pub struct SimRobot {
    port: u16,
    stop: Arc<AtomicBool>,
    thread: Mutex<Option<JoinHandle<crate::Result<SimRobotReport>>>>,
}

#[pymethods]
impl SimRobot {
    #[new]
    #[pyo3(signature = (port=0, *, host="127.0.0.1", rate=1000.0, watchdog=20,
        max_command_age=10, duration=60.0, start=None, beam=None, robot="point", gravity=None,
        sleep="sleep_spin", spin_us=100.0, priority=None, cpu=None, lock_memory=false))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        port: u16,
        host: &str,
        #[pyo3(from_py_with = crate::py::conv::real::rate)] rate: f64,
        watchdog: u32,
        max_command_age: u64,
        #[pyo3(from_py_with = crate::py::conv::real::duration)] duration: f64,
        start: Option<&Bound<'_, PyAny>>,
        beam: Option<bool>,
        robot: &str,
        gravity: Option<&Bound<'_, PyAny>>,
        sleep: &str,
        #[pyo3(from_py_with = crate::py::conv::real::spin_us)] spin_us: f64,
        priority: Option<i32>,
        cpu: Option<usize>,
        lock_memory: bool,
    ) -> PyResult<Self> {
        ticks_for(duration, rate)?;
        let config = SimRobotConfig {
            scene: scene_config(start, beam, robot, gravity)?,
            rate,
            watchdog,
            max_command_age,
            sleep: sleep_strategy(sleep, spin_us)?,
            realtime: request(priority, cpu, lock_memory)?,
        };
        let server = SimRobotServer::bind(address(host, port, "host")?, config)?;
        let port = server.local_addr()?.port();
        let stop = Arc::new(AtomicBool::new(false));
        let flag = stop.clone();
        let thread = std::thread::spawn(move || server.run(duration, &flag));
        Ok(Self {
            port,
            stop,
            thread: Mutex::new(Some(thread)),
        })
    }

    /// The UDP port the robot listens on.
    #[getter]
    fn port(&self) -> u16 {
        self.port
    }

    /// Whether the robot still runs (it ends after ``duration`` or :meth:`stop`).
    #[getter]
    fn running(&self) -> bool {
        self.thread
            .lock()
            .map(|t| t.as_ref().is_some_and(|h| !h.is_finished()))
            .unwrap_or(false)
    }

    /// Stops the robot (if still running) and returns its report.
    ///
    /// Returns
    /// -------
    /// dict
    ///     ``summary`` (its own loop's timing, as :attr:`LoopResult.summary`), ``round_trip_us``
    ///     (distribution of the command round trips it measured, us), ``round_trip_samples_us``
    ///     (array, us), the command counters ``commands_accepted``, ``commands_malformed``
    ///     (including commands for another end-effector count), ``commands_out_of_order``,
    ///     ``commands_stale``, ``commands_io_errors``, ``commands_applied``, the watchdog's
    ///     ``watchdog_trips`` and ``held_periods``, and ``realtime`` (what the operating system
    ///     granted).
    ///
    /// Raises
    /// ------
    /// InvalidArgumentError
    ///     When called a second time.
    fn stop<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.stop.store(true, Ordering::Relaxed);
        let handle = self
            .thread
            .lock()
            .ok()
            .and_then(|mut t| t.take())
            .ok_or_else(|| invalid("stop", "a running SimRobot", "one already stopped"))?;
        let report = py.detach(|| {
            handle.join().unwrap_or_else(|_| {
                Err(crate::Error::Internal {
                    detail: "the simulated robot's thread panicked".into(),
                })
            })
        })?;
        warn_refusals(py, &report.realtime)?;
        let out = PyDict::new(py);
        out.set_item("summary", summary_dict(py, &report.timing.summary())?)?;
        out.set_item("round_trip_us", round_trips(py, &report.round_trip_ns)?)?;
        out.set_item(
            "round_trip_samples_us",
            micros(py, report.round_trip_ns.iter().map(|&v| v as f64)),
        )?;
        counters_into(&out, "commands_", &report.counters)?;
        out.set_item("commands_applied", report.commands_applied)?;
        out.set_item("watchdog_trips", report.watchdog_trips)?;
        out.set_item("held_periods", report.held_periods)?;
        out.set_item("realtime", status_dict(py, &report.realtime)?)?;
        Ok(out)
    }

    fn __repr__(&self) -> String {
        format!("SimRobot(port={}, running={})", self.port, self.running())
    }
}

impl Drop for SimRobot {
    /// A robot dropped without `stop()` ends within a period instead of running out its
    /// duration.
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
    }
}

/// Adds the classes to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<RealtimeLoop>()?;
    m.add_class::<LoopResult>()?;
    m.add_class::<PySceneRobot>()?;
    m.add_class::<PyUdpRobot>()?;
    m.add_class::<SimRobot>()?;
    Ok(())
}
