"""The assembled agent: its merged mesh, skeleton and FAP displacement basis."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from app.agent import body, ears, eyes, faps, hair, hair_short, head, mouth
from app.agent.mesh import Mesh, Part, merge
from app.agent.skeleton import JOINT_INDEX
from app.agent.style import Style, style_named
from experiment.agent_style import AgentStyleName


@dataclass(frozen=True, slots=True)
class AgentModel:
    """Everything the renderer uploads once.

    Parameters
    ----------
    mesh : Mesh
    style : Style
    fap_names : tuple of str [shape=(K,)]
        FAP channels of the displacement basis, in row order.
    face_vertices : np.ndarray [shape=(F,)]
        Indices of the deformable vertices in ``mesh``.
    basis, normal_basis : np.ndarray [shape=(K, F, 3)]
        Position and normal change of each deformable vertex per FAP unit (m).
    """

    mesh: Mesh
    style: Style
    fap_names: tuple[str, ...]
    face_vertices: np.ndarray
    basis: np.ndarray
    normal_basis: np.ndarray

    def deformed_positions(self, fap_values: np.ndarray) -> np.ndarray:
        """Rest positions plus FAP displacement [shape=(N, 3)] (before skinning), on the CPU."""
        positions = self.mesh.positions.copy()
        positions[self.face_vertices] += np.tensordot(fap_values, self.basis, axes=1)
        return positions


CORNER_SHADING = 0.35
"""Share of the lip corners' linearised normal change that shades the skin: the folds of a
smile stay soft, with no dark creases beside the corners of a laugh."""


def _hair(style: Style) -> list[tuple[str, Part]]:
    """The hair of the style's cut; the short cut leaves the ears free, the bob covers them."""
    if style.hair_cut == "short":
        ear_parts = [(f"{side}_ear", ears.build_ear(side, style)) for side in ("l", "r")]
        return [("hair", hair_short.build_short_hair(style)), *ear_parts]
    return hair.build_hair(style)


def _parts(style: Style) -> tuple[list[tuple[str, Part]], dict[str, np.ndarray]]:
    skin, tags = head.build_head(style)
    parts = [
        ("head", skin),
        ("l_brow", eyes.build_brow("l", style)),
        ("r_brow", eyes.build_brow("r", style)),
        *_hair(style),
        ("neck", body.build_neck(style)),
        ("torso", body.build_torso(style)),
        ("collar", body.build_collar(style)),
        ("l_arm", body.build_arm("l", style)),
        ("r_arm", body.build_arm("r", style)),
        ("cavity", mouth.build_cavity(style)),
        ("l_pocket", mouth.build_pocket("l", style)),
        ("r_pocket", mouth.build_pocket("r", style)),
        ("upper_teeth", mouth.build_teeth(style, upper=True)),
        ("lower_teeth", mouth.build_teeth(style, upper=False)),
        ("tongue", mouth.build_tongue(style)),
    ]
    for side in ("l", "r"):
        parts += [
            (f"{side}_eye", eyes.build_eyeball(side, style)),
            (f"{side}_upper_lid", eyes.build_lid(side, upper=True, style=style)),
            (f"{side}_lower_lid", eyes.build_lid(side, upper=False, style=style)),
            (f"{side}_lashes", eyes.build_lashes(side, style)),
        ]
    jaw = np.where(skin.joints[:, 1] == JOINT_INDEX["jaw"], skin.weights[:, 1], 0.0)
    return parts, {"lower": tags["lower"], "outer": tags["outer"], "jaw": jaw}


def build_agent(style: Style | AgentStyleName | None = None) -> AgentModel:
    """Generate the agent's geometry and deformation basis (about a second; cached per style):
    of ``style``, a shipped style's name (``"female"``, ``"male"``) or the default female."""
    if isinstance(style, str):
        style = style_named(style)
    return _build(style or Style())


@lru_cache(maxsize=4)
def _build(style: Style) -> AgentModel:
    parts, head_tags = _parts(style)
    mesh = merge(parts)
    face_vertices = np.flatnonzero(mesh.deformable)
    tags = {name: np.zeros(len(face_vertices)) for name in head_tags}
    head_range = mesh.part("head")
    for name, values in head_tags.items():
        tags[name][: head_range.stop - head_range.start] = values
    positions = mesh.positions[face_vertices]
    basis = faps.displacement_basis(positions, tags)
    normals = faps.normal_basis(mesh.positions, mesh.triangles, mesh.normals, basis, face_vertices)
    # A laugh pulls the corners about 1 cm, far past where their normals' linearisation holds:
    # the linear sum would shade dark creases and a grey shadow around the mouth.
    corners = [k for k, name in enumerate(faps.BASIS_FAPS) if "cornerlip" in name]
    normals[corners] *= CORNER_SHADING
    return AgentModel(mesh, style, faps.BASIS_FAPS, face_vertices, basis, normals)
