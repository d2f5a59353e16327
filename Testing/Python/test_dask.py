"""colorvol.dask: the opacity of any chunking bit for bit, renderings brick by brick within the
stated bounds of the in-memory rendering, zarr stores, a dask.distributed cluster of three worker
processes, and a worker killed in the middle of a render."""

import os
import signal
import time

import numpy
import pytest

import dask.array as da

import colorvol
import colorvol.dask as cdask


@pytest.fixture(scope="module")
def volume():
    return colorvol.phantom((70, 52, 36), spacing=(1.0, 1.0, 1.5), seed=9)


@pytest.mark.parametrize("chunks", [(16, 16, 16, 3), (7, 9, 11, 3), (36, 52, 70, 3), (1, 5, 3, 3), (5, 52, 2, 1)])
@pytest.mark.parametrize("tf", ["L", "v", "rgb-grad", "luv-grad", "rgb-dot16", "luv-dot17", "luv-dot18"])
def test_the_opacity_of_any_chunking_is_the_in_memory_opacity(volume, chunks, tf):
    # Chunks thinner than the halo (1 or 2 voxels) on a corner of the volume (thousands of tasks).
    rgb = volume.array[:6, :20, :24] if min(chunks[:3]) < 3 else volume.array
    darr = da.from_array(rgb, chunks=chunks)
    expected = colorvol.opacity(rgb, tf=tf, background=(40, 80, 185), background_tolerance=20)
    got = cdask.opacity(darr, tf=tf, background=(40, 80, 185), background_tolerance=20).compute(scheduler="threads")
    assert got.dtype == numpy.float32
    numpy.testing.assert_array_equal(got, expected)


@pytest.mark.parametrize("dtype", [numpy.uint16, numpy.float32])
def test_16bit_and_float_chunks(volume, dtype):
    rgb = volume.array.astype(dtype) * (257 if dtype == numpy.uint16 else numpy.float32(1 / 255))
    got = cdask.opacity(da.from_array(rgb, chunks=(9, 20, 13, 3)), tf="luv-dot18").compute()
    numpy.testing.assert_array_equal(got, colorvol.opacity(rgb, tf="luv-dot18"))


def test_a_halo_too_small_would_be_caught(volume, monkeypatch):
    # Negative control: with one voxel of overlap the dot products differ at the chunk faces.
    monkeypatch.setattr(cdask, "halo", lambda tf: 1)
    got = cdask.opacity(da.from_array(volume.array, chunks=(9, 20, 13, 3)), tf="luv-dot18").compute()
    assert not numpy.array_equal(got, colorvol.opacity(volume, tf="luv-dot18"))


SCENES = [
    dict(view="left"),
    dict(view=(0.3, 1, 0.4)),
    dict(view="anterior", perspective=True),
    dict(view="superior", shading=False, sample_distance=0.5),
    dict(view=(1, 1, 1), crop=(6, 4, 3, 60, 45, 30)),
]


@pytest.mark.parametrize("scene", SCENES)
def test_a_render_in_bricks_is_the_in_memory_render_within_its_bounds(volume, scene):
    # The partials' over operator rounds differently from one ray's compositing: within 1e-5
    # with early termination off; each brick's rays stop on their own: within 1 - 0.99 with it.
    darr = da.from_array(volume.array, chunks=(16, 16, 16, 3))
    alpha = colorvol.opacity(volume, tf="luv-dot18")
    for threshold, bound in ((1.0, 1e-5), (0.99, 0.01 + 1e-5)):
        expected = colorvol.render(volume, alpha, size=96, early_termination=threshold, **scene)
        got = cdask.render(darr, tf="luv-dot18", spacing=volume.spacing, brick=16, size=96, early_termination=threshold, **scene)
        assert got.shape == (96, 96, 4) and got.dtype == numpy.float32
        assert numpy.abs(got - expected).max() <= bound, (scene, threshold, numpy.abs(got - expected).max())
        assert got[..., 3].max() > 0.5


