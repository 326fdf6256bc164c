// The rosbridge transport: WebSocketServer and WebSocketClient over real sockets on 127.0.0.1,
// with ephemeral ports, and raw Asio/Beast peers that misbehave.
#include <gtest/gtest.h>

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/read.hpp>
#include <boost/asio/write.hpp>
#include <boost/beast/core/buffers_to_string.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/websocket/stream.hpp>
#include <any>
#include <chrono>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "robocoop/environment/connectors/websocket_client.hpp"
#include "robocoop/environment/connectors/websocket_server.hpp"

namespace {

using namespace robocoop::environment::connectors;
using namespace std::chrono_literals;
namespace asio = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using Kind = Incoming::Kind;

constexpr auto kDeadline = 5s;
const Backoff kFast{0.01, 0.05, 2.0};

// Polls `done` until it holds or the deadline passes; never hangs a test.
template <typename Pred>
bool eventually(Pred done, std::chrono::steady_clock::duration limit = kDeadline) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(1ms);
  }
  return true;
}

std::string url_of(std::uint16_t port, const std::string& path = "/") {
  return "ws://127.0.0.1:" + std::to_string(port) + path;
}

// Accumulates what a link hands out.
struct Log {
  std::vector<Incoming> items;

  template <typename Link>
  void pull(Link& link) {
    for (Incoming& i : link.drain()) items.push_back(std::move(i));
  }
  std::vector<std::string> messages(std::optional<ConnectionId> of = std::nullopt) const {
    std::vector<std::string> out;
    for (const Incoming& i : items)
      if (i.kind == Kind::message && (!of || i.connection == *of)) out.push_back(i.text);
    return out;
  }
  std::size_t count(Kind kind) const {
    std::size_t n = 0;
    for (const Incoming& i : items) n += i.kind == kind ? 1 : 0;
    return n;
  }
  std::vector<ConnectionId> opened() const {
    std::vector<ConnectionId> out;
    for (const Incoming& i : items)
      if (i.kind == Kind::opened) out.push_back(i.connection);
    return out;
  }
  bool closed(ConnectionId id) const {
    for (const Incoming& i : items)
      if (i.kind == Kind::closed && i.connection == id) return true;
    return false;
  }
};

// Waits for the next opened connection on `server` (beyond those already in `log`).
std::optional<ConnectionId> wait_opened(WebSocketServer& server, Log& log, std::size_t nth) {
  if (!eventually([&] {
        log.pull(server);
        return log.opened().size() >= nth;
      }))
    return std::nullopt;
  return log.opened()[nth - 1];
}

// A raw Beast peer driven from the test thread, each operation bounded by the deadline.
struct RawPeer {
  asio::io_context ioc;
  websocket::stream<tcp::socket> ws{ioc};

  // Runs one asynchronous operation to completion (or the deadline).
  template <typename Start>
  beast::error_code run(Start start) {
    std::optional<beast::error_code> result;
    start([&](beast::error_code ec, auto&&...) { result = ec; });
    ioc.restart();
    const auto deadline = std::chrono::steady_clock::now() + kDeadline;
    while (!result && std::chrono::steady_clock::now() < deadline) ioc.run_one_for(10ms);
    return result.value_or(asio::error::timed_out);
  }
  beast::error_code connect(std::uint16_t port) {
    const auto ec = run([&](auto h) {
      ws.next_layer().async_connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), port), h);
    });
    beast::error_code ignored;
    if (!ec) ws.next_layer().set_option(tcp::no_delay(true), ignored);
    return ec;
  }
  beast::error_code handshake(std::uint16_t port) {
    if (auto ec = connect(port)) return ec;
    return run([&](auto h) { ws.async_handshake("127.0.0.1:" + std::to_string(port), "/", h); });
  }
  beast::error_code write_raw(const std::string& bytes) {
    return run([&](auto h) { asio::async_write(ws.next_layer(), asio::buffer(bytes), h); });
  }
  beast::error_code write(const std::string& text, bool binary = false) {
    ws.binary(binary);
    return run([&](auto h) { ws.async_write(asio::buffer(text), h); });
  }
  std::string read_text() {
    beast::flat_buffer buffer;
    if (run([&](auto h) { ws.async_read(buffer, h); })) return "<error>";
    return beast::buffers_to_string(buffer.data());
  }
  // Reads raw bytes until the server closes the TCP connection; true if it did in time.
  bool server_closes() {
    std::vector<char> sink(4096);
    for (;;) {
      const auto ec = run([&](auto h) { ws.next_layer().async_read_some(asio::buffer(sink), h); });
      if (ec == asio::error::timed_out) return false;
      if (ec) return true;
    }
  }
  void reset_hard() {  // RST, no FIN, no close frame
    beast::error_code ignored;
    ws.next_layer().set_option(asio::socket_base::linger(true, 0), ignored);
    ws.next_layer().close(ignored);
  }
};

// A stuck peer: a socket with a small receive buffer, completing the handshake and then
// reading nothing, so that what is sent to it piles up on the server.
struct StuckPeer : RawPeer {
  beast::error_code handshake(std::uint16_t port) {
    ws.next_layer().open(tcp::v4());
    ws.next_layer().set_option(asio::socket_base::receive_buffer_size(4096));
    return RawPeer::handshake(port);
  }
};

// ----------------------------------------------------------------------- the queues, alone

detail::Frame frame_of(std::size_t bytes, char fill = 'f') {
  return std::make_shared<const std::string>(bytes, fill);
}

Incoming message_of(ConnectionId connection, std::string text) {
  Incoming item;
  item.connection = connection;
  item.text = std::move(text);
  return item;
}

