"""rocklab-pointload: an example third-party lab-test plugin for rocklab.

It provides the ``direct_tension`` lab test (:class:`DirectTensionTest`), registered through the
``rocklab.labtests`` entry-point group in this package's ``pyproject.toml``.
"""
from rocklab_pointload.direct_tension import DirectTensionParams, DirectTensionTest

__version__ = "0.1.0"

__all__ = ["DirectTensionParams", "DirectTensionTest", "__version__"]
