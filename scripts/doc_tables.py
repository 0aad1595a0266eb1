"""Markdown tables for docs/ and the blocks of generated text they sit in.

The one formatting of a value with its error (pm), of a table, and of a generated block
<!-- KIND:NAME --> ... <!-- /KIND:NAME --> that a study's script writes and --fill puts into a
page of docs/ in place of the old block (scripts/validation.py: KIND validation;
scripts/jamming_fit.py: KIND jamming).
"""

import math
import re
import sys

SUPERSCRIPTS = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def g(x, digits=4):
    return f"{x:.{digits}g}" if math.isfinite(x) else "–"


def pm(mean, sem):
    """mean ± sem with sem to two significant digits and mean to the same decimal; a power of
    ten taken out where the larger of the two is below 1e-3 or above 1e4."""
    if not math.isfinite(mean):
        return "–"
    if not math.isfinite(sem) or sem <= 0:
        return g(mean)
    scale, size = 0, max(abs(mean), sem)
    if not (1e-3 <= size < 1e4):
        scale = math.floor(math.log10(size))
    m, s = mean / 10 ** scale, sem / 10 ** scale
    decimals = max(0, 1 - math.floor(math.log10(s)))
    text = f"{m:.{decimals}f} ± {s:.{decimals}f}".replace("-", "−")
    return f"({text}) × 10{str(scale).translate(SUPERSCRIPTS)}" if scale else text


def sigma_text(value, reference, stderr):
    """The deviation of value from reference, in units of stderr ("–" for no value)."""
    if not math.isfinite(value):
        return "–"
    difference = ("+" if value >= reference else "−") + f"{abs(value - reference):.3g}"
    if not (math.isfinite(stderr) and stderr > 0):
        return difference
    return f"{difference}, {abs(value - reference) / stderr:.1f}σ"


def table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def block(tag, body):
    """The generated block `tag` (KIND:NAME) holding `body`."""
    return f"<!-- {tag} -->\n{body.strip()}\n<!-- /{tag} -->"


def fill(path, blocks, warn=lambda message: print(message, file=sys.stderr)):
    """Replaces each block {tag: body} of the file `path` (a pathlib.Path); a tag the file
    does not hold is reported through `warn` and skipped."""
    text = path.read_text()
    for tag, body in blocks.items():
        marker = re.escape(tag)
        pattern = re.compile(rf"<!-- {marker} -->.*?<!-- /{marker} -->", re.S)
        if not pattern.search(text):
            warn(f"{path}: no block {tag}")
            continue
        text = pattern.sub(lambda _, t=tag, b=body: block(t, b), text)
    path.write_text(text)
