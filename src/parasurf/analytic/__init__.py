"""The analytic layer: numpy only, never imports build123d or OCP.

Every curve and surface of the chapter, vectorized, with exact derivatives.
"""
from . import transforms  # noqa: F401
from .base import *  # noqa: F401,F403
from .basis import *  # noqa: F401,F403
from .curves import *  # noqa: F401,F403
from .differential import *  # noqa: F401,F403
from .measure import *  # noqa: F401,F403
from .splines import *  # noqa: F401,F403
from .surfaces.coons import *  # noqa: F401,F403
from .surfaces.loft import *  # noqa: F401,F403
from .surfaces.mug import *  # noqa: F401,F403
from .surfaces.patches import *  # noqa: F401,F403
from .surfaces.quadrics import *  # noqa: F401,F403
from .surfaces.revolution import *  # noqa: F401,F403
from .surfaces.ruled import *  # noqa: F401,F403
from .surfaces.sweep import *  # noqa: F401,F403
from .transforms import *  # noqa: F401,F403
