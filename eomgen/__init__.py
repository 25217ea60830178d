"""eomgen: symbolic equations of motion from YAML, emitted as checked C and NumPy code.

import eomgen
system = eomgen.load("systems/spring_pendulum.yaml")
eqs = system.derive()              # Equations: M q_ddot = F, outputs, ...
eomgen.generate(eqs, "c", "generated")  # writes generated/spring_pendulum/spring_pendulum.h
"""

from eomgen.api import System, generate, load
from eomgen.version import __version__

__all__ = ["System", "__version__", "generate", "load"]
