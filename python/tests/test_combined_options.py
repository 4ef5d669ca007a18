"""Culled vs unculled filter on random scenes that combine the issue-15 options:
danger pose / pose_exact (random 6-D covariances, singular ones included),
class_k, rotation, the relaxation modes, inflation, per-obstacle overrides.
Also the pose modes' analytic dh/dt against the finite difference, and the
danger offset of a (numerically) indefinite covariance within the culling bound."""

import math

import numpy as np
import pytest

import tvcbf

INF = math.inf

INF = math.inf
def rot(rng):  # a uniformly random rotation matrix
    q = rng.normal(size=4); q /= np.linalg.norm(q); w,x,y,z = q
    return np.array([[1-2*(y*y+z*z),2*(x*y-z*w),2*(x*z+y*w)],[2*(x*y+z*w),1-2*(x*x+z*z),2*(y*z-x*w)],[2*(x*z-y*w),2*(y*z+x*w),1-2*(x*x+y*y)]])
def shape(rng):
    t = rng.integers(0,4)
    if t==0: return tvcbf.Shape.sphere(rng.uniform(0.1,0.6))
    if t==1: return tvcbf.Shape.box(list(rng.uniform(0.1,3.0,size=3)))
    if t==2: return tvcbf.Shape.capsule(rng.uniform(0.05,0.3), rng.uniform(0.2,3.0))
    return tvcbf.Shape.ellipsoid(list(rng.uniform(0.1,1.5,size=3)))
def scene(seed, far, danger=None, relax=None, bounded=True):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2,5))
    ub = rng.uniform(0.3,2.0)
    kw = dict(num_inputs=n,
        u_min=[-ub]*n if bounded else [-INF]*n, u_max=[ub]*n if bounded else [INF]*n,
        params=tvcbf.BarrierParams(gamma=rng.uniform(0.3,3), beta=rng.uniform(1.0,1.5), k=rng.uniform(0.5,3), b=rng.choice([0, rng.uniform(0.5,3)]), gamma2=rng.choice([0.0, 10**rng.uniform(-2,1)])),
        dhdt=str(rng.choice(['analytic','analytic','static'])),
        danger=danger or str(rng.choice(['pose','pose_exact'])),
        inflation=str(rng.choice(['right_hand_side','whole_constraint'])),
        class_k=str(rng.choice(['linear','quadratic','log'])),
        rotation=str(rng.choice(['full','clearance'])),
        relaxation=relax or str(rng.choice(['hard_bounds','soft_bounds','soft_bounds_clip'])))
    P = int(rng.integers(1,4))
    rshapes = [shape(rng) for _ in range(P)]
    robot = []
    for i in range(P):
        J = rng.normal(size=(6,n))*rng.uniform(0.2,1.5)
        robot.append(tvcbf.RobotPrimitiveState(pose=tvcbf.Pose(rng.normal(size=3)*0.5, rot(rng)), velocity=rng.normal(size=3), jacobian=J))
    models, obs = [], []
    for j in range(int(rng.integers(1,4))):
        L = int(rng.integers(1,4))
        shp = [shape(rng) for _ in range(L)]
        X = [tvcbf.Pose(rng.normal(size=3)*rng.uniform(0,2), rot(rng)) for _ in range(L)]
        prm = None
        if rng.integers(0,3)==0:
            prm = tvcbf.BarrierParams(gamma=rng.uniform(0.3,3), beta=rng.uniform(1.0,1.5), k=rng.choice([0, rng.uniform(0.5,3)]), b=rng.choice([0, rng.uniform(0.5,3)]), gamma2=10**rng.uniform(-2,1))
        models.append(tvcbf.ObstacleModel(shp, X, prm))
        d = rng.uniform(*far)
        dirn = rng.normal(size=3); dirn/=np.linalg.norm(dirn)
        B = rng.normal(size=(6,6))*np.array([0.08]*3+[0.2]*3)[:,None]
        if rng.integers(0,3)==0: B[:, rng.integers(0,6)] = 0  # singular
        S = B@B.T
        if rng.integers(0,4)==0: S[3:,:]=0; S[:,3:]=0
        obs.append(tvcbf.ObstacleState(pose=tvcbf.Pose(d*dirn, rot(rng)), velocity=rng.normal(size=3)*rng.uniform(0,1.5),
            angular_velocity=rng.normal(size=3)*rng.uniform(0,3), position_covariance=S[:3,:3], orientation_covariance=S[3:,3:], cross_covariance=S[:3,3:]))
    u_ref = rng.normal(size=n)*1.5
    return kw, rshapes, models, robot, obs, u_ref