TEST(TransportQueues, OutboxIsBoundedInBytesKeepingPinnedFramesAndTheNewest) {
  detail::Outbox outbox(100, 1000);
  outbox.open({frame_of(600, 'g')});  // a greeting: counted, never dropped
  EXPECT_EQ(outbox.push(frame_of(300, 'a')).dropped, 0u);
  auto pushed = outbox.push(frame_of(300, 'b'));  // 1200 bytes: the oldest unpinned goes
  EXPECT_TRUE(pushed.accepted);
  EXPECT_EQ(pushed.dropped, 1u);
  pushed = outbox.push(frame_of(2000, 'c'));  // over the budget alone: kept, all else dropped
  EXPECT_EQ(pushed.dropped, 1u);
  std::string order;
  for (int i = 0; i < 3; ++i) {
    const detail::Frame next = outbox.next();
    if (!next) break;
    order += next->front();
    outbox.done();
  }
  EXPECT_EQ(order, "gc");
  // Written frames leave the budget: two of 400 fit again.
  EXPECT_EQ(outbox.push(frame_of(400)).dropped, 0u);
  EXPECT_EQ(outbox.push(frame_of(400)).dropped, 0u);
  EXPECT_EQ(outbox.push(frame_of(400)).dropped, 1u);
}

TEST(TransportQueues, InboxBoundsEachConnectionAndKeepsArrivalOrder) {
  detail::Inbox inbox(3, 1000, 4);
  Incoming opened;
  opened.connection = 2;
  opened.kind = Kind::opened;
  EXPECT_EQ(inbox.push(opened, 0), 0u);
  EXPECT_EQ(inbox.push(message_of(2, "b0"), 100), 0u);
  for (int i = 0; i < 10; ++i) inbox.push(message_of(1, "a" + std::to_string(i)), 100);
  EXPECT_EQ(inbox.push(message_of(2, "b1"), 100), 0u);  // 1 flooded, 2 untouched
  EXPECT_EQ(inbox.push(message_of(1, "a10"), 100), 1u);  // messages: a7 goes
  EXPECT_EQ(inbox.push(message_of(1, "big"), 850), 2u);  // a8 (count), a9 (bytes); b0, b1 stay
  EXPECT_EQ(inbox.push(message_of(1, "huge"), 5000), 2u);  // over alone: kept, alone
  std::vector<std::string> order;
  for (const Incoming& i : inbox.drain()) order.push_back(i.kind == Kind::opened ? "open" : i.text);
  EXPECT_EQ(order, (std::vector<std::string>{"open", "b0", "b1", "huge"}));
  EXPECT_TRUE(inbox.drain().empty());
}

TEST(TransportQueues, InboxHoldsAtMostConnectionsWorthClosedOnesFirst) {
  Incoming closed;
  closed.kind = Kind::closed;
  detail::Inbox inbox(2, 1000, 2);  // two connections' worth
  EXPECT_EQ(inbox.push(message_of(1, "1a"), 10), 0u);  // 1 stays open
  for (ConnectionId c : {2, 3}) {                       // 2 and 3 close, not yet drained
    EXPECT_EQ(inbox.push(message_of(c, std::to_string(c) + "a"), 10), c == 3 ? 2u : 0u);
    EXPECT_EQ(inbox.push(message_of(c, std::to_string(c) + "b"), 10), 0u);
    closed.connection = c;
    EXPECT_EQ(inbox.push(closed, 0), 0u);
  }
  // 3 was the third to hold messages: 2, closed, lost its own; 1, open and older, kept its.
  std::vector<std::string> order;
  for (const Incoming& i : inbox.drain()) order.push_back(i.kind == Kind::closed ? "x" : i.text);
  EXPECT_EQ(order, (std::vector<std::string>{"1a", "x", "3a", "3b", "x"}));
}

TEST(TransportQueues, DrainBudgetCountsMessagesAsReceived) {
  detail::Inbox inbox(100, 100000, 1);
  for (int i = 0; i < 4; ++i) inbox.push(message_of(0, ""), 1000);  // text cleared by a hook
  EXPECT_EQ(inbox.drain(2500).size(), 2u);
  EXPECT_EQ(inbox.drain(10).size(), 1u);  // at least one
  EXPECT_EQ(inbox.drain().size(), 1u);
}

// ------------------------------------------------------------------------------ URL parsing

TEST(WsUrl, ParsesHostPortAndPath) {
  auto u = parse_ws_url("ws://127.0.0.1:9090");
  ASSERT_TRUE(u);
  EXPECT_EQ(u->host, "127.0.0.1");
  EXPECT_EQ(u->port, 9090);
  EXPECT_EQ(u->path, "/");

  u = parse_ws_url("WS://robot-1.local:8080/rosbridge?x=1");
  ASSERT_TRUE(u);
  EXPECT_EQ(u->host, "robot-1.local");
  EXPECT_EQ(u->port, 8080);
  EXPECT_EQ(u->path, "/rosbridge?x=1");

  u = parse_ws_url("ws://localhost");
  ASSERT_TRUE(u);
  EXPECT_EQ(u->port, 80);
  EXPECT_EQ(u->path, "/");

  u = parse_ws_url("ws://[::1]:9090/a");
  ASSERT_TRUE(u);
  EXPECT_EQ(u->host, "::1");
  EXPECT_EQ(host_header(*u), "[::1]:9090");

  u = parse_ws_url("ws://h:65535?q");
  ASSERT_TRUE(u);
  EXPECT_EQ(u->port, 65535);
  EXPECT_EQ(u->path, "/?q");
}

