"""The pictures of docs/viewing.md, made as a user makes them:

- docs/img/show.png: the live view's window (`show ids`) under a virtual X server (Debian's
  xvfb), read back from the X server's screen after `shear 1 rate 1` on the 64-bubble
  quickstart foam (the window only, cropped from the screen);
- docs/img/notebook_foam.png and docs/img/notebook_frame.png: docs/notebooks/quickstart.ipynb
  run in a kernel (nbclient), its Session's picture and the first frame of its animation,
  as the notebook shows them; and the DataFrame tables as text on stdout.

    python bench/viewing_pictures.py [--out docs/img]
"""

from __future__ import annotations

import argparse
import base64
import io
import os
import re
import sys
import tempfile
from pathlib import Path

import numpy as np
from PIL import Image

sys.path.insert(0, str(Path(__file__).resolve().parent))
from xvfb import screenshot, virtual_display  # noqa: E402  (bench/ is not a package)

import froth  # noqa: E402

REPO = Path(__file__).resolve().parent.parent


def live_window(out: Path) -> None:
    with virtual_display() as (display, fb):
        os.environ["DISPLAY"] = display
        s = froth.Session(out=io.StringIO(), err=io.StringIO())
        s.run("voronoi 64 seed 1 area 0.09\nrelax until 1e-2\nshow ids\nshear 1 rate 1")
        shot = screenshot(fb)
        s.close()
    background = shot[-1, -1]
    inside = np.nonzero((shot != background).any(axis=2))
    top, bottom = inside[0].min(), inside[0].max() + 1
    left, right = inside[1].min(), inside[1].max() + 1
    Image.fromarray(shot[top:bottom, left:right]).save(out / "show.png")
    print(f"wrote {out / 'show.png'} ({right - left} x {bottom - top}, from the X screen)")


def notebook(out: Path) -> None:
    import nbclient
    import nbformat

    nb = nbformat.read(REPO / "docs" / "notebooks" / "quickstart.ipynb", as_version=4)
    with tempfile.TemporaryDirectory() as where:
        client = nbclient.NotebookClient(
            nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": where}}
        )
        client.execute()
    for cell in nb.cells:
        if cell.cell_type != "code":
            continue
        for o in cell.get("outputs", []):
            data = o.get("data", {})
            if "image/png" in data:
                (out / "notebook_foam.png").write_bytes(base64.b64decode(data["image/png"]))
                print(f"wrote {out / 'notebook_foam.png'}")
            html = data.get("text/html", "")
            m = re.search(r'frames\[0\] = "data:image/png;base64,([^"]+)"', html)
            if m:
                png = base64.b64decode(m.group(1).replace("\\\n", ""))
                (out / "notebook_frame.png").write_bytes(png)
                print(f"wrote {out / 'notebook_frame.png'} (frame 1 of the animation)")
            elif "text/plain" in data and "<table" in html:
                print(f"In: {cell.source.splitlines()[-1]}\n{data['text/plain']}\n")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(REPO / "docs" / "img"))
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    live_window(out)
    notebook(out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
