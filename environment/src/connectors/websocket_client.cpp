#include "robocoop/environment/connectors/websocket_client.hpp"

#include <algorithm>
#include <atomic>
#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core/buffers_to_string.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/http/field.hpp>
#include <boost/beast/websocket/stream.hpp>
#include <chrono>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace robocoop::environment::connectors {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;

// How long stop() lets the connection finish its close handshake before cutting it.
constexpr auto kStopGrace = std::chrono::milliseconds(50);

std::chrono::steady_clock::duration seconds(double s) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(s));
}

WsUrl checked_url(const std::string& url) {
  auto parsed = parse_ws_url(url);
  if (!parsed)
    throw std::invalid_argument("WebSocketClient: invalid URL '" + url +
                                "': expected ws://host[:port][/path] (only ws://, no TLS)");
  return *parsed;
}

void check_settings(const LinkLimits& l, const Backoff& b) {
  if (l.max_frame_bytes == 0 || l.max_queue == 0 || l.max_inbound == 0 ||
      !(l.handshake_timeout > 0.0) || !(l.idle_timeout >= 0.0))
    throw std::invalid_argument(
        "WebSocketClient: limits must be positive (max_frame_bytes, max_queue, max_inbound, "
        "handshake_timeout; idle_timeout >= 0)");
  if (!(b.initial > 0.0) || !(b.max >= b.initial) || !(b.factor >= 1.0) || !(b.max < 1e6))
    throw std::invalid_argument(
        "WebSocketClient: back-off needs 0 < initial <= max and factor >= 1");
}

std::string read_error_reason(const beast::error_code& ec, const websocket::close_reason& cr) {
  if (ec == websocket::error::closed) return "closed by peer (" + std::to_string(cr.code) + ")";
  if (ec == websocket::error::message_too_big) return "oversized frame";
  if (ec == beast::error::timeout) return "timeout";
  if (ec == asio::error::eof || ec == beast::http::error::end_of_stream) return "eof";
  return ec.message();
}

std::vector<detail::Frame> to_frames(std::vector<std::string> texts) {
  std::vector<detail::Frame> frames;
  frames.reserve(texts.size());
  for (std::string& t : texts) frames.push_back(std::make_shared<const std::string>(std::move(t)));
  return frames;
}

}  // namespace

struct WebSocketClient::Impl {
  struct Conn;

  Impl(std::string text, LinkLimits l, Backoff b, std::vector<std::string> greeting_frames);
  // io thread
  void attempt();
  void on_connected(const std::shared_ptr<Conn>& conn, beast::error_code ec);
  void on_handshake(const std::shared_ptr<Conn>& conn, beast::error_code ec);
  void attempt_failed();
  void connection_lost();
  void schedule_retry();
  void begin_shutdown();
  // owner
  void stop();

  asio::io_context ioc;  // first: outlives every socket and timer below
  const std::string url_text;
  const WsUrl url;
  const LinkLimits limits;
  const Backoff backoff;
  tcp::resolver resolver{ioc};
  asio::steady_timer retry_timer{ioc};
  asio::steady_timer connect_timer{ioc};
  asio::steady_timer stop_timer{ioc};
  detail::AtomicStats stats;
  detail::Inbox inbox;

  mutable std::mutex mutex;
  std::shared_ptr<Conn> current;        // the open connection, if any (under mutex)
  std::vector<detail::Frame> greeting;  // under mutex
  std::atomic<bool> is_connected{false};

  std::shared_ptr<Conn> connecting;  // io thread: the attempt in progress
  double delay = 0.0;                // io thread: the next back-off wait, s
  bool ever_opened = false;          // io thread
  bool shutting_down = false;        // io thread
  std::atomic<bool> stopped{false};
  std::thread thread;
};

struct WebSocketClient::Impl::Conn : std::enable_shared_from_this<Conn> {
  enum class State { connecting, open, closing, done };

  explicit Conn(Impl& c) : client(c), ws(c.ioc), outbox(c.limits.max_queue) {}

  void read();
  void on_read(beast::error_code ec, std::size_t bytes);
  void pump();
  void on_write(beast::error_code ec, std::size_t bytes);
  void on_close(beast::error_code ec);
  void shutdown();
  void end(const std::string& reason);
  bool enqueue(detail::Frame frame);  // any thread

  Impl& client;
  websocket::stream<tcp::socket> ws;
  beast::flat_buffer buffer;
  detail::Outbox outbox;
  detail::Frame writing;            // io thread: the frame being written
  State state = State::connecting;  // io thread
};

// ------------------------------------------------------------------------------------- Conn

void WebSocketClient::Impl::Conn::read() {
  ws.async_read(buffer, beast::bind_front_handler(&Conn::on_read, shared_from_this()));
}

