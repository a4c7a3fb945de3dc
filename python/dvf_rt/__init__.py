"""dvf_rt: dynamic virtual fixture on SE(3) for admittance-type surgical robots.

The C++ core is `dvf_rt.core`; the LCM message types are `dvf_rt.lcmtypes`.
"""

from . import core

__version__ = core.__version__
__all__ = ["core", "__version__"]
