#!/usr/bin/env python3
"""colorvol.dask on a dask.distributed LocalCluster of this machine: the phantom written to a
zarr store slab by slab (never whole in memory), then rendered from the store by 1 and 2 worker
processes (one thread each, ITK's filters on one thread: the workers are the parallelism), eq. 18 opacity with the blue medium suppressed, shading on, from
the left. Reports the median wall time of the renders per worker count, their ratio, and each
worker's peak RSS; writes the last image as PNG.

    PYTHONPATH=build/Wrapping/Python /usr/bin/python3 Testing/Benchmarks/colorvol_dask_benchmark.py \\
        --size 512x512x256 --brick 64 --workers 1,2 --repeat 3 --store /tmp/phantom.zarr --out out/dask

Not a test: numbers go to docs/performance.md.
"""

import argparse
import json
import os
import resource
import statistics
import sys
import time

import colorvol
import colorvol.dask as cdask


def write_store(path, size, brick):
    import zarr

    w, h, d = size
    marker = os.path.join(path, ".colorvol-size")
    if os.path.exists(marker) and open(marker).read() == "%dx%dx%d/%d" % (w, h, d, brick):
        return 0.0
    start = time.perf_counter()
    store = zarr.open(path, mode="w", shape=(d, h, w, 3), chunks=cdask.brick_chunks(brick), dtype="u1")
    for z in range(0, d, brick):  # one slab of bricks at a time: the store is never whole in memory
        slab = colorvol.read_slices("phantom:%dx%dx%d" % (w, h, d), slices=(z, min(d, z + brick) - 1))
        store[z : z + slab.shape[0]] = slab.array
    with open(marker, "w") as f:
        f.write("%dx%dx%d/%d" % (w, h, d, brick))
    return time.perf_counter() - start


def peak_rss_mib():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--size", default="512x512x256", help="phantom WxHxD (2048x1216x1871: the Visible Male)")
    parser.add_argument("--brick", type=int, default=64)
    parser.add_argument("--workers", default="1,2")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--image", type=int, default=1024)
    parser.add_argument("--view", default="left")
    parser.add_argument("--itk-threads", type=int, default=1, help="ITK threads per worker (workers are the unit here)")
    parser.add_argument("--store", required=True)
    parser.add_argument("--out", required=True)
    args = parser.parse_args()
    import dask.array as da
    import distributed

    size = tuple(int(v) for v in args.size.split("x"))
    os.makedirs(args.out, exist_ok=True)
    written = write_store(args.store, size, args.brick)
    if written:
        print("wrote %s (%s) in %.1f s" % (args.store, args.size, written), flush=True)
    results = {"size": args.size, "brick": args.brick, "image": args.image, "view": args.view, "write_s": written, "runs": {}}
    for n in [int(v) for v in args.workers.split(",")]:
        with distributed.LocalCluster(
            n_workers=n, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None, silence_logs=40
        ) as cluster, distributed.Client(cluster) as client:
            client.run(colorvol.set_number_of_threads, args.itk_threads)
            times = []
            for _ in range(args.repeat):
                darr = da.from_zarr(args.store)
                start = time.perf_counter()
                image = client.compute(
                    cdask.render(
                        darr,
                        tf="luv-dot18",
                        background_color="blue",
                        spacing=(1.0, 1.0, 1.0),
                        brick=args.brick,
                        size=args.image,
                        view=args.view,
                        compute=False,
                    )
                ).result()
                times.append(time.perf_counter() - start)
            rss = sorted(client.run(peak_rss_mib).values())
            colorvol.write_rendering(image, os.path.join(args.out, "dask_%s_%dworkers.png" % (args.size, n)))
            results["runs"][n] = {"times_s": times, "median_s": statistics.median(times), "peak_rss_mib": rss}
            print(
                "%d worker(s): median %.2f s of %s, peak RSS per worker %s MiB, client %.0f MiB"
                % (n, statistics.median(times), ["%.2f" % t for t in times], ["%.0f" % r for r in rss], peak_rss_mib()),
                flush=True,
            )
    counts = sorted(results["runs"])
    if len(counts) >= 2:
        a, b = counts[0], counts[-1]
        ratio = results["runs"][b]["median_s"] / results["runs"][a]["median_s"]
        results["ratio"] = ratio
        print("time with %d workers / with %d: %.2f" % (b, a, ratio))
    with open(os.path.join(args.out, "dask_%s.json" % args.size), "w") as f:
        json.dump(results, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
