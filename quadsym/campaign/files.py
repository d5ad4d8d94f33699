"""A campaign on disk: its spec and summary (JSON), its table (Parquet, or CSV without pyarrow),
the worst flights' paths (CSV) and its figures; read back to re-fly a flight.

:class:`FlightTable` holds a campaign's records as they come in: as columns
(8 bytes a number, not a dictionary per flight) and, given a directory, written
there batch by batch (a Parquet row group or a block of CSV lines each), so
that a campaign given its table from the start keeps in memory only the
columns its summary reads.
"""

import json
import math
from pathlib import Path

import numpy as np

__all__ = ["CAMPAIGN_FILES", "FlightTable", "write_campaign", "read_campaign", "table_backend"]

#: The columns a campaign's summary and its worst flights read (``quadsym.campaign.run.summarise``).
SUMMARY_COLUMNS = ("flight", "seed", "failed", "failure", "sim_time_s", "err_percent", "rms_error_m", "max_error_m",
                   "max_tilt_rad", "landing_error_m")

#: Every file a campaign directory may hold (one of the two tables).
CAMPAIGN_FILES = ("campaign.json", "flights.parquet", "flights.csv", "worst_flights.csv", "histograms.png",
                  "parameters.png", "worst_paths.png")


def table_backend():
    """How the table is written: ``"parquet"`` when pandas and pyarrow import, else ``"csv"``.

    Returns
    -------
    str
        ``"parquet"`` or ``"csv"``.
    """
    try:
        import pandas  # noqa: F401
        import pyarrow  # noqa: F401
    except ImportError:
        return "csv"
    return "parquet"


