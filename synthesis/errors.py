"""The one error type of :mod:`synthesis`.

Every message names what is wrong and quotes the offending value, e.g.
``duration=-0.2 must be > 0 (phoneme 3, 'a')``. Readers prefix the file name, so the command
line can print it as one line: ``laughlab: error: laugh.json: ...``.
"""

from __future__ import annotations


class SynthesisError(ValueError):
    """Bad input to laughlab's synthesis: a request, a corpus, a model file or an option."""


class SynthesisWarning(UserWarning):
    """Input that laughlab could repair (prosody padded or trimmed); the message says how."""
