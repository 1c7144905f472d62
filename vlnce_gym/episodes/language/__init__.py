"""Instruction generator v2 (R2R-like English), v3 (v2 with far more words) and the choice by version.

Version 1 is :mod:`vlnce_gym.episodes.instructions` (templates); version 2 is this package's
writer.py; version 3 is writer_v3.py (v2's clauses and sentence shapes with larger word lists and
occasional typos). All write from the same arguments, so a split's routes do not depend on the
version. Version 3 is the default and the benchmark (a bare split name means v3); v1 and v2 stay
reachable as ``split@v1`` / ``split@v2`` and their shipped files and hashes stay checked.
"""

from __future__ import annotations

import numpy as np

from vlnce_gym.scene.house import House

GENERATOR_VERSIONS = (1, 2, 3)
CURRENT_VERSION = 3


def make_writer(house: House, rng: np.random.Generator, version: int = CURRENT_VERSION):
    """The instruction writer of a generator version (``write(path, yaw, goal) -> (text, subs)``).

    Raises:
        ValueError: ``version`` is not a known generator version.
    """
    if version == 1:
        from vlnce_gym.episodes.instructions import InstructionWriter

        return InstructionWriter(house, rng)
    if version == 2:
        from vlnce_gym.episodes.language.writer import InstructionWriterV2

        return InstructionWriterV2(house, rng)
    if version == 3:
        from vlnce_gym.episodes.language.writer_v3 import InstructionWriterV3

        return InstructionWriterV3(house, rng)
    raise ValueError(f"unknown instruction generator version {version!r}; "
                     f"choose one of {GENERATOR_VERSIONS}.")
