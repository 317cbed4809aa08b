"""The outputs: ``record`` (the CSV of a run's series, or the foam's trajectory), ``checkpoint``,
``movie``, ``show`` (the live window) and ``plot``.

Each is registered with ``@command`` (froth.interp.commands.registry); its docstring is its
help page."""

from __future__ import annotations

from froth import fileio
from froth.errors import FrothError
from froth.interp import wall_columns
from froth.interp.commands.registry import command
from froth.lang import args as A


@command("record", "write the time series of runs to a CSV file, or the foam to a trajectory")
def record(ctx, a: A.Record):
    """
    ## Syntax

        record "file.csv"
        record "file.csv" columns constraint[N].fx, constraint[N].fy, constraint[N].torque
        record append "file.csv"
        record off
        record positions "file.traj" every DT
        record positions "file.traj"
        record positions off

    ## Examples

        record "shear.csv"
        shear 5 rate 1
        record off

        record append "shear.csv"    // a restarted script continues the same file
        shear 5 rate 1

        record positions "shear.traj" every 0.01
        shear 1 rate 1
        movie "shear.gif"

        record "drag.csv" columns constraint[3].fx, constraint[3].fy
        constraint[3].vx = 0.1
        relax 5

    ## Description

    From now on, relax, shear and oscillate append a row every `record_every` steps with the
    columns t, strain, sxy, sxy_uniform, sxx, syy, gamma_av, t1, energy, area_error, t2
    (header first; each row is written whole, with one system call). Under rkc (the default)
    the rows are every `record_every` x `dt_max` of simulated time instead (1e-3 by default),
    interpolated between steps; in an oscillation either integrator records at least
    `steps_per_cycle` rows a cycle (20 by default). Recording continues across
    commands until `record off`, another `record`, or the end of the script. The rows of the
    last protocol are also kept in memory for `modulus`, `yield`, `moduli` and `plot stress`
    whether or not a file is open.

    `columns` adds the forces on walls after those columns, each named as in expressions:
    `constraint[N].fx`, `constraint[N].fy` (the force the foam exerts on constraint N) and
    `constraint[N].torque` (about a circle's centre), docs/scenes.md. Each row's forces are
    the foam's at the row's time: the runs end their steps on every row's time (every
    `record_every` x `dt_max`, 1e-3 by default) to take them there, which costs a kernel
    call a row, so only a record with columns pays it. They go to the CSV only (the series
    kept in memory has the columns above); a row whose time is no sample's (the explicit
    integrator's rows between them) has nan there.

    `record "file.csv"` starts a new file: the header and rows go to a temporary file in the
    same folder, which replaces `file.csv` when the first row is complete, so an existing
    file is kept until the new run has something to put in its place (a script that fails
    before its first row leaves it as it was). `record append "file.csv"` continues an
    existing CSV: its header must be the columns above (else the command is refused), and a
    partial last row left by a killed run is removed first; a missing file is started new.

    `record positions "file.traj" every DT` streams the foam itself: a frame at the start of
    the next run and then every DT of simulated time (DT > 0), with the points, segments,
    wraps, box (the sheared periods) and per-segment tension and surfactant, time and
    strain. Runs end their steps on each frame's time, so a frame is the foam exactly then.
    Without `every`, frames come at the CSV's row spacing, `record_every` x `dt_max` of
    simulated time (1e-3 by default), plus one at each equilibrium reached (`relax until`,
    a quasi-static `shear S`), as the CSV gets a row there. The file (one file, whatever its
    extension) is froth's append-only trajectory format: a kill at any moment leaves every
    frame but a torn last one readable (docs/trajectories.md); read it with
    `froth.load_trajectory` or render it with `movie`. It replaces an existing file when the
    first frame is complete. `record positions off` stops it; `record off` stops both, as
    does the end of the script.

    ## Restrictions

    `record "file.csv"` replaces an existing file once the first row is written (its mode is
    kept; a symlink is written through). The running script, an included file or a loaded
    datafile cannot be recorded to. A failed write (disk full, no permission) stops the run
    with an error naming the file; the rows (or frames) already written stay whole. Frames
    are whole foams (about 100 bytes a segment): DT sets the disk space a run needs. A
    quasi-static `shear S` takes no simulated time: with `every DT` it adds no frame.
    Another `record` to the same file starts it again (and another `record positions` its
    trajectory); a run says so in a note naming both records, since the rows the first
    wrote are replaced (`record append` keeps them), and so does `froth check`.
    A file that another kind of output of this run writes (a record CSV, a trajectory, a
    checkpoint, a dump, a picture, a movie) is refused, naming that output and its line
    (docs/limits.md, "One file, one output"):
    `record "r.csv"` then `checkpoint "r.csv" every 0.1` is refused at the checkpoint.

    ## Related

    relax, shear, oscillate, plot

    ## Default

    off
    """
    if a.positions:
        return _record_positions(ctx, a)
    if a.off is not None:
        path = ctx.session.recorder.path
        was = ctx.session.recorder.active
        ctx.session.record(None)
        if was:
            ctx.session.say(f"stopped recording to {path}")
        _record_positions(ctx, a)
        return None
    path = ctx.output_path(a.path)
    columns = [wall_columns.parse(str(tok)) for tok in a.columns]
    try:
        notes = ctx.session.record(path, append=a.append, columns=columns)
    except FrothError as err:
        raise err.with_loc(ctx.loc(a.columns[0] if a.columns else a.path)) from None
    for note in notes:
        ctx.session.notice(note)
    ctx.session.say(f"{'appending' if a.append else 'recording'} to {path}")
    return None


