"""Robots from URDF (load_robot, load_urdf_robot), mesh files, convex-hull
polytopes, self-collision rows in the safety filter, and input errors."""

import shutil

import numpy as np
import pytest

import tvcbf

UR5E = dict(base_link="ur5e_base_link", tip_link="ur5e_tool0")
FR3 = dict(base_link="fr3_link0", tip_link="fr3_hand_tcp")
FR3_QBAR = [0.0, -0.7853981633974483, 0.0, -2.356194490192345, 0.0, 1.5707963267948966, 0.7853981633974483]


@pytest.fixture(scope="module")
def ur5e_urdf(source_dir):
    return str(source_dir / "models" / "ur5e" / "ur5e.urdf")


@pytest.fixture(scope="module")
def fr3_urdf(source_dir):
    return str(source_dir / "models" / "fr3" / "fr3.urdf")


def one_link_urdf(collision):
    return f"""<?xml version="1.0"?>
<robot name="r">
  <link name="base"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/>
  </joint>
  <link name="arm">
    <collision name="arm_geom"><geometry>{collision}</geometry></collision>
  </link>
</robot>
"""


# ---------------------------------------------------------------- URDF robots


def test_ur5e_from_its_urdf(ur5e_urdf):
    robot = tvcbf.load_robot(ur5e_urdf, **UR5E)
    assert isinstance(robot, tvcbf.RobotModel)
    assert robot.nq == 6 and robot.joint_names == [f"ur5e_joint{i}" for i in range(1, 7)]
    assert robot.frame_names[0] == "ur5e_base_link" and robot.frame_names[-1] == "ur5e_tool0"
    types = [s.type_name for s in robot.shapes]
    assert "polytope" in types and types.count("capsule") >= 2, types
    # Fused capsules are named after their cylinder; the mesh primitive after its element.
    assert robot.primitive_names[:5] == ["shoulder", "upper_arm", "forearm", "wrist1", "wrist2"]
    assert robot.primitive_names[5] == "wrist3" and types[5] == "polytope"
    assert robot.shapes[5].num_halfspaces <= 32


def test_urdf_robot_sources(ur5e_urdf):
    r = tvcbf.load_urdf_robot(ur5e_urdf, **UR5E)
    assert isinstance(r, tvcbf.UrdfRobot) and isinstance(r.model, tvcbf.RobotModel)
    assert len(r.sources) == r.model.num_primitives == 6
    assert [s.link for s in r.sources] == r.model.primitive_frames
    assert [s.element for s in r.sources[:5]] == ["capsule (fused)"] * 5
    mesh = r.sources[5]
    assert mesh.element == "mesh" and mesh.file.endswith("wrist3.stl")
    assert mesh.mesh_vertices > 0 and mesh.hull_facets >= 4
    assert mesh.approximated == (mesh.hull_facets > 32)
    assert (mesh.hausdorff > 0) == mesh.approximated and mesh.hausdorff < 0.01
    for s in r.sources[:5]:
        assert s.file == "" and s.hull_facets == 0 and not s.approximated and s.hausdorff == 0
    # The face budget reaches the polytope.
    small = tvcbf.load_urdf_robot(ur5e_urdf, hull_max_faces=8, **UR5E)
    assert small.model.shapes[5].num_halfspaces <= 8 and small.sources[5].approximated
    assert small.sources[5].hausdorff >= mesh.hausdorff
    # Without fusion, the cylinders and their end-cap spheres stay separate.
    unfused = tvcbf.load_robot(ur5e_urdf, fuse_capsules=False, **UR5E)
    assert unfused.num_primitives == 5 * 3 + 1
    assert {s.type_name for s in unfused.shapes} == {"cylinder", "sphere", "polytope"}


def test_parse_urdf_robot_is_load_urdf_robot(ur5e_urdf, source_dir):
    with open(ur5e_urdf) as f:
        xml = f.read()
    parsed = tvcbf.parse_urdf_robot(xml, base_dir=str(source_dir / "models" / "ur5e"), **UR5E)
    loaded = tvcbf.load_urdf_robot(ur5e_urdf, **UR5E)
    assert parsed.model.primitive_names == loaded.model.primitive_names
    np.testing.assert_array_equal(parsed.model.shapes[5].normals, loaded.model.shapes[5].normals)
    with pytest.raises(tvcbf.InputError, match=r"^my_robot\.urdf"):
        tvcbf.parse_urdf_robot(xml, source="my_robot.urdf", base_dir="/nonexistent", **UR5E)


