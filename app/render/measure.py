"""What a participant sees of a laugh, measured: face landmarks of each posed frame projected
into the picture.

The landmarks are vertices of the agent's own mesh — the two mouth corners, the middle of each
lip's edge, the middle of each eyelid's margin, the eye centres, the shoulder tips and the base
of the neck — posed by the same arithmetic as the vertex shader (FAP displacement, then
skinning) and projected by the camera that renders the frame, so every figure is where the
pixels are. :func:`measure_track` reports per frame, in :class:`FaceMeasures`:

- mouth opening: the gap between the lips' edges at the midline;
- corner height: the mouth corners' height above the mouth centre (the midpoint of the two
  lips' edges) — positive when the corners are pulled up, negative in a dropped, boxy mouth;
- corner rise: the corners' height above their own neutral place in the head (so a call's
  jaw drop cannot hide a drooping corner);
- eye aperture: the upper to lower lid distance at the eye's middle, relative to neutral;
- head pitch (rad, positive = nod down, as the channel ``head_pitch``);
- shoulder rise and torso lean: the shoulder tips' height and the neck base's forward shift
  relative to neutral, in pixels.

Lengths on the face are in inter-ocular distances (the distance between the eye centres in
the same picture), so figures compare across framings; body figures are in pixels of the
picture, what a participant at the screen sees move.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Final

import numpy as np

from app.agent import landmarks
from app.agent.model import AgentModel
from app.agent.pose import Pose, PoseTrack, neutral_pose
from app.agent.skeleton import EYE_RADIUS, JOINT_INDEX, REST_POSITIONS
from app.render.camera import Camera

LANDMARKS: Final[tuple[str, ...]] = (
    "l_corner",
    "r_corner",
    "upper_lip",
    "lower_lip",
    "l_upper_lid",
    "l_lower_lid",
    "r_upper_lid",
    "r_lower_lid",
    "l_eye",
    "r_eye",
    "l_shoulder",
    "r_shoulder",
    "neck_base",
)
"""Landmark names, in the order of :attr:`FaceLandmarks.vertices`."""

_JOINT_LANDMARKS: Final[dict[str, str]] = {
    "l_eye": "l_eye",
    "r_eye": "r_eye",
    "l_shoulder": "l_acromioclavicular",
    "r_shoulder": "r_acromioclavicular",
    "neck_base": "vc4",
}
"""Landmarks that are joint centres rather than skin vertices."""


@dataclass(frozen=True, slots=True)
class FaceLandmarks:
    """Vertex indices of the skin landmarks of one agent model (:func:`face_landmarks`)."""

    vertices: dict[str, int]
    """Landmark name → vertex index into the model's mesh (corners and eyelids)."""
    lip_columns: dict[str, np.ndarray]
    """``upper_lip``/``lower_lip`` → the vertices of that lip on the face's midline (its edge,
    the inner lip curling into the mouth, the red beyond). The lip's visible edge is whichever
    of them comes closest to the other lip in a pose: a lip that rolls in shows its inner
    surface as its edge."""


@dataclass(frozen=True, slots=True)
class FaceMeasures:
    """Per-frame measures of a posed track [each shape=(T,)] (see the module notes)."""

    fps: float
    mouth_opening: np.ndarray
    """Lip gap at the midline (inter-ocular distances)."""
    corner_height: np.ndarray
    """Mean corner height above the mouth centre (inter-ocular distances)."""
    corner_rise: np.ndarray
    """Mean corner height above the neutral corners, in the head's frame (inter-ocular)."""
    eye_aperture: np.ndarray
    """Mean lid opening of both eyes relative to the neutral pose's."""
    head_pitch: np.ndarray
    """Head pitch in the room (rad, positive = nod down)."""
    shoulder_rise: np.ndarray
    """Mean shoulder-tip height above neutral (pixels)."""
    torso_lean: np.ndarray
    """Neck base's shift towards the camera relative to neutral (pixels of apparent size:
    its forward motion in metres times the picture's pixels per metre at the face)."""

    @property
    def n_frames(self) -> int:
        return len(self.mouth_opening)

    @property
    def times(self) -> np.ndarray:
        return np.arange(self.n_frames) / self.fps