@command("checkpoint", "save everything a run needs to resume exactly, now or every T")
def checkpoint(ctx, a: A.Checkpoint):
    """
    ## Syntax

        checkpoint "file.froth"
        checkpoint "file.froth" every T
        checkpoint off

    ## Examples

        checkpoint "run.froth" every 0.5
        shear 5 rate 1

        repeat 100 { shear 0.01; checkpoint "run.froth" }

    ## Description

    `checkpoint "file.froth" every T` writes a checkpoint each time the simulated time
    passes a multiple of T: inside `relax T`, `shear STRAIN rate R` and `oscillate` at the
    first boundary of the integrator's chunks after it (where the whole state of the run is
    in hand), and before the next statement otherwise. `checkpoint "file.froth"` writes one
    now. `checkpoint off` stops the schedule. A killed run then goes on with
    `froth run SCRIPT --resume file.froth`: the script runs again, the statements finished
    before the checkpoint are skipped (their effects come from the file), and the statement
    that was running (a shear half done) is finished with the same steps, so every output
    after it (the record CSV, the trajectory, dumps, pictures) is the same, bit for bit, as
    an uninterrupted run's.

    The file is a `.froth` dump of the foam (`load` reads it) followed by the exact state in
    `//@` comment lines: the foam's arrays in their own order, the clock, strain and T1 log,
    the settings, the script's variables and results, the recorded series, the record CSV's
    and the `record positions` trajectory's length and checksum, where the script was (the statement, the pass of every loop
    around it) and the integrator's state (its step, counters and pending record times). It
    is written atomically: a kill while it is written leaves the previous checkpoint whole.

    ## Restrictions

    A checkpoint belongs to its script: resuming with another script, or one edited since,
    is refused (a hash of the script's text is kept). Output printed before the checkpoint
    (`print`, results) is not printed again by the resumed run. `relax until`, a
    quasi-static `shear STRAIN` and the generators are not entered mid-way: a checkpoint due
    during them is written before the next statement. The running script, an included file
    or a loaded datafile cannot be written to. `--resume` takes a regular file only: a
    device (`/dev/zero`), a FIFO or a folder is refused at once, from its stat, before it is
    opened.
    A file that another kind of output of this run writes (a record CSV, a trajectory, a
    checkpoint, a dump, a picture, a movie) is refused, naming that output and its line
    (docs/limits.md, "One file, one output"); a
    checkpoint taken now onto the file of the scheduled one is allowed (both are
    checkpoints). Ctrl-C stops the writing of a checkpoint (now or on the schedule) at once,
    leaving the one before. A failed write of the schedule (a full disk) stops the run with
    an error located at the `checkpoint ... every` command.

    ## Related

    record, dump, load

    ## Default

    off
    """
    if a.off is not None:
        ctx.session.checkpoint(None)
        return None
    every = ctx.positive(a.every, "the checkpoint interval") if a.every is not None else None
    path = ctx.output_path(a.path)
    try:
        ctx.session.checkpoint(path, every=every)
    except FrothError as err:
        raise err.with_loc(ctx.loc(a.path)) from None
    if every is None:
        ctx.session.say(f"wrote checkpoint {path}")
    return None


