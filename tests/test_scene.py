"""Python API of the physics scene (rust/src/py/scene/): shapes, the physics seen from Python,
timeline events in the records, the closed loop with a team, and bad input. The physics itself is
tested in Rust (tests/scene.rs, tests/experiment.rs); here the numbers check that the bindings
pass the right values both ways."""

import ast
import inspect
import re
from pathlib import Path

import numpy as np
import pytest

import coopdmp
from coopdmp import BeamScene, CooperativeTeam, DiscreteDMP, Formation, SceneRecords, Timeline

K = 160.0  # Table I stiffness (N/m)
START = np.array([[0.0, 0.0, 0.0], [0.0, 0.5, 0.0]])


def test_records_have_the_documented_shapes_and_dtypes():
    scene = BeamScene(START, beam=None)
    for _ in range(10):
        x = scene.step(START)
    assert x.shape == (2, 3)
    rec = scene.records
    assert isinstance(rec, SceneRecords) and len(rec) == 10
    assert rec.t.shape == (10,) and rec.t[1] == pytest.approx(0.001)
    for name in ("x", "v", "xd", "vd", "command", "grip_force"):
        arr = getattr(rec, name)
        assert arr.shape == (10, 2, 3) and arr.dtype == np.float64, name
    assert rec.internal_force.shape == rec.formation_error.shape == (10,)
    assert rec.held.shape == (10, 2) and rec.held.dtype == np.bool_
    d = rec.to_dict()
    assert set(d) == {
        "t",
        "x",
        "v",
        "xd",
        "vd",
        "command",
        "grip_force",
        "internal_force",
        "tensions",
        "edges",
        "formation_error",
        "held",
    }
    assert scene.time == pytest.approx(0.01) and scene.steps == 10
    assert scene.positions.shape == scene.velocities.shape == (2, 3)
    assert not scene.has_beam and scene.beam_center is None
    assert scene.formation_distance == pytest.approx(0.5)


def test_hanging_beam_grips_carry_its_weight():
    # A 2 kg beam on two grips held in place by the impedance: the vertical grip forces sum to
    # -m g (the beam pulls the grips down), each grip sags by m g / (2 K).
    scene = BeamScene(START, beam={"mass": 2.0}, gravity=True)
    assert scene.has_beam
    scene.run(np.broadcast_to(START, (6000, 2, 3)))  # the slow pole 1.53 1/s has decayed
    rec = scene.records
    fz = rec.grip_force[-1, :, 2]
    np.testing.assert_allclose(fz.sum(), -2.0 * 9.81, rtol=1e-3)
    np.testing.assert_allclose(rec.x[-1, :, 2], -2.0 * 9.81 / (2 * K), rtol=1e-2)
    assert abs(rec.internal_force[-1]) < 1e-6


def test_lwr_arms_carry_the_hanging_beam_like_the_point_masses():
    # robot="lwr": two 7-DoF arms under Cartesian impedance control hold the grips. The weight
    # reaches the grips and they sag by m g / (2 K), as with the reference point masses; the
    # arms' own 16 kg each are compensated (tests/arms.rs has the arm physics).
    scene = BeamScene(START, beam={"mass": 2.0}, gravity=True, robot="lwr")
    scene.run(np.broadcast_to(START, (3000, 2, 3)))
    rec = scene.records
    np.testing.assert_allclose(rec.grip_force[-1, :, 2].sum(), -2.0 * 9.81, rtol=1e-2)
    np.testing.assert_allclose(rec.x[-1, :, 2], -2.0 * 9.81 / (2 * K), rtol=5e-2)


