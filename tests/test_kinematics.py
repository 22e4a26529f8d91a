"""Symbolic kinematics against Pinocchio's numeric algorithms and finite differences,
for every registered backend that imports here, on COMAN and on Pinocchio's sample humanoid."""
from __future__ import annotations

import numpy as np
import pytest

from toolbox.errors import BackendNotFoundError, FrameNotFoundError
from toolbox.kinematics import available_backends, get_backend
from toolbox.model.robot import random_configuration

BACKENDS = ["transcribed", "pinocchio-casadi"]
N_CONFIGS = 100
TOL = 1e-9


def _model(which, robot):
    import pinocchio as pin

    if which == "coman":
        return robot.model
    return pin.buildSampleModelHumanoid(True)


@pytest.fixture(params=BACKENDS)
def backend(request):
    if request.param not in available_backends():
        pytest.skip(f"kinematics backend '{request.param}' is not importable here "
                    "(pinocchio.casadi exists only in conda/source builds, Pinocchio issue #2759)")
    return request.param


@pytest.fixture(params=["coman", "sample_humanoid"])
def setup(request, robot, backend):
    from toolbox.kinematics import SymbolicKinematics

    model = _model(request.param, robot)
    return model, SymbolicKinematics(model, backend)


def _frames(model):
    return [f.name for f in model.frames][1:]


def test_frames_com_gravity_match_pinocchio(setup, rng):
    import pinocchio as pin

    model, kin = setup
    data = model.createData()
    names = _frames(model)
    fk = kin.frames_function(names, jacobians=True)
    rot = [kin.frame_placement_function(n) for n in names]
    com, grav = kin.com_function(), kin.gravity_function()
    for _ in range(N_CONFIGS):
        q = random_configuration(model, rng)
        pin.framesForwardKinematics(model, data, q)
        pin.computeJointJacobians(model, data, q)
        p, J = (np.array(x) for x in fk(q))
        for k, name in enumerate(names):
            fid = model.getFrameId(name)
            assert np.abs(p[3 * k:3 * k + 3].ravel() - data.oMf[fid].translation).max() < TOL, name
            assert np.abs(np.array(rot[k](q)[1]) - data.oMf[fid].rotation).max() < TOL, name
            J_ref = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
            assert np.abs(J[6 * k:6 * k + 6] - J_ref).max() < TOL, name
        assert np.abs(np.array(com(q)).ravel() - pin.centerOfMass(model, data, q)).max() < TOL
        assert np.abs(np.array(grav(q)).ravel() - pin.computeGeneralizedGravity(model, data, q)).max() < 1e-8


def test_subtree_com_matches_pinocchio_numerics(setup, rng):
    import pinocchio as pin

    model, kin = setup
    data = model.createData()
    joints = [model.names[j] for j in range(2, model.njoints, 3)]
    funcs = {n: kin.subtree_com_function(n) for n in joints}
    for _ in range(N_CONFIGS):
        q = random_configuration(model, rng)
        pin.forwardKinematics(model, data, q)
        for name, fn in funcs.items():
            jid = model.getJointId(name)
            members = model.subtrees[jid]
            masses = np.array([model.inertias[j].mass for j in members])
            points = np.array([data.oMi[j].act(model.inertias[j].lever) for j in members])
            ref = masses @ points / masses.sum()
            assert np.abs(np.array(fn(q)).ravel() - ref).max() < TOL, name


def test_jacobians_against_finite_differences(setup, rng):
    import pinocchio as pin

    model, kin = setup
    names = _frames(model)[::5]
    fk = kin.frames_function(names, jacobians=True)
    h = 1e-6
    for _ in range(10):
        q = random_configuration(model, rng)
        p0, J = (np.array(x) for x in fk(q))
        for i in range(model.nv):
            dv = np.zeros(model.nv)
            dv[i] = h
            p_plus = np.array(fk(pin.integrate(model, q, dv))[0])
            p_minus = np.array(fk(pin.integrate(model, q, -dv))[0])
            fd = ((p_plus - p_minus) / (2 * h)).ravel()
            lin = np.concatenate([J[6 * k:6 * k + 3, i] for k in range(len(names))])
            assert np.abs(fd - lin).max() < 1e-6


def test_gravity_against_finite_differences_of_potential(setup, rng):
    import pinocchio as pin

    model, kin = setup
    com, grav = kin.com_function(), kin.gravity_function()
    m, g = kin.total_mass, kin.gravity_vector
    q = random_configuration(model, rng)
    h = 1e-6
    U = lambda qq: -m * g @ np.array(com(qq)).ravel()  # noqa: E731
    fd = [(U(pin.integrate(model, q, h * e)) - U(pin.integrate(model, q, -h * e))) / (2 * h) for e in np.eye(model.nv)]
    assert np.abs(np.array(fd) - np.array(grav(q)).ravel()).max() < 1e-5


def test_unknown_frame_and_backend(robot):
    from toolbox.kinematics import SymbolicKinematics

    kin = SymbolicKinematics(robot.model)
    with pytest.raises(FrameNotFoundError, match="unknown frame 'l_hnd'.*valid frames"):
        kin.frame_position_function("l_hnd")
    with pytest.raises(BackendNotFoundError, match="unknown backend 'pinocchio_casady'.*pinocchio-casadi"):
        get_backend("pinocchio_casady")


def test_functions_embed_in_larger_graphs(robot):
    import casadi as ca

    from toolbox.kinematics import SymbolicKinematics

    kin = SymbolicKinematics(robot.model)
    x = ca.MX.sym("x", robot.model.nq)
    f = ca.Function("h", [x], [kin.frame_position_function("l_sole")(x)[2]])
    assert abs(float(f(robot.q_home))) < 1e-6
