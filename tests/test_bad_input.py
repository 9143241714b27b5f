"""Bad input raises a typed faultkin.errors exception whose message names the culprit: never a
crash, a PanicException, or a bare TypeError/OverflowError from the binding layer."""

import warnings

import faultkin
import faultkin.physics
import faultkin.plots
import faultkin.view.colors
import numpy as np
import pytest
import trimesh
from faultkin import errors

ROBOT = faultkin.models.planar([1.0, 1.0, 1.0])
M = faultkin.Moments.sphere((0, 0, 0), 0.1)
OBJS = [M, None, M]
CAL = faultkin.Calibration(0.1)
Q = [0.1, 0.2, 0.3]
E = np.eye(4)
SHEAR = np.array([[1, 0.5, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])
BOTTOM = np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 1, 1.0]])
Z = np.array([[0, 0, 1.0]])
with_inf = np.r_[np.zeros((99, 3)), [[0, 0, np.inf]]]
# a NaN in a late slice of a long batch (the batch is checked a slice at a time)
nan_late = np.zeros((20_000, 3))
nan_late[17_345, 1] = np.nan

CASES = {
    # wrong shapes
    "q too short": (
        lambda: faultkin.measures(ROBOT, [0, 0], CAL, OBJS),
        errors.DimensionError,
        r"q: .*\(3,\).*got \(2,\)",
    ),
    "q 3-d": (
        lambda: faultkin.measures_gradient(ROBOT, np.zeros((2, 2, 3)), CAL, OBJS),
        errors.DimensionError,
        r"q: .*\(2, 2, 3\)",
    ),
    "q not numbers": (
        lambda: ROBOT.fkine("abc"),
        errors.InvalidArgumentError,
        r"^q must be an array of numbers",
    ),
    "q of numeric strings": (
        lambda: ROBOT.fkine(["0.1", "0.2", "0.3"]),
        errors.InvalidArgumentError,
        r"^q must be an array of numbers, got strings",
    ),
    "fkine q length": (lambda: ROBOT.fkine(np.zeros(4)), errors.DimensionError, r"q: .*got \(4,\)"),
    "frames q 3-d": (lambda: ROBOT.frames(np.zeros((1, 1, 3))), errors.DimensionError, r"q: "),
    "r shape": (
        lambda: faultkin.point_error(ROBOT, Q, 0, 1, (0, 0), CAL),
        errors.DimensionError,
        r"^r: .*\(3,\)",
    ),
    "gravity shape": (lambda: faultkin.FreeSwinging((0, 0)), errors.DimensionError, r"^gravity"),
    "locked length": (
        lambda: faultkin.measures(ROBOT, Q, faultkin.Locked([0, 0]), OBJS),
        errors.DimensionError,
        r"q_locked",
    ),
    "calibration length": (
        lambda: faultkin.measures(ROBOT, Q, faultkin.Calibration([0, 0]), OBJS),
        errors.DimensionError,
        r"calibration offsets",
    ),
    "joint errors width": (
        lambda: faultkin.measures(ROBOT, Q, faultkin.JointErrors(np.zeros((4, 2))), OBJS),
        errors.DimensionError,
        r"JointErrors errors",
    ),
    "joint errors rows": (
        lambda: faultkin.measures(
            ROBOT, np.zeros((4, 3)), faultkin.JointErrors(np.zeros((3, 3))), OBJS
        ),
        errors.DimensionError,
        r"joint errors.*4 rows",
    ),
    "jacobian shape": (
        lambda: faultkin.JointErrors(np.zeros(3), np.zeros((3, 2))),
        errors.DimensionError,
        r"^jacobian",
    ),
    "dh rows shape": (
        lambda: faultkin.Robot.from_dh(np.zeros((3, 3))),
        errors.DimensionError,
        r"^rows: .*\(n, 4\)",
    ),
    "joint types length": (
        lambda: faultkin.Robot.from_dh(np.zeros((2, 4)), joint_types="RRR"),
        errors.DimensionError,
        r"joint_types",
    ),
    "qlim shape": (
        lambda: faultkin.Robot.from_dh(np.zeros((2, 4)), qlim=np.zeros((2, 3))),
        errors.DimensionError,
        r"^qlim",
    ),
    "masses length": (
        lambda: faultkin.Robot.from_dh(np.zeros((2, 4)), masses=[1.0]),
        errors.DimensionError,
        r"^masses",
    ),
    "transform shape": (lambda: M.transformed(np.eye(3)), errors.DimensionError, r"^T: .*\(4, 4\)"),
    # NaN and infinity
    "q NaN": (
        lambda: faultkin.measures(ROBOT, [0, np.nan, 0], CAL, OBJS),
        errors.NotFiniteError,
        r"q\[1\] must be finite",
    ),
    "q inf in a batch": (
        lambda: faultkin.measures(ROBOT, with_inf, CAL, OBJS),
        errors.NotFiniteError,
        r"q\[99, 2\] must be finite",
    ),
    "q NaN late in a long batch": (
        lambda: faultkin.measures_and_gradient(ROBOT, nan_late, CAL, OBJS),
        errors.NotFiniteError,
        r"q\[17345, 1\] must be finite",
    ),
    "jacob0 NaN": (lambda: ROBOT.jacob0([0, np.nan, 0]), errors.NotFiniteError, r"q\[1\]"),
    "offsets NaN": (
        lambda: faultkin.measures(ROBOT, Q, faultkin.Calibration([0, np.nan, 0]), OBJS),
        errors.NotFiniteError,
        r"calibration offsets\[1\]",
    ),
    "r NaN": (
        lambda: faultkin.point_error(ROBOT, Q, 0, 1, (0, np.nan, 0), CAL),
        errors.NotFiniteError,
        r"r\[1\]",
    ),
    "gravity NaN": (
        lambda: faultkin.FreeSwinging((0, 0, np.nan)),
        errors.NotFiniteError,
        r"gravity",
    ),
    "DH NaN": (
        lambda: faultkin.Robot.from_dh(np.array([[0, np.nan, 0, 0.0]])),
        errors.NotFiniteError,
        r"DH row 0",
    ),
    "tool NaN": (
        lambda: ROBOT.with_tool(np.full((4, 4), np.nan)),
        errors.NotFiniteError,
        r"^T must be finite",
    ),
    # indices out of range
    "joint index": (
        lambda: faultkin.point_error(ROBOT, Q, 3, 1, (0, 0, 0), CAL),
        errors.InvalidArgumentError,
        r"joint index.* 3 is out of range.*0\.\.2",
    ),
    "link index": (
        lambda: faultkin.object_measure(ROBOT, Q, 0, 5, M, CAL),
        errors.InvalidArgumentError,
        r"link index.* 5 is out of range",
    ),
    "negative index": (
        lambda: faultkin.object_measure(ROBOT, Q, -1, 2, M, CAL),
        errors.InvalidArgumentError,
        r"joint index.* -1 is out of range",
    ),
    "float index": (
        lambda: faultkin.object_measure_gradient(ROBOT, Q, 1.5, 2, M, CAL),
        errors.InvalidArgumentError,
        r"i \(joint index\) must be an integer",
    ),
    "gradient link index": (
        lambda: faultkin.object_measure_gradient(ROBOT, Q, 0, 3, M, CAL),
        errors.InvalidArgumentError,
        r"link index.* 3 is out of range",
    ),
    # empty robots
    "empty DH table": (
        lambda: faultkin.Robot.from_dh(np.zeros((0, 4))),
        errors.DimensionError,
        r"^rows",
    ),
    "no joint types": (
        lambda: faultkin.Robot.from_placements("", np.zeros((0, 4, 4)), np.zeros((0, 3))),
        errors.InvalidModelError,
        r"at least one joint",
    ),
    # non-rigid transforms
    "scaled base": (
        lambda: faultkin.Robot.from_dh(np.zeros((2, 4)), base=2 * E),
        errors.InvalidArgumentError,
        r"^base is not a rigid",
    ),
    "sheared base": (lambda: ROBOT.with_base(SHEAR), errors.InvalidArgumentError, r"not a rigid"),
    "reflection": (
        lambda: ROBOT.with_base(np.diag([1, 1, -1, 1.0])),
        errors.InvalidArgumentError,
        r"not a rigid",
    ),
    "projective row": (
        lambda: ROBOT.with_tool(BOTTOM),
        errors.InvalidArgumentError,
        r"not a rigid",
    ),
    "scaled moments transform": (
        lambda: M.transformed(np.diag([2, 1, 1, 1.0])),
        errors.InvalidArgumentError,
        r"^T is not a rigid",
    ),
    "scaled origin": (
        lambda: faultkin.Robot.from_placements("R", 2 * E[None], Z),
        errors.InvalidArgumentError,
        r"origins\[0\]",
    ),
    # other model errors
    "zero axis": (
        lambda: faultkin.Robot.from_placements("R", E[None], np.zeros((1, 3))),
        errors.InvalidModelError,
        r"axes\[0\] has zero length",
    ),
    "crossed limits": (
        lambda: faultkin.Robot.from_dh(np.zeros((2, 4)), qlim=[[0, 1], [1, 0]]),
        errors.InvalidModelError,
        r"joint 1: lower limit 1",
    ),
    "negative mass": (
        lambda: faultkin.Robot.from_dh(np.zeros((2, 4)), masses=[1, -1]),
        errors.InvalidModelError,
        r"joint 1: link mass",
    ),
    "joint type letter": (
        lambda: faultkin.Robot.from_dh(np.zeros((2, 4)), joint_types="RX"),
        errors.InvalidArgumentError,
        r"'X'",
    ),
    "convention": (
        lambda: faultkin.Robot.from_dh(np.zeros((2, 4)), convention="weird"),
        errors.InvalidArgumentError,
        r"convention.*weird",
    ),
    # objects
    "objects too short": (
        lambda: faultkin.measures(ROBOT, Q, CAL, OBJS[:2]),
        errors.DimensionError,
        r"objects: expected 3 entries.*got 2",
    ),
    "objects too long": (
        lambda: faultkin.measures_gradient(ROBOT, Q, CAL, OBJS + [M]),
        errors.DimensionError,
        r"objects: expected 3",
    ),
    "objects entry": (
        lambda: faultkin.measures(ROBOT, Q, CAL, [M, 3, M]),
        errors.InvalidArgumentError,
        r"objects\[1\] must be a Moments",
    ),
    "objects None": (
        lambda: faultkin.measures(ROBOT, Q, CAL, None),
        errors.InvalidArgumentError,
        r"^objects must be",
    ),
    "objects single": (
        lambda: faultkin.measures(ROBOT, Q, CAL, M),
        errors.InvalidArgumentError,
        r"got a single Moments",
    ),
    "moments None": (
        lambda: faultkin.object_measure(ROBOT, Q, 0, 2, None, CAL),
        errors.InvalidArgumentError,
        r"moments must be a faultkin.Moments, got NoneType",
    ),
    # phi and failure
    "unknown phi": (
        lambda: faultkin.measures(ROBOT, Q, CAL, OBJS, phi="manhattan"),
        errors.InvalidArgumentError,
        r"phi must be .*manhattan",
    ),
    "unknown phi (object)": (
        lambda: faultkin.object_measure(ROBOT, Q, 0, 2, M, CAL, phi="l1"),
        errors.InvalidArgumentError,
        r"phi must be",
    ),
    "failure type": (
        lambda: faultkin.measures(ROBOT, Q, "locked", OBJS),
        errors.InvalidArgumentError,
        r"failure must be .*got str",
    ),
    "given errors without jacobian": (
        lambda: faultkin.measures_gradient(ROBOT, Q, faultkin.JointErrors([0.1] * 3), OBJS),
        errors.InvalidArgumentError,
        r"pass `jacobian`",
    ),
    # meshes
    "missing mesh file": (
        lambda: faultkin.Moments.from_mesh("/nonexistent/link.stl"),
        errors.MeshError,
        r"/nonexistent/link.stl",
    ),
    "not a mesh": (lambda: faultkin.Moments.from_mesh(5), errors.MeshError, r"no triangle mesh"),
}


