/*=========================================================================
 *
 *  colorvol view: explore a volume in the browser. A local HTTP server (cpp-httplib) serves one
 *  page, built into the tool, and renders the frames it asks for through one ViewSession.
 *
 *=========================================================================*/
#include "colorvolCommands.h"
#include "colorvolInput.h"
#include "colorvolViewPage.h"
#include "colorvolViewSession.h"

#include <httplib.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstring>
#include <iostream>
#include <set>
#include <netdb.h>
#include <sys/socket.h>
#include <unistd.h>
#if defined(__GLIBC__)
#  include <malloc.h>
#endif

namespace colorvol
{
const char * const ViewHelp = R"(usage: colorvol view IN [input options] [options]

Explore IN in the browser: a local HTTP server prints its URL and serves one page (everything
it needs comes from the tool: it works offline). Drag to rotate, wheel to zoom; the controls set
the transfer function, scale and exponent (beside the opacity's histogram), the background and
its tolerance, shading, shadows, sample distance, a crop box and a cut-away plane. "Copy command"
gives the colorvol render line that writes the view shown; "Save" downloads its PNG.

  --port N                 the port (default 8765; 0: any free one)
  --host H                 the address to listen on (default 127.0.0.1: this machine only;
                           another address lets other machines reach it)
  --max-size N             the largest frame, N x N pixels (default 2048)
  --tf, --scale, --exponent, --view, --up, --zoom, --shading, --shadows
                           the page's first state (as colorvol render takes them)
  --memory-budget SIZE, --brick-size N
                           as colorvol render: a volume larger than the budget renders brick
                           by brick, its bricks cached between frames
  --quiet                  no line per request

The server answers only requests whose Host (and Origin, when sent) name it, so that no other
web page can drive it; a bad parameter gets 400 and a line saying why. Ctrl-C stops it.
)";

namespace
{
const std::vector<std::string> ViewOptions = { "--port",     "--host",          "--max-size",  "--tf",   "--scale",
                                               "--exponent", "--view",          "--up",        "--zoom", "--shading",
                                               "--shadows",  "--memory-budget", "--brick-size" };
const std::vector<std::string> ViewFlags = { "--quiet" };

std::string
Lower(std::string s)
{
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}

/** Whether \a host (a Host header's host part) is a literal IPv4 or bracketed IPv6 address. */
bool
IsAddressLiteral(const std::string & host)
{
  if (host.size() > 2 && host.front() == '[' && host.back() == ']')
  {
    return host.find_first_not_of("0123456789abcdef:.", 1) == host.size() - 1;
  }
  return !host.empty() && host.find_first_not_of("0123456789.") == std::string::npos;
}

/** The Host values that name this server: localhost's names and, listening on another address,
 * that address, this machine's name and address literals (a DNS name that is not the machine's
 * is what a rebinding attack sends). */
struct HostCheck
{
  std::string port;
  std::set<std::string> names;
  bool anyAddressLiteral{ false };

