"""Session-wide settings: `seqplan run` journals every run, by default under the working
directory; the tests' runs (in process or as subprocesses) journal into a folder of their
own instead, so the repository stays clean."""

from __future__ import annotations

import os
import tempfile

os.environ.setdefault("SEQPLAN_JOURNALS", tempfile.mkdtemp(prefix="seqplan-test-journals-"))