@pytest.mark.parametrize("name", list(CASES))
def test_bad_input_raises_a_typed_error_naming_the_culprit(name):
    call, kind, message = CASES[name]
    with pytest.raises(kind, match=message) as info:
        call()
    assert isinstance(info.value, errors.FaultkinError)
    assert isinstance(info.value, ValueError)  # every one of these is a bad argument


def test_non_watertight_mesh_file_is_a_mesh_error(tmp_path):
    """A surface that cannot be closed has no volume: MeshError naming the file."""
    sheet = trimesh.Trimesh([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0.2]], [[0, 1, 2], [1, 3, 2]])
    path = tmp_path / "sheet.stl"
    sheet.export(path)
    with pytest.raises(errors.MeshError, match=r"sheet\.stl.*not a closed surface"):
        faultkin.Moments.from_mesh(str(path))
    junk = tmp_path / "junk.stl"
    junk.write_text("solid nothing here\n")
    with pytest.raises(errors.MeshError, match=r"junk\.stl"):
        faultkin.Moments.from_mesh(str(junk))


def test_a_mesh_with_a_small_hole_is_repaired_exactly(tmp_path):
    """One triangle missing from a box: a planar hole that filling closes exactly."""
    box = trimesh.creation.box(extents=(0.3, 0.2, 0.1))
    holed = trimesh.Trimesh(box.vertices, box.faces[1:], process=False)
    assert not holed.is_watertight
    path = tmp_path / "holed.stl"
    holed.export(path)
    M = faultkin.Moments.from_mesh(str(path))
    # STL stores float32 vertices: agreement to ~1e-7 relative
    np.testing.assert_allclose(M.m, 0.3 * 0.2 * 0.1, rtol=1e-6)
    np.testing.assert_allclose(M.S, faultkin.Moments.box((0.3, 0.2, 0.1)).S, rtol=1e-5, atol=1e-11)