def test_lwr_arm_bases_can_be_placed():
    # Bases beside the middle of each grip's path (tests/arms.rs carries the Fig. 6 motion from
    # these); the start posture is solved so the flanges start on START.
    start = np.array([[-0.25, 0.0, 0.0], [0.25, 0.0, 0.0]])
    bases = [[0.2, -0.375, -0.5], [0.82, -0.17, -0.5]]
    scene = BeamScene(start, beam=None, gravity=True, robot="lwr", arm_bases=bases)
    scene.run(np.broadcast_to(start, (200, 2, 3)))
    np.testing.assert_allclose(scene.positions, start, atol=1e-6)
    with pytest.raises(coopdmp.InvalidArgumentError, match=r"^arm_bases: expected None with"):
        BeamScene(start, robot="point", arm_bases=bases)
    with pytest.raises(coopdmp.InvalidArgumentError, match=r"^arm_bases\[0\]\[2\]: expected a fin"):
        BeamScene(start, robot="lwr", arm_bases=[[0.0, 0.0, np.nan], bases[1]])
    with pytest.raises(coopdmp.InvalidArgumentError, match=r"^arm.bases\[1\]: expected a base"):
        BeamScene(start, robot="lwr", arm_bases=[bases[0], [3.0, 0.0, 0.0]])


def test_arm_bases_beside_stand_to_the_right_of_each_grips_path_and_below_it():
    # The Fig. 6 carry: the beam's centre moves 0.6 m along and 0.3 m across, turning 30 deg.
    start = np.array([[-0.25, 0.0], [0.25, 0.0]])
    along = 0.25 * np.array([np.cos(np.pi / 6), np.sin(np.pi / 6)])
    goal = np.array([[0.6, 0.3] - along, [0.6, 0.3] + along])
    bases = coopdmp.arm_bases_beside(start, goal)
    assert bases.shape == (2, 3) and bases.dtype == np.float64
    for k in range(2):
        path, middle = goal[k] - start[k], (start[k] + goal[k]) / 2
        side = bases[k, :2] - middle
        assert bases[k, 2] == pytest.approx(-0.5)
        assert np.linalg.norm(side) == pytest.approx(0.48)
        assert side @ path == pytest.approx(0.0, abs=1e-12)
        assert path[0] * side[1] - path[1] * side[0] < 0  # to the right, seen along the path
    # Planar (and 1-D) positions lie in z = 0 (y = 0), as a team's first world axes do.
    padded = np.hstack([start, np.zeros((2, 1))]), np.hstack([goal, np.zeros((2, 1))])
    np.testing.assert_array_equal(coopdmp.arm_bases_beside(*padded), bases)
    np.testing.assert_allclose(
        coopdmp.arm_bases_beside([[-0.1], [0.4]], [[0.1], [0.6]]),
        [[0.0, -0.48, -0.5], [0.5, -0.48, -0.5]],
        atol=1e-15,
    )
    # A grip that does not move gets its base behind it (-y).
    still = coopdmp.arm_bases_beside(start, [goal[0], start[1]])
    np.testing.assert_allclose(still[1], [0.25, -0.48, -0.5])
    # One base per grip for three or more (arms around a plate), each beside its own path.
    three = coopdmp.arm_bases_beside(np.vstack([start, [[0.0, 0.4]]]), np.vstack([goal, [[0.0, 0.4]]]))
    assert three.shape == (3, 3)
    np.testing.assert_allclose(three[:2], bases)
    np.testing.assert_allclose(three[2], [0.0, -0.08, -0.5])
    # The arms stand there, start on the grips and record their joints.
    scene = BeamScene(np.hstack([start, np.zeros((2, 1))]), beam=None, robot="lwr", arm_bases=bases)
    scene.run(np.broadcast_to(scene.positions, (20, 2, 3)))
    rec = scene.records
    assert rec.joint_angles.shape == (20, 2, 7) and rec.joint_limits.shape == (7, 2)
    lower, upper = rec.joint_limits.T
    assert np.all((lower < rec.joint_angles) & (rec.joint_angles < upper))
    np.testing.assert_array_equal(lower, -upper)
    assert {"joint_angles", "joint_limits"} <= set(rec.to_dict())
    point = BeamScene(START, beam=None).records
    assert point.joint_angles is None and point.joint_limits is None


