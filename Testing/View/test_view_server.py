"""colorvol view's server: its frames are the PNGs its copied command writes, bad parameters get
400 and one line while it stays up, only its own Host and Origin are served, no file outside its
page, a newer request cancels the render in flight, and a flood of requests leaves it answering."""

import io
import json
import os
import re
import socket
import threading
import time

import numpy as np
import pytest
from PIL import Image

from conftest import run_command, tool_path

PHANTOM = "phantom:96x80x48"


def pixels(png):
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGBA"), dtype=np.int16)


def oblique(**extra):
    p = {"tf": "luv-dot18", "view": "-0.8,0.5,0.33", "up": "0,0,1", "size": "160x120"}
    p.update(extra)
    return p


SCENES = [
    oblique(),
    oblique(tf="luv-grad", exponent="2", shading="off", zoom="1.3"),
    oblique(tf="L", scale="0.6", background="30,60,200", **{"background-tolerance": "20"}, perspective="on"),
    oblique(crop="10,5,4,80,70,40", clip="48,40,24,0.6,0.8,0", **{"sample-distance": "0.5"}),
    oblique(view="0,0,-1", up="0,-1,0", shadows="on", background="none"),
]


@pytest.fixture
def phantom_server(start_server):
    return start_server(PHANTOM)


def test_page_is_served_whole_from_the_tool(phantom_server):
    status, headers, html = phantom_server.request("/")
    assert status == 200 and headers["Content-Type"].startswith("text/html")
    assert b'src="/view.js"' in html and b'href="/view.css"' in html
    for path, kind in (("/view.js", "text/javascript"), ("/view.css", "text/css")):
        status, headers, body = phantom_server.request(path)
        assert status == 200 and headers["Content-Type"].startswith(kind) and len(body) > 500
        # Offline: nothing the page loads comes from elsewhere.
        assert not re.search(rb"https?://", body), path
    assert not re.search(rb"https?://", html)
    info = json.loads(phantom_server.request("/info")[2])
    assert info["size"] == [96, 80, 48] and info["input"] == PHANTOM
    assert len(info["transferFunctions"]) == 11 and info["first"]["view"] == [-1, 0, 0]


@pytest.mark.parametrize("scene", range(len(SCENES)))
def test_full_frame_is_the_png_of_its_command(phantom_server, tmp_path, scene):
    p = SCENES[scene]
    status, headers, png = phantom_server.request("/render", p)
    assert status == 200, png
    assert headers["Content-Type"] == "image/png" and headers["X-Colorvol-Size"] == p["size"]
    status, _, line = phantom_server.request("/command", p)
    assert status == 200
    written = run_command(line.decode().strip(), tmp_path)
    assert written == png  # the same bytes
    image = pixels(png)
    assert image.shape == (120, 160, 4) and image[..., 3].max() > 100
    # Negative control: another scene's frame is another picture.
    other = phantom_server.request("/render", SCENES[(scene + 1) % len(SCENES)])[2]
    assert np.abs(pixels(other) - image).mean() > 1.0


def test_coarse_frame_has_fewer_pixels_of_the_same_view(phantom_server):
    full = pixels(phantom_server.request("/render", oblique(size="320x240"))[2])
    status, headers, png = phantom_server.request("/render", dict(oblique(size="320x240"), quality="coarse"))
    assert status == 200
    w, h = map(int, headers["X-Colorvol-Size"].split("x"))
    coarse = pixels(png)
    assert coarse.shape == (h, w, 4) and w < 320 and h < 240 and abs(w / h - 320 / 240) < 0.05
    # The same view: the full frame reduced to the coarse size is close to it; another view is not.
    reduced = np.asarray(Image.fromarray(full.astype(np.uint8)).resize((w, h), Image.BOX), dtype=np.int16)
    other = pixels(phantom_server.request("/render", dict(oblique(size="320x240", view="0.8,0.5,-0.33"),
                                                          quality="coarse"))[2])
    assert np.abs(reduced - coarse).mean() < 0.5 * np.abs(other - coarse).mean()


def test_opacity_is_computed_only_when_its_options_change(phantom_server):
    def updates(**extra):
        status, headers, body = phantom_server.request("/render", oblique(**extra))
        assert status == 200, body
        return int(headers["X-Colorvol-Opacity-Updates"])

    first = updates()
    assert first >= 1
    # Camera, size, lighting, sampling and cut-aways: the opacity held is used again.
    for extra in ({"view": "0.3,0.9,0.2"}, {"zoom": "1.7"}, {"size": "64x48"}, {"shading": "off"},
                  {"shadows": "on"}, {"sample-distance": "0.5"}, {"perspective": "on"},
                  {"crop": "5,5,5,60,60,30"}, {"clip": "48,40,24,0,0,1"}):
        assert updates(**extra) == first, extra
    # Its own options: computed again, once each.
    assert updates(exponent="2") == first + 1
    assert updates(exponent="2", view="0,1,0") == first + 1
    assert updates(tf="L") == first + 2
    assert updates(background="none", tf="L") == first + 3
    assert updates(background="none", tf="L", **{"background-tolerance": "30"}) == first + 4


