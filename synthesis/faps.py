"""MPEG-4 facial animation parameters (FAPs) and the channel groups laughlab synthesizes.

Face channels are named after their FAP (``open_jaw``, ``raise_l_i_eyebrow``) and hold values in
FAPU units, the integers of a ``.fap`` file (a FAPU is a face distance / 1024). Head rotation
(FAPs 48–50) is held in radians as ``head_pitch``, ``head_yaw``, ``head_roll``; body joints as
``<H-Anim joint>.<pitch|yaw|roll>`` in radians.
"""

from __future__ import annotations

from typing import Final

FAP_NAMES: Final[tuple[str, ...]] = (
    "viseme", "expression", "open_jaw", "lower_t_midlip", "raise_b_midlip",
    "stretch_l_cornerlip", "stretch_r_cornerlip", "lower_t_lip_lm", "lower_t_lip_rm",
    "raise_b_lip_lm", "raise_b_lip_rm", "raise_l_cornerlip", "raise_r_cornerlip", "thrust_jaw",
    "shift_jaw", "push_b_lip", "push_t_lip", "depress_chin", "close_t_l_eyelid",
    "close_t_r_eyelid", "close_b_l_eyelid", "close_b_r_eyelid", "yaw_l_eyeball", "yaw_r_eyeball",
    "pitch_l_eyeball", "pitch_r_eyeball", "thrust_l_eyeball", "thrust_r_eyeball",
    "dilate_l_pupil", "dilate_r_pupil", "raise_l_i_eyebrow", "raise_r_i_eyebrow",
    "raise_l_m_eyebrow", "raise_r_m_eyebrow", "raise_l_o_eyebrow", "raise_r_o_eyebrow",
    "squeeze_l_eyebrow", "squeeze_r_eyebrow", "puff_l_cheek", "puff_r_cheek", "lift_l_cheek",
    "lift_r_cheek", "shift_tongue_tip", "raise_tongue_tip", "thrust_tongue_tip", "raise_tongue",
    "tongue_roll", "head_pitch", "head_yaw", "head_roll", "lower_t_midlip_o", "raise_b_midlip_o",
    "stretch_l_cornerlip_o", "stretch_r_cornerlip_o", "lower_t_lip_lm_o", "lower_t_lip_rm_o",
    "raise_b_lip_lm_o", "raise_b_lip_rm_o", "raise_l_cornerlip_o", "raise_r_cornerlip_o",
    "stretch_l_nose", "stretch_r_nose", "raise_nose", "bend_nose", "raise_l_ear", "raise_r_ear",
    "pull_l_ear", "pull_r_ear",
)  # fmt: skip
"""Names of FAPs 1..68 (``FAP_NAMES[n - 1]`` is FAP *n*)."""


def _fapu(number: int) -> str:
    """The FAPU in which FAP ``number`` is expressed (ISO/IEC 14496-2, annex C)."""
    groups = (
        ((6, 7, 15, 53, 54, 43), "MW"),
        ((19, 20, 21, 22, 29, 30), "IRISD"),
        ((27, 28, 37, 38, 39, 40), "ES"),
        ((31, 32, 33, 34, 35, 36, 41, 42, 61, 62, 63, 64, 65, 66, 67, 68), "ENS"),
        ((23, 24, 25, 26, 47, 48, 49, 50), "AU"),
    )
    for numbers, unit in groups:
        if number in numbers:
            return unit
    return "MNS"


FAPU: Final[dict[int, str]] = {n: _fapu(n) for n in range(1, 69)}
"""FAP number → its unit: MNS, MW, ENS, ES, IRISD, or AU (angle unit, 1e-5 rad)."""

LIP_JAW_FAPS: Final[tuple[int, ...]] = (3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 18, *range(51, 61))
"""The 22 lip and jaw FAPs the contextual Gaussian models synthesize (jaw, inner and outer lip
contours, chin: the FaceTracker mouth landmarks of the paper's corpus)."""

EYEBROW_FAPS: Final[tuple[int, ...]] = tuple(range(31, 39))
"""The 8 eyebrow FAPs (31–38) concatenated with head motion."""

HEAD_CHANNELS: Final[tuple[str, ...]] = ("head_pitch", "head_yaw", "head_roll")
"""Head rotation in radians (FAPs 48–50; positive pitch = head down, as in MPEG-4)."""

HEAD_FAPS: Final[tuple[int, ...]] = (48, 49, 50)


def fap_name(number: int) -> str:
    """Channel name of FAP ``number`` (1..68)."""
    return FAP_NAMES[number - 1]


def fap_number(name: str) -> int:
    """FAP number of channel ``name``; raises ``KeyError`` for a non-FAP channel."""
    return FAP_NAMES.index(name) + 1


LIP_JAW_CHANNELS: Final[tuple[str, ...]] = tuple(fap_name(n) for n in LIP_JAW_FAPS)
EYEBROW_CHANNELS: Final[tuple[str, ...]] = tuple(fap_name(n) for n in EYEBROW_FAPS)
MOTION_CHANNELS: Final[tuple[str, ...]] = LIP_JAW_CHANNELS + EYEBROW_CHANNELS + HEAD_CHANNELS
"""Channels of a corpus motion track, in this order: 22 lip/jaw, 8 eyebrow, 3 head."""


def channel_unit(name: str) -> str:
    """Unit of a motion channel: its FAPU for face FAPs, ``rad`` for head and body rotations."""
    if name in HEAD_CHANNELS or "." in name:
        return "rad"
    return FAPU[fap_number(name)]


BODY_JOINTS: Final[tuple[str, ...]] = (
    "vl2",
    "vt10",
    "vt6",
    "vt3",
    "vc4",
    "skullbase",
    "l_sternoclavicular",
    "r_sternoclavicular",
    "l_acromioclavicular",
    "r_acromioclavicular",
    "l_shoulder",
    "r_shoulder",
)
"""H-Anim joints of the upper body that animations drive (``vc4`` stands for the neck).

Each has three channels ``<joint>.pitch``, ``<joint>.yaw``, ``<joint>.roll`` in radians:
pitch bends forward (positive, like a nod: the same sign as ``head_pitch``), yaw turns to the
agent's left, roll tilts to the agent's left. For the clavicle joints (sterno- and
acromioclavicular) roll raises the shoulder and yaw brings it forward.
"""

AXES: Final[tuple[str, ...]] = ("pitch", "yaw", "roll")

TORSO_JOINTS: Final[tuple[str, ...]] = ("vl2", "vt10", "vt6", "vt3")
"""Torso joints driven by the torso PD controller (the paper, section 4.3)."""

SHOULDER_JOINTS: Final[tuple[str, ...]] = (
    "l_sternoclavicular",
    "r_sternoclavicular",
    "l_acromioclavicular",
    "r_acromioclavicular",
)
"""Shoulder joints driven by the shoulder PD controller."""


def body_channels(joints: tuple[str, ...] = BODY_JOINTS) -> tuple[str, ...]:
    """``<joint>.<axis>`` channel names for ``joints``, three per joint."""
    return tuple(f"{joint}.{axis}" for joint in joints for axis in AXES)


EYELID_CHANNELS: Final[tuple[str, ...]] = tuple(fap_name(n) for n in (19, 20, 21, 22))
"""Eyelid closure FAPs (IRISD; 1024 closes the top lid fully onto the iris centre line)."""

CHEEK_CHANNELS: Final[tuple[str, ...]] = (fap_name(41), fap_name(42))
"""Cheek lift (ENS), the AU6 of Duchenne smiles and laughs."""
