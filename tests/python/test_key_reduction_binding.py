"""_a2b.reduce_keys: the core's key reduction (tests/native/test_key_reduction.cpp)
as the add-on calls it: shapes, the kinds, and bad input refused in one
sentence as InvalidInput."""
import numpy as np
import pytest


def turning(frames):
    angle = 0.8 * np.sin(np.linspace(0.0, 6.0, frames))
    return np.stack([np.cos(angle / 2), np.sin(angle / 2), np.zeros(frames), np.zeros(frames)], axis=1)


def test_rotation_keys_within_tolerance(a2b_module):
    q = turning(480)
    r = a2b_module.reduce_keys(q, "rotation", tolerance_degrees=0.5)
    assert r["keys"][0] == 0 and r["keys"][-1] == 479 and len(r["keys"]) < 480 / 4
    assert r["slopes"].shape == (len(r["keys"]), 4)
    assert r["constant"] == [False, False, True, True]
    assert 0.0 < r["max_deviation"] <= 0.5


def test_location_keys(a2b_module):
    v = np.tile([0.0, 0.5, 1.0], (100, 1))
    r = a2b_module.reduce_keys(v, "location")
    assert list(r["keys"]) == [0, 99] and r["constant"] == [True, True, True] and r["max_deviation"] == 0.0


@pytest.mark.parametrize("kwargs, message", [
    ({"values": np.zeros((10, 3)), "kind": "rotation"}, "a rotation has 4 components"),
    ({"values": np.zeros(10), "kind": "location"}, "must be a [frames, components] array"),
    ({"values": np.zeros((10, 4)), "kind": "scale"}, "kind must be 'rotation' or 'location'"),
    ({"values": np.zeros((10, 4)), "step": 9}, "expected 1 (ones)"),
    ({"values": np.full((10, 4), np.nan)}, "non-finite"),
])
def test_bad_input_is_one_sentence(a2b_module, kwargs, message):
    with pytest.raises(a2b_module.InvalidInput) as error:
        a2b_module.reduce_keys(**kwargs)
    assert message in str(error.value)
