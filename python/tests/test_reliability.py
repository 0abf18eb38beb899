"""Regression tests of the Python binding's reliability: bounded reads of special files, one
``Model`` shared by threads, typed shape and configuration errors, messages without a doubled
prefix."""

import math
import os
import threading
from pathlib import Path

import numpy as np
import pytest

import vdcgen

ROOT = Path(__file__).resolve().parents[2]
MODEL = ROOT / "model.yaml"


def test_special_files_are_refused_after_a_bounded_read(tmp_path):
    # /dev/zero reports size 0 and never ends: it used to grow the process until it was killed.
    with pytest.raises(vdcgen.ModelError, match="larger than 1 MiB") as e:
        vdcgen.Model("/dev/zero")
    assert not str(e.value).startswith("error:"), "the class name is the prefix"
    # A FIFO fed without end by a writer thread: the same bounded read.
    fifo = tmp_path / "model.fifo"
    os.mkfifo(fifo)
    stop = threading.Event()

    def feed():
        try:
            with open(fifo, "wb") as f:
                while not stop.is_set():
                    f.write(b"#" * 65536 + b"\n")
        except BrokenPipeError:
            pass

    t = threading.Thread(target=feed)
    t.start()
    try:
        with pytest.raises(vdcgen.ModelError, match="larger than 1 MiB"):
            vdcgen.Model(fifo)
    finally:
        stop.set()
        t.join(timeout=10)
    assert not t.is_alive()
    # The negative control: the real model reads.
    assert vdcgen.Model(MODEL).name == "iha-manipulator"


def test_one_model_shared_by_threads():
    # Four threads calling `forces` and `evaluate` on one Model: every call succeeds (they used
    # to fail with "Already borrowed") and gives the sequential result. Once in a few runs this
    # deadlocked: `evaluate` waited for the engine's lock holding the GIL while the lock's
    # holder, building its result dict, waited for the GIL; the lock is now never waited for
    # with the GIL held (150 runs of this test in a loop, no hang).
    m = vdcgen.Model(MODEL)
    rng = np.random.default_rng(5)
    batches = [np.tile(m.home, (2000, 1)) + 0.01 * rng.standard_normal((2000, 3)) for _ in range(4)]
    expected = [m.forces(b) for b in batches]
    results, errors = [None] * 4, []

    def work(k):
        try:
            for _ in range(5):
                results[k] = m.forces(batches[k])
                m.evaluate(m.home)
        except Exception as e:  # noqa: BLE001 - the test reports any failure
            errors.append(e)

    threads = [threading.Thread(target=work, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == []
    for r, e in zip(results, expected):
        np.testing.assert_array_equal(r, e)


def test_shape_errors_are_not_domain_errors():
    m = vdcgen.generated
    with pytest.raises(vdcgen.ShapeError, match="shape") as e:
        m.forces(np.zeros((2, 4)))
    assert not isinstance(e.value, vdcgen.DomainError)
    with pytest.raises(vdcgen.ShapeError):
        m.forces(np.zeros((2, 3, 1)))
    # A state outside the domain is still a DomainError.
    bad = m.home.copy()
    bad[0] = math.nan
    with pytest.raises(vdcgen.DomainError) as e:
        m.forces(bad)
    assert not str(e.value).startswith("error:")


def test_controller_configuration_is_checked_with_its_slot():
    c = vdcgen.generated.controller("joint")
    for value, match in [(0.0, "must be positive"), (-1e-3, "must be positive"), (math.nan, "is not finite")]:
        with pytest.raises(vdcgen.ConfigError, match=r"`sample_time`\[0\] " + match):
            c.configure(sample_time=value)
    with pytest.raises(vdcgen.ConfigError, match=r"`joint_gain`\[0\] is not finite"):
        c.configure(joint_gain=math.nan)
    c.configure(sample_time=1e-3)  # the negative control


def test_a_run_that_stops_keeps_its_partial_columns():
    # A desired motion that leaves the domain after 0.1 s: the run stops with a DomainError whose
    # `partial` holds the ticks so far (configuration errors are refused before it starts).
    m = vdcgen.generated
    t = np.arange(0.0, 0.3, 1e-3)
    theta = np.tile(m.home, (len(t), 1))
    theta[t > 0.1, 2] = 5.0  # the extension far past its stroke
    zeros = np.zeros_like(theta)
    with pytest.raises(vdcgen.DomainError) as e:
        m.simulate((t, theta, zeros, zeros), duration=0.25)
    assert 0 < len(e.value.partial["time_s"]) <= 101


def test_motion_files_are_read_with_a_bound():
    with pytest.raises(ValueError, match="longer than 16 MiB"):
        vdcgen.generated.simulate("/dev/zero", duration=0.01)


def test_degrees_given_for_radians_are_a_domain_error():
    # θ = [45, −90, 0.5] wraps modulo 2π onto angles where the strokes fit: both entry points
    # returned plausible forces (48.3 / 32.3 / −4.8 kN). Now a DomainError naming the coordinate
    # and the likely mistake, from the generated code and from the generic evaluator alike.
    theta = np.array([45.0, -90.0, 0.5])
    for m in [vdcgen.generated, vdcgen.Model(MODEL)]:
        with pytest.raises(vdcgen.DomainError) as e:
            m.forces(theta)
        text = str(e.value)
        assert text.startswith("coordinate `theta1` = 45 rad is outside its range"), text
        assert text.endswith("did you give degrees? 45° is 0.7854 rad"), text
        with pytest.raises(vdcgen.DomainError, match="theta1"):
            m.forces(np.tile(theta, (4, 1)))
        # The negative control: the same state in radians.
        assert np.all(np.isfinite(m.forces(np.radians([45.0, -90.0, 0.0]) + [0, 0, 0.5])))