def test_errors_in_a_batch_do_not_crash_the_parallel_pool():
    """A failing row inside a parallel batch is reported like a single one, and the pool stays
    usable afterwards."""
    rows = np.array([[0.3, 0.0, 0.5, 0.0], [0.0, 0.0, 0.0, 0.0]])
    robot = faultkin.Robot.from_dh(rows, joint_types="RP", masses=[1.0, 1.0])
    objects = [M, M]
    Qb = np.random.default_rng(0).uniform(-1, 1, (500, 2))
    with pytest.raises(errors.InvalidModelError, match="unbounded"):
        faultkin.measures(robot, Qb, faultkin.FreeSwinging(), objects)
    out = faultkin.measures(robot, Qb, faultkin.Locked([0.0, 0.0]), objects)
    assert out.shape == (500, 2) and np.all(np.isfinite(out))


# ---------------------------------------------------------------- integers and densities

BAD_INTEGERS = {
    "local_fault_tolerance k": lambda v: faultkin.local_fault_tolerance(ROBOT, Q, k=v),
    "rods k": lambda v: faultkin.rods(ROBOT, Q, k=v),
    "planar_ftws k": lambda v: faultkin.planar_ftws([1.0, 1.0], v),
    "failure_sets k": lambda v: faultkin.tolerance.failure_sets(3, v),
    "ikine max_iter": lambda v: faultkin.ikine(ROBOT, E, max_iter=v),
    "ikine restarts": lambda v: faultkin.ikine(ROBOT, E, restarts=v),
    "ikine seed": lambda v: faultkin.ikine(ROBOT, E, seed=v),
    "ftws seed": lambda v: faultkin.ftws(ROBOT, resolution=4, seed=v),
    "graded_workspace k": lambda v: faultkin.graded_workspace(ROBOT, k=v),
    "orientation_samples orientations": lambda v: faultkin.workspace.orientation_samples(v),
    "gradient_projection failed": lambda v: faultkin.gradient_projection(
        [[1.0, 1.0]], [1.0], [0.0, 1.0], failed=[v]
    ),
    "objectives.object_measure i": lambda v: faultkin.objectives.object_measure(
        ROBOT, v, 0, M, CAL
    ),
}