void WebSocketClient::Impl::Conn::on_read(beast::error_code ec, std::size_t bytes) {
  if (state == State::done) return;
  if (ec) {
    if (ec == websocket::error::message_too_big) detail::bump(client.stats.oversized);
    end(state == State::closing ? "client stopped" : read_error_reason(ec, ws.reason()));
    return;
  }
  if (ws.got_text()) {
    detail::bump(client.stats.frames_in);
    detail::bump(client.stats.bytes_in, bytes);
    if (client.inbox.push({0, Incoming::Kind::message, beast::buffers_to_string(buffer.data())}))
      detail::bump(client.stats.dropped_in);
  } else {
    detail::bump(client.stats.binary_frames);
  }
  buffer.consume(buffer.size());
  read();
}

void WebSocketClient::Impl::Conn::pump() {
  if (state != State::open) return;
  detail::Frame frame = outbox.next();
  if (!frame) return;
  writing = std::move(frame);
  ws.async_write(asio::buffer(*writing),
                 beast::bind_front_handler(&Conn::on_write, shared_from_this()));
}

void WebSocketClient::Impl::Conn::on_write(beast::error_code ec, std::size_t bytes) {
  writing.reset();
  outbox.done();
  if (ec) {
    end("write failed: " + ec.message());
    return;
  }
  detail::bump(client.stats.frames_out);
  detail::bump(client.stats.bytes_out, bytes);
  pump();
}

void WebSocketClient::Impl::Conn::on_close(beast::error_code) {
  end("client stopped");
}

void WebSocketClient::Impl::Conn::shutdown() {
  if (state == State::open && outbox.idle()) {
    // The server is keeping up: say goodbye properly (1001), within the stop grace period.
    state = State::closing;
    detail::bump(client.stats.dropped_offline, outbox.close());
    ws.async_close(websocket::close_code::going_away,
                   beast::bind_front_handler(&Conn::on_close, shared_from_this()));
    return;
  }
  end("client stopped");
}

void WebSocketClient::Impl::Conn::end(const std::string& reason) {
  if (state == State::done) return;
  const bool was_open = state != State::connecting;
  state = State::done;
  std::size_t discarded = 0;
  {
    std::lock_guard lock(client.mutex);
    if (client.current.get() == this) client.current.reset();
    discarded = outbox.close();
  }
  beast::error_code ignored;
  beast::get_lowest_layer(ws).close(ignored);
  if (!was_open) return;
  client.is_connected = false;
  detail::bump(client.stats.dropped_offline, discarded);
  detail::bump(client.stats.connections_closed);
  client.inbox.push({0, Incoming::Kind::closed, reason});
  client.connection_lost();
}

bool WebSocketClient::Impl::Conn::enqueue(detail::Frame frame) {
  const detail::Outbox::Pushed pushed = outbox.push(std::move(frame));
  if (!pushed.accepted) {
    detail::bump(client.stats.dropped_offline);
    return false;
  }
  if (pushed.dropped) detail::bump(client.stats.dropped_out);
  if (pushed.wake) asio::post(client.ioc, [self = shared_from_this()] { self->pump(); });
  return true;
}

// ------------------------------------------------------------------------------------- Impl

WebSocketClient::Impl::Impl(std::string text, LinkLimits l, Backoff b,
                            std::vector<std::string> greeting_frames)
    : url_text(std::move(text)),
      url(checked_url(url_text)),
      limits(l),
      backoff(b),
      inbox(l.max_inbound),
      greeting(to_frames(std::move(greeting_frames))),
      delay(b.initial) {
  check_settings(limits, backoff);
  asio::post(ioc, [this] { attempt(); });
  thread = std::thread([this] {
    for (;;) {
      try {
        ioc.run();
        return;
      } catch (const std::exception&) {
        // A handler threw (out of memory, most likely): keep the link going.
      }
    }
  });
}

void WebSocketClient::Impl::attempt() {
  if (shutting_down) return;
  auto conn = std::make_shared<Conn>(*this);
  connecting = conn;
  // The TCP connect (and name lookup) gets handshake_timeout; the websocket timeouts take over
  // from the opening handshake on.
  connect_timer.expires_after(seconds(limits.handshake_timeout));
  connect_timer.async_wait([this, conn](beast::error_code ec) {
    if (!ec && connecting == conn && conn->state == Conn::State::connecting) {
      resolver.cancel();
      beast::error_code ignored;
      beast::get_lowest_layer(conn->ws).close(ignored);  // the connect fails: operation_aborted
    }
  });
  beast::error_code ec;
  const asio::ip::address address = asio::ip::make_address(url.host, ec);
  if (!ec) {
    beast::get_lowest_layer(conn->ws).async_connect(
        tcp::endpoint(address, url.port),
        [this, conn](beast::error_code e) { on_connected(conn, e); });
    return;
  }
  // A name: the system resolver (asio runs it on its own thread).
  resolver.async_resolve(
      url.host, std::to_string(url.port),
      [this, conn](beast::error_code e, const tcp::resolver::results_type& results) {
        if (shutting_down) return;
        if (e) {
          attempt_failed();
          return;
        }
        asio::async_connect(
            beast::get_lowest_layer(conn->ws), results,
            [this, conn](beast::error_code e2, const tcp::endpoint&) { on_connected(conn, e2); });
      });
}

