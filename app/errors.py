"""Errors the command line reports as one line, and how each package's errors are recognised."""

from __future__ import annotations


class CommandError(Exception):
    """A bad command-line option or an input file the command cannot use."""


def user_error_types() -> tuple[type[BaseException], ...]:
    """Every package's error type for bad input: the CLI prints these as one line, exit 2."""
    from synthesis.errors import SynthesisError

    types: list[type[BaseException]] = [CommandError, SynthesisError]
    try:
        from analysis.errors import AnalysisError
    except ImportError:  # the analysis package is optional while it is being built
        pass
    else:
        types.append(AnalysisError)
    try:
        from experiment.errors import ExperimentError
    except ImportError:
        pass
    else:
        types.append(ExperimentError)
    return tuple(types)
