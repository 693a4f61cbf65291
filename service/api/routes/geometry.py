"""Rotations fitted to data: aligning vector pairs, the mean of rotations, random rotations."""

from __future__ import annotations

import secrets
from typing import Annotated

import numpy as np
from fastapi import APIRouter, Body

from ...core import geometry
from ..conventions import CONVENTIONS_DOC, resolve
from ..errors import INDEX, check_count, sources
from ..openapi import PROBLEMS
from ..routing import AppSettings, OperationRoute, serving
from ..schemas.geometry import (
    MAX_SEED,
    AlignRequest,
    AlignResponse,
    MeanRequest,
    MeanResponse,
    RandomRequest,
    RandomResponse,
)

router = APIRouter(prefix="/v1", tags=["geometry"], route_class=OperationRoute)

ALIGN_EXAMPLES = {
    "two-pairs": {
        "summary": "x onto y and y onto −x: 90° about Z",
        "value": {
            "unit": "deg",
            "source": [[1, 0, 0], [0, 1, 0]],
            "target": [[0, 1, 0], [-1, 0, 0]],
            "to": ["axis_angle"],
        },
    },
    "weighted-noisy": {
        "summary": "Three noisy pairs, the first trusted most",
        "value": {
            "source": [[1, 0, 0], [0, 1, 0], [0, 0, 1]],
            "target": [[0, 1, 0], [-1, 0.02, 0], [0, 0.01, 1]],
            "weights": [10, 1, 1],
            "to": ["quaternion"],
        },
    },
    "one-pair": {
        "summary": "One pair: the shortest turn from one direction to the other",
        "value": {"source": [[1, 0, 0]], "target": [[0, 0, 2]], "to": ["rotation_vector"]},
    },
}


@router.post(
    "/align",
    summary="The rotation that best turns vectors onto others",
    description="The rotation R minimising Σ wᵢ |targetᵢ − R sourceᵢ|² (Wahba's problem), by "
    "the SVD of Σ wᵢ targetᵢ sourceᵢᵀ (Kabsch, with the nearest proper rotation): scipy's "
    "`Rotation.align_vectors(target, source, weights, return_sensitivity=True)`. R turns "
    "source onto target: target ≈ source R in row convention, R source in column convention. "
    "The vectors' lengths weigh them too, as in scipy. `rssd` is the root of the weighted sum "
    "of squared distances left (computed from the residuals, which keeps digits that scipy's "
    "Σ w(|t|² + |s|²) − 2 Σ σ cancels). `sensitivity` (with two or more pairs) is scipy's "
    "sensitivity matrix in the output coordinates and the angle unit squared. One pair gives "
    "the shortest turn (for opposite vectors a half turn about the axis scipy picks) and no "
    "sensitivity. Pairs that are all parallel (or antiparallel), whatever their number, leave "
    "the turn about their direction open: a 422 `not-unique` (scipy warns and returns one of "
    "them). Zero vectors, unequal lengths, negative or all-zero weights are 422s. Vectors are "
    "read in the input coordinates; everything is answered in the output ones.\n" + CONVENTIONS_DOC,
    responses=PROBLEMS,
)
@serving(offload=lambda b: len(b.source) > 10_000)
def align(
    body: Annotated[AlignRequest, Body(openapi_examples=ALIGN_EXAMPLES)], settings: AppSettings
) -> AlignResponse:
    check_count(len(body.source), settings.max_points, ("body", "source"), "vectors")
    check_count(len(body.target), settings.max_points, ("body", "target"), "vectors")
    conv = resolve(body)
    weights = body.weights if "weights" in body.model_fields_set else None
    with sources(source=("body", "source", INDEX), target=("body", "target", INDEX),
                 weights=("body", "weights", INDEX)):  # fmt: skip
        q, rssd, sensitivity = geometry.align(
            conv.points(body.source), conv.points(body.target), weights
        )
    out: AlignResponse = {  # type: ignore[typeddict-item]  # conventions follow
        "rotation": conv.render_one(q, body.to),
        "rssd": float(conv.points_out(np.array(rssd))),
    }
    if sensitivity is not None:
        out["sensitivity"] = conv.squared_angles_out(sensitivity).tolist()
    out["conventions"] = conv.echo()
    return out


