"""eomgen: symbolic equations of motion from YAML, emitted as checked C and NumPy code.

import eomgen
system = eomgen.load("systems/spring_pendulum.yaml")
eqs = system.derive()              # Equations: M q_ddot = F, outputs, ...
eomgen.generate(eqs, "c", "generated")  # writes generated/spring_pendulum/spring_pendulum.h
model = eomgen.compile(eqs)        # the C in a shared library: model.rhs(t, x), rhs_batch
"""

from eomgen.api import CompiledModel, System, compile, generate, load
from eomgen.version import __version__

__all__ = ["CompiledModel", "System", "__version__", "compile", "generate", "load"]
