"""Markdown written by quadsym renders as intended: every table row keeps its cells (checked by parsing
it with markdown-it-py, a CommonMark parser with GitHub's tables)."""

import pytest

from quadsym.common.markdown import escape, table

markdown_it = pytest.importorskip("markdown_it")


def _tables(text):
    """Each table of ``text`` as a list of rows, each a list of cell texts, as a renderer sees it."""
    tokens = markdown_it.MarkdownIt("commonmark").enable("table").parse(text)
    tables, row, cell = [], None, None
    for tok in tokens:
        if tok.type == "table_open":
            tables.append([])
        elif tok.type == "tr_open":
            row = []
        elif tok.type in ("th_open", "td_open"):
            cell = []
        elif tok.type == "inline" and cell is not None:
            cell.append(tok.content)
        elif tok.type in ("th_close", "td_close"):
            row.append("".join(cell))
            cell = None
        elif tok.type == "tr_close":
            tables[-1].append(row)
    return tables


def test_a_pipe_in_a_cell_stays_in_its_cell():
    lines = table(["claim", "value"], [("|phi| <= pi/6 on the circle", "0.52"), ("a\nb", 1)])
    (rows,) = _tables("\n".join(lines))
    assert rows == [["claim", "value"], ["|phi| <= pi/6 on the circle", "0.52"], ["a b", "1"]]


def test_unescaped_pipes_would_break_the_row():
    """The check above is live: the same row written without escaping loses its value cell."""
    (rows,) = _tables("| claim | value |\n|---|---|\n| |phi| <= pi/6 | 0.52 |")
    assert rows[1] != ["|phi| <= pi/6", "0.52"]
    assert escape("|x|") == "\\|x\\|"


def test_certificate_tables_keep_every_cell(tmp_path):
    from quadsym import preset
    from quadsym.verify.certificate import certify, write_certificate

    cert = certify(preset("ardrone2"), fly=True)
    write_certificate(cert, tmp_path)
    tables = _tables((tmp_path / "certificate.md").read_text())
    claims = tables[0]
    assert claims[0] == ["claim", "value", "bound", "result"]
    assert len(claims) == len(cert.claims) + 1
    for row, claim in zip(claims[1:], cert.claims):
        assert row[0] == claim.name and len(row) == 4 and row[3] in ("pass", "**FAIL**")
    assert any("|" in c.name for c in cert.claims), "no claim name holds a '|' any more: the check is idle"
    for rows in tables:
        assert all(len(r) == len(rows[0]) for r in rows)
