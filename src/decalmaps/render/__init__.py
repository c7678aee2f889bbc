"""GPU side: device, passes, pipelines and WGSL. Imports the CPU side, never the other way."""

from .context import RenderContext
from .renderer import Renderer

__all__ = ["RenderContext", "Renderer"]
