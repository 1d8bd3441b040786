"""Nothing lost: failed writes, full disks and interruptions.

A write that fails midway (ENOSPC) leaves neither a fragment nor a damaged
earlier file and is reported on one line; a simulation whose final write
fails keeps the finished run as a checkpoint; an interrupted simulation keeps
what it measured and says how to resume.
"""

from __future__ import annotations

import errno
import os
import signal

import numpy as np
import pytest
import xarray as xr

from granmix import Model
from granmix.cli import main
from granmix.errors import OutputError
from granmix.io import atomic_write, atomic_write_bytes, atomic_write_text, write_netcdf
from granmix.simulation import Run, SimulationSettings, simulate
from shared import PAPER_TOML

REAL_CHUNKS = Run.chunks


def _disk_full(*args, **kwargs):
    raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))


def _listing(directory):
    return sorted(p.name for p in directory.iterdir())


def _half_then_full(tmp):
    """A writer that gets half its data onto the disk, then finds it full."""
    with open(tmp, "wb") as stream:
        stream.write(b"half of the new ")
        stream.flush()
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))


@pytest.mark.parametrize("existing", [False, True])
def test_failing_writer_leaves_no_fragment_and_no_damage(tmp_path, existing):
    target = tmp_path / "result.txt"
    if existing:
        target.write_text("the old result")
    before = _listing(tmp_path)
    with pytest.raises(OutputError) as info:
        atomic_write(target, _half_then_full, force=True)
    message = str(info.value)
    assert "\n" not in message
    assert str(target) in message and "No space left on device" in message
    assert ("the existing file is unchanged" if existing else "nothing was written") in message
    assert _listing(tmp_path) == before  # no temporary file left behind
    if existing:
        assert target.read_text() == "the old result"


@pytest.mark.parametrize("write", [
    lambda path: atomic_write_text(path, "new text " * 1000, force=True),
    lambda path: atomic_write_bytes(path, b"\0" * 10_000, force=True),
    lambda path: write_netcdf(xr.Dataset({"x": ("i", np.arange(1000.0))}), path, force=True),
], ids=["text", "bytes", "netcdf"])
def test_disk_full_at_fsync_keeps_the_old_file(tmp_path, monkeypatch, write):
    """Delayed allocation: the data 'fits' and the disk is found full when flushed."""
    import granmix.io

    target = tmp_path / "out.dat"
    target.write_bytes(b"old")

    monkeypatch.setattr(granmix.io.os, "fsync", _disk_full)
    with pytest.raises(OutputError, match="No space left on device.*existing file is unchanged"):
        write(target)
    assert _listing(tmp_path) == ["out.dat"]
    assert target.read_bytes() == b"old"


def test_netcdf_writer_failing_midway(tmp_path, monkeypatch):
    def to_netcdf(self, path, *args, **kwargs):
        with open(path, "wb") as stream:
            stream.write(b"\x89HDF\r\n\x1a\n" + b"\0" * 100)
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(xr.Dataset, "to_netcdf", to_netcdf)
    with pytest.raises(OutputError, match="nothing was written"):
        write_netcdf(xr.Dataset({"x": ("i", [1.0])}), tmp_path / "a.nc")
    assert _listing(tmp_path) == []


