#!/usr/bin/env python3
"""colorvol view's frames over HTTP, as the page asks for them: full frames at new views, coarse
frames while a drag moves the view, a full frame after the opacity changes, how soon a render in
flight gives way to a newer request, and a flood of 200 changes. Reports medians of the server's
own time per frame (X-Colorvol-Milliseconds: rendering and PNG) and of the round trip, and the
server's peak RSS.

    /usr/bin/python3 Testing/Benchmarks/colorvol_view_benchmark.py --tool build/Examples/colorvol/colorvol \\
        --size 980x677 -- ../shared/data/vhp-head --spacing 1.32,1.32,5 --direction 1,-1,-1 --tf luv-dot18

Not a test: numbers go to docs/performance.md.
"""

import argparse
import http.client
import math
import statistics
import subprocess
import threading
import time
import urllib.parse


class Server:
    def __init__(self, tool, args):
        self.process = subprocess.Popen([tool, "view"] + args + ["--port", "0", "--quiet"], stdout=subprocess.PIPE,
                                        stderr=subprocess.DEVNULL, text=True)
        line = self.process.stdout.readline()
        if "http://" not in line:
            raise SystemExit("colorvol view did not start: %r" % line)
        url = urllib.parse.urlparse(line.split()[2])
        self.host, self.port = url.hostname, url.port

    def get(self, path, params):
        connection = http.client.HTTPConnection(self.host, self.port, timeout=600)
        start = time.perf_counter()
        connection.request("GET", path + "?" + urllib.parse.urlencode(params))
        response = connection.getresponse()
        response.read()
        wall = 1e3 * (time.perf_counter() - start)
        connection.close()
        return response.status, float(response.getheader("X-Colorvol-Milliseconds") or "nan"), wall, \
            response.getheader("X-Colorvol-Size")

    def peak_rss_mb(self):
        with open("/proc/%d/status" % self.process.pid) as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 1024.0
        return float("nan")

    def stop(self):
        self.process.terminate()
        self.process.wait()


def view(azimuth, elevation=0.25):
    c = math.cos(elevation)
    return "%.5f,%.5f,%.5f" % (-c * math.cos(azimuth), c * math.sin(azimuth), -math.sin(elevation))


def report(name, samples):
    server = [s[1] for s in samples if s[0] == 200]
    wall = [s[2] for s in samples if s[0] == 200]
    size = next((s[3] for s in samples if s[0] == 200), "-")
    print("| %s | %s | %d | %.1f ms | %.1f ms |" % (name, size, len(server), statistics.median(server),
                                                   statistics.median(wall)), flush=True)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--tool", required=True)
    parser.add_argument("--size", default="980x677")
    parser.add_argument("--frames", type=int, default=12)
    parser.add_argument("view_args", nargs=argparse.REMAINDER)
    a = parser.parse_args()
    args = [x for x in a.view_args if x != "--"]
    tf = args[args.index("--tf") + 1] if "--tf" in args else "luv-grad"
    server = Server(a.tool, args)
    base = {"tf": tf, "size": a.size, "up": "0,0,1"}
    try:
        start = time.perf_counter()
        first = server.get("/render", dict(base, view=view(0.0)))
        print("first frame (opacity, records, rendering, PNG): %.0f ms server, %.0f ms after start"
              % (first[1], 1e3 * (time.perf_counter() - start)))
        print("| frames | size | n | server, median | round trip, median |")
        print("|---|---|---|---|---|")
        report("full, along an axis (left)", [server.get("/render", dict(base, view="-1,0,0", zoom=z))
                                             for z in (1.0, 1.01, 1.02, 1.03, 1.04, 1.05)])
        report("full, oblique, a new view each", [server.get("/render", dict(base, view=view(0.3 + 0.2 * k)))
                                                  for k in range(a.frames)])
        coarse = [server.get("/render", dict(base, view=view(0.02 * k), quality="coarse")) for k in range(40)]
        report("coarse (while dragging), oblique", coarse[10:])  # after its size adapted
        tfs = ["luv-grad", tf, "L"]
        report("full after the opacity changed", [server.get("/render", dict(base, view=view(0.4), tf=tfs[k % 3]))
                                                  for k in range(6)])
        # A slow render in flight, then a coarse frame: how long the coarse one waits.
        waits = []
        for k in range(3):
            slow = dict(base, view=view(1.0 + k), size="2048x2048", shadows="on")
            t = threading.Thread(target=server.get, args=("/render", slow))
            t.start()
            time.sleep(0.5)
            waits.append(server.get("/render", dict(base, view=view(0.1 * k), quality="coarse")))
            t.join()
        report("coarse, cancelling a 2048^2 render with shadows", waits)
        # 200 rapid changes from 8 clients, then one frame.
        statuses = []

        def client(c):
            for i in range(25):
                statuses.append(server.get("/render", dict(base, view=view(0.01 * (25 * c + i))))[0])

        start = time.perf_counter()
        threads = [threading.Thread(target=client, args=(c,)) for c in range(8)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        flood = 1e3 * (time.perf_counter() - start)
        after = server.get("/render", dict(base, view=view(2.0)))
        print("flood: 200 changes in %.0f ms (%d rendered, %d superseded); the next frame %.0f ms server, "
              "%.0f ms round trip" % (flood, statuses.count(200), statuses.count(409), after[1], after[2]))
        print("server peak RSS: %.0f MB" % server.peak_rss_mb())
    finally:
        server.stop()


if __name__ == "__main__":
    main()
