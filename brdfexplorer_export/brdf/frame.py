"""BRDF Explorer's frame: the shading normal N = +z, tangent X = +x, bitangent Y = +y,
and directions by their angles, theta from N and phi from X (as its widgets set L)."""
from __future__ import annotations

import numpy as np

N = np.array([0.0, 0.0, 1.0])
X = np.array([1.0, 0.0, 0.0])
Y = np.array([0.0, 1.0, 0.0])


def direction(theta, phi):
    """Unit vectors (sin t cos p, sin t sin p, cos t) for angles in radians (broadcast)."""
    theta, phi = np.broadcast_arrays(np.asarray(theta, dtype=np.float64),
                                     np.asarray(phi, dtype=np.float64))
    s = np.sin(theta)
    return np.stack([s * np.cos(phi), s * np.sin(phi), np.cos(theta)], axis=-1)


def incident_direction(theta_deg: float = 45.0, phi_deg: float = 45.0) -> np.ndarray:
    """L from the incident-direction sliders (degrees; BRDF Explorer's default 45, 45)."""
    return direction(np.radians(theta_deg), np.radians(phi_deg))


def mirror_direction(L) -> np.ndarray:
    """reflect(-L, N) for N = (0, 0, 1)."""
    return np.asarray(L, dtype=np.float64) * np.array([-1.0, -1.0, 1.0])
