"""Errors the command line reports as one line, and how each package's errors are recognised."""

from __future__ import annotations


class CommandError(Exception):
    """A bad command-line option or an input file the command cannot use."""


def user_error_types() -> tuple[type[BaseException], ...]:
    """Every package's error type for bad input: the CLI prints these as one line, exit 2."""
    from analysis.errors import AnalysisError
    from experiment.errors import ExperimentError
    from synthesis.errors import SynthesisError

    return (CommandError, SynthesisError, AnalysisError, ExperimentError)