TEST(WsUrl, RejectsBadUrls) {
  for (const char* bad :
       {"",           "ws://",         "ws:///path",  "http://h:1/", "wss://h:9090/",
        "ws://h:0",   "ws://h:65536",  "ws://h:",     "ws://h:12a",  "ws://h:123456",
        "ws://:9090", "ws://user@h:1", "ws://h:1/#f", "ws://h o:1",  "ws://h:1/a b",
        "ws://[::1",  "ws://[]:1",     "ws://[::1]x", "ws://h:1:2",  "ws://h\n:1",
        "ws//h:1",    "ws:/h:1"})
    EXPECT_FALSE(parse_ws_url(bad)) << bad;
}

TEST(WebSocketClient, BadUrlThrowsNamingTheUrl) {
  try {
    WebSocketClient client("wss://robot:9090/");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("wss://robot:9090/"), std::string::npos) << e.what();
  }
  EXPECT_THROW(WebSocketClient("ws://robot:0"), std::invalid_argument);
  EXPECT_THROW(WebSocketClient("ws://h:1", LinkLimits{}, Backoff{0.0, 1.0, 2.0}),
               std::invalid_argument);
}

TEST(WebSocketLink, ZeroByteBudgetsAreRejected) {
  LinkLimits no_queue_bytes;
  no_queue_bytes.max_queue_bytes = 0;
  LinkLimits no_inbound_bytes;
  no_inbound_bytes.max_inbound_bytes = 0;
  for (const LinkLimits& bad : {no_queue_bytes, no_inbound_bytes}) {
    EXPECT_THROW(WebSocketServer("127.0.0.1", 0, bad), std::invalid_argument);
    EXPECT_THROW(WebSocketClient("ws://127.0.0.1:1", bad), std::invalid_argument);
  }
}

// ---------------------------------------------------------------------------------- binding

