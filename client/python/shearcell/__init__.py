"""Python client of the shearcell simulation service (``shearcelld``).

Standard library only: ``Client`` submits scenes and sweeps, ``Job`` and ``Sweep``
follow them. ``shearcell.trajectory`` (needs numpy and h5py) reads the H5MD files and
``shearcell.plots`` (needs matplotlib) draws them; both are imported on demand so that
the client works on a bare interpreter.
"""

__version__ = "0.2.0"

from . import errors  # noqa: E402  (the version must exist before transport imports it)
from .errors import *  # noqa: E402,F401,F403  (the exception classes: errors.__all__)
from .events import Event  # noqa: E402
from .job import Job, TERMINAL_STATES  # noqa: E402
from .sweep import Sweep, SweepMember  # noqa: E402
from .client import Client  # noqa: E402

__all__ = [
    "__version__",
    "Client",
    "Job",
    "Sweep",
    "SweepMember",
    "Event",
    "TERMINAL_STATES",
    *errors.__all__,
]
