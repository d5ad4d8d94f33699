"""Markdown tables, written once: a header, a rule and one row per record, every cell escaped."""

__all__ = ["escape", "table"]


def escape(cell):
    """A table cell's text with ``|`` escaped and line breaks folded, so it stays one cell.

    Parameters
    ----------
    cell : object
        The cell's value (``str()`` of it is written).

    Returns
    -------
    str
        The escaped text.
    """
    return " ".join(str(cell).split()).replace("|", "\\|")


def table(header, rows, raw=()):
    """The lines of a Markdown table.

    Parameters
    ----------
    header : sequence of str
        Column titles.
    rows : iterable of sequence
        One sequence of cells per row, as many as ``header``.
    raw : container of int, optional
        Columns written as they are (links, images), not escaped.

    Returns
    -------
    list of str
        Header line, rule, one line per row.
    """
    header = list(header)
    lines = ["| " + " | ".join(escape(h) for h in header) + " |", "|" + "---|" * len(header)]
    for row in rows:
        row = list(row)
        if len(row) != len(header):
            raise ValueError(f"table row has {len(row)} cells, header {len(header)}")
        cells = [str(c) if i in raw else escape(c) for i, c in enumerate(row)]
        lines.append("| " + " | ".join(cells) + " |")
    return lines