TEST(WebSocketServer, PortInUseAndBadAddressThrow) {
  WebSocketServer first("127.0.0.1", 0);
  ASSERT_NE(first.port(), 0);
  try {
    WebSocketServer second("127.0.0.1", first.port());
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(std::to_string(first.port())), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(WebSocketServer("not-an-address", 0), std::runtime_error);
  EXPECT_THROW(WebSocketServer("192.0.2.1", 0), std::runtime_error);  // not a local address
  WebSocketServer by_name("localhost", 0);
  EXPECT_NE(by_name.port(), 0);
}

// ------------------------------------------------------------------------------------- echo

TEST(WebSocketLink, EchoBothWaysInOrder) {
  WebSocketServer server("127.0.0.1", 0);
  WebSocketClient client(url_of(server.port(), "/rosbridge"), LinkLimits{}, kFast);
  Log slog, clog;
  const auto id = wait_opened(server, slog, 1);
  ASSERT_TRUE(id);
  ASSERT_TRUE(eventually([&] { return client.connected(); }));

  constexpr int kFrames = 1000;
  for (int i = 0; i < kFrames; ++i) ASSERT_TRUE(client.send("c" + std::to_string(i)));
  ASSERT_TRUE(eventually([&] {
    slog.pull(server);
    return slog.messages(*id).size() == kFrames;
  }));
  const auto received = slog.messages(*id);
  for (int i = 0; i < kFrames; ++i) ASSERT_EQ(received[i], "c" + std::to_string(i));
  for (const std::string& m : received) ASSERT_TRUE(server.send(*id, "echo " + m));
  const std::string big(512 * 1024, 'x');
  ASSERT_TRUE(server.send(*id, big));
  EXPECT_EQ(server.broadcast("to all"), 1u);

  ASSERT_TRUE(eventually([&] {
    clog.pull(client);
    return clog.count(Kind::message) == kFrames + 2;
  }));
  const auto echoed = clog.messages();
  for (int i = 0; i < kFrames; ++i) ASSERT_EQ(echoed[i], "echo c" + std::to_string(i));
  EXPECT_EQ(echoed[kFrames], big);
  EXPECT_EQ(echoed[kFrames + 1], "to all");
  ASSERT_FALSE(clog.items.empty());
  EXPECT_EQ(clog.items.front().kind, Kind::opened);
  EXPECT_EQ(clog.items.front().connection, 0u);

  EXPECT_EQ(server.connections(), std::vector<ConnectionId>{*id});
  // A counter moves when its write completes, which may be just after the peer has the frame.
  ASSERT_TRUE(eventually([&] {
    return server.stats().frames_out == kFrames + 2 && client.stats().frames_out == kFrames;
  }));
  const LinkStats s = server.stats();
  EXPECT_EQ(s.frames_in, static_cast<std::uint64_t>(kFrames));
  EXPECT_EQ(s.frames_out, static_cast<std::uint64_t>(kFrames + 2));
  EXPECT_EQ(s.dropped_out, 0u);
  EXPECT_EQ(s.connections_opened, 1u);
  const LinkStats c = client.stats();
  EXPECT_EQ(c.frames_out, static_cast<std::uint64_t>(kFrames));
  EXPECT_EQ(c.frames_in, static_cast<std::uint64_t>(kFrames + 2));
  EXPECT_EQ(c.bytes_in, s.bytes_out);
  EXPECT_EQ(c.bytes_out, s.bytes_in);
  EXPECT_FALSE(server.send(*id + 100, "nobody"));
}

TEST(WebSocketLink, ServerCloseWritesWhatIsQueuedFirst) {
  WebSocketServer server("127.0.0.1", 0);
  WebSocketClient client(url_of(server.port()), LinkLimits{}, Backoff{1.0, 2.0, 2.0});
  Log slog, clog;
  const auto id = wait_opened(server, slog, 1);
  ASSERT_TRUE(id);
  server.send(*id, "status: goodbye");
  server.close(*id);
  EXPECT_FALSE(server.send(*id, "too late"));
  ASSERT_TRUE(eventually([&] {
    clog.pull(client);
    return clog.count(Kind::closed) == 1;
  }));
  EXPECT_EQ(clog.messages(), std::vector<std::string>{"status: goodbye"});
  EXPECT_EQ(clog.items.back().kind, Kind::closed);
  EXPECT_NE(clog.items.back().text.find("1000"), std::string::npos) << clog.items.back().text;
  ASSERT_TRUE(eventually([&] {
    slog.pull(server);
    return slog.closed(*id);
  }));
  EXPECT_EQ(server.connection_count(), 0u);
}

// --------------------------------------------------------------------------------- greeting

TEST(WebSocketLink, GreetingComesFirstOnEveryConnection) {
  WebSocketServer server("127.0.0.1", 0);
  WebSocketClient client(url_of(server.port()), LinkLimits{}, Backoff{0.05, 0.1, 2.0},
                         {"advertise", "subscribe"});
  Log slog, clog;
  const auto first = wait_opened(server, slog, 1);
  ASSERT_TRUE(first);
  ASSERT_TRUE(eventually([&] { return client.connected(); }));
  client.send("state 1");
  ASSERT_TRUE(eventually([&] {
    slog.pull(server);
    return slog.messages(*first).size() == 3;
  }));
  EXPECT_EQ(slog.messages(*first), (std::vector<std::string>{"advertise", "subscribe", "state 1"}));

  // The greeting changes for the next connection; the server drops this one. The owner keeps
  // sending meanwhile: what it sends while disconnected is dropped, never replayed, and the new
  // connection still starts with the greeting.
  client.set_greeting({"subscribe v2"});
  server.close(*first);
  std::optional<ConnectionId> second;
  ASSERT_TRUE(eventually([&] {
    client.send("live");
    slog.pull(server);
    if (slog.opened().size() >= 2) second = slog.opened()[1];
    return second && !slog.messages(*second).empty();
  }));
  const auto on_second = slog.messages(*second);
  EXPECT_EQ(on_second.front(), "subscribe v2");
  for (std::size_t i = 1; i < on_second.size(); ++i) EXPECT_EQ(on_second[i], "live");

  clog.pull(client);
  EXPECT_EQ(clog.count(Kind::opened), 2u);
  EXPECT_EQ(clog.count(Kind::closed), 1u);
  const LinkStats c = client.stats();
  EXPECT_EQ(c.reconnects, 1u);
  EXPECT_EQ(c.connections_opened, 2u);
  EXPECT_EQ(c.connections_closed, 1u);
  EXPECT_GT(c.dropped_offline, 0u);  // the back-off wait was observed by the sends
}

TEST(WebSocketClient, SendWhileDisconnectedIsDroppedAndCounted) {
  std::uint16_t port = 0;
  {
    WebSocketServer probe("127.0.0.1", 0);
    port = probe.port();
  }  // nobody listens there now
  WebSocketClient client(url_of(port), LinkLimits{}, kFast);
  EXPECT_FALSE(client.connected());
  EXPECT_FALSE(client.send("lost"));
  ASSERT_TRUE(eventually([&] { return client.stats().connect_failures >= 3; }));
  const LinkStats s = client.stats();
  EXPECT_EQ(s.dropped_offline, 1u);
  EXPECT_EQ(s.connections_opened, 0u);
  EXPECT_TRUE(client.drain().empty());
}

TEST(WebSocketClient, SurvivesServerGoingAwayAndComingBackOnTheSamePort) {
  auto server = std::make_unique<WebSocketServer>("127.0.0.1", 0);
  const std::uint16_t port = server->port();
  WebSocketClient client(url_of(port), LinkLimits{}, kFast, {"hello"});
  Log slog, clog;
  ASSERT_TRUE(eventually([&] {
    slog.pull(*server);
    return slog.messages() == std::vector<std::string>{"hello"};
  }));
  server.reset();  // gone
  ASSERT_TRUE(eventually([&] {
    clog.pull(client);
    return clog.count(Kind::closed) == 1 && client.stats().connect_failures >= 2;
  }));
  EXPECT_FALSE(client.connected());

  server = std::make_unique<WebSocketServer>("127.0.0.1", port);  // back
  Log slog2;
  ASSERT_TRUE(eventually([&] {
    slog2.pull(*server);
    return !slog2.messages().empty();
  }));
  EXPECT_EQ(slog2.messages().front(), "hello");
  ASSERT_TRUE(eventually([&] { return client.connected(); }));
  EXPECT_EQ(client.stats().reconnects, 1u);
  clog.pull(client);
  EXPECT_EQ(clog.count(Kind::opened), 2u);
}

// ------------------------------------------------------------------------- misbehaving peers

TEST(WebSocketServer, SurvivesGarbageAndSilentPeers) {
  LinkLimits limits;
  limits.handshake_timeout = 0.2;
  WebSocketServer server("127.0.0.1", 0, limits);

  RawPeer garbage;
  ASSERT_FALSE(garbage.connect(server.port()));
  static constexpr char kGarbage[] = "\x16\x03\x01 not http at all\r\n\r\n\x01\x02";
  ASSERT_FALSE(garbage.write_raw(std::string(kGarbage, sizeof kGarbage - 1)));
  EXPECT_TRUE(garbage.server_closes());

  RawPeer bad_http;
  ASSERT_FALSE(bad_http.connect(server.port()));
  ASSERT_FALSE(bad_http.write_raw("GET / HTTP/1.1\r\nHost: x\r\n\r\n"));  // no upgrade
  EXPECT_TRUE(bad_http.server_closes());

  RawPeer silent;  // connects, says nothing: dropped after the handshake timeout
  ASSERT_FALSE(silent.connect(server.port()));
  EXPECT_TRUE(silent.server_closes());

  ASSERT_TRUE(eventually([&] { return server.stats().handshake_failures == 3; }));
  WebSocketClient client(url_of(server.port()), limits, kFast, {"ping"});
  Log slog;
  ASSERT_TRUE(eventually([&] {
    slog.pull(server);
    return slog.messages() == std::vector<std::string>{"ping"};
  }));
  EXPECT_EQ(server.stats().connections_opened, 1u);
}

TEST(WebSocketServer, SurvivesAbruptDisconnectMidFrame) {
  WebSocketServer server("127.0.0.1", 0);
  Log slog;
  {
    RawPeer peer;
    ASSERT_FALSE(peer.handshake(server.port()));
    const auto id = wait_opened(server, slog, 1);
    ASSERT_TRUE(id);
    // A masked text frame announcing 100 bytes, of which 10 arrive; then a TCP reset.
    std::string frame = {'\x81', static_cast<char>(0x80 | 100), '\x01', '\x02', '\x03', '\x04'};
    frame += "0123456789";
    ASSERT_FALSE(peer.write_raw(frame));
    peer.reset_hard();
    ASSERT_TRUE(eventually([&] {
      slog.pull(server);
      return slog.closed(*id);
    }));
  }
  EXPECT_TRUE(slog.messages().empty());
  WebSocketClient client(url_of(server.port()), LinkLimits{}, kFast, {"still here"});
  ASSERT_TRUE(eventually([&] {
    slog.pull(server);
    return slog.messages() == std::vector<std::string>{"still here"};
  }));
  const LinkStats s = server.stats();
  EXPECT_EQ(s.connections_opened, 2u);
  EXPECT_EQ(s.connections_closed, 1u);
}

TEST(WebSocketServer, PeerThatNeverReadsDoesNotStallOthers) {
  LinkLimits limits;
  limits.max_queue = 8;
  WebSocketServer server("127.0.0.1", 0, limits);
  RawPeer stuck;
  stuck.ws.next_layer().open(tcp::v4());
  stuck.ws.next_layer().set_option(asio::socket_base::receive_buffer_size(4096));
  ASSERT_FALSE(stuck.handshake(server.port()));
  WebSocketClient reader(url_of(server.port()), limits, kFast);
  Log slog, rlog;
  ASSERT_TRUE(wait_opened(server, slog, 2));
  ASSERT_TRUE(eventually([&] { return reader.connected(); }));

  // 15 MB broadcast, one 100 kB frame at a time, each one read by `reader` before the next.
  constexpr int kRounds = 150;
  std::string payload(100 * 1000, 'p');
  for (int i = 0; i < kRounds; ++i) {
    payload.replace(0, 8, std::to_string(10000000 + i));
    ASSERT_EQ(server.broadcast(payload), 2u);
    ASSERT_TRUE(eventually([&] {
      rlog.pull(reader);
      return rlog.count(Kind::message) == static_cast<std::size_t>(i + 1);
    })) << "round "
        << i;
  }
  const auto got = rlog.messages();
  for (int i = 0; i < kRounds; ++i) ASSERT_EQ(got[i].substr(0, 8), std::to_string(10000000 + i));
  EXPECT_GT(server.stats().dropped_out, 0u);
  EXPECT_EQ(reader.stats().dropped_in, 0u);

  const auto t0 = std::chrono::steady_clock::now();
  server.stop();  // with a peer that reads nothing and full buffers
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 500ms);
}