def test_fr3_urdf_matches_the_robot_file(fr3_urdf, fr3_file):
    urdf = tvcbf.load_robot(fr3_urdf, **FR3)
    yaml = tvcbf.load_robot_file(fr3_file)
    assert urdf.primitive_names == yaml.primitive_names
    assert urdf.primitive_frames == yaml.primitive_frames
    assert [s.type_name for s in urdf.shapes] == [s.type_name for s in yaml.shapes]
    for a, b in zip(urdf.shapes, yaml.shapes):
        assert a.radius == pytest.approx(b.radius, abs=1e-12)
        assert a.length == pytest.approx(b.length, abs=1e-12)
    for name, Xa, Xb in zip(urdf.primitive_names, urdf.primitive_offsets, yaml.primitive_offsets):
        np.testing.assert_allclose(Xa.position, Xb.position, atol=1e-12, err_msg=name)
        np.testing.assert_allclose(Xa.rotation, Xb.rotation, atol=1e-12, err_msg=name)
    assert urdf.frame_names == yaml.frame_names and urdf.joint_names == yaml.joint_names
    np.testing.assert_array_equal(urdf.position_lower_limits, yaml.position_lower_limits)
    np.testing.assert_array_equal(urdf.velocity_limits, yaml.velocity_limits)
    # load_robot reads the robot file too (one entry point).
    also_yaml = tvcbf.load_robot(fr3_file)
    assert also_yaml.primitive_names == yaml.primitive_names


def test_fr3_kinematics_agree_between_urdf_and_robot_file(fr3_urdf, fr3_file):
    urdf, yaml = tvcbf.load_robot(fr3_urdf, **FR3), tvcbf.load_robot_file(fr3_file)
    du, dy = tvcbf.RobotData(urdf), tvcbf.RobotData(yaml)
    rng = np.random.default_rng(3)
    lo, hi = yaml.position_lower_limits, yaml.position_upper_limits
    for _ in range(5):
        q = rng.uniform(lo + 0.1, hi - 0.1)
        tvcbf.forward_kinematics(urdf, du, q)
        tvcbf.forward_kinematics(yaml, dy, q)
        for Xa, Xb in zip(du.frame_poses + du.primitive_poses, dy.frame_poses + dy.primitive_poses):
            np.testing.assert_allclose(Xa.position, Xb.position, atol=1e-12)
            np.testing.assert_allclose(Xa.rotation, Xb.rotation, atol=1e-12)
        for i in range(urdf.num_primitives):
            np.testing.assert_allclose(tvcbf.primitive_jacobian(urdf, du, i), tvcbf.primitive_jacobian(yaml, dy, i),
                                       atol=1e-12)
        np.testing.assert_allclose(tvcbf.joint_inertia_diagonal(urdf, du), tvcbf.joint_inertia_diagonal(yaml, dy),
                                   rtol=1e-12)


def test_joint_inertia_diagonal(fr3_file):
    fr3 = tvcbf.load_robot_file(fr3_file)
    data = tvcbf.RobotData(fr3)
    tvcbf.forward_kinematics(fr3, data, FR3_QBAR)
    d = tvcbf.joint_inertia_diagonal(fr3, data)
    assert d.shape == (7,) and np.all(d > 0)
    # Joint 2 moves everything from link 2 on, joint 7 only the hand: the first is far larger.
    assert d[1] > 10 * d[6]
    other = tvcbf.RobotData(tvcbf.load_robot(fr3_file.replace("collision.yaml", "fr3.urdf"), base_link="fr3_link0",
                                             tip_link="fr3_link4"))
    with pytest.raises(tvcbf.InputError, match="different model"):
        tvcbf.joint_inertia_diagonal(fr3, other)


def test_load_robot_dispatches_on_the_contents(fr3_urdf, tmp_path):
    # A URDF without the .urdf extension is recognised by its text.
    xml = tmp_path / "fr3.xml"
    shutil.copy(fr3_urdf, xml)
    assert tvcbf.load_robot(str(xml), **FR3).num_primitives == 7


