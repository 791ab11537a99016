"""Non-learning policies: the scripted grasp, the random floor, and the cost probes."""

from .probes import PROBES, Probe, run_probe
from .random_policy import RandomPolicy
from .scripted import ScriptedGraspPolicy

__all__ = ["PROBES", "Probe", "RandomPolicy", "ScriptedGraspPolicy", "run_probe"]