def face_landmarks(model: AgentModel) -> FaceLandmarks:
    """Find the landmark vertices of ``model``'s skin and eyelids (once per model)."""
    mesh = model.mesh
    head = mesh.part("head")
    positions = mesh.positions[head]
    x, y, z = positions.T
    on_line = np.isclose(y, landmarks.MOUTH_Y, atol=1e-7) & (z > 0.03)
    jaw = np.where(mesh.joints[head, 1] == JOINT_INDEX["jaw"], mesh.weights[head, 1], 0.0)
    vertices: dict[str, int] = {}
    for name, sign in (("l_corner", 1.0), ("r_corner", -1.0)):
        beside = on_line & (sign * x >= landmarks.MOUTH_HALF_WIDTH - 0.0004)
        candidates = np.flatnonzero(beside)
        vertices[name] = head.start + int(candidates[np.argmin(sign * x[candidates])])
    near = (np.abs(x) < 1e-6) & (np.abs(y - landmarks.MOUTH_Y) < LIP_REACH) & (z > 0.03)
    # the lower lip follows the jaw, the upper lip stays with the skull
    columns = {
        "upper_lip": head.start
        + np.flatnonzero(near & (jaw < 0.5) & (y >= landmarks.MOUTH_Y - 1e-7)),
        "lower_lip": head.start
        + np.flatnonzero(near & (jaw >= 0.5) & (y <= landmarks.MOUTH_Y + 1e-7)),
    }
    for side in "lr":
        centre = model.mesh.positions[mesh.part(f"{side}_eye")].mean(axis=0)
        for lid in ("upper", "lower"):
            part = mesh.part(f"{side}_{lid}_lid")
            lid_positions = mesh.positions[part]
            # the margin is the lid's row that lies on the eyeball; its front-most vertex is
            # the middle of the lid's edge
            on_eyeball = np.linalg.norm(lid_positions - centre, axis=1) < EYE_RADIUS * 1.03
            margin = np.flatnonzero(on_eyeball)
            vertices[f"{side}_{lid}_lid"] = part.start + int(
                margin[np.argmax(lid_positions[margin, 2])]
            )
    return FaceLandmarks(vertices, columns)


def _posed_vertices(model: AgentModel, pose: Pose, index: np.ndarray) -> np.ndarray:
    """World positions [shape=(len(index), 3)] of mesh vertices ``index`` in ``pose``."""
    mesh = model.mesh
    rest = mesh.positions[index].astype(float)
    deformable = np.searchsorted(model.face_vertices, index)
    clipped = np.minimum(deformable, len(model.face_vertices) - 1)
    moves = model.face_vertices[clipped] == index
    if moves.any():
        basis = model.basis[:, deformable[moves]]
        rest[moves] += np.tensordot(pose.fap_values.astype(float), basis, axes=1)
    matrices = pose.matrices.astype(float)
    blended = np.einsum("nk,nkab->nab", mesh.weights[index], matrices[mesh.joints[index]])
    return np.einsum("nab,nb->na", blended, np.hstack([rest, np.ones((len(rest), 1))]))[:, :3]


def posed_landmarks(model: AgentModel, found: FaceLandmarks, pose: Pose) -> np.ndarray:
    """World positions [shape=(len(LANDMARKS), 3)] of the landmarks in ``pose``."""
    matrices = pose.matrices.astype(float)
    names = list(found.vertices)
    posed = dict(
        zip(
            names,
            _posed_vertices(model, pose, np.array([found.vertices[n] for n in names])),
            strict=True,
        )
    )
    for name, column in found.lip_columns.items():
        points = _posed_vertices(model, pose, column)
        heights = _head_frame(pose, points)[:, 1]
        # the upper lip's lowest point and the lower lip's highest face each other
        posed[name] = points[np.argmin(heights) if name == "upper_lip" else np.argmax(heights)]
    for name, joint_name in _JOINT_LANDMARKS.items():
        joint = JOINT_INDEX[joint_name]
        posed[name] = _joint_position(matrices[joint], joint)
    return np.array([posed[name] for name in LANDMARKS])