def test_package_dirs_resolve_meshes(source_dir, tmp_path):
    pkg = tmp_path / "share" / "my_robot" / "meshes"
    pkg.mkdir(parents=True)
    shutil.copy(source_dir / "tests" / "meshes" / "cube.obj", pkg / "cube.obj")
    urdf = tmp_path / "robot" / "r.urdf"
    urdf.parent.mkdir()
    urdf.write_text(one_link_urdf('<mesh filename="package://my_robot/meshes/cube.obj" scale="2 2 2"/>'))
    with pytest.raises(tvcbf.InputError, match="package://my_robot"):
        tvcbf.load_robot(str(urdf), base_link="base", use_ros_package_path=False)
    r = tvcbf.load_urdf_robot(str(urdf), base_link="base", package_dirs=[str(tmp_path / "share")],
                              use_ros_package_path=False)
    assert r.sources[0].file == str(pkg / "cube.obj")
    cube = r.model.shapes[0]
    assert cube.type_name == "polytope" and cube.num_halfspaces == 6
    assert cube.bounding_radius == pytest.approx(np.sqrt(3), rel=1e-9)  # a 2 m cube about its centre
    np.testing.assert_allclose(r.model.primitive_offsets[0].position, [1, 1, 1], atol=1e-12)


# ---------------------------------------------------------------- errors


def test_missing_mesh_names_the_link(tmp_path):
    urdf = tmp_path / "r.urdf"
    urdf.write_text(one_link_urdf('<mesh filename="meshes/missing.stl"/>'))
    with pytest.raises(tvcbf.InputError) as info:
        tvcbf.load_robot(str(urdf), base_link="base")
    msg = str(info.value)
    assert isinstance(info.value, ValueError)
    assert msg.startswith(str(urdf)) and 'link "arm"' in msg and "missing.stl" in msg, msg


def test_bad_urdfs_raise_input_error(tmp_path, ur5e_urdf):
    with pytest.raises(tvcbf.InputError, match="no_such_link"):
        tvcbf.load_robot(ur5e_urdf, base_link="no_such_link")
    with pytest.raises(tvcbf.InputError, match="nowhere.urdf"):
        tvcbf.load_robot(str(tmp_path / "nowhere.urdf"))
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='r'><link name='a'>")
    with pytest.raises(tvcbf.InputError, match="bad.urdf"):
        tvcbf.load_urdf_robot(str(bad))
    with pytest.raises(tvcbf.InputError, match="hull_max_faces|max_faces"):
        tvcbf.load_robot(ur5e_urdf, hull_max_faces=3, **UR5E)


def test_load_robot_file_refuses_a_urdf(fr3_urdf, tmp_path):
    with pytest.raises(tvcbf.RobotFileError, match=r"is a URDF.*tvcbf\.load_robot") as info:
        tvcbf.load_robot_file(fr3_urdf)
    assert isinstance(info.value, tvcbf.InputError) and str(info.value).startswith(fr3_urdf)
    xml = tmp_path / "fr3.xml"
    shutil.copy(fr3_urdf, xml)
    with pytest.raises(tvcbf.RobotFileError, match="load_robot"):
        tvcbf.load_robot_file(str(xml))


def test_urdf_options_are_refused_for_a_robot_file(fr3_file):
    with pytest.raises(tvcbf.RobotFileError, match="base_link applies to URDF files only"):
        tvcbf.load_robot(fr3_file, base_link="fr3_link0")


def test_every_input_error_is_an_input_error(tmp_path):
    assert issubclass(tvcbf.InputError, ValueError)
    assert issubclass(tvcbf.ScenarioError, tvcbf.InputError)
    assert issubclass(tvcbf.RobotFileError, tvcbf.InputError)
    with pytest.raises(tvcbf.InputError, match="^sphere.radius must be finite and > 0, got -1"):
        tvcbf.Shape.sphere(-1)
    with pytest.raises(tvcbf.ScenarioError):
        tvcbf.load_scenario(str(tmp_path / "missing.yaml"))


# ---------------------------------------------------------------- meshes and hulls


def test_load_mesh_cube(source_dir):
    v, t = tvcbf.load_mesh(str(source_dir / "tests" / "meshes" / "cube.obj"))
    assert v.shape == (8, 3) and v.dtype == np.float64
    assert t.shape == (12, 3) and np.issubdtype(t.dtype, np.integer)
    assert t.min() == 0 and t.max() == 7
    # Every corner of the unit cube [0, 1]^3, once.
    assert sorted(map(tuple, v.tolist())) == sorted((x, y, z) for x in (0, 1) for y in (0, 1) for z in (0, 1))
    vs, ts = tvcbf.load_mesh(str(source_dir / "tests" / "meshes" / "cube.obj"), scale=[2, 1, 0.5])
    np.testing.assert_array_equal(vs, v * [2, 1, 0.5])
    np.testing.assert_array_equal(ts, t)
    # The STL of the same cube has the same vertex set.
    v2, t2 = tvcbf.load_mesh(str(source_dir / "tests" / "meshes" / "cube_ascii.stl"))
    assert sorted(map(tuple, v2.tolist())) == sorted(map(tuple, v.tolist())) and t2.shape == (12, 3)


