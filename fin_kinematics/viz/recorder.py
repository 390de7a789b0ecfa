"""An in-memory meshcat scene: records the viewer's commands so a page can replay them offline.

meshcat's :class:`meshcat.Visualizer` sends every command to a *window*. :class:`SceneRecorder`
is a window that needs no server: it keeps the scene's current state (the last object, transform
and property per path, the last animation), in the order a browser must replay it. The live viewer
sends each command to a recorder as well as to the server, so a live scene can be saved as a
self-contained page too (:mod:`fin_kinematics.viz.page`).
"""

from __future__ import annotations

import umsgpack


def _under(path: str, root: str) -> bool:
    return path == root or path.startswith(root.rstrip("/") + "/")


class SceneRecorder:
    """A meshcat window that records the scene instead of sending it anywhere.

    Semantics follow meshcat's server: a new object at a path drops that path's properties; a
    delete drops everything under the path (and is replayed, so meshcat's default elements such
    as ``/Grid`` can be deleted too); the animation is replayed last.
    """

    def __init__(self) -> None:
        self._entries: dict[tuple, bytes] = {}
        self._animation: bytes | None = None
        self.sent = 0  #: number of commands received

    # -- the window interface meshcat.Visualizer uses ------------------------------------------
    def send(self, command) -> None:
        """Record one meshcat command (an object with ``lower()``, as meshcat's commands are)."""
        data = command.lower()
        kind, path = data["type"], data.get("path", "")
        packed = umsgpack.packb(data)
        self.sent += 1
        if kind == "set_animation":
            self._animation = packed
        elif kind == "set_object":
            for key in [k for k in self._entries if k[0] == "property" and k[1] == path]:
                del self._entries[key]
            self._entries.pop(("object", path), None)
            self._entries[("object", path)] = packed
        elif kind == "set_transform":
            self._entries[("transform", path)] = packed
        elif kind == "set_property":
            self._entries[("property", path, data["property"])] = packed
        elif kind == "delete":
            for key in [k for k in self._entries if _under(k[1], path)]:
                del self._entries[key]
            self._entries[("delete", path)] = packed
        else:
            raise ValueError(f"meshcat command {kind!r} cannot be recorded")

    # -- reading the scene back ----------------------------------------------------------------
    def commands(self) -> list[bytes]:
        """The msgpack-encoded commands that rebuild the scene, in replay order."""
        out = list(self._entries.values())
        if self._animation is not None:
            out.append(self._animation)
        return out

    def decoded(self) -> list[dict]:
        """:meth:`commands`, decoded (for inspection and tests)."""
        return [umsgpack.unpackb(c) for c in self.commands()]

    def clear(self) -> None:
        """Forget the whole scene."""
        self._entries.clear()
        self._animation = None
