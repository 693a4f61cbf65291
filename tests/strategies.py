"""Hypothesis strategies for rotations and points."""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

from service.core.euler import SEQUENCES

finite = st.floats(min_value=-1.0, max_value=1.0, allow_nan=False, allow_infinity=False)
angles = st.one_of(
    st.floats(min_value=-np.pi, max_value=np.pi, allow_nan=False),
    st.sampled_from([0.0, np.pi / 2, -np.pi / 2, np.pi, -np.pi, 1e-9, np.pi - 1e-9]),
)
sequences = st.sampled_from(SEQUENCES)
frames = st.sampled_from(["extrinsic", "intrinsic"])
vectors_conventions = st.sampled_from(["row", "column"])


@st.composite
def quaternions(draw: st.DrawFn) -> np.ndarray:
    """Unit quaternions (w, x, y, z), including axis-aligned and half-turn ones."""
    q = np.array(draw(st.lists(finite, min_size=4, max_size=4)))
    if np.linalg.norm(q) < 1e-3:
        q = np.array(
            draw(st.sampled_from([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]))
        )
    unit: np.ndarray = q / np.linalg.norm(q)
    return unit


@st.composite
def points(draw: st.DrawFn) -> np.ndarray:
    coords = st.floats(min_value=-1e3, max_value=1e3, allow_nan=False)
    return np.array(
        draw(st.lists(st.lists(coords, min_size=3, max_size=3), min_size=1, max_size=8))
    )


@st.composite
def euler_angles(draw: st.DrawFn) -> np.ndarray:
    return np.array(draw(st.lists(angles, min_size=3, max_size=3)))
