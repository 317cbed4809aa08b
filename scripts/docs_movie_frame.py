"""The pictures of docs/viewing.md, "Movies and exports": runs scripts/movie.froth's kind of
shear with `froth run`, writes an MP4 with the ffmpeg of imageio-ffmpeg (the `movie` extra),
decodes it back and saves its last frame as docs/img/movie_frame.png.

    python scripts/docs_movie_frame.py [OUT_DIR]     # default: docs/img
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path

import imageio_ffmpeg
import numpy as np
from PIL import Image

SCRIPT = """voronoi 64 seed 1 area 1/64
set E_hat 0.5
relax until 1e-2
record positions "shear.traj" every 0.02
shear 1 rate 1
record positions off
movie "shear.mp4" from "shear.traj" fps 25
dump "shear.h5" from "shear.traj"
dump "f%04d.dmp" from "shear.traj"
dump "sheared.vtu"
"""


def main(argv: list[str]) -> int:
    out = Path(argv[0] if argv else Path(__file__).resolve().parent.parent / "docs" / "img")
    out.mkdir(parents=True, exist_ok=True)
    froth = Path(sys.executable).parent / "froth"
    cmd = [str(froth)] if froth.exists() else [sys.executable, "-m", "froth"]
    with tempfile.TemporaryDirectory() as tmp:
        Path(tmp, "shear.froth").write_text(SCRIPT)
        env = dict(os.environ, PATH=str(Path(tmp, "no-ffmpeg-here")))  # the bundled ffmpeg
        subprocess.run([*cmd, "run", "shear.froth"], cwd=tmp, env=env, check=True)
        gen = imageio_ffmpeg.read_frames(str(Path(tmp, "shear.mp4")))
        meta = next(gen)
        w, h = meta["size"]
        frames = [np.frombuffer(f, dtype=np.uint8).reshape(h, w, 3) for f in gen]
        print(f"shear.mp4: {len(frames)} frames, {w}x{h}, {meta['fps']} fps")
        Image.fromarray(frames[-1]).save(out / "movie_frame.png")
    print(f"wrote {out / 'movie_frame.png'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