TEST(WebSocketServer, StuckPeerHoldsAtMostTheQueueBytes) {
  LinkLimits limits;
  limits.max_queue_bytes = 1 << 20;  // ten frames of 100 kB; max_queue (1024) does not bite
  WebSocketServer server("127.0.0.1", 0, limits);
  StuckPeer stuck;
  ASSERT_FALSE(stuck.handshake(server.port()));
  Log slog;
  const auto id = wait_opened(server, slog, 1);
  ASSERT_TRUE(id);

  // 20 MB: far more than the socket buffers take, so most of it waits on the server.
  constexpr std::uint64_t kFrames = 200;
  constexpr std::size_t kBytes = 100 * 1000;
  std::string payload(kBytes, 'p');
  for (std::uint64_t i = 0; i < kFrames; ++i) {
    payload.replace(0, 8, std::to_string(10000000 + i));
    ASSERT_TRUE(server.send(*id, payload));
    // Every frame sent is written, dropped or waiting: at most the budget's worth waits, and
    // one more is being written.
    const LinkStats s = server.stats();
    ASSERT_LE(i + 1 - s.dropped_out - s.frames_out, limits.max_queue_bytes / kBytes + 1) << i;
  }
  EXPECT_GT(server.stats().dropped_out, 0u);  // the budget was reached
  // The newest frame is never the one dropped: the peer, reading at last, ends with it.
  std::string last;
  while (last.substr(0, 8) != std::to_string(10000000 + kFrames - 1)) {
    last = stuck.read_text();
    ASSERT_NE(last, "<error>");
  }
}