def test_cli_disk_full_is_one_line_and_keeps_the_old_output(tmp_path, capsys, monkeypatch):
    import pathlib

    monkeypatch.chdir(tmp_path)
    (tmp_path / "pdf.csv").write_text("the old table")
    real = pathlib.Path.write_text

    def write_text(self, data, *args, **kwargs):
        if self.name.startswith(".pdf.csv."):
            real(self, data[: len(data) // 2], *args, **kwargs)
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real(self, data, *args, **kwargs)

    monkeypatch.setattr(pathlib.Path, "write_text", write_text)
    assert main(["pdf", "--out", "pdf.csv", "--force", "--points", "11",
                 "--sonine-orders", "2"]) == 2
    captured = capsys.readouterr()
    error = captured.err.strip()
    assert error.startswith("granmix: error: pdf.csv: cannot write (No space left on device)")
    assert "\n" not in error and "Traceback" not in captured.err
    assert (tmp_path / "pdf.csv").read_text() == "the old table"
    assert _listing(tmp_path) == ["pdf.csv"]


# --------------------------------------------------------------------------
# simulations: a failed final write, a failed checkpoint, an interruption
# --------------------------------------------------------------------------
CONFIG = PAPER_TOML + """\
[simulation]
n_particles = 400
t_equilibrate = 50.0
t_run = 2000.0
seed = 11
batches = 4
"""

MODEL = Model.binary(m1=1.0, m2=0.5, p=0.5, r=0.5, friction=0.005, bath_temperature=1.0,
                     tau_c=25.0)
SETTINGS = SimulationSettings(n_particles=400, t_equilibrate=50.0, t_run=2000.0, seed=11,
                              batches=4)


def _same_numbers(a, b):
    assert set(a.data_vars) == set(b.data_vars)
    for name in a.data_vars:
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)


@pytest.fixture(scope="module")
def reference():
    return simulate(MODEL, SETTINGS)


def test_simulate_keeps_the_finished_run_when_the_output_cannot_be_written(
        tmp_path, capsys, monkeypatch, reference):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "run.toml").write_text(CONFIG)
    real = xr.Dataset.to_netcdf

    monkeypatch.setattr(xr.Dataset, "to_netcdf", _disk_full)
    assert main(["simulate", "run.toml", "--out", "run.nc", "--quiet"]) == 2
    error = capsys.readouterr().err.strip()
    assert error.startswith("granmix: error: run.nc: cannot write (No space left on device)")
    assert "\n" not in error
    assert ("the finished run is saved in run.nc.ckpt" in error
            and "granmix simulate run.toml --out run.nc --resume run.nc.ckpt" in error)
    assert not (tmp_path / "run.nc").exists()
    assert (tmp_path / "run.nc.ckpt").exists()

    # space freed: the resume writes the result without simulating again
    monkeypatch.setattr(xr.Dataset, "to_netcdf", real)
    import granmix.simulation.driver as driver

    monkeypatch.setattr(driver.kernels, "run_exact", lambda *a: pytest.fail("simulated again"))
    assert main(["simulate", "run.toml", "--out", "run.nc", "--quiet",
                 "--resume", "run.nc.ckpt"]) == 0
    assert not (tmp_path / "run.nc.ckpt").exists()
    with xr.open_dataset(tmp_path / "run.nc", engine="h5netcdf") as ds:
        _same_numbers(ds.load(), reference)


def test_a_failed_checkpoint_does_not_stop_the_run(tmp_path, monkeypatch, reference):
    import granmix.simulation.checkpoint as checkpoint

    def full_disk(path, meta, arrays):
        raise OutputError(f"{path}: cannot write (No space left on device); nothing was written")

    monkeypatch.setattr(checkpoint, "write", full_disk)
    with pytest.warns(UserWarning, match="checkpoint not written, the run goes on:.*No space"):
        ds = simulate(MODEL, SETTINGS.replace(checkpoint_every=1e-9),
                      checkpoint=tmp_path / "run.ckpt")
    _same_numbers(ds, reference)


def _interrupt_after(monkeypatch, chunks_measured: int):
    """SIGINT, as from Ctrl-C, once ``chunks_measured`` chunks of measurement are done."""
    real = Run.chunks

    def chunks(self, chunk_seconds=None):
        seen = 0
        for item in real(self, chunk_seconds=1e-3):
            if self.phase == "measure":
                seen += 1
                if seen == chunks_measured:
                    signal.raise_signal(signal.SIGINT)
            yield item

    monkeypatch.setattr(Run, "chunks", chunks)


