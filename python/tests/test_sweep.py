"""`vdcgen.sweep` against `vdcgen sweep`: the rows computed here on threads, and as Dask tasks on a
`LocalCluster` of two worker processes, equal the program's CSV run by run (every number bit for
bit, a failing run's error included); a negative control shows the comparison tells two sweeps
apart. Needs the built vdcgen program (VDCGEN_BIN); the Dask part needs `dask distributed`
(.ci/run installs it and sets VDCGEN_REQUIRE_DASK, which makes a missing package a failure)."""

import csv
import math
import os
import pathlib
import subprocess

import pytest

import vdcgen

ROOT = pathlib.Path(__file__).resolve().parents[2]
MODEL = ROOT / "model.yaml"

SWEEP = """\
duration: 0.6
noise: true
grid:
  motion: [joint, out.csv]
  payload_kg: [0, 90]
  seed: [1, 2]
"""


def cli():
    """The built `vdcgen` program: $VDCGEN_BIN, else target/release, else target/debug."""
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    for c in [os.environ.get("VDCGEN_BIN"), target / "release" / "vdcgen", target / "debug" / "vdcgen"]:
        if c and pathlib.Path(c).is_file():
            return str(c)
    pytest.skip("the vdcgen program is not built (cargo build --release, or set VDCGEN_BIN)")


@pytest.fixture()
def sweep_file(tmp_path):
    """The sweep and its motion file, which leaves θ1's range at t ≈ 0.52 s (those runs fail)."""
    lines = ["time_s,theta1_rad,theta2_rad,x3_m"]
    lines += [f"{k * 0.01},{math.pi / 4 + 2.5 * k * 0.01},{-math.pi / 2},0.5" for k in range(101)]
    (tmp_path / "out.csv").write_text("\n".join(lines) + "\n")
    path = tmp_path / "sweep.yaml"
    path.write_text(SWEEP)
    return path


def cli_rows(path):
    out = path.with_name("runs.csv")
    p = subprocess.run([cli(), "sweep", str(path), "--model", str(MODEL), "-o", str(out)], capture_output=True, text=True)
    assert p.returncode == 1, p.stderr  # the motion file's runs fail
    with open(out, newline="") as f:
        return list(csv.DictReader(f))


def same(row, text):
    """Whether a dict row is the CSV row `text` (a dict of strings), value by value, exactly."""
    if set(row) != set(text):
        return False
    for k, v in row.items():
        t = text[k]
        if v is None:
            ok = t == ""
        elif isinstance(v, bool):
            ok = t == str(v).lower()
        elif isinstance(v, int):
            ok = t == str(v)
        elif isinstance(v, float):
            ok = (math.isnan(v) and t == "NaN") or float(t) == v
        else:
            ok = t == v
        if not ok:
            return False
    return True


def check(rows, expected):
    assert len(rows) == len(expected) == 8
    assert [r["status"] for r in rows].count("failed") == 4
    for r, e in zip(rows, expected):
        assert same(r, e), (r, e)
    # Negative control: rows of runs with another seed are told apart.
    assert not same(rows[0], expected[1])


def test_local_rows_are_the_programs(sweep_file):
    check(vdcgen.sweep(MODEL, sweep_file, jobs=2), cli_rows(sweep_file))


def test_a_bad_sweep_raises_config_error(tmp_path):
    with pytest.raises(vdcgen.ConfigError, match="grid.payload_kg"):
        vdcgen.sweep(MODEL, {"grid": {"payload_kg": [-1]}})


def test_dask_rows_are_the_programs(sweep_file):
    if os.environ.get("VDCGEN_REQUIRE_DASK"):
        import distributed
    else:
        distributed = pytest.importorskip("distributed")
    expected = cli_rows(sweep_file)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            rows = vdcgen.sweep(MODEL, sweep_file, client=client)
    check(rows, expected)