TEST(WebSocketServer, OversizedFrameClosesThatConnectionOnly) {
  LinkLimits limits;
  limits.max_frame_bytes = 1000;
  WebSocketServer server("127.0.0.1", 0, limits);
  WebSocketClient good(url_of(server.port()), LinkLimits{}, kFast);
  WebSocketClient big(url_of(server.port()), LinkLimits{}, Backoff{1.0, 2.0, 2.0});
  Log slog, blog;
  ASSERT_TRUE(wait_opened(server, slog, 2));
  ASSERT_TRUE(eventually([&] { return good.connected() && big.connected(); }));
  ASSERT_TRUE(big.send(std::string(2000, 'b')));
  ASSERT_TRUE(eventually([&] {
    blog.pull(big);
    return blog.count(Kind::closed) == 1;
  }));
  // The server answers with close code 1009 and cuts the connection; whether the client reads
  // that close frame before the reset is a race, so its reason is not checked.
  ASSERT_TRUE(eventually([&] { return server.stats().oversized == 1; }));
  good.send(std::string(1000, 'g'));  // exactly at the limit: fine
  ASSERT_TRUE(eventually([&] {
    slog.pull(server);
    return slog.messages().size() == 1;
  }));
  EXPECT_EQ(slog.messages().front(), std::string(1000, 'g'));
  EXPECT_EQ(slog.count(Kind::closed), 1u);
  EXPECT_EQ(server.connection_count(), 1u);
}

TEST(WebSocketClient, OversizedFrameFromServerIsCountedAndTheClientReconnects) {
  WebSocketServer server("127.0.0.1", 0);
  LinkLimits small;
  small.max_frame_bytes = 100;
  WebSocketClient client(url_of(server.port()), small, kFast, {"hi"});
  Log slog, clog;
  const auto id = wait_opened(server, slog, 1);
  ASSERT_TRUE(id);
  server.send(*id, std::string(101, 'x'));
  ASSERT_TRUE(eventually([&] { return client.stats().reconnects == 1 && client.connected(); }));
  EXPECT_EQ(client.stats().oversized, 1u);
  clog.pull(client);
  EXPECT_TRUE(clog.messages().empty());
}

TEST(WebSocketServer, BinaryFramesAreCountedAndDropped) {
  WebSocketServer server("127.0.0.1", 0);
  RawPeer peer;
  ASSERT_FALSE(peer.handshake(server.port()));
  ASSERT_FALSE(peer.write("\x01\x02 cbor?", true));
  ASSERT_FALSE(peer.write("{\"op\":\"publish\"}"));
  Log slog;
  ASSERT_TRUE(eventually([&] {
    slog.pull(server);
    return slog.messages().size() == 1;
  }));
  EXPECT_EQ(slog.messages().front(), "{\"op\":\"publish\"}");
  EXPECT_EQ(server.stats().binary_frames, 1u);
  // The connection stays open: the protocol layer decides whether persisting offenders go.
  const auto ids = slog.opened();
  ASSERT_EQ(ids.size(), 1u);
  ASSERT_TRUE(server.send(ids.front(), "ack"));
  EXPECT_EQ(peer.read_text(), "ack");
}

TEST(WebSocketServer, ReconnectStormLeaksNothing) {
  LinkLimits limits;
  limits.max_connections = 256;
  WebSocketServer server("127.0.0.1", 0, limits);
  constexpr int kCycles = 200;
  for (int i = 0; i < kCycles; ++i) {
    RawPeer peer;
    if (i % 4 == 0) {
      ASSERT_FALSE(peer.connect(server.port()));  // TCP only
    } else {
      ASSERT_FALSE(peer.handshake(server.port())) << i;
      if (i % 4 == 1)
        peer.run([&](auto h) { peer.ws.async_close(websocket::close_code::normal, h); });
      if (i % 4 == 2) peer.reset_hard();
    }  // else: plain close of the socket, no close frame
  }
  Log slog;
  constexpr std::uint64_t kHandshakes = kCycles - kCycles / 4;
  ASSERT_TRUE(eventually([&] {
    slog.pull(server);
    const LinkStats s = server.stats();
    return s.connections_opened == kHandshakes && s.connections_closed == kHandshakes &&
           s.handshake_failures == kCycles / 4 && server.connection_count() == 0 &&
           slog.count(Kind::closed) == kHandshakes;
  }));
  EXPECT_EQ(slog.count(Kind::opened), kHandshakes);
  EXPECT_EQ(slog.count(Kind::closed), kHandshakes);
  EXPECT_EQ(server.stats().refused, 0u);

  WebSocketClient client(url_of(server.port()), LinkLimits{}, kFast, {"after the storm"});
  ASSERT_TRUE(eventually([&] {
    slog.pull(server);
    return slog.messages() == std::vector<std::string>{"after the storm"};
  }));
  EXPECT_EQ(server.connection_count(), 1u);
}

TEST(WebSocketServer, RefusesConnectionsOverTheLimit) {
  LinkLimits limits;
  limits.max_connections = 2;
  WebSocketServer server("127.0.0.1", 0, limits);
  auto a = std::make_unique<WebSocketClient>(url_of(server.port()), LinkLimits{}, kFast);
  WebSocketClient b(url_of(server.port()), LinkLimits{}, kFast);
  ASSERT_TRUE(eventually([&] { return a->connected() && b.connected(); }));

  RawPeer third;
  EXPECT_TRUE(third.handshake(server.port()));  // closed at once
  EXPECT_EQ(server.stats().refused, 1u);
  EXPECT_EQ(server.connection_count(), 2u);

  a.reset();
  ASSERT_TRUE(eventually([&] { return server.connection_count() == 1; }));
  RawPeer fourth;
  EXPECT_FALSE(fourth.handshake(server.port()));
  ASSERT_TRUE(eventually([&] { return server.connection_count() == 2; }));
}

