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


def test_mat_keeps_every_column_under_a_name_matlab_can_hold(tmp_path):
    """A leading '_', a name the file itself uses ('units', 'names'), an output spelt like a state
    ('platen_position' beside 'platen.position') and a 43-character name: each column its own
    variable, mapped back by the file's names and variables, with a warning that says so."""
    from scipy.io import loadmat
    text = (CIRCUITS / "press.yaml").read_text().replace("outputs:\n", "outputs:\n"
        "  _hidden: {signal: pressure_line.p, unit: bar}\n  units: {signal: ram.s, unit: mm}\n"
        "  names: {signal: ram.s, unit: m}\n  platen_position: {signal: ram.v, unit: m/s}\n"
        "  a_forty_three_character_output_name_here_x: {signal: ram.s, unit: m}\n")
    (tmp_path / "c.yaml").write_text(text)
    runs = {}
    for fmt in ("csv", "mat"):
        r = CliRunner().invoke(app, ["simulate", str(tmp_path / "c.yaml"), "--t-end", "0.5", "--format", fmt,
                                     "--out", str(tmp_path / fmt)])
        assert r.exit_code == 0, r.output
        runs[fmt] = r.output
    assert "MATLAB cannot hold every name" in runs["mat"] and "'platen.position' as 'platen_position_2'" in runs["mat"]
    ref = _csv(tmp_path / "csv")
    mat = loadmat(tmp_path / "mat" / "results.mat", simplify_cells=True)
    names, variables = list(mat["names"]), list(mat["variables"])
    assert names == list(ref) and len(set(variables)) == len(variables)
    for name, var in zip(names, variables):
        np.testing.assert_allclose(mat[var], ref[name][1], rtol=1e-7)
        assert mat["units"][var] == ref[name][0]
    assert mat["units"]["units_2"] == "mm" and isinstance(mat["units"], dict)


def test_a_data_file_over_2_mb_is_compared(tmp_path):
    """A long record is data, not a circuit file: the 2 MB limit is the circuit file's."""
    rows = "".join(f"{t / 2e4:.5f},{39.0 + t * 1e-6:.6f},{0.7 - t * 4e-8:.8f}\n" for t in range(80000))
    data = tmp_path / "long.csv"
    data.write_text("time [s],p [bar],s [m]\n" + rows)
    assert data.stat().st_size > 2_000_000
    r = CliRunner().invoke(app, ["compare", str(CIRCUITS / "meter_out.yaml"), str(data), "--out", str(tmp_path / "o")])
    assert r.exit_code == 0, r.output