def _joint_position(matrix: np.ndarray, joint: int) -> np.ndarray:
    return matrix[:3, :3] @ REST_POSITIONS[joint] + matrix[:3, 3]


def project(points: np.ndarray, camera: Camera, size: tuple[int, int]) -> np.ndarray:
    """Pixel coordinates [shape=(N, 2)] (x right, y down, top-left origin) of world ``points``."""
    width, height = size
    clip = camera.view_projection(width / height) @ np.hstack([points, np.ones((len(points), 1))]).T
    ndc = clip[:2] / clip[3]
    return np.stack([(ndc[0] + 1.0) * 0.5 * width, (1.0 - ndc[1]) * 0.5 * height], axis=-1)


def _head_pitch(pose: Pose) -> float:
    rotation = pose.matrices[JOINT_INDEX["skullbase"], :3, :3].astype(float)
    forward = rotation @ np.array([0.0, 0.0, 1.0])
    return float(np.arctan2(-forward[1], forward[2]))


def _head_frame(pose: Pose, points: np.ndarray) -> np.ndarray:
    """``points`` [shape=(N, 3)] expressed in the head's rest frame (undoing skull motion)."""
    matrix = pose.matrices[JOINT_INDEX["skullbase"]].astype(float)
    return (points - matrix[:3, 3]) @ matrix[:3, :3]


def measure_poses(
    model: AgentModel,
    poses: list[Pose],
    camera: Camera,
    *,
    size: tuple[int, int] = (1280, 720),
    fps: float = 25.0,
) -> FaceMeasures:
    """Measures of each of ``poses`` seen through ``camera`` in a picture of ``size``."""
    found = face_landmarks(model)
    at = {name: i for i, name in enumerate(LANDMARKS)}
    neutral = posed_landmarks(model, found, neutral_pose(model))
    neutral_px = project(neutral, camera, size)
    neutral_eyes = _lid_gaps(neutral_px, at)
    neutral_corners = _head_frame(neutral_pose(model), neutral[[at["l_corner"], at["r_corner"]]])
    metres = float(np.linalg.norm(neutral[at["l_eye"]] - neutral[at["r_eye"]]))
    columns: dict[str, list[float]] = {name: [] for name in _MEASURE_NAMES}
    for pose in poses:
        world = posed_landmarks(model, found, pose)
        pixels = project(world, camera, size)
        ocular = float(np.linalg.norm(pixels[at["l_eye"]] - pixels[at["r_eye"]]))
        upper, lower = pixels[at["upper_lip"]], pixels[at["lower_lip"]]
        centre_y = 0.5 * (upper[1] + lower[1])
        corners_y = 0.5 * (pixels[at["l_corner"], 1] + pixels[at["r_corner"], 1])
        in_head = _head_frame(pose, world[[at["l_corner"], at["r_corner"]]])
        columns["mouth_opening"].append(float(np.linalg.norm(lower - upper)) / ocular)
        columns["corner_height"].append((centre_y - corners_y) / ocular)
        rise = float(np.mean(in_head[:, 1] - neutral_corners[:, 1]))
        columns["corner_rise"].append(rise / metres)
        columns["eye_aperture"].append(float(np.mean(_lid_gaps(pixels, at) / neutral_eyes)))
        columns["head_pitch"].append(_head_pitch(pose))
        shoulders = [at["l_shoulder"], at["r_shoulder"]]
        columns["shoulder_rise"].append(
            float(np.mean(neutral_px[shoulders, 1] - pixels[shoulders, 1]))
        )
        lean = world[at["neck_base"], 2] - neutral[at["neck_base"], 2]
        columns["torso_lean"].append(float(lean) * ocular / metres)
    return FaceMeasures(fps, **{name: np.asarray(v) for name, v in columns.items()})