TEST(WebSocketServer, IdlePeerIsDroppedAfterIdleTimeout) {
  LinkLimits limits;
  limits.idle_timeout = 0.2;  // ping after 0.1 s, closed 0.2 s after the last data
  WebSocketServer server("127.0.0.1", 0, limits);
  RawPeer peer;  // completes the handshake, then neither reads nor answers pings
  ASSERT_FALSE(peer.handshake(server.port()));
  Log slog;
  const auto id = wait_opened(server, slog, 1);
  ASSERT_TRUE(id);
  ASSERT_TRUE(eventually([&] {
    slog.pull(server);
    return slog.closed(*id);
  }));
  EXPECT_EQ(slog.items.back().text, "timeout");

  // A live client answers pings (while reading) and stays.
  WebSocketClient client(url_of(server.port()), limits, kFast);
  ASSERT_TRUE(eventually([&] { return client.connected(); }));
  std::this_thread::sleep_for(300ms);
  EXPECT_TRUE(client.connected());
  EXPECT_EQ(client.stats().connections_closed, 0u);
}

TEST(WebSocketLink, InboundQueueIsBoundedDropOldest) {
  LinkLimits limits;
  limits.max_inbound = 10;
  WebSocketServer server("127.0.0.1", 0, limits);
  WebSocketClient client(url_of(server.port()), LinkLimits{}, kFast);
  ASSERT_TRUE(eventually([&] { return client.connected(); }));
  for (int i = 0; i < 100; ++i) client.send(std::to_string(i));
  ASSERT_TRUE(eventually([&] { return server.stats().frames_in == 100; }));
  Log slog;
  slog.pull(server);
  std::vector<std::string> expected;
  for (int i = 90; i < 100; ++i) expected.push_back(std::to_string(i));
  EXPECT_EQ(slog.messages(), expected);
  EXPECT_EQ(slog.count(Kind::opened), 1u);  // events are never dropped
  EXPECT_EQ(server.stats().dropped_in, 90u);
}

TEST(WebSocketLink, InboundQueueIsBoundedInBytes) {
  LinkLimits limits;
  limits.max_inbound_bytes = 10500;  // ten frames of 1000 bytes
  WebSocketServer server("127.0.0.1", 0, limits);
  WebSocketClient client(url_of(server.port()), limits, kFast);
  Log slog, clog;
  const auto id = wait_opened(server, slog, 1);
  ASSERT_TRUE(id);
  ASSERT_TRUE(eventually([&] { return client.connected(); }));
  for (int i = 0; i < 100; ++i) {
    const std::string text = std::to_string(1000 + i) + std::string(996, '.');
    client.send(text);
    server.send(*id, text);
  }
  client.send(std::string(20000, 'L'));  // over the budget alone: kept, and alone
  ASSERT_TRUE(eventually([&] {
    return server.stats().frames_in == 101 && client.stats().frames_in == 100;
  }));
  slog.pull(server);
  clog.pull(client);
  EXPECT_EQ(slog.messages(), std::vector<std::string>{std::string(20000, 'L')});
  EXPECT_EQ(server.stats().dropped_in, 100u);
  const auto kept = clog.messages();
  ASSERT_EQ(kept.size(), 10u);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(kept[i].substr(0, 4), std::to_string(1090 + i));
  EXPECT_EQ(client.stats().dropped_in, 90u);
  EXPECT_EQ(clog.count(Kind::opened), 1u);
}

TEST(WebSocketServer, FloodingConnectionDropsOnlyItsOwnFrames) {
  LinkLimits limits;
  limits.max_inbound = 50;
  WebSocketServer server("127.0.0.1", 0, limits);
  WebSocketClient quiet(url_of(server.port()), LinkLimits{}, kFast);
  ASSERT_TRUE(eventually([&] { return quiet.connected(); }));
  for (int i = 0; i < 5; ++i) quiet.send("quiet " + std::to_string(i));
  ASSERT_TRUE(eventually([&] { return server.stats().frames_in == 5; }));
  // The flood comes after: with one bound for all, the quiet frames, oldest, would go first.
  LinkLimits deep;  // so that the flooding client itself drops nothing
  deep.max_queue = 4096;
  WebSocketClient flood(url_of(server.port()), deep, kFast);
  ASSERT_TRUE(eventually([&] { return flood.connected(); }));
  constexpr int kFlood = 2000;
  for (int i = 0; i < kFlood; ++i) flood.send("flood " + std::to_string(i));
  ASSERT_TRUE(eventually([&] { return server.stats().frames_in == 5 + kFlood; }));

  Log slog;
  slog.pull(server);
  const auto ids = slog.opened();
  ASSERT_EQ(ids.size(), 2u);
  std::vector<std::string> expected;
  for (int i = 0; i < 5; ++i) expected.push_back("quiet " + std::to_string(i));
  EXPECT_EQ(slog.messages(ids[0]), expected);
  expected.clear();
  for (int i = kFlood - 50; i < kFlood; ++i) expected.push_back("flood " + std::to_string(i));
  EXPECT_EQ(slog.messages(ids[1]), expected);
  EXPECT_EQ(server.stats().dropped_in, static_cast<std::uint64_t>(kFlood - 50));
  // In arrival order across connections: the quiet frames came first.
  EXPECT_EQ(slog.messages().front(), "quiet 0");
}

