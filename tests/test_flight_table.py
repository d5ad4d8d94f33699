"""The campaign's table written as the batches come (quadsym.campaign.files.FlightTable)."""

import math

import numpy as np
import pytest

from quadsym import preset
from quadsym.campaign import files
from quadsym.campaign.files import SUMMARY_COLUMNS, FlightTable, read_campaign, write_campaign
from quadsym.campaign.flights import CampaignSpec, same_record
from quadsym.campaign.run import run_campaign

DESIGN = preset("ardrone2")


def _records(flights):
    return [{"flight": k, "seed": 100 + k, "mass": 1.0 + k / 10, "failed": k % 2 == 1,
             "failure": "tilt" if k % 2 else "none", "sim_time_s": 10.0, "err_percent": math.nan,
             "rms_error_m": 0.1 * k, "max_error_m": 0.2 * k, "max_tilt_rad": 0.01, "landing_error_m": math.nan}
            for k in flights]


@pytest.mark.parametrize("backend", ["parquet", "csv"])
def test_batches_are_on_disk_as_they_come_and_read_back_in_flight_order(backend, tmp_path, monkeypatch):
    monkeypatch.setattr(files, "table_backend", lambda: backend)
    table = FlightTable(tmp_path)
    table.extend(_records([3, 4, 5]))  # a later batch first, as from a pool
    assert table.path.exists() and table.path.stat().st_size > 0
    if backend == "csv":
        assert len(table.path.read_text().splitlines()) == 4  # the header and the first batch, already there
    table.extend(_records([0, 1, 2]))
    table.sort()
    table.close()
    assert set(table._kept()) == set(SUMMARY_COLUMNS)  # the drawn quantities stay on disk only
    want = _records(range(6))
    kept = [{k: r[k] for k in SUMMARY_COLUMNS} for r in want]
    assert all(same_record(a, b) for a, b in zip(table, kept)) and len(table) == 6
    columns = table.columns()
    assert np.array_equal(columns["mass"], [r["mass"] for r in want])  # read back, in the table's order
    assert [r["flight"] for r in files._read_table(tmp_path)] == list(range(6))
    assert all(same_record(a, b) for a, b in zip(files._read_table(tmp_path), want))


def test_a_campaign_writing_its_table_as_it_goes_is_the_campaign_in_memory(tmp_path):
    spec = CampaignSpec(DESIGN, 5, "hover", seed=7, duration=10.5, batch_size=2)
    memory = run_campaign(spec, keep_worst=1)
    table = FlightTable(tmp_path / "c")
    streamed = run_campaign(spec, keep_worst=1, table=table)
    assert streamed.summary == memory.summary
    assert all(same_record(a, {k: b[k] for k in SUMMARY_COLUMNS}) for a, b in zip(streamed.records, memory.records))
    a, b = streamed.table(), memory.table()
    assert list(a) == list(b) and all(np.array_equal(a[k], b[k], equal_nan=a[k].dtype.kind == "f") for k in a)
    paths = write_campaign(streamed, tmp_path / "c")
    assert paths["table"] == str(table.path)
    _, records = read_campaign(tmp_path / "c")
    assert all(same_record(x, y) for x, y in zip(records, memory.records))