BAD = [
    ({"tf": "bogus"}, "--tf expects one of"),
    ({"scale": "-1"}, "--scale"),
    ({"exponent": "0"}, "--exponent"),
    ({"view": "0,0,0"}, "ViewDirection"),
    ({"view": "1,2"}, "--view"),
    ({"size": "99999x99999"}, "size"),
    ({"size": "5000x5000"}, "pixels the server renders"),
    ({"size": "abc"}, "--size"),
    ({"crop": "1,2"}, "--crop"),
    ({"clip": "1,2,3,0,0,0"}, "clip"),
    ({"zoom": "nan"}, "--zoom"),
    ({"sample-distance": "0.000001"}, "SampleDistance"),
    ({"background": "300,0,0"}, "--background"),
    ({"background": "sample:0,0,1000,1000"}, "--background"),
    ({"shading": "maybe"}, "--shading"),
    ({"perspective": "sometimes"}, "perspective"),
    ({"colour": "red"}, "unknown parameter 'colour'"),
    ({"tf": "L' ; rm -rf /"}, "bad value"),
    ({"tf": "x" * 200}, "bad value"),
    ({"quality": "ultra"}, "quality"),
]


@pytest.mark.parametrize("case", range(len(BAD)))
def test_bad_parameter_gets_400_and_one_line(phantom_server, case, tmp_path):
    params, says = BAD[case]
    for path in ("/render", "/command", "/histogram"):
        if path != "/render" and "quality" in params:
            continue
        status, headers, body = phantom_server.request(path, params)
        text = body.decode()
        assert status == 400, (path, params, status, text)
        assert headers["Content-Type"].startswith("text/plain")
        assert text.endswith("\n") and "\n" not in text[:-1] and len(text) < 400, text
        assert says in text, text
    assert phantom_server.alive()
    assert_frame_is_its_command(phantom_server, oblique(), tmp_path)


def test_repeated_parameter_and_too_many_planes(phantom_server):
    status, _, body = phantom_server.request("/render?tf=L&tf=u")
    assert status == 400 and b"given 2 times" in body
    planes = [("clip", "48,40,%d,1,0,0" % (20 + k)) for k in range(7)]
    status, _, body = phantom_server.request("/render", planes)
    assert status == 400 and b"given 7 times" in body
    assert phantom_server.request("/render", planes[:6])[0] == 200


def raw_request(server, text):
    """The status line of a request sent as raw bytes (no client-side normalisation)."""
    with socket.create_connection((server.host, server.port), timeout=30) as s:
        s.sendall(text.encode("latin-1"))
        data = b""
        while b"\r\n" not in data:
            chunk = s.recv(4096)
            if not chunk:
                break
            data += chunk
    return data.split(b"\r\n", 1)[0].decode("latin-1")


def test_only_its_own_host_and_origin(phantom_server):
    s = phantom_server
    own = "127.0.0.1:%d" % s.port
    assert s.request("/info", headers={"Host": own})[0] == 200
    assert s.request("/info", headers={"Host": "localhost:%d" % s.port})[0] == 200
    for host in ("evil.example:%d" % s.port, "127.0.0.1:1", "attacker.127.0.0.1.nip.io:%d" % s.port, ""):
        status, _, body = s.request("/render", oblique(), headers={"Host": host})
        assert status == 403 and b"Host" in body, host
    assert s.request("/info", headers={"Origin": "http://" + own})[0] == 200
    for origin in ("http://evil.example", "null", "https://" + own, "http://localhost:1"):
        status, _, body = s.request("/render", oblique(), headers={"Origin": origin})
        assert status == 403 and b"another web page" in body, origin
    assert raw_request(s, "GET /info HTTP/1.0\r\n\r\n").split()[1] == "403"  # no Host at all
    assert s.alive()


def test_no_file_outside_its_page(phantom_server, tmp_path):
    s = phantom_server
    host = "Host: 127.0.0.1:%d\r\n" % s.port
    for path in ("/../../../../etc/passwd", "/%2e%2e/%2e%2e/etc/passwd", "/view.js/../../etc/passwd",
                 "/etc/passwd", "//etc/passwd", "/index.html", "/CMakeLists.txt", "/view.js%00.png"):
        status = raw_request(s, "GET %s HTTP/1.1\r\n%s\r\n" % (path, host)).split()[1]
        assert status in ("400", "404"), (path, status)
    status, _, body = s.request("/nothing")
    assert status == 404 and b"not found" in body
    assert s.request("/render", method="POST", body=b"x")[0] in (405, 413)
    assert s.request("/info", method="PUT", body=b"")[0] == 405
    # The request size is capped: a long query, a body.
    assert s.request("/render?tf=" + "L" * 20000)[0] in (400, 414)
    assert s.request("/info", method="GET", body=b"x" * 5000)[0] in (400, 413)
    assert s.alive()