@pytest.mark.parametrize(
    "start,goal,match",
    [
        ([[0.0, np.nan], [0.5, 0.0]], [[1, 0], [1.5, 0]], r"^start\[0\]\[1\]: expected a finite"),
        ([[0, 0], [0.5, 0]], [[1, 0], [np.inf, 0]], r"^goal\[1\]\[0\]: expected a finite value"),
        ([[0, 0], [0.5, 1e300]], [[1, 0], [1, 0]], r"^start\[1\]\[1\]: expected a value with"),
        (
            [[0, 0], [0.5, 0], [1, 0]],
            [[1, 0], [1.5, 0]],
            r"^goal: expected an array of shape \(3, n\) with n = 1, 2 or 3 \(m\), got shape "
            r"\(2, 2\)",
        ),
        ([[0, 0]], [[1, 0]], r"^start: expected an array of shape \(N, n\) with N = 2 to 64"),
        ([[0, 0], [0.5, 0]], [[1, 0, 0, 0], [1, 0, 0, 0]], r"^goal: expected .* got shape \(2, 4\)"),
        ([0.0, 0.5], [[1, 0], [1.5, 0]], r"^start: expected .* got shape \(2\)"),
        ("here", [[1, 0], [1.5, 0]], r"^start: expected an array of numbers, got 'str'"),
    ],
)
def test_arm_bases_beside_refuses_bad_input_naming_it(start, goal, match):
    with pytest.raises(coopdmp.InvalidArgumentError, match=match):
        coopdmp.arm_bases_beside(start, goal)


def test_static_squeeze_gives_k_delta_over_two():
    # Desired grips 2 cm closer than the rigid beam allows: each pushes with K * 0.02 / 2 = 1.6 N,
    # the beam is in compression (negative internal force).
    desired = START.copy()
    desired[1, 1] -= 0.02
    scene = BeamScene(START)
    for _ in range(3000):
        scene.step(desired)
    assert scene.records.internal_force[-1] == pytest.approx(-K * 0.02 / 2, rel=2e-3)


def test_gains_accept_matrices_and_gravity_a_vector():
    stiff = np.diag([160.0, 320.0, 160.0])
    scene = BeamScene(START, beam=None, stiffness=stiff, gravity=[0.0, 0.0, -1.0])
    # Without a beam gravity only acts on the compensated end-effectors: nothing moves.
    scene.run(np.broadcast_to(START, (100, 2, 3)))
    np.testing.assert_allclose(scene.positions, START, atol=1e-9)


def test_push_and_hold_show_in_the_records():
    timeline = Timeline().push(1, 0.2, 1.2, [0.0, 8.0, 0.0]).hold(0, 0.5, 0.8)
    assert timeline.holds == [(0, 0.5, 0.8)]
    ((agent, t0, t1, force),) = timeline.pushes
    assert (agent, t0, t1) == (1, 0.2, 1.2) and list(force) == [0.0, 8.0, 0.0]
    assert timeline.is_held(0, 0.6) and not timeline.is_held(0, 0.8)
    scene = BeamScene(START, timeline, beam=None)
    scene.run(np.broadcast_to(START, (1500, 2, 3)))
    rec = scene.records
    # Pushed with 8 N for 1 s, end-effector 1 moves towards the static deflection 8 / K = 5 cm.
    assert 0.02 < rec.x[1199, 1, 1] - 0.5 < 8.0 / K
    assert rec.x[199, 1, 1] == pytest.approx(0.5)
    held = rec.held[:, 0]
    assert not held[499] and held[500] and held[799] and not held[800]
    assert not rec.held[:, 1].any()
    # Held, end-effector 0 does not move and gets no command.
    assert np.all(rec.x[500:800, 0] == rec.x[500, 0])
    assert np.all(rec.command[500:800, 0] == 0.0)


def line_dmp(start, goal):
    t = np.linspace(0, 2, 401)
    u = (t / 2)[:, None]
    y = np.asarray(start) + (np.asarray(goal) - np.asarray(start)) * (
        10 * u**3 - 15 * u**4 + 6 * u**5
    )
    dmp = DiscreteDMP(2, 30)
    dmp.fit(t, y)
    return dmp


def pair_team(on=True):
    goals = np.array([[0.6, 0.0], [0.6, 0.5]])
    dmps = [line_dmp([0, 0], goals[0]), line_dmp([0, 0.5], goals[1])]
    team = CooperativeTeam(dmps, Formation.from_positions(goals, edges=[(0, 1)]))
    return team


