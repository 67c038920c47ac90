"""The one error type of :mod:`experiment`: bad study input, reported as one line by the CLI."""

from __future__ import annotations


class ExperimentError(ValueError):
    """A study configuration, participant, recording or database the experiment cannot use.

    The message names the file (when there is one), what is wrong and the offending value:
    ``riddles.toml: listener.end_silence_s must be > 0 (-1.0)``.
    """