def test_load_mesh_errors(source_dir, tmp_path):
    with pytest.raises(tvcbf.InputError, match="open_box.obj.*not a closed mesh"):
        tvcbf.load_mesh(str(source_dir / "tests" / "meshes" / "open_box.obj"))
    with pytest.raises(tvcbf.InputError, match="missing.stl"):
        tvcbf.load_mesh(str(tmp_path / "missing.stl"))
    with pytest.raises(tvcbf.InputError, match="^scale must be a vector of 3 numbers"):
        tvcbf.load_mesh(str(source_dir / "tests" / "meshes" / "cube.obj"), scale=[1, 1])


def test_convex_hull_polytope_of_a_cube():
    corners = np.array([(x, y, z) for x in (-1, 3) for y in (0, 2) for z in (1, 2)], dtype=float)
    h = tvcbf.convex_hull_polytope(corners)
    assert isinstance(h.shape, tvcbf.Shape) and h.shape.type_name == "polytope"
    assert h.hull_facets == 6 and h.shape.num_halfspaces == 6
    assert not h.approximated and h.hausdorff == 0
    np.testing.assert_allclose(h.p_MC, [1, 1, 1.5], atol=1e-12)
    # The corners lie on the boundary of the polytope placed at p_MC.
    for c in corners:
        assert h.shape.gauge(c - h.p_MC) == pytest.approx(1, abs=1e-9)
    assert h.shape.gauge([0, 0, 0]) == 0


def test_convex_hull_polytope_outer_approximation():
    rng = np.random.default_rng(5)
    d = rng.normal(size=(400, 3))
    points = 0.3 * d / np.linalg.norm(d, axis=1, keepdims=True) + [1, 2, 3]
    h = tvcbf.convex_hull_polytope(points, max_faces=16)
    assert h.hull_facets > 16 and h.approximated and h.shape.num_halfspaces <= 16
    assert 0 < h.hausdorff < 0.3
    np.testing.assert_allclose(h.p_MC, [1, 2, 3], atol=0.05)
    # Conservative: every point is inside the approximation.
    assert max(h.shape.gauge(p - h.p_MC) for p in points) <= 1 + 1e-9


def test_convex_hull_polytope_errors():
    with pytest.raises(tvcbf.InputError, match="^points must have at least 4 points, got 3"):
        tvcbf.convex_hull_polytope(np.eye(3))
    flat = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], dtype=float)
    with pytest.raises(tvcbf.InputError, match="^points"):
        tvcbf.convex_hull_polytope(flat)
    with pytest.raises(tvcbf.InputError, match="^points must be a n x 3 matrix"):
        tvcbf.convex_hull_polytope(np.zeros((5, 2)))
    cube = np.array([(x, y, z) for x in (0, 1) for y in (0, 1) for z in (0, 1)], dtype=float)
    with pytest.raises(tvcbf.InputError, match="max_faces"):
        tvcbf.convex_hull_polytope(cube, max_faces=5)


# ---------------------------------------------------------------- self-collision


def test_self_collision_pairs_as_the_arm_harness(fr3_file, source_dir):
    fr3 = tvcbf.load_robot_file(fr3_file)
    pairs = tvcbf.self_collision_pairs(fr3, FR3_QBAR)
    sc = tvcbf.load_scenario(str(source_dir / "scenarios" / "fr3_board_top.yaml"), ["robot.self_collision=true"])
    assert pairs == sc.self_collision_pairs and len(pairs) > 0
    assert tvcbf.load_scenario(str(source_dir / "scenarios" / "fr3_board_top.yaml")).self_collision_pairs == []
    assert all(a < b for a, b in pairs)
    # Disabling a link pair removes its primitive pairs.
    frames = fr3.primitive_frames
    a, b = pairs[0]
    fewer = tvcbf.self_collision_pairs(fr3, FR3_QBAR, disabled=[(frames[b], frames[a])])
    assert (a, b) not in fewer and set(fewer) < set(pairs)
    with pytest.raises(ValueError, match="^q must be a vector of 7 numbers"):
        tvcbf.self_collision_pairs(fr3, [0, 0])


