#pragma once
// The connection machinery WebSocketServer and WebSocketClient share (DESIGN.md §10): what a
// link's sessions share with it (io thread, limits, counters, inbox, frame hook), and one
// session's reads, writes and close. Private to src/, so Beast and Asio may show here.
#include <atomic>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core/bind_handler.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/core/stream_traits.hpp>
#include <boost/beast/websocket/stream.hpp>
#include <chrono>
#include <cstddef>
#include <exception>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <string_view>
#include <thread>
#include <utility>
#include <vector>

#include "robocoop/environment/connectors/websocket_link.hpp"

namespace robocoop::environment::connectors {

// For the two link implementations, the only includers of this header.
namespace asio = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;

namespace detail {

// How long stop() lets connections finish their close handshake before cutting them.
inline constexpr auto kStopGrace = std::chrono::milliseconds(50);

inline std::chrono::steady_clock::duration seconds(double s) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(s));
}

// `l`, or std::invalid_argument naming `who` if the limits make no sense. Only a server has a
// use for max_connections.
inline const LinkLimits& check_limits(const LinkLimits& l, const std::string& who, bool server) {
  if (l.max_frame_bytes == 0 || l.max_queue == 0 || l.max_queue_bytes == 0 || l.max_inbound == 0 ||
      l.max_inbound_bytes == 0 || (server && l.max_connections == 0) ||
      !(l.handshake_timeout > 0.0) || !(l.idle_timeout >= 0.0))
    throw std::invalid_argument(who +
                                ": limits must be positive (max_frame_bytes, max_queue, "
                                "max_queue_bytes, max_inbound, max_inbound_bytes, " +
                                (server ? "max_connections, " : "") +
                                "handshake_timeout; idle_timeout >= 0)");
  return l;
}

inline std::string read_error_reason(const beast::error_code& ec,
                                     const websocket::close_reason& cr) {
  if (ec == websocket::error::closed) return "closed by peer (" + std::to_string(cr.code) + ")";
  if (ec == websocket::error::message_too_big) return "oversized frame";
  if (ec == beast::error::timeout) return "timeout";
  if (ec == asio::error::eof || ec == beast::http::error::end_of_stream) return "eof";
  return ec.message();
}

struct Session;

// What a link's sessions share with it. A link's Impl derives from it, so that the io context
// (first here) outlives every socket and timer of the link.
struct LinkCore {
  // `connections`: how many connections' worth of frames the inbox holds at most.
  LinkCore(const LinkLimits& l, std::size_t connections)
      : limits(l), inbox(l.max_inbound, l.max_inbound_bytes, connections) {}

  // Any thread. Waits out a call of the previous hook in progress.
  void set_hook(FrameHook h) {
    std::lock_guard lock(hook_mutex);
    hook = std::move(h);
  }

  // io thread. A received text message, `payload` as received: through the hook, then queued.
  void deliver(ConnectionId id, std::string_view payload) {
    Incoming item;
    item.connection = id;
    item.text.assign(payload);
    {
      std::lock_guard lock(hook_mutex);
      if (hook) {
        try {
          hook(item);
        } catch (...) {
          // Queued as received: the owner decodes it as if there were no hook.
          bump(stats.hook_errors);
          item.decoded.reset();
          item.text.assign(payload);
        }
        item.connection = id;  // the inbox's accounting goes by these
        item.kind = Incoming::Kind::message;
      }
    }
    bump(stats.dropped_in, inbox.push(std::move(item), payload.size()));
  }

  void push_event(ConnectionId id, Incoming::Kind kind, std::string text) {
    Incoming item;
    item.connection = id;
    item.kind = kind;
    item.text = std::move(text);
    const std::size_t bytes = item.text.size();
    inbox.push(std::move(item), bytes);  // never drops: events are not counted
  }

  // Runs the io context on the link's thread until it is stopped.
  void start_io() {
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

  // Owner. Runs `begin_shutdown` on the io thread and joins it; false when already stopped.
  template <typename F>
  bool stop_io(F begin_shutdown) {
    if (stopped.exchange(true)) return false;
    asio::post(ioc, std::move(begin_shutdown));
    if (thread.joinable()) thread.join();
    return true;
  }

  // io thread. Shuts the `live` sessions down and stops the io context after the stop grace at
  // the latest (the link stops it sooner when the last session ends).
  void shut(const std::vector<std::shared_ptr<Session>>& live, const std::string& reason);

  asio::io_context ioc;
  const LinkLimits limits;
  AtomicStats stats;
  Inbox inbox;
  asio::steady_timer stop_timer{ioc};
  std::atomic<bool> stopped{false};
  std::thread thread;

 private:
  std::mutex hook_mutex;  // held while the hook runs
  FrameHook hook;
};

// One WebSocket connection, from the end of its TCP connect to its end: reads into the inbox,
// writes its outbox, closes. The server's and the client's sessions derive from it and add
// how they open. io thread only, but for enqueue() and is_open.
struct Session : std::enable_shared_from_this<Session> {
  enum class State { opening, open, closing, done };

