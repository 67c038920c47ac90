"""Geometry and deformation of the agent (CPU side, the same arithmetic as the shader)."""

from __future__ import annotations

import numpy as np
import pytest

from app.agent import faps, landmarks
from app.agent.model import AgentModel
from app.agent.pose import PoseTrack, jaw_angle, pose_from_values, posed_positions
from app.agent.skeleton import JOINT_INDEX, REST_POSITIONS, rotation_x
from synthesis.model import Animation, Track


def _lower_lip_midpoint(model: AgentModel) -> int:
    mesh = model.mesh
    head = np.arange(*mesh.parts["head"])
    on_jaw = (mesh.joints[head, 1] == JOINT_INDEX["jaw"]) & (mesh.weights[head, 1] == 1.0)
    rim = head[on_jaw & (np.abs(mesh.positions[head, 1] - landmarks.MOUTH_Y) < 1e-9)]
    return int(rim[np.argmin(np.abs(mesh.positions[rim, 0]))])


def test_mesh_is_consistent(model: AgentModel) -> None:
    mesh = model.mesh
    assert mesh.triangles.max() < mesh.n_vertices
    np.testing.assert_allclose(mesh.weights.sum(axis=1), 1.0, atol=1e-9)
    assert np.isfinite(mesh.positions).all()
    assert np.isfinite(model.basis).all()
    assert model.basis.shape == (len(model.fap_names), len(model.face_vertices), 3)


@pytest.mark.parametrize("open_jaw", [100.0, 500.0])
def test_open_jaw_lowers_the_lower_lip_by_its_fapu(model: AgentModel, open_jaw: float) -> None:
    vertex = _lower_lip_midpoint(model)
    neutral = posed_positions(model, pose_from_values(model, {}))[vertex]
    opened = posed_positions(model, pose_from_values(model, {"open_jaw": open_jaw}))[vertex]
    expected = open_jaw * landmarks.FAPU_METRES["MNS"]
    # float32 matrices, as on the GPU: exact to a micrometre
    assert neutral[1] - opened[1] == pytest.approx(expected, abs=1e-6)


def test_lip_faps_move_by_their_fapu(model: AgentModel) -> None:
    vertex = _lower_lip_midpoint(model)
    rest = model.mesh.positions[vertex]
    raised = posed_positions(model, pose_from_values(model, {"raise_b_midlip": 200.0}))[vertex]
    assert raised[1] - rest[1] == pytest.approx(200 * landmarks.FAPU_METRES["MNS"], rel=0.02)
    upper_only = posed_positions(model, pose_from_values(model, {"lower_t_midlip": 200.0}))
    assert upper_only[vertex] == pytest.approx(rest)


def test_blink_closes_the_eyelids(model: AgentModel) -> None:
    mesh = model.mesh

    def edges(values: dict[str, float]) -> tuple[float, float]:
        posed = posed_positions(model, pose_from_values(model, values))
        upper, lower = posed[mesh.part("l_upper_lid")], posed[mesh.part("l_lower_lid")]
        front = lambda points: points[np.abs(points[:, 0] - landmarks.EYE_X) < 0.002]  # noqa: E731
        return float(front(upper)[:, 1].min()), float(front(lower)[:, 1].max())

    open_upper, open_lower = edges({})
    assert open_upper - open_lower > 0.008
    closed_upper, closed_lower = edges({"close_t_l_eyelid": 1024, "close_b_l_eyelid": 1024})
    assert closed_upper - closed_lower < 0.0005
    half_upper, _ = edges({"close_t_l_eyelid": 512})
    assert closed_upper < half_upper < open_upper


def test_head_pitch_rotates_the_head_about_the_skull_base(model: AgentModel) -> None:
    skull = REST_POSITIONS[JOINT_INDEX["skullbase"]]
    nose = int(np.argmax(model.mesh.positions[model.mesh.part("head"), 2]))
    rest = model.mesh.positions[nose]
    pitched = posed_positions(model, pose_from_values(model, {"head_pitch": 0.2}))[nose]
    np.testing.assert_allclose(pitched, skull + rotation_x(0.2) @ (rest - skull), atol=1e-6)
    assert pitched[1] < rest[1]  # positive pitch nods down


