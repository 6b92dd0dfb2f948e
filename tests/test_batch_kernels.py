"""The numpy batch kernels equal the scalar ones, row by row."""
import numpy as np
import pytest

from gantrytau.machine import default_kernels as kernels

# kernel -> sizes of its arguments
KERNELS = {
    "w_poly_coefficients": (7,),
    "arm3_coefficients": (7,),
    "arm3_equations": (12, 2),
    "actuators": (9, 2, 1),
    "jacobians": (9, 5),
    "constraints": (9, 5),
    "constraints_dq": (9, 5),
    "link_velocities": (9, 5, 5),
}


def _arguments(rng, sizes, rows):
    pose = np.column_stack([rng.uniform(0.3, 1.9, rows), rng.uniform(0.6, 1.0, rows), rng.uniform(0.6, 1.2, rows)])
    angles = rng.uniform(-0.4, 0.4, (rows, 3))
    trig = np.column_stack([pose, np.cos(angles[:, 0]), np.sin(angles[:, 0]), np.cos(angles[:, 1]),
                            np.sin(angles[:, 1]), np.cos(angles[:, 2]), np.sin(angles[:, 2])])
    # the pose's trig, or (arm3_equations) the arm-3 coefficients
    out = [trig[:, :sizes[0]] if sizes[0] <= trig.shape[1] else rng.uniform(-0.3, 1.5, (rows, sizes[0]))]
    for size in sizes[1:]:
        if size == 2:
            out.append(rng.choice([-1.0, 1.0], (rows, 2)))
        else:
            out.append(rng.uniform(-0.3, 1.5, (rows, size)))
    return out


@pytest.mark.parametrize("name", sorted(KERNELS))
def test_batch_equals_scalar(name):
    rng = np.random.default_rng(5)
    args = _arguments(rng, KERNELS[name], 200)
    batch = getattr(kernels, f"{name}_batch")(*args)
    scalar = getattr(kernels, name)
    for row in range(200):
        values = scalar(*[list(a[row]) for a in args])
        assert len(values) == len(batch)
        for expected, got in zip(values, batch):
            np.testing.assert_allclose(got[row], expected, rtol=1e-14, atol=1e-14)