  bool
  Accepts(const std::string & hostHeader) const
  {
    const std::string h = Lower(hostHeader);
    const auto colon = h.rfind(':');
    if (colon == std::string::npos || h.substr(colon + 1) != port ||
        (h.find(']') != std::string::npos && h.find(']') > colon))
    {
      return false;
    }
    const std::string name = h.substr(0, colon);
    return names.count(name) > 0 || (anyAddressLiteral && IsAddressLiteral(name));
  }
};

void
Answer(httplib::Response & res, int status, const std::string & line)
{
  res.status = status;
  res.set_content(line + "\n", "text/plain; charset=utf-8");
}

ViewParameters
RenderParameters(const httplib::Request & req)
{
  ViewParameters p;
  for (const auto & kv : req.params)
  {
    if (kv.first != "quality")
    {
      p.insert(kv);
    }
  }
  return p;
}

/** Runs \a work, answering what it throws: 400 for a bad request, 409 superseded, 500 else. */
template <typename TWork>
void
Guarded(httplib::Response & res, TWork && work)
{
  try
  {
    work();
  }
  catch (const BadRequest & e)
  {
    Answer(res, 400, e.what());
  }
  catch (const Superseded & e)
  {
    Answer(res, 409, e.what());
  }
  catch (const std::exception & e)
  {
    std::string what = e.what();
    std::replace(what.begin(), what.end(), '\n', ' ');
    Answer(res, 500, what);
  }
}
/** The checks every request passes before its route (pre-routing): its Host and Origin name this
 * server, GET only, no body. */
void
GuardRequests(httplib::Server & server, const HostCheck & hosts)
{
  server.set_pre_routing_handler([&hosts](const httplib::Request & req, httplib::Response & res) {
    static const std::string scheme = "http://";
    res.set_header("Cache-Control", "no-store");
    res.set_header("X-Content-Type-Options", "nosniff");
    if (!hosts.Accepts(req.get_header_value("Host")))
    {
      Answer(res, 403, "refused: the Host header does not name this server");
      return httplib::Server::HandlerResponse::Handled;
    }
    if (req.has_header("Origin") && !(Lower(req.get_header_value("Origin")).rfind(scheme, 0) == 0 &&
                                      hosts.Accepts(req.get_header_value("Origin").substr(scheme.size()))))
    {
      Answer(res,
             403,
             "refused: the request comes from another web page (Origin " +
               req.get_header_value("Origin").substr(0, 80) + ")");
      return httplib::Server::HandlerResponse::Handled;
    }
    if (req.method != "GET" && req.method != "HEAD")
    {
      Answer(res, 405, "only GET: the page's files, info, render, histogram and command");
      return httplib::Server::HandlerResponse::Handled;
    }
    if (!req.body.empty() || (req.has_header("Content-Length") && req.get_header_value("Content-Length") != "0") ||
        req.has_header("Transfer-Encoding"))
    {
      Answer(res, 413, "a GET request has no body");
      return httplib::Server::HandlerResponse::Handled;
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });
}

/** The page's files and the session's routes; every other path is 404 with one line. */
void
AddRoutes(httplib::Server & server, ViewSession & session, bool quiet)
{
  for (const auto & file : ViewPageFiles())
  {
    const ViewPageFile page = file;
    server.Get(file.path == "/index.html" ? "/" : file.path, [page](const httplib::Request &, httplib::Response & res) {
      res.set_header("Content-Security-Policy",
                     "default-src 'self'; img-src 'self' blob: data:; style-src 'self'; script-src 'self'");
      res.set_content(page.content, page.type);
    });
  }
  server.Get("/info", [&session](const httplib::Request &, httplib::Response & res) {
    Guarded(res, [&] { res.set_content(session.Info(), "application/json"); });
  });
  server.Get("/command", [&session](const httplib::Request & req, httplib::Response & res) {
    Guarded(res, [&] { res.set_content(session.Command(RenderParameters(req)) + "\n", "text/plain; charset=utf-8"); });
  });
  server.Get("/histogram", [&session](const httplib::Request & req, httplib::Response & res) {
    Guarded(res, [&] { res.set_content(session.Histogram(RenderParameters(req)), "application/json"); });
  });
  server.Get("/render", [&session, quiet](const httplib::Request & req, httplib::Response & res) {
    Guarded(res, [&] {
      const std::string quality = req.has_param("quality") ? req.get_param_value("quality") : "full";
      if (quality != "full" && quality != "coarse")
      {
        throw BadRequest("quality expects full or coarse, got '" + quality.substr(0, 40) + "'");
      }
      const ViewParameters p = RenderParameters(req);
      const auto frame = session.Render(p, quality == "coarse");
      res.set_header("X-Colorvol-Milliseconds", std::to_string(frame.milliseconds));
      res.set_header("X-Colorvol-Size", std::to_string(frame.width) + "x" + std::to_string(frame.height));
      res.set_header("X-Colorvol-Opacity-Changed", frame.opacityChanged ? "1" : "0");
      res.set_header("X-Colorvol-Opacity-Updates", std::to_string(frame.opacityRuns));
      res.set_content(std::string(frame.png.begin(), frame.png.end()), "image/png");
      if (!quiet)
      {
        std::cerr << "colorvol view: " << quality << " " << frame.width << "x" << frame.height << " frame in "
                  << long(frame.milliseconds) << " ms (rendering " << long(frame.renderMilliseconds) << " ms)\n";
      }
    });
  });
  server.set_error_handler([](const httplib::Request &, httplib::Response & res) {
    if (res.status == 404 && res.body.empty())
    {
      Answer(res, 404, "not found: the server serves its page, info, render, histogram and command only");
    }
  });
}

/** Binds \a server to \a host and \a port (0: any free port) and returns the Host values that name
 * it there; a host that does not resolve or a port taken is one Failure line. */
HostCheck
Bind(httplib::Server & server, const std::string & host, int port)
{
  // SO_REUSEADDR only (cpp-httplib's default adds SO_REUSEPORT, with which a second server on the
  // same port would share its connections instead of failing).
  server.set_socket_options([](int socket) {
    int yes = 1;
    ::setsockopt(socket, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
  });
  {
    addrinfo hints{};
    hints.ai_socktype = SOCK_STREAM;
    hints.ai_flags = AI_PASSIVE;
    addrinfo * found = nullptr;
    const int error = ::getaddrinfo(host.c_str(), nullptr, &hints, &found);
    if (error != 0)
    {
      throw Failure("--host '" + host + "' does not resolve: " + ::gai_strerror(error));
    }
    ::freeaddrinfo(found);
  }
  errno = 0;
  const int bound = port == 0 ? server.bind_to_any_port(host) : (server.bind_to_port(host, port) ? port : -1);
  if (bound < 0)
  {
    const int error = errno;
    throw Failure("cannot listen on " + host + (port == 0 ? " (any free port)" : ":" + std::to_string(port)) +
                  (error ? std::string(": ") + std::strerror(error) : std::string()));
  }
  HostCheck hosts;
  hosts.port = std::to_string(bound);
  hosts.names = { "127.0.0.1", "localhost", "[::1]" };
  const bool ipv6 = host.find(':') != std::string::npos;
  hosts.names.insert(Lower(ipv6 ? "[" + host + "]" : host));
  if (host != "127.0.0.1" && host != "localhost" && host != "::1")
  {
    char name[256] = {};
    if (::gethostname(name, sizeof(name) - 1) == 0)
    {
      hosts.names.insert(Lower(name));
    }
    hosts.anyAddressLiteral = host == "0.0.0.0" || host == "::";
  }
  return hosts;
}
} // namespace

int
View(int argc, char * argv[])
{
  Arguments a;
  if (!ParseInputCommand(argc, argv, ViewOptions, ViewFlags, std::string(ViewHelp) + InputHelp, a))
  {
    return 0;
  }
  const double port = a.Has("--port") ? Number("--port", a.Get("--port")) : 8765.0;
  if (!(port >= 0 && port <= 65535 && port == std::floor(port)))
  {
    throw UsageError("--port expects 0..65535, got '" + a.Get("--port") + "'");
  }
  const double maxSize = a.Has("--max-size") ? Number("--max-size", a.Get("--max-size")) : 2048.0;
  if (!(maxSize >= 16 && maxSize <= 16384 && maxSize == std::floor(maxSize)))
  {
    throw UsageError("--max-size expects 16..16384, got '" + a.Get("--max-size") + "'");
  }
  const std::string host = a.Get("--host", "127.0.0.1");
#if defined(__GLIBC__)
  // Two malloc arenas: renders run on whichever request thread comes, and each thread's own
  // arena would keep up to main()'s trim threshold of freed bricks (peak 2.6 GB at
  // --memory-budget 1G over a session; 1.4 GB so, as fast).
  mallopt(M_ARENA_MAX, 2);
#endif

  ViewSession session(a, maxSize * maxSize);

  httplib::Server server;
  // Eight connections at once (a browser keeps up to six open to one server, idle ones for the
  // keep-alive's 2 s); renders take turns, the newest cancelling the one in flight.
  server.new_task_queue = [] { return new httplib::ThreadPool(8); };
  server.set_keep_alive_timeout(2);
  server.set_payload_max_length(1024);
  server.set_keep_alive_max_count(1000);
  server.set_read_timeout(10, 0);
  server.set_write_timeout(30, 0);
  HostCheck hosts; // filled by Bind before the first request is read
  GuardRequests(server, hosts);
  AddRoutes(server, session, a.Has("--quiet"));
  std::signal(SIGPIPE, SIG_IGN);
  hosts = Bind(server, host, int(port));
  const bool ipv6 = host.find(':') != std::string::npos;
  const std::string shown = host == "0.0.0.0" || host == "::" ? "127.0.0.1" : ipv6 ? "[" + host + "]" : host;
  std::cout << "colorvol view: http://" << shown << ":" << hosts.port << "/ (Ctrl-C stops)" << std::endl;
  server.listen_after_bind();
  return 0;
}
} // namespace colorvol