def test_listens_on_loopback_only(phantom_server):
    listening = []
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        if os.path.exists(table):
            with open(table) as f:
                for line in f.readlines()[1:]:
                    local, state = line.split()[1], line.split()[3]
                    address, port = local.split(":")
                    if int(port, 16) == phantom_server.port and state == "0A":  # LISTEN
                        listening.append(address)
    assert listening == ["0100007F"], listening  # 127.0.0.1 only


def assert_frame_is_its_command(server, params, folder):
    status, _, png = server.request("/render", params)
    assert status == 200, png
    line = server.request("/command", params)[2].decode().strip()
    assert run_command(line, folder) == png, "the frame is not its command's PNG"


def test_newer_request_cancels_the_render_in_flight(start_server, tmp_path):
    s = start_server(PHANTOM)
    slow = oblique(size="2048x2048", shadows="on", **{"sample-distance": "0.2"})
    answers = {}

    def first():
        answers["slow"] = s.request("/render", slow)

    thread = threading.Thread(target=first)
    thread.start()
    time.sleep(1.0)
    quick = s.request("/render", oblique())
    thread.join()
    assert quick[0] == 200
    assert answers["slow"][0] == 409 and b"superseded" in answers["slow"][2]
    # The same slow scene, not cancelled, renders (so the 409 above was the cancel), and frames
    # after a cancelled render are their command's (an aborted update must not leave it stuck).
    assert s.request("/render", dict(slow, size="256x256"))[0] == 200
    assert_frame_is_its_command(s, oblique(view="0.2,0.9,0.4"), tmp_path)


@pytest.mark.parametrize("tf", ["luv-dot18", "L"])
def test_an_opacity_cut_short_is_computed_again(start_server, tmp_path, tf):
    # A new opacity (here a new exponent) for a volume held whole takes most of a frame; a request
    # with the same opacity that comes meanwhile aborts it half-way and computes it again (the
    # opacity filter's updates count 2 for the two requests, where an opacity already done counts
    # 1), and its frame is its command's PNG. Delays from short to long until one lands in the
    # opacity computation. Eq. 18 runs in one pass, L through a mini-pipeline (the server crashed
    # on the update after its abort until the filter reset its mini-pipeline).
    s = start_server("phantom:320x320x256", "--specimen", "off")
    size = {"size": "96x96"}
    status, headers, _ = s.request("/render", oblique(tf=tf, **size))
    assert status == 200
    updates = int(headers["X-Colorvol-Opacity-Updates"])
    cut_short = None
    for k, delay in enumerate([0.02, 0.05, 0.1, 0.2, 0.02, 0.05, 0.1, 0.2]):
        p = oblique(tf=tf, exponent="%.2f" % (1.5 + 0.1 * k), **size)
        answers = {}
        thread = threading.Thread(target=lambda: answers.update(first=s.request("/render", p)))
        thread.start()
        time.sleep(delay)
        second = dict(p, view="0.2,0.9,0.4")
        status, headers, png = s.request("/render", second)
        thread.join()
        assert status == 200, png
        now = int(headers["X-Colorvol-Opacity-Updates"])
        if answers["first"][0] == 409 and now == updates + 2:
            cut_short = second
            break
        updates = now
    assert cut_short is not None, "no request landed in an opacity computation"
    assert_frame_is_its_command(s, cut_short, tmp_path)