@pytest.mark.parametrize("name", list(BAD_INTEGERS))
@pytest.mark.parametrize("value", [-1, 2**64, 1.7, float("nan"), "3"])
def test_bad_integers_are_typed_errors_naming_the_argument(name, value):
    argument = name.split()[-1]
    with pytest.raises(errors.InvalidArgumentError, match=rf"^{argument} must be"):
        BAD_INTEGERS[name](value)


def test_integral_floats_and_numpy_integers_are_accepted():
    exact = faultkin.local_fault_tolerance(ROBOT, Q, k=1).measure
    assert faultkin.local_fault_tolerance(ROBOT, Q, k=1.0).measure == exact
    assert faultkin.local_fault_tolerance(ROBOT, Q, k=np.int64(1)).measure == exact


@pytest.mark.parametrize("resolution", [0, 0.5, float("nan"), -3])
def test_ftws_resolution_must_be_a_positive_integer(resolution):
    with pytest.raises(errors.InvalidArgumentError, match="^resolution must be"):
        faultkin.ftws(ROBOT, resolution=resolution)


@pytest.mark.parametrize(
    "build",
    [
        lambda d: faultkin.Moments.box([1.0, 1.0, 1.0], [0.0, 0.0, 0.0], d),
        lambda d: faultkin.Moments.cylinder([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 0.1, d),
        lambda d: faultkin.Moments.sphere([0.0, 0.0, 0.0], 0.1, d),
    ],
)
def test_negative_densities_are_refused_and_zero_is_empty(build):
    with pytest.raises(errors.InvalidArgumentError, match="density must be non-negative"):
        build(-1.0)
    assert build(0.0).m == 0.0


def test_moments_that_overflow_are_not_finite_errors():
    with pytest.raises(errors.NotFiniteError, match="S"):
        faultkin.Moments.box([1.0, 1.0, 1e155], [0.0, 0.0, 0.0], 1.0)
    with pytest.raises(errors.NotFiniteError, match="m"):
        faultkin.Moments.sphere([0.0, 0.0, 0.0], 1e110, 1.0)


def test_measures_that_overflow_are_not_finite_errors():
    # A link offset d of 1e155 m overflows the single-configuration route to NaN, which must
    # not be returned; the batched kernel sends such blocks to that route and flags the NaN as
    # it writes the results in place (the first of them named).
    far = faultkin.Robot.from_dh([[0.0, 1e155, 0.0, 0.0]])
    box = faultkin.Moments.box([0.1, 0.1, 0.2], [0.0, 0.0, 0.1], 1.0)
    for call in (faultkin.measures, faultkin.measures_gradient):
        for q in ([0.0], np.zeros((20, 1))):
            with pytest.raises(errors.NotFiniteError, match=r"^measures\[0\] \(an overflow"):
                call(far, q, faultkin.Calibration(0.1), [box])


def test_gradient_projection_epsilon_must_be_positive():
    for epsilon in (0.0, -1.0, float("nan")):
        with pytest.raises(errors.InvalidArgumentError, match="^epsilon must be positive"):
            faultkin.gradient_projection(np.ones((2, 3)), [1, 1], [1, 1, 1], epsilon=epsilon)


def test_negative_urdf_mass_is_a_urdf_error_naming_the_link(tmp_path):
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(
        """<robot name="arm">
  <link name="base"/>
  <link name="upper"><inertial><mass value="-3"/>
    <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="upper"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>"""
    )
    with pytest.raises(errors.URDFError, match="link 'upper' has mass -3"):
        faultkin.load(str(urdf))


# ---------------------------------------------------------------- CLI output paths

CLI_OUTPUTS = [
    (["ftws", "planar-3", "--plot"], "file"),
    (["ftws", "planar-3", "--view"], "folder"),
    (["measures", "planar-3", "--view"], "folder"),
    (["graded", "planar-3", "--plot"], "folder"),
    (["atlas", "planar-3", "--out"], "folder"),
    (["reproduce", "all", "--out"], "folder"),
    (["task", "planar-3", "--plot"], "folder"),
    (["design", "planar", "--out"], "folder"),
    (["design", "planar", "--plot"], "file"),
    (["swing", "planar-3", "--plot"], "file"),
]


def _bad_outputs(tmp_path, kind):
    a_file = tmp_path / "a_file"
    a_file.write_text("")
    bad = {"empty": ("", "the path is empty"), "under a file": (str(a_file / "x"), "not a folder")}
    if kind == "folder":
        bad["a file"] = (str(a_file), "is a file, not a folder")
    else:
        bad["a folder"] = (str(tmp_path), "is a folder, not a file")
        bad["no folder"] = (str(tmp_path / "missing" / "x.png"), "does not exist")
    return bad


@pytest.mark.parametrize(("args", "kind"), CLI_OUTPUTS, ids=[" ".join(a) for a, _ in CLI_OUTPUTS])
def test_cli_bad_output_paths_are_one_line_errors_before_computing(tmp_path, args, kind):
    from faultkin.cli import app
    from typer.testing import CliRunner

    for path, message in _bad_outputs(tmp_path, kind).values():
        res = CliRunner().invoke(app, [*args, path])
        assert res.exit_code == 2, res.output
        assert res.exception is None or isinstance(res.exception, SystemExit)
        lines = res.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith(f"error: {args[-1]}"), res.stderr
        assert message in lines[0], res.stderr


@pytest.mark.parametrize(
    "call",
    [
        lambda r, z, objs: r.fkine(z),
        lambda r, z, objs: r.jacob0(list(z)),
        lambda r, z, objs: faultkin.measures(r, z, faultkin.Calibration(0.1), objs),
        lambda r, z, objs: faultkin.measures(r, [0.1, 0.2], faultkin.Locked(z), objs),
        lambda r, z, objs: faultkin.Calibration(z),
        lambda r, z, objs: faultkin.ikine(r, np.eye(4) + 0j),
        lambda r, z, objs: faultkin.nullspace(np.ones((2, 3)) + 1j),
        lambda r, z, objs: faultkin.local_fault_tolerance(r, z),
    ],
    ids=["fkine", "jacob0-list", "measures", "locked", "calibration", "ikine", "nullspace", "lft"],
)
def test_complex_values_are_refused_not_truncated(call):
    # numpy's cast would keep the real part and only warn: a number that lies
    robot = faultkin.models.planar([1.0, 1.0])
    objs = [faultkin.Moments.point(1.0, [0.0, 0.0, 0.0])] * 2
    with pytest.raises(faultkin.errors.InvalidArgumentError, match="complex"):
        call(robot, np.array([0.1 + 1j, 0.2]), objs)


def _c(shape):
    """A complex array of ``shape`` (an imaginary part numpy's float cast would drop)."""
    return np.full(shape, 0.25 + 1j)


_ARM = faultkin.models.planar([1.0, 1.0, 1.0])
_LINE = faultkin.Path.polyline([[2.0, 0.0], [0.0, 2.0]])


def _plan_with_complex_start():
    pre = faultkin.preimage(_ARM, _LINE, n_alpha=6, n_beta=12)
    return faultkin.plan_fault_tolerant(_ARM, faultkin.acceptability(_ARM, pre), start=_c(3))


def _graded_reliability_of_complex_r():
    g = faultkin.graded_workspace(_ARM, points=[[1.5, 0.0, 0.0]], frozen=2)
    return g.reliability(_c(3))


# one complex input to each public function that converts with numpy in Python before the core
# (those that hand the array to the core straight are covered by the bindings, above)
COMPLEX_INPUTS = {
    "plan_fault_tolerant start": _plan_with_complex_start,
    "simulate secondary": lambda: faultkin.simulate(
        _ARM, _LINE, [0.0, 0.5, 0.5], secondary=_c((4, 3, 2))
    ),
    "Path.polyline waypoints": lambda: faultkin.Path.polyline(_c((2, 2))),
    "Path alpha": lambda: _LINE(_c(2)),
    "orientation_samples planar_normal": lambda: faultkin.workspace.orientation_samples(3, _c(3)),
    "ftws points": lambda: faultkin.ftws(_ARM, points=_c((2, 3))),
    "ftws orientations": lambda: faultkin.ftws(
        _ARM, task="pose", points=[[1.0, 0.0, 0.0]], orientations=_c((1, 3, 3))
    ),
    "rod_reach targets": lambda: faultkin.workspace.rod_reach(
        _ARM, _c((1, 4, 4)), [[0]], [[0.0]], task="position"
    ),
    "rod_reach frozen": lambda: faultkin.workspace.rod_reach(
        _ARM, np.eye(4)[None], [[0]], _c((1, 1)), task="position"
    ),
    "graded_workspace points": lambda: faultkin.graded_workspace(_ARM, points=_c((2, 3))),
    "GradedWorkspace.reliability r": _graded_reliability_of_complex_r,
    "weighted_measures weights": lambda: faultkin.objectives.weighted_measures(
        _ARM, _c(3), faultkin.Calibration(0.1), [M, M, M]
    ),
    "reliability.series r": lambda: faultkin.reliability.series(_c(3)),
    "m_out_of_n r": lambda: faultkin.m_out_of_n(0.5 + 1j, 3, 1),
    "Branch q": lambda: faultkin.Branch(_c((4, 3))),
    "plots.chain_points q": lambda: faultkin.plots.chain_points(_ARM, _c(3)),
    "plots.box_edges size": lambda: faultkin.plots.box_edges(np.eye(4), _c(3)),
    "to_mjcf gravity": lambda: faultkin.physics.to_mjcf(_ARM, gravity=_c(3)),
    "to_mjcf damping": lambda: faultkin.physics.to_mjcf(_ARM, damping=_c(3)),
    "simulate_failure q": lambda: faultkin.physics.simulate_failure(
        _ARM, _c(3), faultkin.Calibration(0.1), 0
    ),
    "view colors.graded values": lambda: faultkin.view.colors.graded(_c(4)),
}


@pytest.mark.parametrize("name", list(COMPLEX_INPUTS))
def test_complex_input_to_python_wrappers_is_refused_naming_the_argument(name):
    # np.asarray(x, float) would keep the real part with only a ComplexWarning: a wrong number
    argument = name.split()[-1]
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the refusal comes before any numpy cast
        message = rf"\b{argument} must be real numbers, got complex values"
        with pytest.raises(errors.InvalidArgumentError, match=message):
            COMPLEX_INPUTS[name]()


@pytest.mark.parametrize(
    ("value", "message"),
    [
        (["0.5", "1.5"], "dtype <U3"),
        ([0.5, None], "element None"),
        (np.array([0.5, "x"], dtype=object), "element 'x'"),
        ([[0.5, 1.0], [2.0]], "array of numbers"),
        ([0.5, 2j], "complex values"),
    ],
)
def test_the_real_array_check_refuses_strings_objects_and_ragged_input(value, message):
    from faultkin._checks import real_array

    with pytest.raises(errors.InvalidArgumentError, match=rf"^weights.*{message}"):
        real_array(value, "weights")


def test_the_real_array_check_keeps_real_input_exactly():
    from faultkin._checks import real_array

    for value in ([1, 2.5], np.array([1.5, 2.0], dtype=object), np.float32(0.1), [True], 2**70):
        got = real_array(value, "x")
        assert got.dtype == np.float64
        np.testing.assert_array_equal(got, np.asarray(value, dtype=float))
