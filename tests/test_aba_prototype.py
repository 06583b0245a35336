"""The Numba ABA prototype (benchmarks/bench_aba.py) against Pinocchio's own pin.aba."""
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from roadlib.truck import TruckParameters
from roadlib.truck.kinematics import Tree
from roadlib.truck.simulate import _get_model, _linearised

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
from bench_aba import aba, spatial_inertias  # noqa: E402


@pytest.mark.parametrize("tyre", ["ring", "point"])
@pytest.mark.parametrize("spread", [0.02, 0.5])
def test_prototype_aba_matches_pinocchio(tyre, spread):
    tm = _get_model(TruckParameters(), tyre)
    ss, _ = _linearised(tm, 100.0)
    model, data = tm.model, tm.model.createData()
    tree = Tree(model)
    inertias = spatial_inertias(tree)
    rng = np.random.default_rng(11)
    for _ in range(10):
        q = ss["q"] + spread * rng.standard_normal(tm.nv)
        v = ss["v"] + 5 * spread * rng.standard_normal(tm.nv)
        tau = 1000.0 * rng.standard_normal(tm.nv)
        ref = pin.aba(model, data, q, v, tau).copy()
        got = aba(tree, inertias, q, v, tau, model.gravity.linear[2])
        assert np.abs(got - ref).max() <= 1e-12 * np.abs(ref).max()


def test_prototype_aba_at_rest_is_gravity_on_the_tree():
    """No velocity and no joint force: Pinocchio's and the prototype's free fall agree, and are not zero."""
    tm = _get_model(TruckParameters(), "point")
    model, data = tm.model, tm.model.createData()
    tree = Tree(model)
    q, v, tau = tm.q_design.copy(), np.zeros(tm.nv), np.zeros(tm.nv)
    got = aba(tree, spatial_inertias(tree), q, v, tau, model.gravity.linear[2])
    ref = pin.aba(model, data, q, v, tau)
    assert np.abs(ref).max() > 1.0
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-12 * np.abs(ref).max())
