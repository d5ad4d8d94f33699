"""A campaign on disk: its spec and summary (JSON), its table (Parquet, or CSV without pyarrow),
the worst flights' paths (CSV) and its figures; read back to re-fly a flight."""

import json
import math
from pathlib import Path

__all__ = ["CAMPAIGN_FILES", "write_campaign", "read_campaign", "table_backend"]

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


def _write_table(result, out):
    columns = result.table()
    if table_backend() == "parquet":
        import pandas as pd

        path = out / "flights.parquet"
        pd.DataFrame(columns).to_parquet(path, index=False)
        return path
    path = out / "flights.csv"
    names = list(columns)
    lines = [",".join(names)]
    for record in result.records:
        lines.append(",".join(repr(float(v)) if isinstance(v, float) else str(v) for v in record.values()))
    path.write_text("\n".join(lines) + "\n")
    return path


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
        return [{k: (v.item() if hasattr(v, "item") else v) for k, v in row.items()}
                for row in frame.to_dict(orient="records")]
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