@pytest.mark.parametrize("partial_writable", [True, False])
def test_interrupted_simulate_keeps_what_it_measured(tmp_path, capsys, monkeypatch, reference,
                                                     partial_writable):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "run.toml").write_text(CONFIG)
    _interrupt_after(monkeypatch, 2)
    real = xr.Dataset.to_netcdf
    if not partial_writable:
        monkeypatch.setattr(xr.Dataset, "to_netcdf", _disk_full)
    assert main(["simulate", "run.toml", "--out", "run.nc", "--quiet"]) == 128 + signal.SIGINT
    err = capsys.readouterr().err
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert lines[-2].startswith("granmix: SIGINT at t = ")
    assert "checkpoint saved to run.nc.ckpt" in lines[-2]
    assert lines[-1] == "granmix: resume with: granmix simulate run.toml --out run.nc --resume run.nc.ckpt"
    assert (tmp_path / "run.nc.ckpt").exists() and not (tmp_path / "run.nc").exists()
    if partial_writable:
        assert "measured so far: run.partial.nc" in lines[-2]
        with xr.open_dataset(tmp_path / "run.partial.nc", engine="h5netcdf") as partial:
            assert partial.attrs["complete"] == 0
            assert 0 < partial.attrs["t_run_measured"] < reference.attrs["t_run_measured"]
            assert np.all(np.isfinite(partial.temperature.values))
        assert main(["show", "run.partial.nc"]) == 0
        assert "(PARTIAL)" in capsys.readouterr().out
    else:
        assert "the partial result was not written" in lines[-2]
        assert not (tmp_path / "run.partial.nc").exists()
        monkeypatch.setattr(xr.Dataset, "to_netcdf", real)

    # the printed command finishes the run, bit-identical to an uninterrupted one
    monkeypatch.setattr(Run, "chunks", REAL_CHUNKS)
    assert main(lines[-1].removeprefix("granmix: resume with: granmix ").split() + ["--quiet"]) == 0
    assert not (tmp_path / "run.nc.ckpt").exists()
    with xr.open_dataset(tmp_path / "run.nc", engine="h5netcdf") as ds:
        _same_numbers(ds.load(), reference)


def test_the_printed_resume_line_keeps_the_flags_of_the_run(tmp_path, capsys, monkeypatch):
    """A run started with flags is resumed with the same flags (without them its
    checkpoint is refused as written with other settings); --quiet is left out, and an
    argument with a space is quoted."""
    import shlex

    monkeypatch.chdir(tmp_path)
    (tmp_path / "my run.toml").write_text(CONFIG)
    _interrupt_after(monkeypatch, 2)
    flags = ["--out", "run.nc", "--seed", "12", "--t-run", "1500", "--restitution", "0.6"]
    assert main(["simulate", "my run.toml", *flags, "--quiet"]) == 128 + signal.SIGINT
    resume = capsys.readouterr().err.strip().splitlines()[-1]
    assert resume == ("granmix: resume with: granmix simulate 'my run.toml' "
                      "--out run.nc --seed 12 --t-run 1500 --restitution 0.6 "
                      "--resume run.nc.ckpt")
    monkeypatch.setattr(Run, "chunks", REAL_CHUNKS)
    argv = shlex.split(resume.removeprefix("granmix: resume with: granmix "))
    assert main([*argv, "--quiet"]) == 0
    with xr.open_dataset(tmp_path / "run.nc", engine="h5netcdf") as ds:
        _same_numbers(ds.load(), simulate(
            Model.binary(m1=1.0, m2=0.5, p=0.5, r=0.6, friction=0.005, bath_temperature=1.0,
                         tau_c=25.0), SETTINGS.replace(seed=12, t_run=1500.0)))



def test_provenance_names_the_source_revision():
    """Two development states share a version number; the git revision tells them apart."""
    import subprocess
    from pathlib import Path

    import granmix
    from granmix.io import provenance, source_revision

    root = Path(granmix.__file__).resolve().parents[2]
    if not (root / ".git").exists():  # an installed copy: nothing to name
        assert source_revision() == "" and "granmix_revision" not in provenance()
        return
    head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=root, capture_output=True,
                          text=True, check=True).stdout.strip()
    revision = provenance()["granmix_revision"]
    assert head.startswith(revision.removesuffix("-dirty"))
