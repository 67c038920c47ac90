"""The riddle experiment: configuration, counterbalancing, the session, listening, storage.

Modules (import what you need; nothing heavy is imported here)
-------------------------------------------------------------
config
    ``load_config(path) -> StudyConfig``: a study's TOML file as frozen dataclasses.
orders
    ``ALTERNATING_ORDERS``, ``check_order``, ``order_number_for``, ``riddle_indices_for``,
    ``balance``: counterbalancing and its report.
check
    ``check_study(config, database=..., simulation=...)``: what a session needs, before it.
plan
    ``make_plan(config, participant, number) -> Plan`` of four ``Trial``; participant IDs.
ids
    ``check_participant_id``, ``shown``: valid participant IDs, bad values cut in messages.
fingerprint
    ``design_of``, ``design_changes``: the study's design as stored in its database.
digests
    ``file_sha256``: the digest of a file a study names (which laugh was played).
session
    ``Session``: the pure state machine (events in, actions out, timestamped log).
listener
    ``Listener`` (live, frame by frame), ``listen_samples`` / ``listen_pcm`` (recordings).
speech
    ``synthesize_speech``, ``SpeechCache``, ``load_recording``: the agent's voice, with phonemes.
audio_io
    ``AudioInput``, ``AudioOutput``, ``open_microphone``, ``find_device``: sound devices.
storage
    ``StudyDatabase``, ``open_participant``, ``response_rows``: the study's SQLite file (one
    storage layer: lock-tolerant writes, exclusive participant sessions, read-only opening).
simulate
    ``simulate_study``, ``simulate_session``, ``tell_riddle``: scripted participants.
response_model
    ``ResponseModel``, ``Rater``: how scripted participants answer.
loopback
    End-to-end latency through a sound server (a PulseAudio null sink on test machines).
errors
    ``ExperimentError``: the package's one error type for bad input.
"""
