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


@contextlib.contextmanager
def output(path):
    """A temporary path beside `path` with the same extension (writers such as
    matplotlib's savefig pick the format by it), renamed onto `path` when the
    block ends and removed if it raises."""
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
