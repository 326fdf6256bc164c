#include "robocoop/environment/connectors/websocket_server.hpp"

#include <boost/beast/http/field.hpp>
#include <map>
#include <mutex>
#include <stdexcept>

#include "websocket_session.hpp"

namespace robocoop::environment::connectors {
namespace {

// Pause before accepting again after an accept error (e.g. out of file descriptors).
constexpr auto kAcceptRetry = std::chrono::milliseconds(50);

}  // namespace

struct WebSocketServer::Impl : detail::LinkCore {
  struct Session;

  Impl(const std::string& host, std::uint16_t requested_port, LinkLimits l);
  void accept_next();
  void on_accept(beast::error_code ec, tcp::socket socket);
  void session_ended(ConnectionId id);  // io thread
  void begin_shutdown();                // io thread
  void stop();
  std::shared_ptr<Session> find(ConnectionId id) const;

  tcp::acceptor acceptor{ioc};
  asio::steady_timer retry_timer{ioc};
  std::uint16_t port = 0;
  mutable std::mutex sessions_mutex;
  // Every live session (opening, open or closing); a session removes itself when it ends.
  std::map<ConnectionId, std::shared_ptr<Session>> sessions;
  ConnectionId next_id = 1;    // io thread
  bool shutting_down = false;  // io thread
};

struct WebSocketServer::Impl::Session : detail::Session {
  Session(Impl& s, ConnectionId i, tcp::socket socket)
      : detail::Session(s, i, std::move(socket)), server(s), close_timer(s.ioc) {}

  void start();
  void on_handshake(beast::error_code ec);
  void request_close();  // graceful, after the queue is written
  void ended(bool was_open) override;

