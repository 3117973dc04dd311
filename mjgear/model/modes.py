"""Natural frequencies of generated models (the step and damping rules use them)."""

from __future__ import annotations

import mujoco
import numpy as np
import numpy.typing as npt

from mjgear.model.mjcf import GeneratedModel

FloatArray = npt.NDArray[np.float64]


def hinge_frequencies(generated: GeneratedModel, count: int = 1) -> FloatArray:
    """Lowest natural frequencies of the hinge degrees of freedom [rad/s].

    K φ = ω² M φ with K the joints' elastic stiffness and M MuJoCo's own mass matrix
    (segment masses, inertias and armature) at the reference configuration, all other
    degrees of freedom held.
    """
    from scipy.linalg import eigh

    model = generated.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    full = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, full)
    joints = [model.joint(name) for triple in generated.hinges.joint_names for name in triple]
    dofs = [int(j.dofadr[0]) for j in joints]
    stiffness = np.diag([float(model.jnt_stiffness[j.id]) for j in joints])
    eigenvalues = eigh(stiffness, full[np.ix_(dofs, dofs)], eigvals_only=True, subset_by_index=[0, count - 1])
    return np.sqrt(eigenvalues)
