"""What to draw: layers (one module per kind), the Scene, Camera, interaction arithmetic, the
scene spec model and the one builder that turns a spec into a Scene.

Imports ``core`` and ``decals``; never ``render`` or ``app``. The few conveniences that need a
GPU (``Scene.render``, ``Scene.save``, ``Scene.show``) reach it through hooks that the package's
top level installs (``decalmaps/__init__.py``), so this layer stays importable and testable
without wgpu.
"""

from .camera import Camera
from .scene import Lighting, Scene

__all__ = ["Camera", "Lighting", "Scene"]
