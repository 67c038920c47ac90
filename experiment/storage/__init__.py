"""The study database: one SQLite file per study, every answer committed the moment it is given.

This package is the one storage layer: everything laughlab writes to a study database goes
through :meth:`StudyDatabase._write`, one transaction (``BEGIN IMMEDIATE`` … ``COMMIT``) that
waits for another program's lock (SQLite's busy timeout) and runs again while the lock stays,
for up to ``timeout_s`` seconds; only then does it give up, with one clear message.

Guarantees (``docs/running-a-session.md`` says the same for experimenters):

- WAL journal with ``synchronous=FULL``: a committed answer survives a crash or a power cut.
  After every trial the WAL is checkpointed, so the main file alone holds every finished trial.
- A participant runs in one session at a time: :func:`open_participant` takes the
  participant's row of ``leases`` (this program, its process and computer) in the same
  transaction that registers or resumes them, and every later write of the session checks it.
  A second session is refused while the holder runs; a crashed holder's lease (its process is
  gone, or, from another computer, silent for :data:`LEASE_STALE_S`) is taken over by the
  resume. A resumed trial's partial answers are set aside, so each trial's answers come from
  one session.
- A new participant's number is the next free one, taken in the registering transaction
  (``participants.number`` is UNIQUE), so concurrent registrations never share a number.
- The design (riddles, orders, items; :mod:`experiment.fingerprint`) is stored with the first
  participant; a session under a changed design is refused, naming the change.
- A new file is created complete (schema written, then linked into place) and readable and
  writable by its owner only (0600); an existing file keeps the experimenter's permissions, and
  a write-protected one (no write permission) is refused, never written to. An empty file is
  refused rather than taken for a new study.

Tables: ``participants``, ``trials`` (the plan, stored when a participant first starts, so a
resumed session keeps its order), ``sessions``, ``answers`` (one row per participant, position
and item), ``answers_redone`` (answers set aside: a finished participant run again, or a
partial trial resumed), ``events`` (the timestamped session log) and ``leases`` (who runs a
participant now). The view ``responses`` has the tidy columns of the analysis.

Public API
----------
StudyDatabase
    An open study database: lock-tolerant writes, leases, participants, answers, the log.
open_participant
    Find or register a participant and take their session: their plan and start position.
response_rows, write_responses_csv, TIDY_COLUMNS
    Every answer as tidy rows (read only), and those rows as an owner-only CSV.
read_only
    A read-only connection to a study database, wherever it lies.
design_problem_in, write_protection, Lease, SCHEMA_VERSION
    What ``laughlab check`` reads: a changed design, a write-protected file, who holds a
    participant, the schema version.

Modules
-------
schema
    The tables, the ``responses`` view, the schema version and its upgrade.
connection
    Opening the file: URIs, busy waits, a new file created owner-only, permissions, read-only.
processes
    Which process and computer this is (whether a lease's holder still runs).
sessions
    Leases, participant records and numbers, resuming, the design check, ``open_participant``.
database
    ``StudyDatabase``: the one write path and every read and write of a session.
export
    ``response_rows`` and the CSV export.
"""

from experiment.storage.connection import read_only, write_protection
from experiment.storage.database import StudyDatabase
from experiment.storage.export import response_rows, write_responses_csv
from experiment.storage.schema import SCHEMA_VERSION, TIDY_COLUMNS
from experiment.storage.sessions import Lease, design_problem_in, open_participant

__all__ = [
    "SCHEMA_VERSION",
    "TIDY_COLUMNS",
    "Lease",
    "StudyDatabase",
    "design_problem_in",
    "open_participant",
    "read_only",
    "response_rows",
    "write_protection",
    "write_responses_csv",
]
