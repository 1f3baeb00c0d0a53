"""Small, fast scenes for the client tests (64 discs, seconds per run)."""

from __future__ import annotations

import copy
from typing import Any, Dict

BASE: Dict[str, Any] = {
    "name": "client-test",
    "seed": 7,
    "particles": {
        "count": 64,
        "radius": {"distribution": "uniform_mass", "min": 0.5, "max": 1.0},
        "density": 1.0,
    },
    "contact": {
        "normal": {"model": "linear", "stiffness": 1.0e4, "damping": 50.0},
        "tangential": {"stiffness": 8.0e3, "damping": 25.0, "mu_static": 0.4, "mu_dynamic": 0.32},
        "rotation_threshold": {"mu_c": 0.5},
    },
    "boundary": {"type": "lees_edwards", "confining_pressure": 1.0},
    "protocol": [
        {"stage": "compress", "until": {"kinetic_energy_per_disc": 1.0e-6}},
        {"stage": "shear", "inertial_number": 1.0e-2, "strain": 0.05},
    ],
    "integration": {"dt_fraction": 0.05},
    "output": {
        "observables_every": {"strain": 0.005},
        "frames_every": {"strain": 0.025},
        "fields": ["position", "velocity", "angle", "angular_velocity", "radius", "contacts"],
    },
}


def small_scene(strain: float = 0.05, **overrides: Any) -> Dict[str, Any]:
    """The base scene sheared to ``strain``; ``overrides`` replace top-level blocks."""
    scene = copy.deepcopy(BASE)
    scene["protocol"][1]["strain"] = strain
    scene.update(copy.deepcopy(overrides))
    return scene


def long_scene(strain: float = 20.0) -> Dict[str, Any]:
    """A run that lasts long enough to be cancelled or interrupted while it runs,
    checkpointing often so that a restart resumes it. One unit of strain takes about
    0.5 s on one core of the 2-core machine (2026-12-21): a test that needs the job
    still running after it has seen the shear start must leave it seconds, not
    tenths (the Slurm executor relays events with a delay)."""
    scene = small_scene(strain)
    scene["output"]["observables_every"] = {"strain": 0.01}
    scene["output"]["frames_every"] = {"strain": 0.5}
    scene["output"]["checkpoint_every"] = {"strain": 0.02}
    return scene