  Session(LinkCore& link, ConnectionId i, tcp::socket socket)
      : core(link),
        id(i),
        ws(std::move(socket)),
        outbox(link.limits.max_queue, link.limits.max_queue_bytes) {}
  virtual ~Session() = default;
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  // The TCP connection is up: the socket and stream options the limits ask for.
  void configure() {
    beast::error_code ignored;
    beast::get_lowest_layer(ws).set_option(tcp::no_delay(true), ignored);
    const LinkLimits& l = core.limits;
    websocket::stream_base::timeout timeouts{};
    timeouts.handshake_timeout = seconds(l.handshake_timeout);
    timeouts.idle_timeout =
        l.idle_timeout > 0.0 ? seconds(l.idle_timeout) : websocket::stream_base::none();
    timeouts.keep_alive_pings = l.idle_timeout > 0.0;
    ws.set_option(timeouts);
    ws.read_message_max(l.max_frame_bytes);
    ws.auto_fragment(false);
  }

  // The handshake is done and the outbox open: the opened event, then reading and writing.
  void opened(std::string label) {
    state = State::open;
    ws.text(true);
    is_open = true;
    bump(core.stats.connections_opened);
    core.push_event(id, Incoming::Kind::opened, std::move(label));
    read();
    pump();
  }

  void read() {
    ws.async_read(buffer, beast::bind_front_handler(&Session::on_read, shared_from_this()));
  }

  void on_read(beast::error_code ec, std::size_t bytes) {
    if (state == State::done) return;
    if (ec) {
      if (ec == websocket::error::message_too_big) bump(core.stats.oversized);
      end(state == State::closing && !closing_reason.empty() ? closing_reason
                                                             : read_error_reason(ec, ws.reason()));
      return;
    }
    if (ws.got_text()) {
      const auto data = buffer.cdata();
      core.deliver(id, std::string_view(static_cast<const char*>(data.data()), data.size()));
      // Counted once queued: whoever sees the count can drain the message.
      bump(core.stats.frames_in);
      bump(core.stats.bytes_in, bytes);
    } else {
      bump(core.stats.binary_frames);
    }
    buffer.consume(buffer.size());
    read();
  }

  void pump() {
    if (state != State::open && state != State::closing) return;
    Frame frame = outbox.next();
    if (!frame) {
      maybe_start_close();
      return;
    }
    writing = std::move(frame);
    ws.async_write(asio::buffer(*writing),
                   beast::bind_front_handler(&Session::on_write, shared_from_this()));
  }

  void on_write(beast::error_code ec, std::size_t bytes) {
    writing.reset();
    outbox.done();
    if (ec) {
      end("write failed: " + ec.message());
      return;
    }
    bump(core.stats.frames_out);
    bump(core.stats.bytes_out, bytes);
    pump();
  }

  // A graceful close (closing, outbox sealed) starts once what was queued is written.
  void maybe_start_close() {
    if (state != State::closing || close_started || !outbox.drained()) return;
    close_started = true;
    ws.async_close(websocket::close_code::normal,
                   beast::bind_front_handler(&Session::on_close, shared_from_this()));
  }

  void on_close(beast::error_code) { end(closing_reason); }

  // The link is stopping: a peer that is keeping up gets the close handshake (1001), within the
  // stop grace; one that is not is cut. What is still queued is dropped either way.
  void shutdown(const std::string& reason) {
    if (state == State::done) return;
    if (state == State::open && outbox.idle()) {
      state = State::closing;
      closing_reason = reason;
      is_open = false;
      bump(core.stats.dropped_offline, outbox.close());
      close_started = true;
      ws.async_close(websocket::close_code::going_away,
                     beast::bind_front_handler(&Session::on_close, shared_from_this()));
      return;
    }
    end(reason);
  }

  void end(const std::string& reason) {
    if (state == State::done) return;
    const bool was_open = state != State::opening;
    state = State::done;
    is_open = false;
    bump(core.stats.dropped_offline, outbox.close());
    beast::error_code ignored;
    beast::get_lowest_layer(ws).close(ignored);
    if (was_open) {
      bump(core.stats.connections_closed);
      core.push_event(id, Incoming::Kind::closed, reason);
    }
    ended(was_open);
  }

  // Any thread. False when the outbox is not open, counted as dropped_offline if asked.
  bool enqueue(Frame frame, bool count_offline) {
    const Outbox::Pushed pushed = outbox.push(std::move(frame));
    if (!pushed.accepted) {
      if (count_offline) bump(core.stats.dropped_offline);
      return false;
    }
    bump(core.stats.dropped_out, pushed.dropped);
    if (pushed.wake) asio::post(core.ioc, [self = shared_from_this()] { self->pump(); });
    return true;
  }

  // The session is done (its closed event queued if it had opened): the link forgets it.
  virtual void ended(bool was_open) = 0;

  template <typename Derived>
  std::shared_ptr<Derived> self() {
    return std::static_pointer_cast<Derived>(shared_from_this());
  }

  LinkCore& core;
  const ConnectionId id;
  websocket::stream<tcp::socket> ws;
  beast::flat_buffer buffer;
  Outbox outbox;
  Frame writing;  // the frame being written
  State state = State::opening;
  bool close_started = false;
  std::string closing_reason;  // the closed event's text once closing
  std::atomic<bool> is_open{false};
};

inline void LinkCore::shut(const std::vector<std::shared_ptr<Session>>& live,
                           const std::string& reason) {
  if (live.empty()) {
    ioc.stop();
    return;
  }
  for (const auto& session : live) session->shutdown(reason);
  stop_timer.expires_after(kStopGrace);
  stop_timer.async_wait([this](beast::error_code) { ioc.stop(); });
}

}  // namespace detail
}  // namespace robocoop::environment::connectors
