//! The in-process rapier scene as a [`Robot`]: each command steps the scene by its `dt`, so the
//! simulated robot runs exactly at the loop's rate with its own clock (`steps * dt`) as the
//! state's time stamp.

use nalgebra::Vector3;

use super::robot::{CommandKind, Pair, Robot, RobotCommand, RobotState};
use crate::error::{Error, Result};
use crate::impedance::DesiredState;
use crate::scene::{Robot as Model, Scene, SceneConfig, Timeline, END_EFFECTORS};

/// A scene of point masses or arms, stepped once per command.
pub struct SceneRobot {
    scene: Scene,
    /// The scene's step number last read, to tell a new state from a repeated one.
    read_at: Option<usize>,
    /// The point masses' mass (kg), for force commands; `None` for arms.
    mass: Option<f64>,
}

fn v3(p: &[f64; 3]) -> Vector3<f64> {
    Vector3::new(p[0], p[1], p[2])
}

fn pair(v: impl Fn(usize) -> Vector3<f64>) -> Pair {
    std::array::from_fn(|k| {
        let v = v(k);
        [v.x, v.y, v.z]
    })
}

impl SceneRobot {
    /// Builds the scene of `config` and `timeline`; two end-effectors (a loop's [`Pair`]).
    pub fn new(config: SceneConfig, timeline: Timeline) -> Result<Self> {
        if config.n_agents() != END_EFFECTORS {
            return Err(Error::invalid(
                "config.start",
                format!("{END_EFFECTORS} end-effectors (a real-time loop drives a pair)"),
                config.n_agents(),
            ));
        }
        let mass = match config.robot {
            Model::Point => config.gains.scalar_mass(),
            Model::Lwr(_) => None,
        };
        Ok(Self {
            scene: Scene::new(config, timeline)?,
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
    fn read_state(&mut self, state: &mut RobotState) -> Result<bool> {
        let steps = self.scene.steps();
        let fresh = self.read_at != Some(steps);
        self.read_at = Some(steps);
        state.seq = steps as u64;
        state.time = self.scene.time();
        state.x = pair(|k| self.scene.position(k));
        state.v = pair(|k| self.scene.velocity(k));
        // The force of the last step; zero before the first and without a beam.
        let records = self.scene.records();
        state.force = match records.len().checked_sub(1) {
            Some(i) => {
                pair(|k| Vector3::from_column_slice(&records.grip_force(k)[3 * i..3 * i + 3]))
            }
            None => [[0.0; 3]; END_EFFECTORS],
        };
        state.holding = false;
        state.round_trip_ns = 0;
        Ok(fresh)
    }

    /// Steps the scene by one `dt` under `command`. A force command is applied through the
    /// scene's impedance law with zero tracking error (`x_d = x`, `x_d' = x'`, `x_d'' = F / m`,
    /// so eq (11) commands `M x_d'' = F` exactly); point masses only.
    fn write_command(&mut self, command: &RobotCommand) -> Result<()> {
        if !command.is_finite() {
            return Err(Error::invalid(
                "command",
                "finite values",
                "a NaN or an infinity",
            ));
        }
        let desired: [DesiredState; END_EFFECTORS] = match command.kind {
            CommandKind::Motion => std::array::from_fn(|k| DesiredState {
                x: v3(&command.x[k]),
                v: v3(&command.v[k]),
                a: v3(&command.a[k]),
            }),
            CommandKind::Force => {
                let m = self.mass.ok_or_else(|| {
                    Error::invalid(
                        "command.kind",
                        "a motion command for arms (their impedance uses the arm's own inertia)",
                        "a force command",
                    )
                })?;
                std::array::from_fn(|k| DesiredState {
                    x: self.scene.position(k),
                    v: self.scene.velocity(k),
                    a: v3(&command.force[k]) / m,
                })
            }
        };
        self.scene.step(&desired)
    }
}