# 3769 (pose_exact, clearance, soft_bounds_clip) once under-reported max_slack when culled.
SEEDS = list(range(60)) + [3769]


@pytest.mark.parametrize("seed", SEEDS)
def test_culled_equals_unculled(seed):
    for far in [(1, 6), (3, 20)]:
        for bounded in [True, False]:
            kw, rs, ms, robot, obs, u_ref = scene(seed, far, bounded=bounded)
            on = tvcbf.SafetyFilter(tvcbf.SafetyFilterConfig(cull_far_pairs=True, **kw), rs, ms)
            off = tvcbf.SafetyFilter(tvcbf.SafetyFilterConfig(cull_far_pairs=False, **kw), rs, ms)
            a, b = on.step(robot, obs, u_ref), off.step(robot, obs, u_ref)
            what = (seed, far, bounded, kw["danger"], kw["class_k"], kw["rotation"], kw["relaxation"])
            assert a.status == b.status, what
            np.testing.assert_allclose(a.u, b.u, atol=1e-8, err_msg=str(what))
            assert a.max_slack == pytest.approx(b.max_slack, rel=1e-7, abs=1e-8), what


def expso3(w):
    th = np.linalg.norm(w)
    if th < 1e-15:
        return np.eye(3)
    k = w / th
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(th) * K + (1 - math.cos(th)) * K @ K


@pytest.mark.parametrize("danger", ["paper", "pose", "pose_exact"])
def test_pose_danger_analytic_dhdt_matches_finite_difference(danger):
    """psi_D with a fixed offset turns at Exp(dtheta_D) w: analytic = finite difference."""
    R0 = expso3(np.array([0.3, -0.2, 0.5]))
    po, v, w = np.array([3.0, 1.0, 0.2]), np.array([-0.3, 0.1, 0]), np.array([0.2, -0.4, 1.5])
    dt = 1e-6
    nxt = tvcbf.Pose(po + dt * v, expso3(dt * w) @ R0)
    os_ = tvcbf.ObstacleState(pose=tvcbf.Pose(po, R0), velocity=v, angular_velocity=w,
                              position_covariance=0.05 ** 2 * np.eye(3),
                              orientation_covariance=np.diag([0.2, 0.3, 0.4]) ** 2, pose_next=nxt, fd_dt=dt)
    rs = tvcbf.PrimitiveState(pose=tvcbf.Pose([0, 0, 0]))
    res = {}
    for dh in ["analytic", "finite_difference"]:
        pb = tvcbf.evaluate_pair(tvcbf.Shape.capsule(0.2, 0.8), rs, tvcbf.Shape.box([2.0, 0.3, 0.5]), os_,
                                 tvcbf.PairOptions(params=tvcbf.BarrierParams(k=2), danger=danger, dhdt=dh))
        res[dh] = pb.dhdt
        if danger != "paper":
            assert np.linalg.norm(pb.dtheta_D) > 0.05  # a real rotation offset
    assert res["analytic"] == pytest.approx(res["finite_difference"], rel=1e-4, abs=1e-6)


def test_indefinite_covariance_offset_stays_within_the_culling_bound():
    """A covariance with a -1e-12-relative pivot (accepted as PSD) must not move psi_D
    further than k sqrt(lambda_max bound) of its position block."""
    s, eps, k = 1e-8, 0.9e-12, 1.0
    ratio = math.sqrt(eps / s * (1 + 1e-8))
    po = np.array([ratio, 1.0, 0]) / math.hypot(ratio, 1.0) * 10.0
    os_ = tvcbf.ObstacleState(pose=tvcbf.Pose(po), position_covariance=np.diag([s, -eps, 0.0]),
                              orientation_covariance=np.eye(3))
    rs = tvcbf.PrimitiveState(pose=tvcbf.Pose([0, 0, 0]))
    for danger in ["pose", "pose_exact"]:
        pb = tvcbf.evaluate_pair(tvcbf.Shape.sphere(0.5), rs, tvcbf.Shape.sphere(0.5), os_,
                                 tvcbf.PairOptions(params=tvcbf.BarrierParams(k=k), danger=danger))
        assert pb.status == "ok"
        assert np.linalg.norm(np.array(pb.p_D) - po) <= k * math.sqrt(s) * (1 + 1e-9), danger