@pytest.mark.parametrize("bricked", [False, True])
def test_flood_of_changes_leaves_the_server_answering(start_server, tmp_path, bricked):
    # Bricked: a volume whose records (about 8 bytes a voxel) are over the budget.
    budget_mib = 48 if bricked else 256
    s = start_server("phantom:256x224x160", "--memory-budget", "%dM" % budget_mib,
                     *(["--brick-size", "32"] if bricked else []))
    baseline = s.request("/render", oblique(size="320x240"))
    assert baseline[0] == 200
    frame_ms = float(baseline[1]["X-Colorvol-Milliseconds"])
    rss_before = s.rss_kib()
    statuses = []
    lock = threading.Lock()

    def client(k):
        for i in range(25):
            angle = 0.05 * (k * 25 + i)
            p = oblique(size="320x240", view="%.4f,%.4f,0.3" % (np.cos(angle), np.sin(angle)),
                        tf=["luv-dot18", "luv-grad", "L"][i % 3])
            status = s.request("/render", p, timeout=300)[0]
            with lock:
                statuses.append(status)

    threads = [threading.Thread(target=client, args=(k,)) for k in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(statuses) == 200 and set(statuses) <= {200, 409}, sorted(set(statuses))
    assert statuses.count(409) > 0
    after = oblique(size="320x240", view="0.3,-0.9,0.2")
    status, headers, _ = s.request("/render", after)
    assert status == 200
    assert_frame_is_its_command(s, dict(after, zoom="1.2"), tmp_path)
    # The next frame takes a frame's time (its opacity is recomputed: the flood's last tf may differ).
    assert float(headers["X-Colorvol-Milliseconds"]) < 3.0 * frame_ms + 250.0
    # Memory stays within the budget: the bricks of each new opacity replace the old ones (no
    # second budget's worth, the peak included).
    assert s.rss_kib("VmHWM") - rss_before < budget_mib * 1024, (s.rss_kib("VmHWM"), rss_before)


def opacity_volume(tmp_path, *options):
    import metaimage

    out = tmp_path / "opacity.mha"
    import subprocess

    result = subprocess.run([tool_path(), "opacity", PHANTOM, "-o", str(out), "--quiet"] + list(options),
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    return metaimage.read(str(out))[0]


@pytest.mark.parametrize("options", [("luv-dot18", "0.025", "1"), ("L", "0.5", "2")])
def test_histogram_counts_the_opacity_volume(phantom_server, tmp_path, options):
    tf, scale, exponent = options
    h = json.loads(phantom_server.request("/histogram", {"tf": tf, "scale": scale, "exponent": exponent})[2])
    opacity = opacity_volume(tmp_path, "--tf", tf, "--scale", scale, "--exponent", exponent).ravel()
    inside = opacity[opacity > 0]
    expected = np.bincount(np.minimum(63, (inside.astype(np.float64) * 64).astype(np.int64)), minlength=64)
    assert h["transparent"] == int((opacity <= 0).sum()) and h["sampled"] is False
    assert h["bins"] == expected.tolist()
    # Negative control: another exponent moves the counts.
    other = json.loads(phantom_server.request("/histogram", {"tf": tf, "scale": scale, "exponent": "3"})[2])
    assert other["bins"] != h["bins"]


def test_bricked_volume_frames_and_sampled_histogram(start_server, tmp_path):
    s = start_server("phantom:160x144x128", "--memory-budget", "8M", "--brick-size", "32")
    for p in (oblique(), oblique(view="0,1,0", crop="20,20,20,150,130,100")):
        status, _, png = s.request("/render", p)
        assert status == 200, png
        line = s.request("/command", p)[2].decode().strip()
        assert "--memory-budget 8M --brick-size 32" in line
        assert run_command(line, tmp_path) == png
    h = json.loads(s.request("/histogram", {"tf": "luv-dot18"})[2])
    assert h["sampled"] is True and h["transparent"] + sum(h["bins"]) == 160 * 144 * 8


def test_other_address_accepts_address_literals_not_names(start_server):
    s = start_server(PHANTOM, "--host", "0.0.0.0")
    for host, status in (("127.0.0.1", 200), ("10.1.2.3", 200), ("[fe80::1]", 200), ("localhost", 200),
                         ("evil.example", 403), ("10.1.2.3.evil.example", 403)):
        assert s.request("/info", headers={"Host": "%s:%d" % (host, s.port)})[0] == status, host


def run_view(*args, timeout=60):
    import subprocess

    return subprocess.run([tool_path(), "view"] + list(args), capture_output=True, text=True, timeout=timeout)


def test_command_line_errors_are_one_line():
    for args, code, says in ((["phantom:8x8x8", "--port", "99999"], 2, "--port"),
                             (["phantom:8x8x8", "--max-size", "3"], 2, "--max-size"),
                             (["phantom:8x8x8", "--bogus"], 2, "unknown option"),
                             (["/nonexistent/volume.mha"], 1, "/nonexistent/volume.mha"),
                             (["phantom:8x8x8", "--tf", "nope"], 2, "--tf"),
                             (["phantom:8x8x8", "--host", "192.0.2.1", "--port", "0"], 1, "cannot listen on 192.0.2.1"),
                             (["phantom:8x8x8", "--host", "nosuch.invalid"], 1, "--host 'nosuch.invalid' does not")):
        result = run_view(*args)
        assert result.returncode == code, (args, result.returncode, result.stderr)
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1 and says in lines[0], (args, result.stderr)
    assert "usage: colorvol view IN" in run_view("--help").stdout


def test_port_in_use_is_one_line(start_server):
    s = start_server(PHANTOM)
    result = run_view(PHANTOM, "--port", str(s.port))
    assert result.returncode == 1 and result.stderr.count("\n") == 1
    assert "cannot listen on 127.0.0.1:%d" % s.port in result.stderr