def _strict(value):
    """JSON without NaN or Infinity (None instead)."""
    if isinstance(value, dict):
        return {k: _strict(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_strict(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


class FlightTable:
    """A campaign's records, appended batch by batch; with a directory, written there as they come.

    Parameters
    ----------
    directory : str or os.PathLike, optional
        Where to write ``flights.parquet`` (or ``flights.csv`` without pyarrow, :func:`table_backend`)
        as the batches come. Given one, the table keeps in memory only :data:`SUMMARY_COLUMNS` and
        reads the others back from the file when asked (:meth:`columns`); without one, every column
        is kept in memory.

    Notes
    -----
    Iterating yields the records as dictionaries of Python scalars, in the order they were appended,
    or by flight after :meth:`sort`. The file holds the batches in the order they came;
    :func:`read_campaign` puts them in flight order.
    """

    def __init__(self, directory=None):
        self.path = None
        if directory is not None:
            directory = Path(directory)
            directory.mkdir(parents=True, exist_ok=True)
            self.path = directory / ("flights.parquet" if table_backend() == "parquet" else "flights.csv")
        self._names, self._chunks, self._columns, self._writer, self._count = None, {}, None, None, 0

    def __len__(self):
        return self._count

    def extend(self, records):
        """Append the records of a batch (dicts with the same keys), and write them if the table has a file.

        Parameters
        ----------
        records : iterable of dict
            One batch's records (``quadsym.campaign.flights.fly_batch``).
        """
        records = list(records)
        if not records:
            return
        if self._names is None:
            self._names = list(records[0])
            kept = self._names if self.path is None else [n for n in self._names if n in SUMMARY_COLUMNS]
            self._chunks = {name: [] for name in kept}
        columns = {name: [r[name] for r in records] for name in self._names}
        if self.path is not None:
            self._write(columns, records)
        for name, chunks in self._chunks.items():
            chunks.append(np.array(columns[name]))
        self._columns = None
        self._count += len(records)

    def _write(self, columns, records):
        if self.path.suffix == ".parquet":
            import pyarrow as pa
            import pyarrow.parquet as pq

            batch = pa.table(columns)
            if self._writer is None:
                self._writer = pq.ParquetWriter(self.path, batch.schema)
            self._writer.write_table(batch)  # one row group
            return
        lines = [] if self._writer is not None else [",".join(self._names)]
        for record in records:
            lines.append(",".join(repr(float(v)) if isinstance(v, float) else str(v) for v in record.values()))
        mode = "a" if self._writer is not None else "w"
        with open(self.path, mode) as f:
            f.write("\n".join(lines) + "\n")
        self._writer = True

    def close(self):
        """Finish the file (the Parquet footer); the records stay readable."""
        if self.path is not None and self.path.suffix == ".parquet":
            if self._writer is None:  # no flight at all: an empty table with no columns
                import pyarrow as pa
                import pyarrow.parquet as pq

                pq.write_table(pa.table({}), self.path)
            elif self._writer is not True:
                self._writer.close()
            self._writer = True

    def _kept(self):
        if self._columns is None:
            self._columns = {name: np.concatenate(chunks) if chunks else np.array([])
                             for name, chunks in self._chunks.items()}
            self._chunks = {name: [column] for name, column in self._columns.items()}
        return self._columns

    def sort(self):
        """Put the records in flight order (the file keeps the order they came in)."""
        columns = self._kept()
        if "flight" in columns:
            order = np.argsort(columns["flight"], kind="stable")
            self._columns = {name: column[order] for name, column in columns.items()}
            self._chunks = {name: [column] for name, column in self._columns.items()}

    def __iter__(self):
        columns = self._kept()
        names = list(columns)
        for row in zip(*(columns[name].tolist() for name in names)):
            yield dict(zip(names, row))

    def __getitem__(self, index):
        columns = self._kept()
        return {name: column[index].item() for name, column in columns.items()}

    def columns(self):
        """Every column: name -> array of one value per flight, in the table's order.

        Returns
        -------
        dict
            From memory, or for a table with a file the columns it did not keep read back from the
            file (and put in the kept columns' order).
        """
        kept = self._kept()
        if self.path is None or not self._names or all(name in kept for name in self._names):
            return dict(kept)
        self.close()
        stored = _read_columns(self.path)
        take = np.empty(len(kept["flight"]), dtype=int)  # the stored row of each kept row (flights are unique)
        take[np.argsort(kept["flight"], kind="stable")] = np.argsort(stored["flight"], kind="stable")
        return {name: kept[name] if name in kept else stored[name][take] for name in self._names}


def _read_columns(path):
    """A table file's columns (name -> array), in the file's order."""
    if path.suffix == ".parquet":
        import pyarrow.parquet as pq

        table = pq.read_table(path)
        return {name: table.column(name).to_numpy() for name in table.column_names}
    records = _read_csv(path)
    return {name: np.array([r[name] for r in records]) for name in (records[0] if records else {})}


def _write_table(result, out):
    records = result.records
    if isinstance(records, FlightTable) and records.path is not None and records.path.parent == Path(out):
        records.close()
        return records.path  # written as the flights came
    table = FlightTable(out)
    table.extend(records)
    table.close()
    return table.path


def _write_worst(result, path):
    lines = ["flight,t,x,y,z,x_d,y_d,z_d,phi,theta,psi,mode"]
    for k, flight in result.worst.items():
        for i in range(len(flight.t)):
            row = [flight.t[i], *flight.state[i, 0:3], *flight.reference[i, 0:3], *flight.state[i, 6:9]]
            lines.append(f"{k}," + ",".join(f"{v:.9g}" for v in row) + f",{flight.mode[i]}")
    path.write_text("\n".join(lines) + "\n")
    return path


def write_campaign(result, out):
    """Write a campaign into directory ``out`` (created; the caller stages it, see ``quadsym.common.files``).

    Parameters
    ----------
    result : CampaignResult
        From ``quadsym.campaign.run.run_campaign``.
    out : str or os.PathLike
        Directory.

    Returns
    -------
    dict
        Name -> path written: ``campaign`` (spec, summary, throughput), ``table``,
        ``worst_flights``, ``histograms``, ``parameters``, ``worst_paths``.
    """
    from quadsym.campaign.plots import histogram_plot, parameter_plot, worst_paths_plot

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    doc = {"spec": result.spec.to_dict(), "summary": result.summary, "wall_time_s": result.wall_time_s,
           "workers": result.workers, "table": table_backend()}
    (out / "campaign.json").write_text(json.dumps(_strict(doc), indent=1) + "\n")
    paths = {"campaign": out / "campaign.json", "table": _write_table(result, out),
             "worst_flights": _write_worst(result, out / "worst_flights.csv"),
             "histograms": histogram_plot(result, out / "histograms.png"),
             "parameters": parameter_plot(result, out / "parameters.png"),
             "worst_paths": worst_paths_plot(result, out / "worst_paths.png")}
    return {k: str(v) for k, v in paths.items()}


def _read_table(directory):
    parquet, csv = directory / "flights.parquet", directory / "flights.csv"
    if parquet.exists():
        import pandas as pd

        frame = pd.read_parquet(parquet)
        records = [{k: (v.item() if hasattr(v, "item") else v) for k, v in row.items()}
                   for row in frame.to_dict(orient="records")]
    else:
        records = _read_csv(csv)
    return sorted(records, key=lambda r: r["flight"])  # written in the order the batches came


def _read_csv(csv):
    lines = csv.read_text().splitlines()
    names = lines[0].split(",")
    records = []
    for line in lines[1:]:
        record = {}
        for name, text in zip(names, line.split(",")):
            if text in ("True", "False"):
                record[name] = text == "True"
            elif name in ("flight", "seed"):
                record[name] = int(text)
            else:
                try:
                    record[name] = float(text)
                except ValueError:
                    record[name] = text
        records.append(record)
    return records


def read_campaign(directory):
    """The spec and the records of a campaign directory written by :func:`write_campaign`.

    Parameters
    ----------
    directory : str or os.PathLike
        The campaign's ``--out``.

    Returns
    -------
    spec : CampaignSpec
        What was flown.
    records : list of dict
        The table, one record per flight, in flight order.

    Raises
    ------
    ParameterError
        The directory holds no campaign.
    """
    from quadsym.campaign.flights import CampaignSpec
    from quadsym.common.errors import ParameterError

    directory = Path(directory)
    doc_path = directory / "campaign.json"
    if not doc_path.is_file() or not ((directory / "flights.parquet").exists() or (directory / "flights.csv").exists()):
        raise ParameterError("--replay", str(directory), "a directory written by quadsym campaign --out")
    try:
        doc = json.loads(doc_path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ParameterError("--replay", str(doc_path), f"valid JSON ({exc})") from None
    if not isinstance(doc, dict) or "spec" not in doc:
        raise ParameterError("--replay", str(doc_path), "a campaign.json with a spec")
    return CampaignSpec.from_dict(doc["spec"]), _read_table(directory)
