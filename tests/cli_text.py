"""Reading the command line's printed tables in tests."""
import re


def table_rows(text):
    """The rows of the command line's printed tables: lines of numbers only (a trailing '*'
    dropped)."""
    out = []
    for line in text.splitlines():
        toks = line.replace("*", " ").split()
        if toks and all(re.fullmatch(r"-?\d+(\.\d+)?", t) for t in toks):
            out.append(toks)
    return out
