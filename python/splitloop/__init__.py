"""splitloop from Python: robot dynamics and time-optimal motion, numpy in and out.

    import numpy as np, splitloop
    m = splitloop.load_urdf("config/robots/smart3s2_planar.urdf")
    d = splitloop.Data(m)
    tau = splitloop.rnea(m, d, np.zeros(3), np.zeros(3), np.ones(3))

Arrays are float64 of the model's joint count (anything else: ValueError);
the C++ library's errors are RuntimeError with its message. docs/python.md.
"""
from ._splitloop import (  # noqa: F401
    Data,
    Model,
    Trajectory,
    bias,
    crba,
    forward_dynamics,
    friction,
    gravity,
    load_urdf,
    plan,
    rnea,
)

__all__ = ["Data", "Model", "Trajectory", "bias", "crba", "forward_dynamics", "friction",
           "gravity", "load_urdf", "plan", "rnea"]
