"""See the fin move: meshcat scenes of the fin, live on 127.0.0.1 or as one self-contained page.

- :class:`Viewer`: show a state, play or animate a trajectory, draw polylines and point clouds,
  save a page or a picture (:mod:`.viewer`).
- :func:`compare`: the 2-DoF and the 3-DoF fin side by side (:mod:`.compare`).
- :class:`Camera`, :func:`frame`: where the camera looks from (:mod:`.camera`).
- :meth:`Viewer.annotate`: the picture's key, axes, scale bar, time stamp, link colours
  (:mod:`.annotations`).
- :mod:`.movie`: the fin as a GIF or MP4 (matplotlib 3-D frames, headless).
- :mod:`.swim_animation`: the manta swimming free, with its trail (a run of ``swim``).
- :mod:`.server` (meshcat on loopback), :mod:`.page` (the static page), :mod:`.recorder` (the
  offline scene), :mod:`.browser` (pictures by headless Chromium), :mod:`.animation`,
  :mod:`.shapes`, :mod:`.fin_drawing`.
"""

from ..lazy import exports

_EXPORTS = {"BrowserError": "browser", "find_chromium": "browser", "screenshot": "browser",
            "Camera": "camera", "frame": "camera", "ServerError": "server", "Viewer": "viewer"}

__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = exports(__name__, _EXPORTS)