def test_parts_in_the_wrong_order_are_caught(volume, monkeypatch):
    from colorvol import _colorvol

    darr = da.from_array(volume.array, chunks=(16, 16, 16, 3))
    expected = colorvol.render(volume, colorvol.opacity(volume), size=64, early_termination=1.0, view=(0.3, 1, 0.4))
    plan = _colorvol.render_plan
    monkeypatch.setattr(_colorvol, "render_plan", lambda *a: list(reversed(plan(*a))))
    got = cdask.render(darr, spacing=volume.spacing, brick=16, size=64, early_termination=1.0, view=(0.3, 1, 0.4))
    assert numpy.abs(got - expected).max() > 0.05


def test_a_zarr_store_renders_chunk_by_chunk(tmp_path, volume):
    zarr = pytest.importorskip("zarr")
    store = zarr.open(str(tmp_path / "phantom.zarr"), mode="w", shape=volume.shape, chunks=cdask.brick_chunks(16), dtype="u1")
    for z in range(0, volume.shape[0], 16):  # written slab by slab, as a volume no machine holds
        store[z : z + 16] = volume.array[z : z + 16]
    darr = da.from_zarr(str(tmp_path / "phantom.zarr"))
    assert darr.chunks[0][0] == 16
    got = cdask.render(darr, spacing=volume.spacing, brick=16, size=64, early_termination=1.0)
    expected = colorvol.render(volume, colorvol.opacity(volume), size=64, early_termination=1.0)
    assert numpy.abs(got - expected).max() <= 1e-5


@pytest.fixture(scope="module")
def cluster():
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(
        n_workers=3, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None, silence_logs=40
    )
    client = distributed.Client(cluster)
    yield client
    client.close()
    cluster.close()


def test_a_distributed_cluster_gives_the_threaded_image(volume, cluster):
    darr = da.from_array(volume.array, chunks=(16, 16, 16, 3))
    local = cdask.render(darr, spacing=volume.spacing, brick=16, size=64, view=(0.3, 1, 0.4))
    assert len(cluster.scheduler_info()["workers"]) == 3
    image = cdask.render(darr, spacing=volume.spacing, brick=16, size=64, view=(0.3, 1, 0.4), compute=False)
    got = cluster.compute(image).result()
    numpy.testing.assert_array_equal(got, local)  # the same tasks, the same tree of over operations


def test_a_worker_killed_in_the_middle_of_a_render_still_gives_the_image(cluster):
    big = colorvol.phantom((112, 96, 64), spacing=(1.0, 1.0, 1.0), seed=4)
    darr = da.from_array(big.array, chunks=(16, 16, 16, 3))
    expected = cdask.render(darr, brick=16, size=96, view=(0.4, 1, 0.3))
    image = cdask.render(darr, brick=16, size=96, view=(0.4, 1, 0.3), compute=False)
    future = cluster.compute(image)
    pids = cluster.run(os.getpid)
    deadline = time.time() + 60
    while not any(cluster.processing().values()) and time.time() < deadline:
        time.sleep(0.01)
    assert not future.done(), "the render ended before a worker could be killed"
    victim = sorted(pids)[0]
    os.kill(pids[victim], signal.SIGKILL)  # its tasks and results are lost; the nanny restarts it
    got = future.result(timeout=300)
    numpy.testing.assert_array_equal(got, expected)


def test_bad_input_raises(volume):
    darr = da.from_array(volume.array, chunks=(16, 16, 16, 3))
    with pytest.raises(TypeError, match="takes uint8 RGB"):
        cdask.render(darr.astype(numpy.float32), brick=16)
    with pytest.raises(ValueError, match="cannot render shadows"):
        cdask.render(darr, brick=16, shadows=True)
    with pytest.raises(ValueError, match="needs the whole volume"):
        cdask.opacity(darr, background="medium")
    with pytest.raises(ValueError, match="--tf expects one of"):
        cdask.opacity(darr, tf="nope")
    with pytest.raises(ValueError, match=r"shape \(z, y, x, 3\)"):
        cdask.opacity(darr[..., 0])
    with pytest.raises(ValueError, match="--brick-size expects a multiple of 8"):
        cdask.render(darr, brick=12)
