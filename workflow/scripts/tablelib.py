"""Reading and writing the workflow's text tables (no physics).

A table is the format of `edmd export` / `edmd theory` / collect_summaries.py: '#' comment lines,
the last of which before the first row is the header '# col1 col2 ...', then whitespace-separated
rows of numbers. A comment '# key: c1 c2' names the columns that identify a row (default: the
first column). A column X with a partner X_err is a measured value with its standard error.
"""

import math
import os


class TableError(Exception):
    pass


class Table:
    def __init__(self, path, comments, columns, rows):
        self.path = path
        self.comments = comments
        self.columns = columns
        self.rows = rows
        self.key = columns[:1]
        for c in comments:
            body = c.lstrip("#").strip()
            if body.startswith("key:"):
                self.key = body[4:].split()
        for k in self.key:
            if k not in columns:
                raise TableError(f"{path}: key column '{k}' not in header {columns}")

    def col(self, name):
        try:
            i = self.columns.index(name)
        except ValueError:
            raise TableError(f"{self.path}: no column '{name}' (header: {' '.join(self.columns)})")
        return [r[i] for r in self.rows]

    def has(self, name):
        return name in self.columns

    def values(self):
        """Columns with an error partner: [(value column, error column)]."""
        return [(c, c + "_err") for c in self.columns if c + "_err" in self.columns]

    def plain(self):
        """Columns that are neither keys nor values nor errors (e.g. bin edges, theory columns)."""
        vals = {c for c, _ in self.values()} | {e for _, e in self.values()}
        return [c for c in self.columns if c not in vals and c not in self.key]

    def key_of(self, row):
        return tuple(row[self.columns.index(k)] for k in self.key)

    def comment_value(self, name):
        """Value of a comment line '# name = value' (or 'name: value'), or None."""
        for c in self.comments:
            body = c.lstrip("#").strip()
            for sep in ("=", ":"):
                if body.startswith(name) and body[len(name):].lstrip().startswith(sep):
                    return body[len(name):].lstrip()[1:].strip()
        return None


def parse_number(s):
    try:
        return float(s)
    except ValueError:
        low = s.lower()
        if low in ("nan", "-nan", "+nan"):
            return math.nan
        raise


def read_summary(path, who):
    """The lines 'name value [error]' of `edmd summary` output as {name: (value, error)} text,
    in file order; a missing error is "nan". `who` names the caller in the error message."""
    out = {}
    with open(path) as f:
        for line in f:
            s = line.split()
            if not s or s[0].startswith("#"):
                continue
            if len(s) not in (2, 3):
                raise SystemExit(f"{who}: {path}: unexpected line '{line.rstrip()}'")
            out[s[0]] = (s[1], s[2] if len(s) == 3 else "nan")
    return out


def read_table(path):
    comments, header, rows = [], None, []
    with open(path) as f:
        for lineno, line in enumerate(f, 1):
            s = line.strip()
            if not s:
                continue
            if s.startswith("#"):
                if rows:
                    raise TableError(f"{path}:{lineno}: comment line after the data rows")
                comments.append(s)
                continue
            if header is None:
                if not comments:
                    raise TableError(f"{path}: no '# col1 col2 ...' header line")
                header = comments[-1].lstrip("#").split()
            parts = s.split()
            if len(parts) != len(header):
                raise TableError(f"{path}:{lineno}: {len(parts)} fields, header has {len(header)}")
            try:
                rows.append([parse_number(p) for p in parts])
            except ValueError:
                raise TableError(f"{path}:{lineno}: not a number in '{s}'")
    if header is None:
        if not comments:
            raise TableError(f"{path}: empty table")
        header = comments[-1].lstrip("#").split()
    return Table(path, comments[:-1] if comments else [], header, rows)


def write_atomic(path, text):
    tmp = f"{path}.tmp.{os.getpid()}"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def fmt(x):
    if isinstance(x, float) and math.isnan(x):
        return "nan"
    return format(x, ".10g")