  Impl& server;
  asio::steady_timer close_timer;
  std::string peer;
};

// ---------------------------------------------------------------------------------- Session

void WebSocketServer::Impl::Session::start() {
  beast::error_code ec;
  const tcp::endpoint remote = beast::get_lowest_layer(ws).remote_endpoint(ec);
  peer = ec ? std::string("?") : remote.address().to_string() + ":" + std::to_string(remote.port());
  configure();
  ws.set_option(websocket::stream_base::decorator(
      [](websocket::response_type& res) { res.set(beast::http::field::server, "robocoop"); }));
  ws.async_accept(beast::bind_front_handler(&Session::on_handshake, self<Session>()));
}

void WebSocketServer::Impl::Session::on_handshake(beast::error_code ec) {
  if (state != State::opening) return;
  if (ec) {
    detail::bump(server.stats.handshake_failures);
    end("handshake failed: " + ec.message());
    return;
  }
  if (server.shutting_down) {
    end("server stopped");
    return;
  }
  outbox.open({});
  opened(peer);
}

void WebSocketServer::Impl::Session::request_close() {
  if (state == State::opening) {
    end("closed by server");
    return;
  }
  if (state != State::open) return;
  state = State::closing;
  closing_reason = "closed by server";
  is_open = false;
  outbox.seal();
  close_timer.expires_after(detail::seconds(server.limits.handshake_timeout));
  close_timer.async_wait([self = shared_from_this()](beast::error_code ec) {
    if (!ec) self->end("closed by server (peer did not close in time)");
  });
  maybe_start_close();
}

void WebSocketServer::Impl::Session::ended(bool) {
  close_timer.cancel();
  server.session_ended(id);
}

// ------------------------------------------------------------------------------------- Impl

WebSocketServer::Impl::Impl(const std::string& host, std::uint16_t requested_port, LinkLimits l)
    : detail::LinkCore(detail::check_limits(l, "WebSocketServer", true), l.max_connections) {
  const std::string where = host + ":" + std::to_string(requested_port);
  beast::error_code ec;
  asio::ip::address address =
      host == "localhost" ? asio::ip::address_v4::loopback() : asio::ip::make_address(host, ec);
  if (ec)
    throw std::runtime_error("WebSocketServer: cannot listen on " + where + ": '" + host +
                             "' is not an IP address");
  const tcp::endpoint endpoint(address, requested_port);
  auto fail = [&](const char* what) {
    throw std::runtime_error("WebSocketServer: cannot listen on " + where + ": " + what + ": " +
                             ec.message());
  };
  if (acceptor.open(endpoint.protocol(), ec)) fail("open");
  // Lets a restarted server take its port back while old connections sit in TIME_WAIT. On
  // Linux it does not let two servers listen on one port.
  if (acceptor.set_option(asio::socket_base::reuse_address(true), ec)) fail("set_option");
  if (acceptor.bind(endpoint, ec)) fail("bind");
  if (acceptor.listen(asio::socket_base::max_listen_connections, ec)) fail("listen");
  port = acceptor.local_endpoint(ec).port();
  if (ec) fail("local_endpoint");
  accept_next();
  start_io();
}

void WebSocketServer::Impl::accept_next() {
  acceptor.async_accept(beast::bind_front_handler(&Impl::on_accept, this));
}

void WebSocketServer::Impl::on_accept(beast::error_code ec, tcp::socket socket) {
  if (shutting_down || ec == asio::error::operation_aborted) return;
  if (ec) {
    retry_timer.expires_after(kAcceptRetry);
    retry_timer.async_wait([this](beast::error_code wait_ec) {
      if (!wait_ec && !shutting_down) accept_next();
    });
    return;
  }
  std::size_t live = 0;
  {
    std::lock_guard lock(sessions_mutex);
    live = sessions.size();
  }
  if (live >= limits.max_connections) {
    detail::bump(stats.refused);
    beast::error_code ignored;
    socket.close(ignored);
  } else {
    auto session = std::make_shared<Session>(*this, next_id++, std::move(socket));
    {
      std::lock_guard lock(sessions_mutex);
      sessions.emplace(session->id, session);
    }
    session->start();
  }
  accept_next();
}

void WebSocketServer::Impl::session_ended(ConnectionId id) {
  bool none_left = false;
  {
    std::lock_guard lock(sessions_mutex);
    sessions.erase(id);
    none_left = sessions.empty();
  }
  if (shutting_down && none_left) ioc.stop();
}

void WebSocketServer::Impl::begin_shutdown() {
  shutting_down = true;
  beast::error_code ignored;
  acceptor.close(ignored);
  retry_timer.cancel();
  std::vector<std::shared_ptr<detail::Session>> live;
  {
    std::lock_guard lock(sessions_mutex);
    for (const auto& entry : sessions) live.push_back(entry.second);
  }
  shut(live, "server stopped");
}

void WebSocketServer::Impl::stop() {
  if (!stop_io([this] { begin_shutdown(); })) return;
  std::map<ConnectionId, std::shared_ptr<Session>> left;
  {
    std::lock_guard lock(sessions_mutex);
    left.swap(sessions);
  }
  for (auto& entry : left) entry.second->is_open = false;
}

std::shared_ptr<WebSocketServer::Impl::Session> WebSocketServer::Impl::find(ConnectionId id) const {
  std::lock_guard lock(sessions_mutex);
  const auto it = sessions.find(id);
  return it == sessions.end() ? nullptr : it->second;
}

// -------------------------------------------------------------------------- WebSocketServer

WebSocketServer::WebSocketServer(std::string host, std::uint16_t port, LinkLimits limits)
    : impl_(std::make_unique<Impl>(host, port, limits)) {}

WebSocketServer::~WebSocketServer() {
  stop();
}

std::uint16_t WebSocketServer::port() const {
  return impl_->port;
}

const LinkLimits& WebSocketServer::limits() const {
  return impl_->limits;
}

std::vector<Incoming> WebSocketServer::drain(std::size_t max_bytes) {
  return impl_->inbox.drain(max_bytes);
}

void WebSocketServer::set_frame_hook(FrameHook hook) {
  impl_->set_hook(std::move(hook));
}

bool WebSocketServer::send(ConnectionId connection, std::string text) {
  return send(connection, std::make_shared<const std::string>(std::move(text)));
}

bool WebSocketServer::send(ConnectionId connection, SharedText text) {
  const auto session = impl_->find(connection);
  if (!session || !text) {
    detail::bump(impl_->stats.dropped_offline);
    return false;
  }
  return session->enqueue(std::move(text), true);
}

std::size_t WebSocketServer::broadcast(std::string text) {
  const auto frame = std::make_shared<const std::string>(std::move(text));
  std::vector<std::shared_ptr<Impl::Session>> live;
  {
    std::lock_guard lock(impl_->sessions_mutex);
    live.reserve(impl_->sessions.size());
    for (const auto& entry : impl_->sessions) live.push_back(entry.second);
  }
  std::size_t queued = 0;
  for (const auto& session : live) queued += session->enqueue(frame, false) ? 1 : 0;
  return queued;
}

void WebSocketServer::close(ConnectionId connection) {
  if (auto session = impl_->find(connection)) {
    session->is_open = false;
    session->outbox.seal();  // from now on send() drops
    asio::post(impl_->ioc, [session] { session->request_close(); });
  }
}

std::vector<ConnectionId> WebSocketServer::connections() const {
  std::vector<ConnectionId> out;
  std::lock_guard lock(impl_->sessions_mutex);
  for (const auto& entry : impl_->sessions)
    if (entry.second->is_open) out.push_back(entry.first);
  return out;
}

std::size_t WebSocketServer::connection_count() const {
  return connections().size();
}

LinkStats WebSocketServer::stats() const {
  return impl_->stats.snapshot();
}

void WebSocketServer::stop() {
  impl_->stop();
}

}  // namespace robocoop::environment::connectors
