"""An env reserves a small MuJoCo arena, so a process holding several can still fork."""

from __future__ import annotations

import os
import subprocess

import sdrl_bench
from sdrl_bench.envs.physics.builder import ARENA_BYTES


def test_twelve_envs_leave_room_to_fork_a_subprocess():
    # robosuite's nconmax/njmax of 5000 gave every MjData a 1.3 GB arena (3.3 GB of address
    # space per env): from ten of them on, fork() failed (ENOMEM) on a 24 GiB machine, and with
    # it every video written through imageio-ffmpeg (which forks with a preexec_fn).
    envs = [sdrl_bench.make("grasp_human" if i % 2 else "grasp") for i in range(12)]
    assert all(e.unwrapped.model.narena <= ARENA_BYTES for e in envs)
    done = subprocess.run(["true"], preexec_fn=os.setpgrp, check=False)
    assert done.returncode == 0
    for e in envs:
        e.close()
