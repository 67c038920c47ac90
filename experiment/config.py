"""Study configuration: a TOML file read once, validated into frozen dataclasses.

Every key, its meaning and its default are documented in ``docs/study-config.md``. Paths of
inputs (laugh requests, recordings, label files) are relative to the configuration file's folder;
the database path is relative to the working directory of the command. Errors name the file,
the key and the bad value: ``study.toml: listener.end_silence_s must be > 0 (-1)``.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path

from experiment._toml import Table
from experiment.agent_style import AgentStyleName, style_and_voice
from experiment.design import CONDITIONS, ITEMS, Condition, Role
from experiment.digests import file_sha256
from experiment.errors import ExperimentError
from experiment.ids import check_participant_id, shown
from experiment.orders import ALTERNATING_ORDERS, check_order
from synthesis.voice.voices import VoiceName

LAUGHS = Path(__file__).resolve().parents[1] / "assets" / "laughs"
"""The shipped reaction laughs (``reaction-short.json``, ``reaction-long.json``)."""

REACTION_KINDS = ("laugh", "amused_smile", "polite_smile")


@dataclass(frozen=True, slots=True)
class Riddle:
    """One riddle: the question, the answer, and the two lines shown when the participant tells it.

    ``question_audio``/``answer_audio`` are optional recordings that replace text-to-speech for
    the agent; ``question_labels``/``answer_labels`` optional HTK label files with their phonemes.
    """

    id: str
    question: str
    answer: str
    card: tuple[str, str]
    question_audio: Path | None = None
    answer_audio: Path | None = None
    question_labels: Path | None = None
    answer_labels: Path | None = None


@dataclass(frozen=True, slots=True)
class Item:
    """One questionnaire item: its key and its wording when the agent speaks and listens."""

    key: str
    speaks: str
    listens: str
    labels: tuple[str, str, str, str, str]

    def wording(self, role: Role) -> str:
        """The question the participant reads in a trial where the agent has ``role``."""
        return self.speaks if role == "speaks" else self.listens


@dataclass(frozen=True, slots=True)
class Texts:
    """What the participant reads on the screens (in the study's language)."""

    welcome: str
    speaks_instruction: str
    listens_instruction: str
    questionnaire_title: str
    goodbye: str
    ok: str


@dataclass(frozen=True, slots=True)
class OrderConfig:
    """Condition orders: the list to cycle through and explicit per-participant assignments."""

    orders: tuple[tuple[Condition, ...], ...] = ALTERNATING_ORDERS
    assignment: dict[str, tuple[Condition, ...]] = field(default_factory=dict)
    allow_non_alternating: bool = False
    riddles: str = "rotate"


@dataclass(frozen=True, slots=True)
class ListenerConfig:
    """Voice activity detection and the utterance state machine (seconds unless stated)."""

    vad_mode: int = 2
    frame_ms: int = 30
    smoothing_frames: int = 5
    onset_frames: int = 3
    riddle_pause_s: float = 0.7
    end_silence_s: float = 0.45
    min_speech_s: float = 0.12
    timeout_s: float = 60.0


@dataclass(frozen=True, slots=True)
class AgentConfig:
    """How the agent tells a riddle and reacts."""

    riddle_pause_s: float = 1.5
    reaction_delay_s: float = 0.25
    speaks_laugh: Path = LAUGHS / "reaction-short.json"
    listens_laugh: Path = LAUGHS / "reaction-long.json"
    smile_s: float = 2.5
    style: AgentStyleName = "female"
    laugh_voice: VoiceName = "female"
    speaks_laugh_sha256: str = ""
    listens_laugh_sha256: str = ""
    """SHA-256 of the two laugh files as the study file was read (logged with each laugh)."""


@dataclass(frozen=True, slots=True)
class VoiceConfig:
    """The agent's text-to-speech voice (espeak-ng): voice name, words per minute, pitch 0–100."""

    voice: str = "fr+f3"
    rate: int = 150
    pitch: int = 55


@dataclass(frozen=True, slots=True)
class AudioConfig:
    """Sound devices by (part of their) name; empty means the system default."""

    input_device: str = ""
    output_device: str = ""
    output_rate: int = 48000


@dataclass(frozen=True, slots=True)
class SimulationConfig:
    """Scripted participants: the voices telling riddles and the pause before the answer."""

    voices: tuple[str, ...] = ("fr+m1", "fr+f2", "fr+m3", "fr+f4")
    rate_range: tuple[float, float] = (140.0, 185.0)
    pause_range_s: tuple[float, float] = (0.9, 2.0)
    noise_dbfs: float = -55.0


@dataclass(frozen=True, slots=True)
class StudyConfig:
    """A whole study, as read from its TOML file by :func:`load_config`."""

    path: Path
    name: str
    language: str
    database: Path | None
    riddles: tuple[Riddle, ...]
    items: tuple[Item, ...]
    texts: Texts
    orders: OrderConfig
    listener: ListenerConfig
    agent: AgentConfig
    voice: VoiceConfig
    audio: AudioConfig
    simulation: SimulationConfig

    def riddle(self, riddle_id: str) -> Riddle:
        """The riddle with this id."""
        for riddle in self.riddles:
            if riddle.id == riddle_id:
                return riddle
        raise ExperimentError(f"{self.path}: no riddle with id {riddle_id!r}")


def load_config(path: str | Path) -> StudyConfig:
    """Read and validate a study configuration.

    Parameters
    ----------
    path : str or Path
        A TOML file (see ``docs/study-config.md``).

    Returns
    -------
    StudyConfig

    Raises
    ------
    ExperimentError
        A missing or unreadable file, invalid TOML, a missing, unknown or invalid key; the
        message names the file, the key and the value.
    """
    path = Path(path)
    try:
        if path.exists() and not path.is_file():
            raise ExperimentError(f"{path}: not a file, so not a study configuration")
        with path.open("rb") as stream:
            raw = stream.read(MAX_CONFIG_BYTES + 1)
    except FileNotFoundError:
        raise ExperimentError(f"{path}: no such study configuration") from None
    except OSError as error:
        raise ExperimentError(f"{path}: cannot read ({error.strerror})") from None
    try:
        data = tomllib.loads(_text(raw, path))
    except tomllib.TOMLDecodeError as error:
        raise ExperimentError(f"{path}: not valid TOML ({error})") from None
    return _study(Table(data, path), path)


MAX_CONFIG_BYTES = 1_000_000
"""A study configuration is text of at most this many bytes."""


def _text(raw: bytes, path: Path) -> str:
    """The configuration's UTF-8 text (a UTF-8 byte order mark is allowed), or a clear error."""
    if len(raw) > MAX_CONFIG_BYTES:
        raise ExperimentError(
            f"{path}: larger than {MAX_CONFIG_BYTES // 1000} kB, not a study configuration"
        )
    if raw.startswith((b"\xff\xfe", b"\xfe\xff")):
        raise ExperimentError(f"{path}: UTF-16 text; save the study configuration as UTF-8")
    if b"\0" in raw:
        raise ExperimentError(f"{path}: a binary file, not a TOML study configuration")
    try:
        return raw.decode("utf-8").removeprefix("\ufeff")
    except UnicodeDecodeError as error:
        raise ExperimentError(
            f"{path}: not UTF-8 text (byte 0x{raw[error.start]:02x} at offset {error.start});"
            " save the study configuration as UTF-8"
        ) from None


def _study(top: Table, path: Path) -> StudyConfig:
    base = path.resolve().parent
    study = top.table("study", required=True)
    name = study.text("name")
    language = study.text("language")
    database = Path(study.text("database")) if study.has("database") else None
    study.raw("database", None)
    study.finish()
    config = StudyConfig(
        path=path,
        name=name,
        language=language,
        database=database,
        riddles=_riddles(top, base),
        items=_items(top.table("questionnaire", required=True)),
        texts=_texts(top.table("texts", required=True)),
        orders=_orders(top.table("orders")),
        listener=_listener(top.table("listener")),
        agent=_agent(top.table("agent"), base),
        voice=_voice(top.table("voice")),
        audio=_audio(top.table("audio")),
        simulation=_simulation(top.table("simulation")),
    )
    top.finish()
    return config


def _riddles(top: Table, base: Path) -> tuple[Riddle, ...]:
    riddles = []
    for table in top.tables("riddles"):
        question, answer = table.text("question"), table.text("answer")
        card = table.texts("card", [question, answer], length=2)
        riddles.append(
            Riddle(
                id=table.text("id"),
                question=question,
                answer=answer,
                card=(card[0], card[1]),
                question_audio=table.path("question_audio", base=base),
                answer_audio=table.path("answer_audio", base=base),
                question_labels=table.path("question_labels", base=base),
                answer_labels=table.path("answer_labels", base=base),
            )
        )
        table.finish()
    if len(riddles) < len(CONDITIONS):
        raise top.error("riddles", f"must hold at least {len(CONDITIONS)} riddles", len(riddles))
    ids = [riddle.id for riddle in riddles]
    duplicated = sorted({i for i in ids if ids.count(i) > 1})
    if duplicated:
        raise top.error("riddles", "ids must be unique", duplicated[0])
    for riddle in riddles:
        for audio in (riddle.question_audio, riddle.answer_audio):
            if audio is not None and not audio.is_file():
                raise ExperimentError(
                    f"{top.source}: riddle {riddle.id!r}: no such recording ({audio})"
                )
    return tuple(riddles)


def _items(table: Table) -> tuple[Item, ...]:
    labels = table.texts("labels", length=5)
    items_table = table.table("items", required=True)
    items = []
    for key in ITEMS:
        item = items_table.table(key, required=True)
        own = item.texts("labels", list(labels), length=5)
        items.append(
            Item(
                key=key,
                speaks=item.text("speaks"),
                listens=item.text("listens"),
                labels=(own[0], own[1], own[2], own[3], own[4]),
            )
        )
        item.finish()
    items_table.finish()
    table.finish()
    return tuple(items)


def _texts(table: Table) -> Texts:
    texts = Texts(
        welcome=table.text("welcome"),
        speaks_instruction=table.text("speaks_instruction"),
        listens_instruction=table.text("listens_instruction"),
        questionnaire_title=table.text("questionnaire_title"),
        goodbye=table.text("goodbye"),
        ok=table.text("ok", "OK"),
    )
    table.finish()
    return texts


def _orders(table: Table) -> OrderConfig:
    allow = table.boolean("allow_non_alternating", False)
    orders = ALTERNATING_ORDERS
    if table.has("list"):
        raw = table.raw("list")
        if not isinstance(raw, list) or not raw or not all(isinstance(o, list) for o in raw):
            raise table.error("list", "must be a non-empty list of orders", raw)
        orders = tuple(
            check_order(
                o, allow_non_alternating=allow, where=f"{table.source}: orders.list[{i + 1}]"
            )
            for i, o in enumerate(raw)
        )
    assignment = {}
    for participant, value in table.table("participants").items():
        try:
            check_participant_id(participant)
        except ExperimentError as error:
            key = f"orders.participants.{shown(participant)}"
            raise ExperimentError(f"{table.source}: {key}: {error}") from None
        where = f"{table.source}: orders.participants.{participant}"
        if isinstance(value, int) and not isinstance(value, bool):
            if not 1 <= value <= len(orders):
                raise ExperimentError(
                    f"{where}: order number must be from 1 to {len(orders)} ({value})"
                )
            assignment[participant] = orders[value - 1]
        elif isinstance(value, list):
            assignment[participant] = check_order(value, allow_non_alternating=allow, where=where)
        else:
            raise ExperimentError(
                f"{where}: must be an order number or a list of conditions ({value!r})"
            )
    riddles = table.choice("riddles", ("rotate", "fixed"), "rotate")
    table.finish()
    return OrderConfig(orders, assignment, allow, riddles)


def _listener(table: Table) -> ListenerConfig:
    default = ListenerConfig()
    frame_ms = table.integer("frame_ms", default.frame_ms, low=10, high=30)
    if frame_ms not in (10, 20, 30):
        raise table.error("frame_ms", "must be 10, 20 or 30", frame_ms)
    smoothing = table.integer("smoothing_frames", default.smoothing_frames, low=1, high=50)
    config = ListenerConfig(
        vad_mode=table.integer("vad_mode", default.vad_mode, low=0, high=3),
        frame_ms=frame_ms,
        smoothing_frames=smoothing,
        onset_frames=table.integer("onset_frames", default.onset_frames, low=1, high=smoothing),
        riddle_pause_s=table.number(
            "riddle_pause_s", default.riddle_pause_s, positive=True, high=10.0
        ),
        end_silence_s=table.number(
            "end_silence_s", default.end_silence_s, positive=True, high=10.0
        ),
        min_speech_s=table.number("min_speech_s", default.min_speech_s, low=0.0, high=5.0),
        timeout_s=table.number("timeout_s", default.timeout_s, positive=True, high=600.0),
    )
    table.finish()
    return config


def _agent(table: Table, base: Path) -> AgentConfig:
    default, (style, voice) = AgentConfig(), style_and_voice(table)
    config = AgentConfig(
        riddle_pause_s=table.number("riddle_pause_s", default.riddle_pause_s, low=0.0, high=30.0),
        reaction_delay_s=table.number(
            "reaction_delay_s", default.reaction_delay_s, low=0.0, high=10.0
        ),
        speaks_laugh=table.path("speaks_laugh", base=base) or default.speaks_laugh,
        listens_laugh=table.path("listens_laugh", base=base) or default.listens_laugh,
        smile_s=table.number("smile_s", default.smile_s, positive=True, high=60.0),
        style=style,
        laugh_voice=voice,
    )
    for key in ("speaks_laugh", "listens_laugh"):
        laugh = getattr(config, key)
        if not laugh.is_file():
            raise table.error(key, "names no laugh request file", str(laugh))
    table.finish()
    # Which file a participant heard, recording or request: its digest goes with every trial.
    speaks, listens = file_sha256(config.speaks_laugh), file_sha256(config.listens_laugh)
    return replace(config, speaks_laugh_sha256=speaks, listens_laugh_sha256=listens)


def _voice(table: Table) -> VoiceConfig:
    default = VoiceConfig()
    config = VoiceConfig(
        voice=table.text("voice", default.voice),
        rate=table.integer("rate", default.rate, low=80, high=450),
        pitch=table.integer("pitch", default.pitch, low=0, high=100),
    )
    table.finish()
    return config


def _audio(table: Table) -> AudioConfig:
    default = AudioConfig()
    config = AudioConfig(
        input_device=table.text("input_device", default.input_device, empty=True),
        output_device=table.text("output_device", default.output_device, empty=True),
        output_rate=table.integer("output_rate", default.output_rate, low=8000, high=192000),
    )
    table.finish()
    return config


def _simulation(table: Table) -> SimulationConfig:
    default = SimulationConfig()
    config = SimulationConfig(
        voices=table.texts("voices", list(default.voices), at_least=1),
        rate_range=_range(table, "rate_range", default.rate_range, low=80.0, high=450.0),
        pause_range_s=_range(table, "pause_range_s", default.pause_range_s, low=0.0, high=30.0),
        noise_dbfs=table.number("noise_dbfs", default.noise_dbfs, low=-120.0, high=0.0),
    )
    table.finish()
    return config


def _range(
    table: Table, name: str, default: tuple[float, float], *, low: float, high: float
) -> tuple[float, float]:
    value = table.raw(name, list(default))
    numbers = (
        [float(v) for v in value if isinstance(v, (int, float)) and not isinstance(v, bool)]
        if isinstance(value, list)
        else []
    )
    if len(numbers) != 2 or len(value) != 2 or not low <= numbers[0] <= numbers[1] <= high:  # type: ignore[arg-type]
        raise table.error(name, f"must be [min, max] with {low:g} <= min <= max <= {high:g}", value)
    return numbers[0], numbers[1]