// ------------------------------------------------------------------------------- frame hook

struct Decoded {
  std::thread::id thread;
  std::string text;
};

// Waits for `n` messages on `link`, then returns all that it handed out.
template <typename Link>
std::vector<Incoming> drain_until(Link& link, std::size_t n) {
  std::vector<Incoming> items;
  std::size_t messages = 0;
  eventually([&] {
    for (Incoming& i : link.drain()) {
      messages += i.kind == Kind::message ? 1 : 0;
      items.push_back(std::move(i));
    }
    return messages >= n;
  });
  return items;
}

TEST(WebSocketLink, FrameHookRunsOnTheIoThread) {
  const FrameHook decode = [](Incoming& in) {
    in.decoded = Decoded{std::this_thread::get_id(), in.text};
    in.text.clear();
    in.connection = 999;  // not the hook's to change: undone
    in.kind = Kind::closed;
  };
  WebSocketServer server("127.0.0.1", 0);
  WebSocketClient client(url_of(server.port()), LinkLimits{}, kFast);
  client.set_frame_hook(decode);
  Log slog;
  const auto id = wait_opened(server, slog, 1);
  ASSERT_TRUE(id);
  ASSERT_TRUE(eventually([&] { return client.connected(); }));
  client.send("early");
  ASSERT_TRUE(eventually([&] { return server.stats().frames_in == 1; }));
  server.set_frame_hook(decode);  // "early" is queued already: left as it is
  client.send("late 1");
  client.send("late 2");
  server.send(*id, "to client");

  const auto at_server = drain_until(server, 3);
  std::vector<std::string> texts;
  for (const Incoming& in : at_server) {
    ASSERT_EQ(in.kind, Kind::message);  // the opened event was pulled by wait_opened
    EXPECT_EQ(in.connection, *id);
    const auto* d = std::any_cast<Decoded>(&in.decoded);
    if (in.text == "early") {
      EXPECT_FALSE(in.decoded.has_value());
      texts.push_back(in.text);
      continue;
    }
    ASSERT_NE(d, nullptr);
    EXPECT_TRUE(in.text.empty());
    EXPECT_NE(d->thread, std::this_thread::get_id());
    texts.push_back(d->text);
  }
  EXPECT_EQ(texts, (std::vector<std::string>{"early", "late 1", "late 2"}));

  const auto at_client = drain_until(client, 1);
  ASSERT_EQ(at_client.size(), 2u);
  EXPECT_EQ(at_client[0].kind, Kind::opened);  // events are not the hook's
  EXPECT_FALSE(at_client[0].decoded.has_value());
  EXPECT_EQ(at_client[1].kind, Kind::message);
  EXPECT_EQ(at_client[1].connection, 0u);
  const auto* d = std::any_cast<Decoded>(&at_client[1].decoded);
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->text, "to client");
  EXPECT_NE(d->thread, std::this_thread::get_id());
  EXPECT_EQ(server.stats().hook_errors + client.stats().hook_errors, 0u);
}

TEST(WebSocketLink, ThrowingFrameHookIsCountedAndTheFrameDelivered) {
  WebSocketServer server("127.0.0.1", 0);
  WebSocketClient client(url_of(server.port()), LinkLimits{}, kFast);
  client.set_frame_hook([](Incoming& in) {
    const bool bad = in.text.rfind("bad", 0) == 0;
    in.decoded = in.text.size();
    in.text.clear();
    if (bad) throw std::runtime_error("cannot decode");
  });
  Log slog;
  const auto id = wait_opened(server, slog, 1);
  ASSERT_TRUE(id);
  for (const char* text : {"good", "bad frame", "good again"}) server.send(*id, text);
  const auto items = drain_until(client, 3);
  ASSERT_EQ(items.size(), 4u);  // opened, then the three
  EXPECT_TRUE(items[1].text.empty());
  EXPECT_EQ(std::any_cast<std::size_t>(items[1].decoded), 4u);
  EXPECT_EQ(items[2].text, "bad frame");  // as received, undecoded
  EXPECT_FALSE(items[2].decoded.has_value());
  EXPECT_EQ(std::any_cast<std::size_t>(items[3].decoded), 10u);
  EXPECT_EQ(client.stats().hook_errors, 1u);
  EXPECT_EQ(client.stats().dropped_in, 0u);
}

TEST(WebSocketLink, StopIsPromptWithConnectionsOpen) {
  auto server = std::make_unique<WebSocketServer>("127.0.0.1", 0);
  std::vector<std::unique_ptr<WebSocketClient>> clients;
  for (int i = 0; i < 4; ++i)
    clients.push_back(
        std::make_unique<WebSocketClient>(url_of(server->port()), LinkLimits{}, kFast));
  ASSERT_TRUE(eventually([&] { return server->connection_count() == 4; }));
  for (int i = 0; i < 100; ++i) server->broadcast(std::string(10000, 'z'));

  auto t0 = std::chrono::steady_clock::now();
  clients.back()->stop();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 200ms);
  clients.back()->stop();  // idempotent
  EXPECT_FALSE(clients.back()->send("after stop"));

  t0 = std::chrono::steady_clock::now();
  server->stop();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 200ms);
  EXPECT_EQ(server->broadcast("after stop"), 0u);
  ASSERT_TRUE(eventually([&] {
    for (auto& c : clients)
      if (c->connected()) return false;
    return true;
  }));
  t0 = std::chrono::steady_clock::now();
  clients.clear();  // reconnecting clients, nobody listening
  server.reset();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 200ms);
}

}  // namespace