_MEASURE_NAMES: Final[tuple[str, ...]] = (
    "mouth_opening",
    "corner_height",
    "corner_rise",
    "eye_aperture",
    "head_pitch",
    "shoulder_rise",
    "torso_lean",
)


def _lid_gaps(pixels: np.ndarray, at: dict[str, int]) -> np.ndarray:
    """Upper to lower lid margin distance of each eye (pixels, 0 when shut) [shape=(2,)]."""
    upper = pixels[[at["l_upper_lid"], at["r_upper_lid"]], 1]
    lower = pixels[[at["l_lower_lid"], at["r_lower_lid"]], 1]
    return np.maximum(lower - upper, 0.0)


def measure_track(
    model: AgentModel, track: PoseTrack, camera: Camera, *, size: tuple[int, int] = (1280, 720)
) -> FaceMeasures:
    """:func:`measure_poses` over every frame of ``track``."""
    poses = [track.pose(i) for i in range(track.n_frames)]
    return measure_poses(model, poses, camera, size=size, fps=track.fps)


def call_apexes(measures: FaceMeasures, *, threshold: float = 0.5) -> np.ndarray:
    """Frames [shape=(n,)] at which a call's mouth opening peaks.

    A call is a run of frames whose opening exceeds ``threshold`` times the laugh's widest
    opening; its apex is the run's widest frame.
    """
    opening = measures.mouth_opening
    if opening.size == 0 or opening.max() <= 0:
        return np.zeros(0, dtype=int)
    wide = opening > threshold * opening.max()
    edges = np.flatnonzero(np.diff(np.concatenate([[0], wide.astype(int), [0]])))
    return np.array(
        [start + int(np.argmax(opening[start:stop])) for start, stop in edges.reshape(-1, 2)],
        dtype=int,
    )


def between_calls(measures: FaceMeasures, apexes: np.ndarray) -> np.ndarray:
    """Frames [shape=(n,)] where the mouth is narrowest between consecutive call apexes."""
    opening = measures.mouth_opening
    return np.array(
        [a + int(np.argmin(opening[a : b + 1])) for a, b in itertools.pairwise(apexes)],
        dtype=int,
    )


LIP_REACH: Final[float] = 0.012
"""How far above and below the mouth line the lips' midline vertices reach (m)."""
LIP_MARGIN: Final[float] = 0.002
"""How far beyond the mouth's half-width the lips end and the skin beside the corners begins (m).
(The lips themselves roll over as they part: their inner surfaces turn into the mouth.)"""


def folded_triangles(model: AgentModel, pose: Pose, *, radius: float = 0.02) -> int:
    """Skin triangles beside the mouth corners (within ``radius`` m of a corner, outside the
    lips) that ``pose`` turns inside out.

    A triangle whose normal turns by more than 90° from its rest direction has folded over its
    neighbours: the skin passes through itself there, and the renderer shades a dark crease.
    """
    from app.agent.pose import posed_positions

    found = face_landmarks(model)
    mesh = model.mesh
    head = mesh.part("head")
    triangles = mesh.triangles[
        np.all((mesh.triangles >= head.start) & (mesh.triangles < head.stop), axis=1)
    ]
    corners = mesh.positions[[found.vertices["l_corner"], found.vertices["r_corner"]]]
    centres = mesh.positions[triangles].mean(axis=1)
    near = np.min(np.linalg.norm(centres[:, None] - corners[None], axis=2), axis=1) < radius
    beside = np.abs(centres[:, 0]) > landmarks.MOUTH_HALF_WIDTH + LIP_MARGIN
    triangles = triangles[near & beside]
    posed = _head_frame(pose, posed_positions(model, pose))

    def normals(points: np.ndarray) -> np.ndarray:
        corner = points[triangles]
        return np.cross(corner[:, 1] - corner[:, 0], corner[:, 2] - corner[:, 0])

    return int(np.sum(np.einsum("ij,ij->i", normals(mesh.positions), normals(posed)) < 0.0))