@pytest.mark.parametrize("on", [True, False])
def test_run_experiment_closes_the_loop_and_writes_the_team_back(on):
    team = pair_team()
    timeline = Timeline(cooperation=on).push(1, 0.5, 1.0, [0.0, 8.0, 0.0])
    rec = coopdmp.run_experiment(team, timeline, duration=1.5, beam=None)
    assert len(rec) == 1500 and rec.x.shape == (1500, 2, 3)
    assert rec.phase.shape == rec.coupling.shape == (1500, 2, 2)
    # The scene starts where the team is; the planner's axes are x, y; z stays at 0.
    np.testing.assert_allclose(rec.x[0, :, :2], [[0, 0], [0, 0.5]])
    assert np.all(rec.x[:, :, 2] == 0.0)
    # The team's state after the loop is its last step's.
    assert team.time == pytest.approx(1.5)
    assert team.cooperation == (1.0 if on else 0.0)
    moved = np.abs(rec.xd[1000, 0, 1])
    if on:
        assert moved > 1e-3  # the push reached manipulator 1's DMP
        assert np.any(rec.coupling[600] != 0.0)
    else:
        assert moved == 0.0


def test_planned_coupling_lowers_the_internal_force_through_python():
    # Arm 1's DMP heads 5 cm further out than the 0.5 m beam allows (Section IV-D): 4 N of
    # tension without cooperation, 4 / (1 + 2 kappa / beta) with the coupling from the plans.
    goals = np.array([[0.6, 0.0], [0.6, 0.55]])
    forces = {}
    for on in (False, True):
        dmps = [line_dmp([0, 0], goals[0]), line_dmp([0, 0.5], goals[1])]
        team = CooperativeTeam(dmps, Formation.from_edges(2, 2, [(0, 1, 0.5, 1.0)]))
        rec = coopdmp.run_experiment(
            team, Timeline(cooperation=on), duration=4.0, coupling="planned"
        )
        forces[on] = rec.internal_force[-1]
    assert forces[False] == pytest.approx(K * 0.05 / 2, rel=0.02)
    assert forces[True] == pytest.approx(forces[False] / (1 + 2 * 10 / 6.25), rel=0.05)


@pytest.mark.parametrize(
    "kwargs,match",
    [
        (dict(start=np.zeros((3, 2))), r"^start: expected shape \(N, 3\) with N = 2 to 64, got \(3, 2\)"),
        (dict(start=np.zeros((3, 3))), r"^start\[0\], start\[1\]: expected distinct grip positions"),
        (dict(start=START, beam={"length": 0.4}), r"^start: expected grips beam.length"),
        (dict(start=START, beam={"mass": -1.0}), r"^beam.mass: expected a finite value > 0"),
        (dict(start=START, beam={"colour": 1.0}), r"^beam: expected .*got key 'colour'"),
        (dict(start=START, beam="heavy"), "^beam: expected None, True or a dict"),
        (dict(start=START, gravity=[0, 0]), "^gravity: expected True, False or a vector"),
        (dict(start=START, mass=np.diag([1.0, 2.0, 3.0])), "^gains.mass: expected an isotropic"),
        (dict(start=START, stiffness=-1.0), "^stiffness: expected a symmetric positive definite"),
        (dict(start=START, damping=np.zeros((2, 2))), "^damping: expected a scalar or a 3 x 3"),
        (dict(start=START, dt=0.0), "^dt: expected a finite value > 0"),
        (dict(start=START, solver_iterations=0), "^solver_iterations: expected an integer >= 1"),
        (dict(start=[[0, 0, 0], [0, 0, 0]], beam=None), "^start: expected two distinct grip"),
        (dict(start=START, robot="kuka"), '^robot: expected "point", "lwr" or the path of a .urdf file, got \'kuka\''),
    ],
)
def test_bad_scene_arguments_raise_clear_errors(kwargs, match):
    with pytest.raises(coopdmp.InvalidArgumentError, match=match):
        BeamScene(**kwargs)


