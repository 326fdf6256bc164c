#include "robocoop/environment/connectors/websocket_server.hpp"

#include <atomic>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core/buffers_to_string.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/http/field.hpp>
#include <boost/beast/websocket/stream.hpp>
#include <chrono>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace robocoop::environment::connectors {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;

// How long stop() lets connections finish their close handshake before cutting them.
constexpr auto kStopGrace = std::chrono::milliseconds(50);
// Pause before accepting again after an accept error (e.g. out of file descriptors).
constexpr auto kAcceptRetry = std::chrono::milliseconds(50);

std::chrono::steady_clock::duration seconds(double s) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(s));
}

void check_limits(const LinkLimits& l) {
  if (l.max_frame_bytes == 0 || l.max_queue == 0 || l.max_inbound == 0 || l.max_connections == 0 ||
      !(l.handshake_timeout > 0.0) || !(l.idle_timeout >= 0.0))
    throw std::invalid_argument(
        "WebSocketServer: limits must be positive (max_frame_bytes, max_queue, max_inbound, "
        "max_connections, handshake_timeout; idle_timeout >= 0)");
}

std::string read_error_reason(const beast::error_code& ec, const websocket::close_reason& cr) {
  if (ec == websocket::error::closed) return "closed by peer (" + std::to_string(cr.code) + ")";
  if (ec == websocket::error::message_too_big) return "oversized frame";
  if (ec == beast::error::timeout) return "timeout";
  if (ec == asio::error::eof || ec == beast::http::error::end_of_stream) return "eof";
  return ec.message();
}

}  // namespace

struct WebSocketServer::Impl {
  struct Session;

  Impl(const std::string& host, std::uint16_t requested_port, LinkLimits l);
  void accept_next();
  void on_accept(beast::error_code ec, tcp::socket socket);
  void session_ended(ConnectionId id);  // io thread
  void begin_shutdown();                // io thread
  void stop();
  std::shared_ptr<Session> find(ConnectionId id) const;

  asio::io_context ioc;  // first: outlives every socket and timer below
  LinkLimits limits;
  tcp::acceptor acceptor{ioc};
  asio::steady_timer retry_timer{ioc};
  asio::steady_timer stop_timer{ioc};
  std::uint16_t port = 0;
  detail::AtomicStats stats;
  detail::Inbox inbox;
  mutable std::mutex sessions_mutex;
  // Every live session (opening, open or closing); a session removes itself when it ends.
  std::map<ConnectionId, std::shared_ptr<Session>> sessions;
  ConnectionId next_id = 1;    // io thread
  bool shutting_down = false;  // io thread
  std::atomic<bool> stopped{false};
  std::thread thread;
};

struct WebSocketServer::Impl::Session : std::enable_shared_from_this<Session> {
  enum class State { opening, open, closing, done };

  Session(Impl& s, ConnectionId i, tcp::socket socket)
      : server(s), id(i), ws(std::move(socket)), outbox(s.limits.max_queue), close_timer(s.ioc) {}

  void start();
  void on_handshake(beast::error_code ec);
  void read();
  void on_read(beast::error_code ec, std::size_t bytes);
  void pump();
  void on_write(beast::error_code ec, std::size_t bytes);
  void on_close(beast::error_code ec);
  void request_close();  // graceful, after the queue is written
  void maybe_start_close();
  void shutdown();  // server stopping
  void end(const std::string& reason);
  // Any thread.
  bool enqueue(detail::Frame frame, bool count_offline);

  Impl& server;
  const ConnectionId id;
  websocket::stream<tcp::socket> ws;
  beast::flat_buffer buffer;
  detail::Outbox outbox;
  detail::Frame writing;  // io thread: the frame being written
  asio::steady_timer close_timer;
  std::string peer;
  State state = State::opening;  // io thread
  bool close_started = false;    // io thread
  std::string closing_reason;    // io thread
  std::atomic<bool> is_open{false};
};

// ---------------------------------------------------------------------------------- Session

void WebSocketServer::Impl::Session::start() {
  beast::error_code ec;
  auto& socket = beast::get_lowest_layer(ws);
  const tcp::endpoint remote = socket.remote_endpoint(ec);
  peer = ec ? std::string("?") : remote.address().to_string() + ":" + std::to_string(remote.port());
  socket.set_option(tcp::no_delay(true), ec);

  const LinkLimits& l = server.limits;
  websocket::stream_base::timeout timeouts{};
  timeouts.handshake_timeout = seconds(l.handshake_timeout);
  timeouts.idle_timeout =
      l.idle_timeout > 0.0 ? seconds(l.idle_timeout) : websocket::stream_base::none();
  timeouts.keep_alive_pings = l.idle_timeout > 0.0;
  ws.set_option(timeouts);
  ws.set_option(websocket::stream_base::decorator(
      [](websocket::response_type& res) { res.set(beast::http::field::server, "robocoop"); }));
  ws.read_message_max(l.max_frame_bytes);
  ws.auto_fragment(false);
  ws.async_accept(beast::bind_front_handler(&Session::on_handshake, shared_from_this()));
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
  state = State::open;
  ws.text(true);
  outbox.open({});
  is_open = true;
  detail::bump(server.stats.connections_opened);
  server.inbox.push({id, Incoming::Kind::opened, peer});
  read();
}

