"""What colorvol view's tests share: the tool, a server started on a volume, and requests to it."""

import http.client
import os
import subprocess
import sys
import threading
import urllib.parse

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "Python"))


def tool_path():
    path = os.environ.get("COLORVOL_TOOL")
    if not path or not os.path.exists(path):
        pytest.skip("COLORVOL_TOOL is not set (run the tests through CTest)")
    return path


def head_stack():
    """The Visible Human head stack and its geometry options, or None when the data is absent."""
    path = os.path.join(os.environ.get("COLORVOL_SHARED_DATA_DIR", ""), "vhp-head")
    if not os.path.exists(os.path.join(path, "1020.jpg")):
        return None
    return [path, "--direction", "1,-1,-1", "--spacing", "1.32,1.32,5"]


class Server:
    """colorvol view on a volume, on a free port of 127.0.0.1; stopped by stop()."""

    def __init__(self, *args):
        self.args = [tool_path(), "view"] + [str(a) for a in args] + ["--port", "0", "--quiet"]
        self.process = subprocess.Popen(self.args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        line = self.process.stdout.readline()
        if not line.startswith("colorvol view: http://"):
            self.process.kill()
            raise AssertionError("colorvol view did not start: %r %s" % (line, self.process.stderr.read()))
        self.url = line.split()[2]
        parsed = urllib.parse.urlparse(self.url)
        self.host, self.port = parsed.hostname, parsed.port
        # Drain standard error so that the server never blocks on it.
        self.stderr = []
        threading.Thread(target=lambda: self.stderr.extend(self.process.stderr), daemon=True).start()

    def request(self, path, params=None, headers=None, method="GET", body=None, timeout=120):
        """(status, headers, body bytes) of one request on its own connection."""
        if params is not None:
            path += "?" + urllib.parse.urlencode(params, doseq=True)
        connection = http.client.HTTPConnection(self.host, self.port, timeout=timeout)
        try:
            connection.request(method, path, body=body, headers=headers or {})
            response = connection.getresponse()
            return response.status, dict(response.getheaders()), response.read()
        finally:
            connection.close()

    def alive(self):
        return self.process.poll() is None and self.request("/info")[0] == 200

    def rss_kib(self, field="VmRSS"):
        with open("/proc/%d/status" % self.process.pid) as f:
            for line in f:
                if line.startswith(field + ":"):
                    return int(line.split()[1])
        raise AssertionError("no %s for the server" % field)

    def stop(self):
        self.process.terminate()
        try:
            self.process.wait(10)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
        self.process.stdout.close()


@pytest.fixture
def start_server():
    started = []

    def start(*args):
        server = Server(*args)
        started.append(server)
        return server

    yield start
    for server in started:
        server.stop()


def run_command(line, folder):
    """Runs a copied `colorvol render ...` line (the tool in place of `colorvol`) in \a folder; returns
    the PNG it wrote."""
    import shlex

    args = shlex.split(line)
    assert args[:2] == ["colorvol", "render"], line
    out = args[args.index("-o") + 1]
    result = subprocess.run([tool_path()] + args[1:] + ["--quiet"], cwd=folder, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    with open(os.path.join(folder, out), "rb") as f:
        return f.read()