void WebSocketClient::Impl::on_connected(const std::shared_ptr<Conn>& conn, beast::error_code ec) {
  if (shutting_down) return;
  connect_timer.cancel();
  if (ec) {
    attempt_failed();
    return;
  }
  beast::get_lowest_layer(conn->ws).set_option(tcp::no_delay(true), ec);
  websocket::stream_base::timeout timeouts{};
  timeouts.handshake_timeout = seconds(limits.handshake_timeout);
  timeouts.idle_timeout =
      limits.idle_timeout > 0.0 ? seconds(limits.idle_timeout) : websocket::stream_base::none();
  timeouts.keep_alive_pings = limits.idle_timeout > 0.0;
  conn->ws.set_option(timeouts);
  conn->ws.set_option(websocket::stream_base::decorator(
      [](websocket::request_type& req) { req.set(beast::http::field::user_agent, "robocoop"); }));
  conn->ws.read_message_max(limits.max_frame_bytes);
  conn->ws.auto_fragment(false);
  conn->ws.async_handshake(host_header(url), url.path,
                           [this, conn](beast::error_code e) { on_handshake(conn, e); });
}

void WebSocketClient::Impl::on_handshake(const std::shared_ptr<Conn>& conn, beast::error_code ec) {
  if (shutting_down) return;
  if (ec) {
    attempt_failed();
    return;
  }
  connecting.reset();
  conn->state = Conn::State::open;
  conn->ws.text(true);
  detail::bump(stats.connections_opened);
  if (ever_opened) detail::bump(stats.reconnects);
  ever_opened = true;
  delay = backoff.initial;
  {
    std::lock_guard lock(mutex);
    conn->outbox.open(greeting);  // greeting first, before anything send() adds
    current = conn;
  }
  is_connected = true;
  inbox.push({0, Incoming::Kind::opened, url_text});
  conn->read();
  conn->pump();
}

void WebSocketClient::Impl::attempt_failed() {
  if (connecting) {
    beast::error_code ignored;
    beast::get_lowest_layer(connecting->ws).close(ignored);
    connecting->state = Conn::State::done;
    connecting.reset();
  }
  detail::bump(stats.connect_failures);
  schedule_retry();
}

void WebSocketClient::Impl::connection_lost() {
  if (shutting_down) {
    ioc.stop();
    return;
  }
  schedule_retry();
}

void WebSocketClient::Impl::schedule_retry() {
  if (shutting_down) return;
  const double wait = delay;
  delay = std::min(delay * backoff.factor, backoff.max);
  retry_timer.expires_after(seconds(wait));
  retry_timer.async_wait([this](beast::error_code ec) {
    if (!ec && !shutting_down) attempt();
  });
}

void WebSocketClient::Impl::begin_shutdown() {
  shutting_down = true;
  retry_timer.cancel();
  connect_timer.cancel();
  resolver.cancel();
  if (connecting) {
    beast::error_code ignored;
    beast::get_lowest_layer(connecting->ws).close(ignored);
    connecting.reset();
  }
  std::shared_ptr<Conn> conn;
  {
    std::lock_guard lock(mutex);
    conn = current;
  }
  if (!conn) {
    ioc.stop();
    return;
  }
  conn->shutdown();
  stop_timer.expires_after(kStopGrace);
  stop_timer.async_wait([this](beast::error_code) { ioc.stop(); });
}

void WebSocketClient::Impl::stop() {
  if (stopped.exchange(true)) return;
  asio::post(ioc, [this] { begin_shutdown(); });
  if (thread.joinable()) thread.join();
  std::shared_ptr<Conn> left;
  {
    std::lock_guard lock(mutex);
    left.swap(current);
  }
  if (left) left->outbox.close();
  is_connected = false;
}

// -------------------------------------------------------------------------- WebSocketClient

WebSocketClient::WebSocketClient(std::string url, LinkLimits limits, Backoff backoff,
                                 std::vector<std::string> greeting)
    : impl_(std::make_unique<Impl>(std::move(url), limits, backoff, std::move(greeting))) {}

WebSocketClient::~WebSocketClient() {
  stop();
}

const WsUrl& WebSocketClient::url() const {
  return impl_->url;
}

bool WebSocketClient::connected() const {
  return impl_->is_connected;
}

void WebSocketClient::set_greeting(std::vector<std::string> frames) {
  auto converted = to_frames(std::move(frames));
  std::lock_guard lock(impl_->mutex);
  impl_->greeting = std::move(converted);
}

bool WebSocketClient::send(std::string text) {
  std::shared_ptr<Impl::Conn> conn;
  {
    std::lock_guard lock(impl_->mutex);
    conn = impl_->current;
  }
  if (!conn) {
    detail::bump(impl_->stats.dropped_offline);
    return false;
  }
  return conn->enqueue(std::make_shared<const std::string>(std::move(text)));
}

std::vector<Incoming> WebSocketClient::drain(std::size_t max_bytes) {
  return impl_->inbox.drain(max_bytes);
}

LinkStats WebSocketClient::stats() const {
  return impl_->stats.snapshot();
}

void WebSocketClient::stop() {
  impl_->stop();
}

}  // namespace robocoop::environment::connectors