def test_safety_filter_self_rows(fr3_file):
    fr3 = tvcbf.load_robot_file(fr3_file)
    pairs = tvcbf.self_collision_pairs(fr3, FR3_QBAR)
    config = tvcbf.SafetyFilterConfig(num_inputs=7, u_min=-np.ones(7), u_max=np.ones(7), self_pairs=pairs,
                                      self_beta=1.01)
    assert config.self_pairs == pairs and config.self_gamma is None and config.self_beta == 1.01
    f = tvcbf.SafetyFilter(config, fr3.shapes, [tvcbf.ObstacleModel([tvcbf.Shape.sphere(0.05)])])
    assert f.num_pairs == fr3.num_primitives and f.num_self_pairs == len(pairs)
    assert f.num_rows == f.num_pairs + f.num_self_pairs
    assert f.config.self_gamma == 1.0  # filled in from params.gamma
    data = tvcbf.RobotData(fr3)
    tvcbf.forward_kinematics(fr3, data, FR3_QBAR)
    J = [tvcbf.primitive_jacobian(fr3, data, i) for i in range(fr3.num_primitives)]
    robot = [tvcbf.RobotPrimitiveState(pose=data.primitive_poses[i], jacobian=J[i]) for i in range(fr3.num_primitives)]
    far = tvcbf.ObstacleState(pose=tvcbf.Pose([3, 0, 0]))
    out = f.step(robot, [far], np.full(7, 0.5))
    assert out.num_pairs == f.num_pairs and out.num_self_pairs == len(out.self) == len(pairs)
    assert len(out.active) == f.num_rows
    C = f.barrier_rows
    assert C.shape == (f.num_rows, 7)
    for k, ((a, b), s) in enumerate(zip(pairs, out.self)):
        assert isinstance(s, tvcbf.SelfPairBarrier) and s.status == "ok"
        assert s.h == pytest.approx(s.alpha - 1.01, abs=1e-12) and s.alpha > 1
        r = tvcbf.compute_scaling(fr3.shapes[a], data.primitive_poses[a], fr3.shapes[b], data.primitive_poses[b])
        assert s.alpha == pytest.approx(r.alpha, rel=1e-6)
        np.testing.assert_allclose(C[f.num_pairs + k], s.grad_a @ J[a] + s.grad_b @ J[b], atol=1e-9)
    # Bad pairs are refused by the filter, naming the field.
    with pytest.raises(tvcbf.InputError, match=r"self_pairs\[0\]"):
        tvcbf.SafetyFilter(tvcbf.SafetyFilterConfig(num_inputs=7, self_pairs=[(0, 0)]), fr3.shapes, [])
    with pytest.raises(tvcbf.InputError, match=r"self_pairs\[0\]"):
        tvcbf.SafetyFilter(tvcbf.SafetyFilterConfig(num_inputs=7, self_pairs=[(0, 99)]), fr3.shapes, [])


def test_srdf_disabled_collisions(tmp_path, fr3_file):
    srdf = tmp_path / "fr3.srdf"
    srdf.write_text("""<?xml version="1.0"?>
<robot name="fr3">
  <disable_collisions link1="fr3_link3" link2="fr3_link5" reason="Never"/>
  <disable_collisions link1="fr3_link4" link2="fr3_link7" reason="Never"/>
</robot>
""")
    disabled = tvcbf.load_srdf_disabled_collisions(str(srdf))
    assert disabled == [("fr3_link3", "fr3_link5"), ("fr3_link4", "fr3_link7")]
    fr3 = tvcbf.load_robot_file(fr3_file)
    links = fr3.primitive_frames
    pairs = tvcbf.self_collision_pairs(fr3, FR3_QBAR, disabled=disabled)
    assert pairs and all({links[a], links[b]} not in ({"fr3_link3", "fr3_link5"}, {"fr3_link4", "fr3_link7"})
                         for a, b in pairs)
    bad = tmp_path / "bad.srdf"
    bad.write_text('<robot name="r"><disable_collisions link1="a"/></robot>')
    with pytest.raises(tvcbf.InputError, match="bad.srdf"):
        tvcbf.load_srdf_disabled_collisions(str(bad))
