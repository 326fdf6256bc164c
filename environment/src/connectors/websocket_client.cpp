#include "robocoop/environment/connectors/websocket_client.hpp"

#include <algorithm>
#include <boost/asio/connect.hpp>
#include <boost/beast/http/field.hpp>
#include <mutex>
#include <stdexcept>

#include "websocket_session.hpp"

namespace robocoop::environment::connectors {
namespace {

WsUrl checked_url(const std::string& url) {
  auto parsed = parse_ws_url(url);
  if (!parsed)
    throw std::invalid_argument("WebSocketClient: invalid URL '" + url +
                                "': expected ws://host[:port][/path] (only ws://, no TLS)");
  return *parsed;
}

const LinkLimits& checked(const LinkLimits& l, const Backoff& b) {
  if (!(b.initial > 0.0) || !(b.max >= b.initial) || !(b.factor >= 1.0) || !(b.max < 1e6))
    throw std::invalid_argument(
        "WebSocketClient: back-off needs 0 < initial <= max and factor >= 1");
  return detail::check_limits(l, "WebSocketClient", false);
}

std::vector<detail::Frame> to_frames(std::vector<std::string> texts) {
  std::vector<detail::Frame> frames;
  frames.reserve(texts.size());
  for (std::string& t : texts) frames.push_back(std::make_shared<const std::string>(std::move(t)));
  return frames;
}

}  // namespace

// One connection at a time, so the inbox holds one connection's worth of frames.
struct WebSocketClient::Impl : detail::LinkCore {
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

  const std::string url_text;
  const WsUrl url;
  const Backoff backoff;
  tcp::resolver resolver{ioc};
  asio::steady_timer retry_timer{ioc};
  asio::steady_timer connect_timer{ioc};

  mutable std::mutex mutex;
  std::shared_ptr<Conn> current;        // the open connection, if any (under mutex)
  std::vector<detail::Frame> greeting;  // under mutex
  std::atomic<bool> is_connected{false};

  std::shared_ptr<Conn> connecting;  // io thread: the attempt in progress
  double delay = 0.0;                // io thread: the next back-off wait, s
  bool ever_opened = false;          // io thread
  bool shutting_down = false;        // io thread
};

struct WebSocketClient::Impl::Conn : detail::Session {
  explicit Conn(Impl& c) : detail::Session(c, 0, tcp::socket(c.ioc)), client(c) {}

  void ended(bool was_open) override {
    {
      std::lock_guard lock(client.mutex);
      if (client.current.get() == this) client.current.reset();
    }
    if (!was_open) return;
    client.is_connected = false;
    client.connection_lost();
  }

  Impl& client;
};

// ------------------------------------------------------------------------------------- Impl

WebSocketClient::Impl::Impl(std::string text, LinkLimits l, Backoff b,
                            std::vector<std::string> greeting_frames)
    : detail::LinkCore(checked(l, b), 1),
      url_text(std::move(text)),
      url(checked_url(url_text)),
      backoff(b),
      greeting(to_frames(std::move(greeting_frames))),
      delay(b.initial) {
  asio::post(ioc, [this] { attempt(); });
  start_io();
}

void WebSocketClient::Impl::attempt() {
  if (shutting_down) return;
  auto conn = std::make_shared<Conn>(*this);
  connecting = conn;
  // The TCP connect (and name lookup) gets handshake_timeout; the websocket timeouts take over
  // from the opening handshake on.
  connect_timer.expires_after(detail::seconds(limits.handshake_timeout));
  connect_timer.async_wait([this, conn](beast::error_code ec) {
    if (!ec && connecting == conn && conn->state == Conn::State::opening) {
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
  conn->configure();
  conn->ws.set_option(websocket::stream_base::decorator(
      [](websocket::request_type& req) { req.set(beast::http::field::user_agent, "robocoop"); }));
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
  if (ever_opened) detail::bump(stats.reconnects);
  ever_opened = true;
  delay = backoff.initial;
  {
    std::lock_guard lock(mutex);
    conn->outbox.open(greeting);  // greeting first, before anything send() adds
    current = conn;
  }
  is_connected = true;
  conn->opened(url_text);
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
  retry_timer.expires_after(detail::seconds(wait));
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
  std::vector<std::shared_ptr<detail::Session>> live;
  {
    std::lock_guard lock(mutex);
    if (current) live.push_back(current);
  }
  shut(live, "client stopped");
}

void WebSocketClient::Impl::stop() {
  if (!stop_io([this] { begin_shutdown(); })) return;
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
  return conn->enqueue(std::make_shared<const std::string>(std::move(text)), true);
}

std::vector<Incoming> WebSocketClient::drain(std::size_t max_bytes) {
  return impl_->inbox.drain(max_bytes);
}

void WebSocketClient::set_frame_hook(FrameHook hook) {
  impl_->set_hook(std::move(hook));
}

LinkStats WebSocketClient::stats() const {
  return impl_->stats.snapshot();
}

void WebSocketClient::stop() {
  impl_->stop();
}

}  // namespace robocoop::environment::connectors