def _record_positions(ctx, a: A.Record) -> None:
    """`record positions "file" [every DT]`, and `record [positions] off`."""
    s = ctx.session
    if a.off is not None:
        if s.positions is not None:
            path, n = s.positions.path, s.positions.frames
            s.record_positions(None)
            ctx.session.say(f"stopped recording positions to {path} ({n} frames)")
        return None
    every = ctx.positive(a.every, "the frame interval DT") if a.every is not None else None
    path = ctx.output_path(a.path)
    try:
        s.record_positions(path, every)
    except FrothError as err:
        raise err.with_loc(ctx.loc(a.path)) from None
    spacing = f"every {every:g}" if every is not None else f"every {s.positions.spacing:g}"
    ctx.session.say(f"recording positions to {path} ({spacing} of simulated time)")
    return None


@command("movie", "render a recorded trajectory to a .gif or .mp4 movie")
def movie(ctx, a: A.Movie):
    """
    ## Syntax

        movie "file.gif"
        movie "file.mp4" from "run.traj"
        movie "file.gif" from "run.traj" fps 20

    ## Examples

        record positions "shear.traj" every 0.02
        shear 1 rate 1
        movie "shear.gif"
        movie "shear.mp4" from "shear.traj" fps 25

    ## Description

    Draws every frame of a trajectory as `plot` draws the foam (films coloured by tension,
    the box dashed), on one colour scale and one view for the whole movie, and writes the
    frames as an animated GIF (Pillow, which comes with matplotlib) or an MP4 (ffmpeg: the
    one on the PATH, else the binary the imageio-ffmpeg package ships).
    Without `from`, the trajectory is the one `record positions` is writing now (its frames
    so far); `from "run.traj"` reads a trajectory file written by this or an earlier run
    (a torn last frame of a killed run is left out, with a note). `fps` is the frames per
    second of the movie. The file is written atomically.

    ## Restrictions

    The format follows the extension: `.gif` or `.mp4`. An `.mp4` needs `ffmpeg`: on the
    PATH, or from `pip install "froth[movie]"` (imageio-ffmpeg; without either the error
    says so, and names the `.gif` alternative). A GIF is assembled in
    memory, so at most 300 frames are drawn (evenly chosen from a longer trajectory); an
    MP4 streams its frames to ffmpeg (at most 100,000). The movie cannot be written over
    the trajectory or an input of the run.
    A file that another kind of output of this run writes (a record CSV, a trajectory, a
    checkpoint, a dump, a picture, a movie) is refused, naming that output and its line
    (docs/limits.md, "One file, one output"). Ctrl-C (or SIGTERM) stops
    the movie between two frames, within about a frame's drawing, and leaves the old file.

    ## Related

    record, plot

    ## Default

    fps 10; the trajectory being recorded
    """
    out_tok, src_tok = a.path, a.source
    path = ctx.output_path(out_tok)
    source = ctx.input_path(src_tok) if src_tok is not None else None
    fps = ctx.positive(a.fps, "fps") if a.fps is not None else None
    from froth import plot as pictures  # matplotlib: loaded when a picture is made

    try:
        pictures.movie_format(path)
        ctx.session._claim(path, "movie")  # (Session.movie claims it; the caret goes here)
        fileio.check_folder(path)
    except FrothError as err:
        raise err.with_loc(ctx.loc(out_tok)) from None
    try:
        result = ctx.session.movie(path, source=source, fps=fps)
    except FrothError as err:
        raise err.with_loc(ctx.loc(src_tok if src_tok is not None else out_tok)) from None
    for note in result.get("notes", ()):
        ctx.session.notice(note)
    ctx.session.say(f"wrote {path} ({result['frames']} frames from {result['source']})")
    return None


