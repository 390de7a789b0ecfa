"""A self-contained HTML page of a recorded meshcat scene: no server, no network.

The page inlines meshcat's viewer script (three.js and its controls, from the installed meshcat
package) and the scene's commands as base64 strings, decoded and replayed synchronously on load.
Meshes, colours, the camera and the animation all travel inside the file. The only ``http``
strings left are XML namespace names inside the viewer script, which a browser never fetches.
"""

from __future__ import annotations

import base64
import html
import json
from pathlib import Path

import meshcat

#: meshcat's bundled viewer (three.js, dat.GUI, the viewer class), inlined into every page.
VIEWER_JS = Path(meshcat.__file__).resolve().parent / "viewer" / "dist" / "main.min.js"

_TEMPLATE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{title}</title>
<style>
body {{ margin: 0; overflow: hidden; }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
{extra_css}
</style>
</head>
<body>
<div id="meshcat-pane"></div>
<script>
{viewer_js}
</script>
<script>
(function () {{
  var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
  var commands = {commands};
  for (var i = 0; i < commands.length; i++) {{
    var raw = atob(commands[i]);
    var bytes = new Uint8Array(raw.length);
    for (var j = 0; j < raw.length; j++) {{ bytes[j] = raw.charCodeAt(j); }}
    viewer.handle_command_bytearray(bytes);
  }}
  window.finViewer = viewer;
  document.body.setAttribute("data-scene-commands", String(commands.length));
}})();
</script>
</body>
</html>
"""


def static_page(commands: list[bytes], *, title: str = "fin-kinematics", controls: bool = True
                ) -> str:
    """The HTML text of a page that replays ``commands`` (msgpack-encoded meshcat commands).

    ``controls=False`` hides meshcat's control panel (for still pictures).
    """
    viewer_js = VIEWER_JS.read_text(encoding="utf-8")
    if "</script" in viewer_js.lower():  # would end the inline script early
        raise RuntimeError(f"{VIEWER_JS} contains '</script': it cannot be inlined")
    encoded = json.dumps([base64.b64encode(c).decode("ascii") for c in commands])
    extra_css = "" if controls else ".dg.ac, .dg.main { display: none !important; }"
    return _TEMPLATE.format(title=html.escape(title), extra_css=extra_css, viewer_js=viewer_js,
                            commands=encoded)


def write_page(path: str | Path, commands: list[bytes], **kwargs) -> Path:
    """Write :func:`static_page` to ``path`` (UTF-8); returns the path."""
    path = Path(path)
    path.write_text(static_page(commands, **kwargs), encoding="utf-8")
    return path