MEAN_EXAMPLES = {
    "yaws": {
        "summary": "The mean of yaw 10°, 20° and 60° (about 30°)",
        "value": {
            "unit": "deg",
            "rotations": [
                {"type": "cardan", "angles": [0, 0, 10]},
                {"type": "cardan", "angles": [0, 0, 20]},
                {"type": "cardan", "angles": [0, 0, 60]},
            ],
            "to": ["cardan"],
        },
    },
    "weighted": {
        "summary": "Weighted: three times as much of the second",
        "value": {
            "unit": "deg",
            "rotations": [
                {"type": "axis_angle", "axis": [1, 0, 0], "angle": 0},
                {"type": "axis_angle", "axis": [1, 0, 0], "angle": 40},
            ],
            "weights": [1, 3],
            "to": ["axis_angle"],
        },
    },
}


@router.post(
    "/mean",
    summary="The mean of rotations",
    description="The weighted chordal L2 mean: the rotation R minimising Σ wᵢ ‖R − Rᵢ‖²_F, "
    "the eigenvector of Σ wᵢ qᵢ qᵢᵀ with the largest eigenvalue (q and −q count as the same "
    "rotation), as scipy's `Rotation.mean`. Weights are non-negative and not all zero "
    "(default all 1). Rotations balanced between two or more equally good means (e.g. the "
    "identity and a half turn, equally weighted) have no single one: a 422 `not-unique`.\n"
    + CONVENTIONS_DOC,
    responses=PROBLEMS,
)
@serving(inline_max_bytes=16 * 1024)  # as convert
def mean(
    body: Annotated[MeanRequest, Body(openapi_examples=MEAN_EXAMPLES)], settings: AppSettings
) -> MeanResponse:
    check_count(len(body.rotations), settings.max_rotations, ("body", "rotations"), "rotations")
    conv = resolve(body)
    locs = [("body", "rotations", i) for i in range(len(body.rotations))]
    q = conv.rotations(body.rotations, locs, settings)
    weights = body.weights if "weights" in body.model_fields_set else None
    with sources(weights=("body", "weights", INDEX), rotations=("body", "rotations")):
        m = geometry.mean(q, weights)
    return {"rotation": conv.render_one(m, body.to), "conventions": conv.echo()}


RANDOM_EXAMPLES = {
    "seeded": {
        "summary": "Three rotations, reproducible with a seed",
        "value": {"count": 3, "seed": 42, "to": ["quaternion"]},
    },
    "fresh": {
        "summary": "Fresh rotations as rotation vectors (the seed used comes back)",
        "value": {"count": 2, "to": ["rotation_vector"]},
    },
}


@router.post(
    "/random",
    summary="Uniformly random rotations",
    description="`count` rotations drawn uniformly from SO(3) (the Haar measure): four "
    "Gaussian numbers per rotation, normalised. With a `seed`, the rows of "
    "`numpy.random.default_rng(seed).normal(size=(count, 4))` read as (x, y, z, w): exactly "
    "scipy's `Rotation.random(count, rng=numpy.random.default_rng(seed))`, up to the "
    "quaternion's sign (outputs have w >= 0). Without one, the service draws a seed from the "
    "operating system's entropy and answers it in `seed`, so any answer can be repeated. The "
    "rotations are drawn in the input coordinates (`handedness`) and answered in the output "
    "ones, like any rotation of the request.\n" + CONVENTIONS_DOC,
    responses=PROBLEMS,
)
@serving(offload=lambda b: b.count > 500)
def random(
    body: Annotated[RandomRequest, Body(openapi_examples=RANDOM_EXAMPLES)], settings: AppSettings
) -> RandomResponse:
    check_count(body.count, settings.max_rotations, ("body", "count"), "rotations")
    conv = resolve(body)
    seed = body.seed if "seed" in body.model_fields_set else secrets.randbelow(MAX_SEED + 1)
    q = conv.quaternions(geometry.random(body.count, seed))
    return {"rotations": conv.render(q, body.to), "seed": seed, "conventions": conv.echo()}