@command("show", "open a window that redraws the foam and the stress curve as runs go")
def show(ctx, a: A.Show):
    """
    ## Syntax

        show
        show ids
        show off

    ## Examples

        voronoi 64 seed 1 area 0.09
        show                 // a window: the foam, and the stress curve of what is recorded
        relax until 1e-2
        shear 1 rate 1       // redrawn while it runs
        show ids             // the same, with the bubble ids
        show off

    ## Description

    Opens a window (matplotlib on Tk) with the foam on the left, films coloured by tension
    as `plot` colours them and the box dashed, and on the right σxy of the series being
    recorded (against strain in a shear, against time in a relax or an oscillation). While
    relax, shear and oscillate run, the window is redrawn at their chunk boundaries at most
    every 0.5 s of wall time, and only while the view's redraws and event handling stay
    within 5% of the wall time since the line (or script) started; between redraws the
    window handles its events (moving, resizing, closing), at most every 0.1 s. It is
    redrawn after each command when a redraw is due, and always at the end of each line of
    the REPL (or text given to `Session.run`). docs/viewing.md has the measured cost. `show ids` labels every bubble with its id (as `bubble[i]` counts
    them); `show` again takes the labels off. `show off` closes the window, as does the end
    of the script or of the REPL. Closing the window by hand turns the view off.

    ## Restrictions

    Needs a display: without one (no `DISPLAY`, or a window cannot be opened) `show` says
    so in a note and the script goes on without a window (`plot "foam.png"` draws a
    picture instead). A Newton solve (`relax until`, a quasi-static `shear S`) is not
    redrawn while it runs, only after it. The window shows the foam as the last redraw
    found it: within 0.5 s of a run, not every step. Under the REPL the window handles its
    events while the prompt waits.

    ## Related

    plot, movie, record

    ## Default

    off (no window)
    """
    if a.off:
        ctx.session.show(False)
        return None
    why = ctx.session.show(True, ids=a.ids)
    if why is not None:
        ctx.session.notice(f"note: show: {why}; no window opens and the script goes on")
    return None


@command("plot", "draw the foam, the stress-strain curve or a Lissajous loop to an image")
def plot(ctx, a: A.Plot):
    """
    ## Syntax

        plot "file.png"
        plot foam "file.png"
        plot stress "file.png"
        plot lissajous "file.png"

    ## Examples

        plot "foam.png"
        shear 5 rate 1
        plot stress "stress.png"

    ## Description

    `plot` (or `plot foam`) draws the foam periodic-aware, films coloured by tension.
    `plot stress` draws sxy against strain for the last recorded shear (or oscillation);
    `plot lissajous` the stress-strain loop of the last oscillation. The format follows the
    extension (.png, .pdf, .svg).

    ## Restrictions

    Needs a foam, or the recorded series it draws. Another `plot` to the same file
    overwrites it.
    A file that another kind of output of this run writes (a record CSV, a trajectory, a
    checkpoint, a dump, a picture, a movie) is refused, naming that output and its line
    (docs/limits.md, "One file, one output"). Ctrl-C stops a long drawing at once and leaves the
    old file.

    ## Related

    record, dump

    ## Default

    foam
    """
    kind = str(a.kind).lower() if a.kind is not None else "foam"
    path = ctx.session.plot(ctx.output_path(a.path), kind=kind)
    ctx.session.say(f"wrote {path}")
    return None
