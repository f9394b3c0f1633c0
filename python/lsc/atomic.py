"""Outputs written whole or not at all, as every lsc tool writes them: to a
temporary name beside the output, renamed onto it once complete, so that an
existing output is never overwritten by a failed or interrupted write.

    from lsc import atomic
    atomic.write_text("report.md", text)
    atomic.write_json("summary.json", obj, indent=1)
    with atomic.output("figure.png") as tmp:
        fig.savefig(tmp)
"""
import contextlib
import json
import os
import stat
import sys

_KINDS = {stat.S_IFDIR: "a folder", stat.S_IFCHR: "a character device", stat.S_IFBLK: "a block device",
          stat.S_IFIFO: "a FIFO", stat.S_IFSOCK: "a socket"}


def target(path):
    """The file that writing `path` replaces: `path`, or the file a symbolic
    link points to (the link stays a link). Raises ValueError where that
    exists and is not a regular file (/dev/null, a FIFO, a folder): renaming
    the temporary onto it would replace the node itself."""
    real = os.path.realpath(path) if os.path.islink(path) else path
    try:
        mode = os.stat(real).st_mode
    except FileNotFoundError:
        return real
    if not stat.S_ISREG(mode):
        kind = _KINDS.get(stat.S_IFMT(mode), "not a regular file")
        shown = path if real == path else f"{path} (-> {real})"
        raise ValueError(f"{shown}: the output is {kind}, not a regular file; give the path of a file to write")
    return real


@contextlib.contextmanager
def output(path):
    """A temporary path beside `path` with the same extension (writers such as
    matplotlib's savefig pick the format by it), renamed onto `path` (or the
    file it links to, `target`) when the block ends and removed if it
    raises."""
    path = target(path)
    root, ext = os.path.splitext(path)
    tmp = f"{root}.tmp.{os.getpid()}{ext}"
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def write_text(path, text):
    with output(path) as tmp, open(tmp, "w") as f:
        f.write(text)


def write_json(path, obj, **dump_args):
    """obj as JSON (json.dumps with dump_args) and a final newline."""
    write_text(path, json.dumps(obj, **dump_args) + "\n")


def check_outputs(prog, *paths):
    """Before any work: exits with status 2 and one line naming the output
    where one of `paths` (None: not given) cannot be written (`target`)."""
    for p in paths:
        if p is None:
            continue
        try:
            target(p)
        except ValueError as e:
            print(f"{prog}: error: {e}", file=sys.stderr)
            sys.exit(2)
