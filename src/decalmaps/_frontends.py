"""The composition root: what ``Scene.render``, ``Scene.save`` and ``Scene.show`` do.

``scene/`` must not import ``render/`` or ``app/`` (the import-direction test holds it to
that), yet a scene should render itself in one call. The top of the package, which sits above
every layer, installs these functions into :data:`decalmaps.scene.scene.FRONTENDS`; each imports
its GPU or window code on first use, so ``import decalmaps`` stays free of wgpu.
"""

from __future__ import annotations


def render(scene, *, width, height, camera=None, renderer=None, ssaa=1, edge_aa=True):
    from .render import Renderer

    r = renderer or Renderer(width=width, height=height, ssaa=ssaa, edge_aa=edge_aa)
    if camera is None:  # the default camera was fitted for some aspect ratio: refit it for this one
        camera = scene.camera.for_aspect(r.width / r.height)
    return r.render(scene, camera=camera)


def save(scene, path, *, legend=False, **kwargs):
    from .app.image import save_figure

    return save_figure(scene, path, legend=legend, **kwargs)


def show(scene, *, backend=None, **kwargs):
    if backend == "web":
        from .app.export import show_web

        return show_web(scene, **kwargs)
    if backend is not None:
        from .core.errors import DecalmapsError

        raise DecalmapsError(f"backend must be None (the viewer) or 'web' (the page in a notebook), got {backend!r}")
    from .app.viewer import view

    return view(scene, **kwargs)


def to_html(scene, path, **kwargs):
    from .app.export import export_html

    return export_html(scene, path, **kwargs)


def install(frontends: dict) -> None:
    frontends.update(render=render, save=save, show=show, to_html=to_html)
