"""Study configuration, counterbalancing, the session state machine, VAD, audio I/O, storage."""