void WebSocketServer::Impl::Session::read() {
  ws.async_read(buffer, beast::bind_front_handler(&Session::on_read, shared_from_this()));
}

void WebSocketServer::Impl::Session::on_read(beast::error_code ec, std::size_t bytes) {
  if (state == State::done) return;
  if (ec) {
    if (ec == websocket::error::message_too_big) detail::bump(server.stats.oversized);
    end(state == State::closing && !closing_reason.empty() ? closing_reason
                                                           : read_error_reason(ec, ws.reason()));
    return;
  }
  if (ws.got_text()) {
    detail::bump(server.stats.frames_in);
    detail::bump(server.stats.bytes_in, bytes);
    if (server.inbox.push({id, Incoming::Kind::message, beast::buffers_to_string(buffer.data())}))
      detail::bump(server.stats.dropped_in);
  } else {
    detail::bump(server.stats.binary_frames);
  }
  buffer.consume(buffer.size());
  read();
}

void WebSocketServer::Impl::Session::pump() {
  if (state != State::open && state != State::closing) return;
  detail::Frame frame = outbox.next();
  if (!frame) {
    maybe_start_close();
    return;
  }
  writing = std::move(frame);
  ws.async_write(asio::buffer(*writing),
                 beast::bind_front_handler(&Session::on_write, shared_from_this()));
}

void WebSocketServer::Impl::Session::on_write(beast::error_code ec, std::size_t bytes) {
  writing.reset();
  outbox.done();
  if (ec) {
    end("write failed: " + ec.message());
    return;
  }
  detail::bump(server.stats.frames_out);
  detail::bump(server.stats.bytes_out, bytes);
  pump();
}

void WebSocketServer::Impl::Session::on_close(beast::error_code) {
  end(closing_reason);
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
  close_timer.expires_after(seconds(server.limits.handshake_timeout));
  close_timer.async_wait([self = shared_from_this()](beast::error_code ec) {
    if (!ec) self->end("closed by server (peer did not close in time)");
  });
  maybe_start_close();
}

void WebSocketServer::Impl::Session::maybe_start_close() {
  if (state != State::closing || close_started || !outbox.drained()) return;
  close_started = true;
  ws.async_close(websocket::close_code::normal,
                 beast::bind_front_handler(&Session::on_close, shared_from_this()));
}

void WebSocketServer::Impl::Session::shutdown() {
  if (state == State::done) return;
  if (state == State::open && outbox.idle()) {
    // The peer is keeping up: say goodbye properly (1001), within the stop grace period.
    state = State::closing;
    closing_reason = "server stopped";
    is_open = false;
    detail::bump(server.stats.dropped_offline, outbox.close());
    close_started = true;
    ws.async_close(websocket::close_code::going_away,
                   beast::bind_front_handler(&Session::on_close, shared_from_this()));
    return;
  }
  end("server stopped");
}

void WebSocketServer::Impl::Session::end(const std::string& reason) {
  if (state == State::done) return;
  const bool was_open = state != State::opening;
  state = State::done;
  is_open = false;
  close_timer.cancel();
  detail::bump(server.stats.dropped_offline, outbox.close());
  beast::error_code ignored;
  beast::get_lowest_layer(ws).close(ignored);
  if (was_open) {
    detail::bump(server.stats.connections_closed);
    server.inbox.push({id, Incoming::Kind::closed, reason});
  }
  server.session_ended(id);
}

bool WebSocketServer::Impl::Session::enqueue(detail::Frame frame, bool count_offline) {
  const detail::Outbox::Pushed pushed = outbox.push(std::move(frame));
  if (!pushed.accepted) {
    if (count_offline) detail::bump(server.stats.dropped_offline);
    return false;
  }
  if (pushed.dropped) detail::bump(server.stats.dropped_out);
  if (pushed.wake) asio::post(server.ioc, [self = shared_from_this()] { self->pump(); });
  return true;
}

// ------------------------------------------------------------------------------------- Impl

WebSocketServer::Impl::Impl(const std::string& host, std::uint16_t requested_port, LinkLimits l)
    : limits(l), inbox(l.max_inbound) {
  check_limits(limits);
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
  thread = std::thread([this] {
    for (;;) {
      try {
        ioc.run();
        return;
      } catch (const std::exception&) {
        // A handler threw (out of memory, most likely): keep serving the others.
      }
    }
  });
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
  std::vector<std::shared_ptr<Session>> live;
  {
    std::lock_guard lock(sessions_mutex);
    for (const auto& entry : sessions) live.push_back(entry.second);
  }
  if (live.empty()) {
    ioc.stop();
    return;
  }
  for (const auto& session : live) session->shutdown();
  stop_timer.expires_after(kStopGrace);
  stop_timer.async_wait([this](beast::error_code) { ioc.stop(); });
}

void WebSocketServer::Impl::stop() {
  if (stopped.exchange(true)) return;
  asio::post(ioc, [this] { begin_shutdown(); });
  if (thread.joinable()) thread.join();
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