def test_jaw_angle_is_zero_when_closed() -> None:
    assert jaw_angle(0.0) == pytest.approx(0.0, abs=1e-12)
    assert jaw_angle(-50.0) == pytest.approx(0.0, abs=1e-12)
    assert jaw_angle(500.0) > jaw_angle(100.0) > 0


def test_pose_track_ignores_unknown_channels_and_picks_frames(model: AgentModel, rng) -> None:
    values = rng.normal(size=(10, 3)) * [100.0, 0.1, 1.0]
    track = Track.from_names(
        25.0, ["open_jaw", "head_pitch", "no_such"], ["MNS", "rad", "x"], values
    )
    poses = PoseTrack(model, Animation.stack(25.0, [track]))
    assert poses.n_frames == 10
    assert poses.frame_at(0.0) == 0
    assert poses.frame_at(0.079) == 1
    assert poses.frame_at(99.0) == 9
    expected = pose_from_values(model, {"open_jaw": values[3, 0], "head_pitch": values[3, 1]})
    np.testing.assert_allclose(poses.pose(3).matrices, expected.matrices, atol=1e-5)


def test_inner_and_outer_lip_faps_move_the_lips_once(model: AgentModel) -> None:
    vertex = _lower_lip_midpoint(model)
    rest = model.mesh.positions[vertex]
    both = {"raise_b_midlip": 200.0, "raise_b_midlip_o": 200.0}
    raised = posed_positions(model, pose_from_values(model, both))[vertex]
    assert raised[1] - rest[1] == pytest.approx(200 * landmarks.FAPU_METRES["MNS"], rel=0.02)
    outer_only = posed_positions(model, pose_from_values(model, {"raise_b_midlip_o": 200.0}))
    assert outer_only[vertex] == pytest.approx(rest)  # the mouth line is the inner contour


def test_a_smile_raises_the_corners_and_the_cheeks(model: AgentModel) -> None:
    mesh = model.mesh
    head = np.arange(*mesh.parts["head"])
    on_line = head[np.abs(mesh.positions[head, 1] - landmarks.MOUTH_Y) < 1e-9]
    front = on_line[mesh.positions[on_line, 2] > 0.05]
    corner = front[np.argmin(np.abs(mesh.positions[front, 0] - landmarks.MOUTH_HALF_WIDTH))]
    smile = {"raise_l_cornerlip": 150.0, "raise_l_cornerlip_o": 150.0}
    posed = posed_positions(model, pose_from_values(model, smile))
    lift = posed[corner, 1] - mesh.positions[corner, 1]
    # up by the smile gain times the FAPU amount (the cheek it carries adds a little)
    expected = 150 * landmarks.FAPU_METRES["MNS"] * faps.SMILE_GAIN
    assert expected * 0.9 < lift < expected * 1.4
    assert posed[corner, 2] < mesh.positions[corner, 2]  # and back, around the teeth
    # the cheek beside the nasolabial fold bunches forward; the right side stays still
    cheek = head[np.argmin(np.linalg.norm(mesh.positions[head] - [0.037, 1.607, 0.07], axis=1))]
    assert posed[cheek, 2] - mesh.positions[cheek, 2] > 0.0008
    right = head[mesh.positions[head, 0] < -0.035]
    deformed = model.deformed_positions(pose_from_values(model, smile).fap_values.astype(float))
    np.testing.assert_allclose(deformed[right], mesh.positions[right], atol=1e-6)


def test_torso_pitch_under_an_opposite_neck_leaves_the_head_at_its_rotation(
    model: AgentModel,
) -> None:
    # the synthesizer's convention: vc4 cancels the torso's rotation, head_pitch is applied at
    # the skull base, so the head shows the corpus' rotation relative to the room
    values = {"vt10.pitch": -0.03, "vt6.pitch": -0.04, "vc4.pitch": 0.07, "head_pitch": 0.2}
    matrices = pose_from_values(model, values).matrices
    skull = matrices[JOINT_INDEX["skullbase"]][:3, :3]
    np.testing.assert_allclose(skull, rotation_x(0.2), atol=1e-6)
    chest = matrices[JOINT_INDEX["vt3"]][:3, :3]
    np.testing.assert_allclose(chest, rotation_x(-0.07), atol=1e-6)
