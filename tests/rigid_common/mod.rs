//! Shared by the rigid-grip tests (`rigid_grip.rs`, point carriers; `rigid_arms.rs`, the arms):
//! desired states at rest and a scene settled towards constant poses.

use coopdmp::scene::{DesiredOrientation, DesiredState, Scene, SceneConfig, Timeline};
use nalgebra::{UnitQuaternion, Vector3};

/// Each position as a desired state at rest.
pub fn at_rest(x: &[Vector3<f64>]) -> Vec<DesiredState> {
    x.iter().copied().map(DesiredState::at_rest).collect()
}

/// `steps` steps towards constant desired positions and orientations.
pub fn settle(
    config: SceneConfig,
    x: &[Vector3<f64>],
    q: &[UnitQuaternion<f64>],
    steps: usize,
) -> Scene {
    let mut scene = Scene::new(config, Timeline::default()).unwrap();
    let (desired, orientations): (Vec<_>, Vec<_>) = (
        at_rest(x),
        q.iter().copied().map(DesiredOrientation::at_rest).collect(),
    );
    for _ in 0..steps {
        scene.step_pose(&desired, &orientations).unwrap();
    }
    scene
}
