"""Arrays a call cannot read as real numbers are refused, naming the
argument and the dtype, rather than converted silently: a complex array
would lose its imaginary part, a bool array would be read as 0 and 1. An
``out=`` array that cannot be written is refused saying so."""

import numpy as np
import pytest

import stewart

POSE = [0.0, 0.0, 70.0, 0.0, 0.0, 0.0]


@pytest.mark.parametrize(
    "call,what",
    [
        (lambda d, a: stewart.lengths(d, a), "poses"),
        (lambda d, a: stewart.ik(d, a), "poses"),
        (lambda d, a: stewart.fk(d, a), "lengths"),
        (lambda d, a: stewart.fk_all(d, a), "lengths"),
    ],
)
def test_complex_and_bool_arrays_are_refused(table1, call, what):
    z = np.array([POSE], dtype=np.complex128) + 1j
    with pytest.raises(TypeError, match=rf"^{what}: an array of dtype complex128 \(allowed: real numbers"):
        call(table1, z[0] if what == "lengths" else z)
    b = np.ones((1, 6), dtype=bool)
    with pytest.raises(TypeError, match=rf"^{what}: an array of dtype bool \(allowed: numbers"):
        call(table1, b[0] if what == "lengths" else b)


def test_complex_reference_is_refused(table1):
    lengths = stewart.lengths(table1, POSE)
    with pytest.raises(TypeError, match=r"^reference: an array of dtype complex128"):
        stewart.fk_all(table1, lengths, reference=np.array(POSE, dtype=complex))


def test_a_read_only_out_array_is_refused_as_such(table1):
    poses = np.array([POSE, POSE])
    out = np.zeros((2, 6))
    out.flags.writeable = False
    with pytest.raises(ValueError, match=r"^out: a read-only array \(allowed: a writeable"):
        stewart.lengths(table1, poses, out=out)
    # Writeable, it is filled and returned.
    out = np.zeros((2, 6))
    assert stewart.lengths(table1, poses, out=out) is out
    assert np.allclose(out, stewart.lengths(table1, poses))