@pytest.mark.parametrize(
    "call,match",
    [
        (lambda s: s.step(np.zeros((2, 2))), r"^desired_x: expected shape \(2, 3\)"),
        (lambda s: s.step(START, desired_v=np.zeros(3)), r"^desired_v: expected"),
        (lambda s: s.step(np.full((2, 3), np.nan)), r"^desired\[0\].x\[0\]: expected a finite"),
        (lambda s: s.run(np.zeros((5, 3, 3))), r"^desired_x: expected shape \(T, 2, 3\)"),
        (
            lambda s: s.run(np.zeros((5, 2, 3)), np.zeros((4, 2, 3))),
            r"^desired_v: expected shape \(5, 2, 3\)",
        ),
        (
            # Row 6, grip 1, axis 2 of the accelerations is flat index 41.
            lambda s: s.run(
                np.zeros((8, 2, 3)),
                desired_a=np.where(np.arange(48) == 41, np.inf, 0.0).reshape(8, 2, 3),
            ),
            r"^desired_a\[6\]\[1\]\[2\]: expected a finite value, got inf",
        ),
    ],
)
def test_bad_step_input_raises_clear_errors(call, match):
    scene = BeamScene(START, beam=None)
    with pytest.raises(coopdmp.InvalidArgumentError, match=match):
        call(scene)


@pytest.mark.parametrize(
    "call,match",
    [
        (
            lambda t: coopdmp.BeamScene(START, t.push(2, 0.0, 1.0, [0, 0, 1])),
            "^timeline.pushes.agent: expected an end-effector index < 2, got 2",
        ),
        (lambda t: t.push(-1, 0.0, 1.0, [0, 0, 1]), "^agent: expected .* got -1"),
        (lambda t: t.push(0, 1.0, 0.5, [0, 0, 1]), "^t1: expected a time >= t0"),
        (lambda t: t.push(0, 0.0, 1.0, [0, 1]), r"^force: expected shape \(3,\)"),
        (lambda t: t.push(0, 0.0, 1.0, [0, np.inf, 1]), r"^force\[1\]: expected a finite"),
        (lambda t: t.hold(0, np.nan, 1.0), "^t0: expected a finite"),
        (lambda t: t.cooperation(np.inf, True), "^t: expected a finite"),
    ],
)
def test_bad_timeline_input_raises_clear_errors(call, match):
    with pytest.raises(coopdmp.InvalidArgumentError, match=match):
        call(Timeline())


def test_bad_experiment_input_raises_clear_errors():
    team = pair_team()
    with pytest.raises(
        coopdmp.InvalidArgumentError, match="^coupling: expected 'measured' or 'planned'"
    ):
        coopdmp.run_experiment(team, duration=0.1, coupling="plans")
    with pytest.raises(
        coopdmp.InvalidArgumentError, match="^duration: expected a finite value >= 0"
    ):
        coopdmp.run_experiment(team, duration=-1.0)
    with pytest.raises(coopdmp.InvalidArgumentError, match="^ramp"):
        coopdmp.run_experiment(team, duration=0.1, ramp=-1.0)
    with pytest.raises(
        coopdmp.InvalidArgumentError, match="^team: expected a coopdmp.CooperativeTeam"
    ):
        coopdmp.run_experiment("team", duration=0.1)
    with pytest.raises(
        coopdmp.InvalidArgumentError, match="^timeline: expected a coopdmp.Timeline"
    ):
        coopdmp.run_experiment(team, [(1, 0.0, 1.0)], duration=0.1)
    with pytest.raises(
        coopdmp.InvalidArgumentError, match="^timeline: expected a coopdmp.Timeline"
    ):
        BeamScene(START, timeline={"push": 1})
    goals = np.array([[0, 0], [1, 0], [0, 1.0]])
    three = CooperativeTeam(
        [line_dmp([0, 0], g) for g in goals],
        Formation.from_positions(goals, edges=[(0, 1), (1, 2), (0, 2)]),
    )
    # Three carriers hold a plate by grips at their start positions: three DMPs that all start
    # at the origin cannot grip one object.
    with pytest.raises(
        coopdmp.InvalidArgumentError,
        match=r"^start\[0\], start\[1\]: expected distinct grip positions, got the same point",
    ):
        coopdmp.run_experiment(three, duration=0.1)
    # Nothing ran: the team is untouched.
    assert team.time == 0.0


