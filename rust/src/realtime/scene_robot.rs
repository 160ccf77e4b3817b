//! The in-process rapier scene as a [`Robot`]: each command steps the scene by its `dt`, so the
//! simulated robot runs exactly at the loop's rate with its own clock (`steps * dt`) as the
//! state's time stamp.

use nalgebra::Vector3;

use super::robot::{check_count, points, CommandKind, Points, Robot, RobotCommand, RobotState};
use crate::error::{Error, Result};
use crate::impedance::DesiredState;
use crate::scene::{Robot as Model, Scene, SceneConfig, Timeline};

/// A scene of point masses or arms, stepped once per command.
pub struct SceneRobot {
    scene: Scene,
    /// Its end-effectors N.
    count: usize,
    /// The desired states handed to the scene, N, reused every command.
    desired: Vec<DesiredState>,
    /// The scene's step number last read, to tell a new state from a repeated one.
    read_at: Option<usize>,
    /// The point masses' mass (kg), for force commands; `None` for arms.
    mass: Option<f64>,
}

fn v3(p: &[f64; 3]) -> Vector3<f64> {
    Vector3::new(p[0], p[1], p[2])
}

/// The first `count` rows from `v`, the rest zero.
fn rows(count: usize, v: impl Fn(usize) -> Vector3<f64>) -> Points {
    std::array::from_fn(|k| {
        if k < count {
            let v = v(k);
            [v.x, v.y, v.z]
        } else {
            [0.0; 3]
        }
    })
}

impl SceneRobot {
    /// Builds the scene of `config` and `timeline`: its N end-effectors (1 to
    /// [`super::MAX_END_EFFECTORS`]) are the robot's.
    pub fn new(config: SceneConfig, timeline: Timeline) -> Result<Self> {
        let count = check_count("config.start", config.n_agents())?;
        let mass = match config.robot {
            Model::Point => config.gains.scalar_mass(),
            Model::Arm(_) => None,
        };
        Ok(Self {
            scene: Scene::new(config, timeline)?,
            count,
            desired: vec![DesiredState::default(); count],
            read_at: None,
            mass,
        })
    }

    /// The scene.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The scene, consuming the robot.
    pub fn into_scene(self) -> Scene {
        self.scene
    }
}

impl Robot for SceneRobot {
    fn end_effectors(&self) -> usize {
        self.count
    }

    fn read_state(&mut self, state: &mut RobotState) -> Result<bool> {
        let steps = self.scene.steps();
        let fresh = self.read_at != Some(steps);
        self.read_at = Some(steps);
        state.seq = steps as u64;
        state.time = self.scene.time();
        let n = self.count;
        state.count = n;
        state.x = rows(n, |k| self.scene.position(k));
        state.v = rows(n, |k| self.scene.velocity(k));
        // The force of the last step; zero before the first and without an object.
        let records = self.scene.records();
        state.force = match records.len().checked_sub(1) {
            Some(i) => rows(n, |k| {
                Vector3::from_column_slice(&records.grip_force(k)[3 * i..3 * i + 3])
            }),
            None => points(&[]),
        };
        state.holding = false;
        state.round_trip_ns = 0;
        Ok(fresh)
    }

    /// Steps the scene by one `dt` under `command`. A force command is applied through the
    /// scene's impedance law with zero tracking error (`x_d = x`, `x_d' = x'`, `x_d'' = F / m`,
    /// so eq (11) commands `M x_d'' = F` exactly); point masses only.
    fn write_command(&mut self, command: &RobotCommand) -> Result<()> {
        command.check(self.count)?;
        match command.kind {
            CommandKind::Motion => {
                for (k, d) in self.desired.iter_mut().enumerate() {
                    *d = DesiredState {
                        x: v3(&command.x[k]),
                        v: v3(&command.v[k]),
                        a: v3(&command.a[k]),
                    };
                }
            }
            CommandKind::Force => {
                let m = self.mass.ok_or_else(|| {
                    Error::invalid(
                        "command.kind",
                        "a motion command for arms (their impedance uses the arm's own inertia)",
                        "a force command",
                    )
                })?;
                for (k, d) in self.desired.iter_mut().enumerate() {
                    *d = DesiredState {
                        x: self.scene.position(k),
                        v: self.scene.velocity(k),
                        a: v3(&command.force[k]) / m,
                    };
                }
            }
        }
        self.scene.step(&self.desired)
    }
}
