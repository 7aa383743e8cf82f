"""Where the tools find the project's executables once built or installed:
beside the entry script (build/bin, <prefix>/bin), or four levels above this
package (<prefix>/share/gptd/python/gpt_analysis -> <prefix>/bin)."""
from __future__ import annotations

import os
import sys
from typing import Optional


def executable_candidates(name: str) -> list[str]:
    """The places `name` is looked for, in order."""
    pkg_bin = os.path.join(os.path.dirname(os.path.realpath(__file__)), "..", "..", "..", "..", "bin")
    return [os.path.join(os.path.dirname(os.path.realpath(sys.argv[0])), name),
            os.path.normpath(os.path.join(pkg_bin, name))]


def find_executable(name: str) -> tuple[Optional[str], list[str]]:
    """The first executable candidate for `name` (None if none is), and the
    candidates looked at (for the caller's message)."""
    cands = executable_candidates(name)
    for c in cands:
        if os.access(c, os.X_OK):
            return c, cands
    return None, cands
