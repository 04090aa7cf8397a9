"""The run folder's MANIFEST: the files a run (lbdem) and its report (postprocess/report) wrote.

Plain text, one path per line relative to the run folder; lines starting with '#' are comments,
blank lines are skipped. lbdem writes it (and `lbdem run --overwrite` removes exactly what it
lists); the report appends the files it wrote (report.md, the pictures, the csv and json files),
each once, and creates the file when the run folder has none yet.
"""
import os

_written = []  # absolute paths of every file written by this process, in order


def record(path):
    """Note that `path` was written (by the report's writers)."""
    _written.append(os.path.abspath(path))
    return path


def mark():
    """A position in the record: the files written after it are written[mark:]."""
    return len(_written)


def written_since(start, folder):
    """The files written since `start` that lie directly in `folder` (absolute paths, once each)."""
    folder = os.path.abspath(folder)
    out = []
    for p in _written[start:]:
        if os.path.dirname(p) == folder and p not in out:
            out.append(p)
    return out


def entries(path):
    """The paths listed in a MANIFEST (comments and blank lines left out)."""
    try:
        with open(path, encoding="utf-8") as f:
            lines = f.read().splitlines()
    except FileNotFoundError:
        return []
    return [ln.strip() for ln in lines if ln.strip() and not ln.lstrip().startswith("#")]


def append(folder, paths, who="postprocess/report"):
    """Appends to folder/MANIFEST the paths (absolute or relative to folder) it does not list yet.
    Returns the entries added. Raises OSError (with its filename) when the file cannot be written."""
    manifest = os.path.join(folder, "MANIFEST")
    have = set(entries(manifest))
    new = []
    for p in paths:
        rel = os.path.relpath(os.path.abspath(p), os.path.abspath(folder)).replace(os.sep, "/")
        if rel not in have and rel not in new and rel != "MANIFEST":
            new.append(rel)
    if not new:
        return []
    old = ""
    if os.path.exists(manifest):
        with open(manifest, encoding="utf-8") as f:
            old = f.read()
    if old and not old.endswith("\n"):
        old += "\n"
    if not old:
        old = "# files of this run folder, one per line relative to it\n"
    text = old + f"# written by {who}\n" + "".join(r + "\n" for r in new)
    tmp = manifest + ".tmp"
    try:
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, manifest)
    except OSError as e:
        try:
            os.remove(tmp)
        except OSError:
            pass
        if e.filename is None:
            e.filename = manifest
        raise
    return new
