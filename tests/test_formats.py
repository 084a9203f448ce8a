"""Each result format read back by its own library gives the CSV's numbers, units and the circuit's
hash (issue 16)."""
import csv
import json

import numpy as np
import pytest
from typer.testing import CliRunner

from cli.main import app

from .conftest import CIRCUITS


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    out = {}
    for fmt in ("csv", "mat", "h5", "parquet"):
        folder = tmp_path_factory.mktemp(fmt)
        r = CliRunner().invoke(app, ["simulate", str(CIRCUITS / "meter_out.yaml"), "--format", fmt, "--out",
                                     str(folder)])
        assert r.exit_code == 0, r.output
        out[fmt] = (folder, json.loads((folder / "summary.json").read_text()))
    return out


def _csv(folder):
    rows = list(csv.reader((folder / "results.csv").open()))
    names = [h.rsplit(" [", 1) for h in rows[0]]
    data = np.array(rows[1:], float)
    return {n: (u.rstrip("]"), data[:, i]) for i, (n, u) in enumerate(names)}


def test_mat_h5_and_parquet_hold_the_csvs_numbers_units_and_hash(runs):
    from scipy.io import loadmat
    import h5py
    import pyarrow.parquet as pq
    ref = _csv(runs["csv"][0])
    assert all(runs[f][1]["results"].endswith(f"results.{f}") for f in runs)
    hashes = {}
    mat = loadmat(runs["mat"][0] / "results.mat", simplify_cells=True)
    with h5py.File(runs["h5"][0] / "results.h5") as f:
        h5 = {n: (f[n].attrs["unit"], f[n][()]) for n in f}
        hashes["h5"] = f.attrs["circuit_hash"]
    table = pq.read_table(runs["parquet"][0] / "results.parquet")
    hashes["parquet"] = table.schema.metadata[b"circuit_hash"].decode()
    hashes["mat"] = mat["circuit_hash"]
    assert len(set(hashes[f] for f in ("mat", "h5", "parquet"))) == 1 and len(hashes["mat"]) == 64
    assert list(mat["names"]) == list(ref)
    for name, (unit, values) in ref.items():
        key = name.replace(".", "_")
        np.testing.assert_allclose(mat[key], values, rtol=1e-7)         # the CSV keeps 8 digits
        assert mat["units"][key] == unit and h5[name][0] == unit
        np.testing.assert_allclose(h5[name][1], values, rtol=1e-7)
        col = table.column(name).to_numpy()
        np.testing.assert_allclose(col, values, rtol=1e-7)
        assert table.schema.field(name).metadata[b"unit"].decode() == unit
    assert ref["v"][0] == "m/s" and ref["v"][1][-1] < 0                  # lowering


def test_an_unknown_format_is_one_error_line(tmp_path):
    r = CliRunner().invoke(app, ["simulate", str(CIRCUITS / "meter_out.yaml"), "--format", "xlsx", "--out",
                                 str(tmp_path)])
    assert r.exit_code == 2 and "--format must be one of csv, mat, h5, parquet" in r.output
