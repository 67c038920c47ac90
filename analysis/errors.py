"""The one error type of :mod:`analysis`: bad study data or a bad analysis option."""

from __future__ import annotations


class AnalysisError(ValueError):
    """Study data the analysis cannot use, or an option it does not know.

    The message names what is wrong, where (file, line or row) and the offending value, so that
    the command line can print it as one line.
    """