def test_a_run_that_blows_up_keeps_its_records_and_leaves_the_team_alone():
    # dt = 0.5 s is far beyond the DMP's explicit-Euler limit (about 2 tau / alpha = 0.08 s):
    # the plans grow until the team's state leaves MAX_STATE (1e12 m, a DivergenceError) or the
    # desired state is no longer finite and the scene refuses it.
    team = pair_team()
    with pytest.raises(coopdmp.CoopDmpError, match=r"^(desired\[0\]|diverged at step)") as info:
        coopdmp.run_experiment(team, duration=500.0, dt=0.5, beam=None)
    rec = info.value.record
    assert isinstance(rec, SceneRecords) and 0 < len(rec) < 1000
    assert rec.phase.shape == rec.coupling.shape == (len(rec), 2, 2)
    assert np.isfinite(rec.xd).all()
    assert team.time == 0.0


def _stub():
    """The stub ``_core.pyi`` parsed: top-level functions, classes and TypedDicts by name."""
    here = Path(coopdmp.__file__)
    # The TypedDicts (SceneKeywords) live in coopdmp/types.py, which the stub imports.
    text = here.with_name("_core.pyi").read_text() + "\n" + here.with_name("types.py").read_text()
    tree = ast.parse(text)
    return text, {n.name: n for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}


def _stub_signature(fn: ast.FunctionDef, defs: dict) -> list:
    """(name, kind, default) per parameter of a stub function, ``**kwargs: Unpack[TD]`` read as
    TD's keys, keyword-only, with no default written (their defaults are in TD's comments)."""
    a = fn.args
    out = []
    positional = a.posonlyargs + a.args
    defaults = [None] * (len(positional) - len(a.defaults)) + list(a.defaults)
    for arg, d in zip(positional, defaults):
        if arg.arg not in ("self", "cls"):
            out.append((arg.arg, "POSITIONAL_OR_KEYWORD", d))
    for arg, d in zip(a.kwonlyargs, a.kw_defaults):
        out.append((arg.arg, "KEYWORD_ONLY", d))
    if a.kwarg is not None:
        ann = a.kwarg.annotation
        assert isinstance(ann, ast.Subscript) and ast.unparse(ann.value) == "Unpack", ast.unparse(ann)
        td = defs[ast.unparse(ann.slice)]
        for item in td.body:
            if isinstance(item, ast.AnnAssign):
                out.append((item.target.id, "KEYWORD_ONLY", "shared"))
    return out


@pytest.mark.parametrize("name", ["BeamScene", "run_experiment"])
def test_the_stub_matches_the_runtime_signatures(name):
    # The scene keywords are written once on each side (`scene_keywords!` in the bindings,
    # `SceneKeywords` in the stub): the two lists, their order and kinds must agree, and so must
    # every default the stub writes out.
    text, defs = _stub()
    node = defs[name]
    fn = node if isinstance(node, ast.FunctionDef) else next(
        f for f in node.body if isinstance(f, ast.FunctionDef) and f.name == "__new__"
    )
    stub = _stub_signature(fn, defs)
    runtime = inspect.signature(getattr(coopdmp, name)).parameters.values()
    assert [(n, k) for n, k, _ in stub] == [(p.name, p.kind.name) for p in runtime]
    for (n, _, d), p in zip(stub, runtime):
        if d is None:
            assert p.default is inspect.Parameter.empty, n
        elif d == "shared":
            # Where the runtime default is the value itself, the stub's comment names it.
            if p.default is not None and p.default is not Ellipsis:
                shown = f'"{p.default}"' if isinstance(p.default, str) else repr(p.default)
                assert re.search(rf"^    {n}: .*# default {re.escape(shown)}(\s|$)", text, re.M), n
        else:
            assert ast.literal_eval(d) == p.default, n
