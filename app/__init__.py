"""The laughlab desktop program: the ``laughlab`` command line, the agent's window and renderer.

Public API: :func:`app.cli.main` (the console script).
"""
