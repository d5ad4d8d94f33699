"""docs/design-file.md lists every key the design-file loader accepts, and no other, table by table."""

import re
from pathlib import Path

import pytest

from quadsym.design import design_file
from quadsym.design.airframe import AIRFRAME_KEYS
from quadsym.design.inner import AXIS_KEYS

PAGE = Path(__file__).resolve().parents[1] / "docs" / "design-file.md"

#: The page's section headings (what follows "## " or "### ") and the keys the loader accepts there.
LOADER = {
    "Top level": set(design_file._TOP_KEYS),
    "`[vehicle]`": set(design_file._VEHICLE_KEYS),
    "What an owner knows (in `[vehicle]`)": set(AIRFRAME_KEYS),
    "`[design]`": set(design_file._DESIGN_KEYS),
    "`[attitude]`": set(design_file._DESIGN_KEYS),  # _attitude is checked against the same keys
    "`[inner]`": set(design_file._INNER_KEYS),
    "`[inner.<channel>]` first-order": set(design_file._CHANNEL_KEYS["first-order"]),
    "`[inner.<channel>]` second-order": set(design_file._CHANNEL_KEYS["second-order"]),
    "`[inner.<channel>.interval]`": {k for keys in AXIS_KEYS.values() for k in keys},
}


def page_tables(text):
    """``{heading: [keys]}``: the first column of each key table, under its heading."""
    tables, heading = {}, None
    for line in text.splitlines():
        found = re.match(r"#{2,3} (.+)$", line)
        if found:
            heading = found.group(1).strip()
            continue
        cell = re.match(r"\| `([^`]+)` \|", line)
        if cell and heading is not None:
            tables.setdefault(heading, []).append(cell.group(1))
    return tables


def test_the_page_parser_reads_a_table():
    text = "## `[x]`\n\n| key | unit |\n|---|---|\n| `a` | m |\n| `b` | |\n\nprose `c` |\n"
    assert page_tables(text) == {"`[x]`": ["a", "b"]}


def test_every_table_of_the_page_is_one_the_loader_reads_and_back():
    tables = page_tables(PAGE.read_text())
    assert set(tables) == set(LOADER), "a table of the page or of the loader is missing in the other"


@pytest.mark.parametrize("heading", sorted(LOADER))
def test_the_page_lists_exactly_the_keys_the_loader_accepts(heading):
    keys = page_tables(PAGE.read_text())[heading]
    assert len(keys) == len(set(keys)), f"a key listed twice under {heading}"
    assert set(keys) - LOADER[heading] == set(), f"documented but refused by the loader under {heading}"
    assert LOADER[heading] - set(keys) == set(), f"accepted by the loader but not documented under {heading}"


def test_a_key_the_page_lists_is_accepted_and_an_unlisted_one_refused(tmp_path):
    from quadsym.common.errors import DesignFileError
    from quadsym.design.design_file import load_design

    ok = tmp_path / "ok.toml"
    ok.write_text('preset = "crazyflie"\n[vehicle]\nmotor_time_constant = 0.02\n')
    assert load_design(ok).vehicle.motor_time_constant == 0.02
    bad = tmp_path / "bad.toml"
    bad.write_text('preset = "crazyflie"\n[vehicle]\nmotor_lag = 0.02\n')
    with pytest.raises(DesignFileError, match="unknown key vehicle.'motor_lag'"):
        load_design(bad)
