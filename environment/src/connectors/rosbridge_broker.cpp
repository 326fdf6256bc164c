// The rosbridge v2 server side of serve-sim; see the header. Semantics follow the protocol
// spec (ROSBRIDGE_PROTOCOL.md, RobotWebTools/rosbridge_suite: §3.2.1-§3.2.5 of the ros2 branch
// for topic ops; status and set_level are §3.2 "Status messages" of the ros1 branch, dropped
// from the newer text but still what rosbridge_server sends) and, where the spec is silent,
// rosbridge_library itself (subscription_modifiers.py for throttle_rate and queue_length).
#include "robocoop/environment/connectors/rosbridge_broker.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <deque>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>
#include <utility>
#include <variant>

#include "robocoop/environment/connectors/rosbridge_protocol.hpp"
#include "robocoop/environment/connectors/websocket_server.hpp"

namespace robocoop::environment::connectors {

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;
using SharedText = std::shared_ptr<const std::string>;

std::string dump(const json& j) {
  // `replace`: never throw on a string holding invalid UTF-8.
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

// The frame every subscriber of `topic` receives; built by hand so the msg is not copied into a
// Publish first. No id: rosbridge's outgoing publishes carry none.
std::string publish_text(std::string_view topic, const json& msg) {
  std::string out = R"({"op":"publish","topic":)";
  out += dump(json(std::string(topic)));
  out += R"(,"msg":)";
  out += dump(msg);
  out += '}';
  return out;
}

// Peer-supplied text (an op or topic name) made short and ASCII for a status message.
std::string printable(std::string_view s, std::size_t max = 80) {
  std::string out;
  for (const char c : s) {
    if (out.size() == max) return out + "...";
    out += (c >= 0x20 && c <= 0x7e) ? c : '?';
  }
  return out;
}

// Status levels (ros1 spec §3.2): a connection is sent the status messages at or below its
// level; rosbridge's default is "error".
enum class Level { none = 0, error = 1, warning = 2, info = 3 };

const char* level_name(Level level) {
  switch (level) {
    case Level::error:
      return "error";
    case Level::warning:
      return "warning";
    case Level::info:
      return "info";
    case Level::none:
      break;
  }
  return "none";
}

// Ops of the rosbridge v2 protocol (both spec versions) that this broker does not serve: a
// well-formed one is answered and counted, but is no sign of a broken peer.
bool known_unsupported_op(std::string_view op) {
  // Transformation, authentication and status ops, then services (service_request is the
  // ros1 spec's) and actions.
  static constexpr std::string_view kOps[] = {"fragment",
                                              "png",
                                              "auth",
                                              "status",
                                              "advertise_service",
                                              "unadvertise_service",
                                              "call_service",
                                              "service_response",
                                              "service_request",
                                              "advertise_action",
                                              "unadvertise_action",
                                              "send_action_goal",
                                              "cancel_action_goal",
                                              "action_feedback",
                                              "action_result"};
  return std::find(std::begin(kOps), std::end(kOps), op) != std::end(kOps);
}

// The id of a frame that failed to decode, so its status error can carry it (spec §1). Only
// worth a second parse when the JSON itself was fine (a field had the wrong type).
std::optional<std::string> salvage_id(std::string_view text, const std::string& reason) {
  if (reason.starts_with("malformed JSON") || reason.starts_with("JSON text of")) {
    return std::nullopt;
  }
  const Decoded<json> parsed = parse_json(text);
  const json* root = std::get_if<json>(&parsed);
  if (root == nullptr || !root->is_object()) return std::nullopt;
  const auto id = root->find("id");
  if (id == root->end()) return std::nullopt;
  if (id->is_string()) return printable(id->get_ref<const std::string&>(), 200);
  if (id->is_number_unsigned()) return std::to_string(id->get<std::uint64_t>());
  if (id->is_number_integer()) return std::to_string(id->get<std::int64_t>());
  return std::nullopt;
}

std::string normalised(std::string_view type) {
  return ros_type(type, RosVersion::ros1);
}

}  // namespace

struct RosbridgeBroker::Impl {
  // One subscription id of a connection on a topic (spec §3.2.4).
  struct Params {
    std::int64_t throttle_ms = 0;
    std::size_t queue_length = 0;
    bool typed = false;  // holds a reference on the topic's type
  };

  // A connection's subscription to a topic: its ids merged as the spec says ("the lowest
  // throttle_rate ... and highest queue_length").
  struct Subscription {
    std::map<std::string, Params> ids;  // "" for no id, "#" + id otherwise
    std::int64_t throttle_ms = 0;
    std::size_t queue_length = 0;
    std::optional<Clock::time_point> last_sent;
    std::deque<SharedText> pending;  // held back by throttle_rate, at most queue_length
  };

  struct Topic {
    std::string type;  // ROS 1 spelling; empty when unknown
    bool local_typed = false;
    bool local_advertised = false;
    bool listened = false;
    std::size_t type_refs = 0;  // client declarations holding `type` (advertise, typed subscribe)
    std::size_t advertisers = 0;
    std::map<ConnectionId, Subscription> subscriptions;
    std::deque<json> inbox;  // client messages for take(), when listened
  };

  struct Connection {
    std::string peer;
    std::uint64_t bad_frames = 0;
    std::uint64_t bad_in_a_row = 0;
    std::uint64_t unsupported = 0;
    Level level = Level::error;
    bool closing = false;  // close() requested: ignore what it still sends
    std::set<std::string, std::less<>> subscribed;
    std::set<std::string, std::less<>> advertised;
  };

  using Topics = std::map<std::string, Topic, std::less<>>;

  WebSocketServer server;
  BrokerLimits limits;
  Topics topics;
  std::map<ConnectionId, Connection> conns;
  // Subscriptions with pending messages, visited by poll(); empty when idle.
  std::set<std::pair<ConnectionId, std::string>> waiting;
  BrokerStats counters;

  Impl(std::string host, std::uint16_t port, LinkLimits link, BrokerLimits broker)
      : server(std::move(host), port, link), limits(broker) {}

  // --- Types ---------------------------------------------------------------------------------

  // Registers a client declaration of `type` (normalised); false on a mismatch (spec §3.2.1:
  // "an error status message is sent and this message is dropped").
  static bool hold_type(Topic& t, const std::string& type) {
    if (!t.type.empty() && t.type != type) return false;
    t.type = type;
    ++t.type_refs;
    return true;
  }
  static void release_type(Topic& t) {
    if (t.type_refs > 0) --t.type_refs;
    if (t.type_refs == 0 && !t.local_typed) t.type.clear();
  }
  void erase_if_unused(Topics::iterator it) {
    const Topic& t = it->second;
    if (!t.local_advertised && !t.listened && t.subscriptions.empty() && t.advertisers == 0) {
      topics.erase(it);
    }
  }
  Topic& declare_local(std::string_view topic, std::string_view type) {
    Topic& t = topics.try_emplace(std::string(topic)).first->second;
    std::string n = normalised(type);
    if (n.empty())
      throw std::invalid_argument("rosbridge broker: empty type for " + printable(topic));
    if (t.local_typed && t.type != n) {
      throw std::invalid_argument("rosbridge broker: topic " + printable(topic) + " declared as " +
                                  t.type + " and as " + n);
    }
    t.type = std::move(n);
    t.local_typed = true;
    return t;
  }

  // --- Sending -------------------------------------------------------------------------------

  void status(ConnectionId id, const Connection& c, Level level, std::string_view msg,
              const std::optional<std::string>& op_id) {
    if (level > c.level) return;
    json j{{"op", "status"}, {"level", level_name(level)}, {"msg", std::string(msg)}};
    if (op_id) j["id"] = *op_id;
    server.send(id, dump(j));
    ++counters.status_sent;
  }

  void send_publish(ConnectionId id, Subscription& s, std::string text, Clock::time_point now) {
    server.send(id, std::move(text));
    s.last_sent = now;
    ++counters.delivered;
  }

  static bool due(const Subscription& s, Clock::time_point now) {
    return s.throttle_ms == 0 || !s.last_sent ||
           now - *s.last_sent >= std::chrono::milliseconds(s.throttle_ms);
  }

  // One publish to one subscription, as rosbridge_library's subscription_modifiers.py does:
  // without queue_length, a message arriving sooner than throttle_rate after the last one sent
  // is dropped; with it, messages wait in a queue of that length (oldest dropped when full) and
  // leave it one per throttle_rate, from poll(). `shared` is made on first need so that every
  // queue holds the same copy.
  bool deliver(const std::string& topic, ConnectionId id, Subscription& s, const std::string& text,
               SharedText& shared, Clock::time_point now) {
    if (s.queue_length == 0 || (s.pending.empty() && due(s, now))) {
      if (!due(s, now)) {
        ++counters.dropped_by_throttle;
        return false;
      }
      send_publish(id, s, text, now);
      return true;
    }
    if (!shared) shared = std::make_shared<const std::string>(text);
    if (s.pending.size() >= s.queue_length) {
      s.pending.pop_front();
      ++counters.dropped_by_throttle;
    }
    s.pending.push_back(shared);
    waiting.emplace(id, topic);
    return true;
  }

  std::size_t fan_out(Topics::iterator it, const std::string& text, Clock::time_point now) {
    SharedText shared;
    std::size_t n = 0;
    for (auto& [id, s] : it->second.subscriptions) {
      n += deliver(it->first, id, s, text, shared, now) ? 1 : 0;
    }
    return n;
  }

  void flush(Clock::time_point now) {
    for (auto w = waiting.begin(); w != waiting.end();) {
      Subscription* s = find_subscription(w->second, w->first);
      if (s != nullptr && !s->pending.empty() && due(*s, now)) {
        send_publish(w->first, *s, *s->pending.front(), now);
        s->pending.pop_front();
      }
      if (s == nullptr || s->pending.empty()) {
        w = waiting.erase(w);
      } else {
        ++w;
      }
    }
  }

  Subscription* find_subscription(std::string_view topic, ConnectionId id) {
    const auto t = topics.find(topic);
    if (t == topics.end()) return nullptr;
    const auto s = t->second.subscriptions.find(id);
    return s == t->second.subscriptions.end() ? nullptr : &s->second;
  }

  // Merges a subscription's ids (spec §3.2.4) and trims its queue to the new length.
  void recompute(ConnectionId id, const std::string& topic, Subscription& s) {
    s.throttle_ms = std::numeric_limits<std::int64_t>::max();
    s.queue_length = 0;
    for (const auto& entry : s.ids) {
      s.throttle_ms = std::min(s.throttle_ms, entry.second.throttle_ms);
      s.queue_length = std::max(s.queue_length, entry.second.queue_length);
    }
    if (s.ids.empty()) s.throttle_ms = 0;
    while (s.pending.size() > s.queue_length) {
      s.pending.pop_front();
      ++counters.dropped_by_throttle;
    }
    if (s.pending.empty()) waiting.erase({id, topic});
  }

  // --- Connections ---------------------------------------------------------------------------

  void remove_subscription(Topics::iterator it, ConnectionId id) {
    const auto s = it->second.subscriptions.find(id);
    if (s == it->second.subscriptions.end()) return;
    for (const auto& entry : s->second.ids) {
      if (entry.second.typed) release_type(it->second);
    }
    waiting.erase({id, it->first});
    it->second.subscriptions.erase(s);
  }

  // A closed connection leaves nothing behind (reconnect storms must not leak).
  void drop(ConnectionId id) {
    const auto c = conns.find(id);
    if (c == conns.end()) return;
    for (const std::string& topic : c->second.subscribed) {
      const auto it = topics.find(topic);
      if (it == topics.end()) continue;
      remove_subscription(it, id);
      erase_if_unused(it);
    }
    for (const std::string& topic : c->second.advertised) {
      const auto it = topics.find(topic);
      if (it == topics.end()) continue;
      if (it->second.advertisers > 0) --it->second.advertisers;
      release_type(it->second);
      erase_if_unused(it);
    }
    conns.erase(c);
  }

  void bad_frame(ConnectionId id, Connection& c, std::string_view reason,
                 const std::optional<std::string>& op_id) {
    ++c.bad_frames;
    ++c.bad_in_a_row;
    ++counters.bad_frames;
    status(id, c, Level::error, reason, op_id);
    if (c.bad_in_a_row > limits.max_bad_frames_in_a_row) {
      // The status above is queued first, so the peer learns why before the close handshake.
      server.close(id);
      c.closing = true;
      ++counters.closed_for_bad_frames;
    }
  }

  void refuse(ConnectionId id, Connection& c, std::string_view reason,
              const std::optional<std::string>& op_id) {
    ++counters.refused;
    status(id, c, Level::error, reason, op_id);
  }

  bool topic_too_long(ConnectionId id, Connection& c, const std::string& topic,
                      const std::optional<std::string>& op_id) {
    if (topic.size() <= limits.max_topic_bytes) return false;
    bad_frame(id, c,
              "topic of " + std::to_string(topic.size()) + " bytes is longer than the limit of " +
                  std::to_string(limits.max_topic_bytes),
              op_id);
    return true;
  }

  bool topic_budget_spent(const Connection& c) const {
    return c.subscribed.size() + c.advertised.size() >= limits.max_topics_per_connection;
  }

  // --- Ops -----------------------------------------------------------------------------------

  void on_advertise(ConnectionId id, Connection& c, Advertise& a) {
    if (topic_too_long(id, c, a.topic, a.id)) return;
    c.bad_in_a_row = 0;
    const std::string type = normalised(a.type);
    auto it = topics.find(a.topic);
    if (c.advertised.contains(a.topic)) {
      // Already registered as a publisher (its type held): only the type is checked again.
      if (it != topics.end() && !it->second.type.empty() && it->second.type != type) {
        refuse(id, c,
               "advertise " + printable(a.topic) + ": topic has type " + it->second.type +
                   ", not " + printable(type),
               a.id);
      }
      return;
    }
    if (topic_budget_spent(c)) {
      refuse(id, c,
             "advertise " + printable(a.topic) + ": more than " +
                 std::to_string(limits.max_topics_per_connection) + " topics on one connection",
             a.id);
      return;
    }
    if (it == topics.end()) it = topics.try_emplace(a.topic).first;
    if (!hold_type(it->second, type)) {
      refuse(id, c,
             "advertise " + printable(a.topic) + ": topic has type " + it->second.type + ", not " +
                 printable(type),
             a.id);
      erase_if_unused(it);
      return;
    }
    ++it->second.advertisers;
    c.advertised.insert(a.topic);
  }

  void on_unadvertise(ConnectionId id, Connection& c, const Unadvertise& u) {
    c.bad_in_a_row = 0;
    const auto mine = c.advertised.find(u.topic);
    if (mine == c.advertised.end()) {
      // Spec §3.2.2: a warning, and the op is dropped.
      status(id, c, Level::warning,
             "unadvertise " + printable(u.topic) + ": not advertised by this client", u.id);
      return;
    }
    c.advertised.erase(mine);
    const auto it = topics.find(u.topic);
    if (it == topics.end()) return;
    if (it->second.advertisers > 0) --it->second.advertisers;
    release_type(it->second);
    erase_if_unused(it);
  }

  // Spec §3.2.3 drops a publish on a topic that does not exist; rosbridge_server itself
  // advertises it on the fly, and so does this broker, in effect: it is routed to whoever
  // listens (possibly nobody). The msg is not checked against the topic's type: the receiver
  // decodes it.
  void on_publish(ConnectionId id, Connection& c, Publish& p, Clock::time_point now) {
    if (topic_too_long(id, c, p.topic, p.id)) return;
    c.bad_in_a_row = 0;
    ++counters.routed;
    const auto it = topics.find(p.topic);
    if (it == topics.end()) return;
    Topic& t = it->second;
    if (!t.subscriptions.empty()) fan_out(it, publish_text(p.topic, p.msg), now);
    if (t.listened) {
      if (t.inbox.size() >= limits.local_queue) {
        t.inbox.pop_front();
        ++counters.dropped_local;
      }
      t.inbox.push_back(std::move(p.msg));
      ++counters.received_local;
    }
  }

  void on_subscribe(ConnectionId id, Connection& c, Subscribe& s) {
    if (topic_too_long(id, c, s.topic, s.id)) return;
    c.bad_in_a_row = 0;
    const std::string what = "subscribe " + printable(s.topic) + ": ";
    if (s.compression && *s.compression != "none") {
      // Our frames are JSON text; a client asking for CBOR expects binary frames.
      refuse(id, c, what + "compression '" + printable(*s.compression) + "' is not supported",
             s.id);
      return;
    }
    std::optional<std::string> type;
    if (s.type) type = normalised(*s.type);
    auto it = topics.find(s.topic);
    const bool subscribed = c.subscribed.contains(s.topic);
    if (!subscribed && topic_budget_spent(c)) {
      refuse(id, c,
             what + "more than " + std::to_string(limits.max_topics_per_connection) +
                 " topics on one connection",
             s.id);
      return;
    }
    if (type && it != topics.end() && !it->second.type.empty() && it->second.type != *type) {
      refuse(id, c, what + "topic has type " + it->second.type + ", not " + printable(*type), s.id);
      return;
    }
    const std::string key = s.id ? "#" + *s.id : std::string();
    if (subscribed && it != topics.end()) {
      const auto sub = it->second.subscriptions.find(id);
      if (sub != it->second.subscriptions.end() && !sub->second.ids.contains(key) &&
          sub->second.ids.size() >= limits.max_subscription_ids) {
        refuse(id, c,
               what + "more than " + std::to_string(limits.max_subscription_ids) +
                   " subscription ids on one topic",
               s.id);
        return;
      }
    }
    if (it == topics.end()) it = topics.try_emplace(s.topic).first;
    Topic& t = it->second;
    Subscription& sub = t.subscriptions[id];
    Params params;
    params.throttle_ms = s.throttle_rate;
    params.queue_length = static_cast<std::size_t>(
        std::min<std::int64_t>(s.queue_length, static_cast<std::int64_t>(limits.max_queue_length)));
    params.typed = type.has_value() && hold_type(t, *type);  // cannot fail: checked above
    // Subscribing again under the same id replaces that subscription's parameters.
    const auto old = sub.ids.find(key);
    if (old != sub.ids.end()) {
      if (old->second.typed) release_type(t);
      old->second = params;
    } else {
      sub.ids.emplace(key, params);
    }
    recompute(id, it->first, sub);
    c.subscribed.insert(s.topic);
  }

  // Spec §3.2.5: with an id only that subscription ends, without one all of them.
  void on_unsubscribe(ConnectionId id, Connection& c, const Unsubscribe& u) {
    c.bad_in_a_row = 0;
    const auto it = topics.find(u.topic);
    if (it == topics.end()) return;
    const auto sub = it->second.subscriptions.find(id);
    if (sub == it->second.subscriptions.end()) return;
    if (u.id) {
      const auto entry = sub->second.ids.find("#" + *u.id);
      if (entry == sub->second.ids.end()) return;
      if (entry->second.typed) release_type(it->second);
      sub->second.ids.erase(entry);
      if (!sub->second.ids.empty()) {
        recompute(id, it->first, sub->second);
        return;
      }
    }
    remove_subscription(it, id);
    c.subscribed.erase(u.topic);
    erase_if_unused(it);
  }

  // ros1 spec §3.2.1: "If a bad string is specified, the message is dropped."
  void on_set_level(ConnectionId id, Connection& c, std::string_view text,
                    const std::optional<std::string>& op_id) {
    const Decoded<json> parsed = parse_json(text);
    const json* root = std::get_if<json>(&parsed);
    const json* level = nullptr;
    if (root != nullptr && root->is_object()) {
      const auto f = root->find("level");
      if (f != root->end() && f->is_string()) level = &*f;
    }
    static constexpr std::array<std::pair<std::string_view, Level>, 4> kLevels = {
        {{"none", Level::none},
         {"error", Level::error},
         {"warning", Level::warning},
         {"info", Level::info}}};
    if (level != nullptr) {
      const std::string& name = level->get_ref<const std::string&>();
      for (const auto& [n, l] : kLevels) {
        if (name == n) {
          c.level = l;
          c.bad_in_a_row = 0;
          return;
        }
      }
    }
    bad_frame(id, c, "set_level: field 'level' must be one of none, error, warning, info", op_id);
  }

  void on_message(ConnectionId id, std::string_view text, Clock::time_point now) {
    const auto found = conns.find(id);
    if (found == conns.end() || found->second.closing) return;
    Connection& c = found->second;
    Frame frame = decode_frame(text);
    if (auto* e = std::get_if<DecodeError>(&frame)) {
      bad_frame(id, c, e->reason, salvage_id(text, e->reason));
    } else if (auto* a = std::get_if<Advertise>(&frame)) {
      on_advertise(id, c, *a);
    } else if (auto* u = std::get_if<Unadvertise>(&frame)) {
      on_unadvertise(id, c, *u);
    } else if (auto* p = std::get_if<Publish>(&frame)) {
      on_publish(id, c, *p, now);
    } else if (auto* s = std::get_if<Subscribe>(&frame)) {
      on_subscribe(id, c, *s);
    } else if (auto* us = std::get_if<Unsubscribe>(&frame)) {
      on_unsubscribe(id, c, *us);
    } else if (auto* op = std::get_if<UnsupportedOp>(&frame)) {
      if (op->op == "set_level") {
        on_set_level(id, c, text, op->id);
      } else if (known_unsupported_op(op->op)) {
        c.bad_in_a_row = 0;
        ++c.unsupported;
        ++counters.unsupported_ops;
        status(id, c, Level::error,
               "op '" + printable(op->op) + "' is not supported by this server (topics only)",
               op->id);
      } else {
        // Spec (ros1 §3.2): "Sending an incorrect opcode" is an error.
        bad_frame(id, c, "unknown op '" + printable(op->op) + "'", op->id);
      }
    }
  }
};

// ------------------------------------------------------------------------------ RosbridgeBroker

RosbridgeBroker::RosbridgeBroker(std::string host, std::uint16_t port, LinkLimits limits,
                                 BrokerLimits broker_limits) {
  if (broker_limits.local_queue == 0 || broker_limits.max_topics_per_connection == 0 ||
      broker_limits.max_subscription_ids == 0 || broker_limits.max_topic_bytes == 0) {
    throw std::invalid_argument(
        "rosbridge broker: local_queue, max_topics_per_connection, max_subscription_ids and "
        "max_topic_bytes must be positive");
  }
  impl_ = std::make_unique<Impl>(std::move(host), port, limits, broker_limits);
}

RosbridgeBroker::~RosbridgeBroker() = default;

std::uint16_t RosbridgeBroker::port() const {
  return impl_->server.port();
}

void RosbridgeBroker::advertise(std::string_view topic, std::string_view type) {
  impl_->declare_local(topic, type).local_advertised = true;
}

std::size_t RosbridgeBroker::publish(std::string_view topic, const nlohmann::json& msg) {
  if (!msg.is_object()) {
    throw std::invalid_argument("rosbridge broker: publish on " + printable(topic) +
                                ": msg must be a JSON object");
  }
  ++impl_->counters.published;
  const auto it = impl_->topics.find(topic);
  if (it == impl_->topics.end() || it->second.subscriptions.empty()) return 0;
  return impl_->fan_out(it, publish_text(topic, msg), Clock::now());
}

void RosbridgeBroker::listen(std::string_view topic, std::string_view type) {
  impl_->declare_local(topic, type).listened = true;
}

std::vector<nlohmann::json> RosbridgeBroker::take(std::string_view topic) {
  const auto it = impl_->topics.find(topic);
  if (it == impl_->topics.end() || it->second.inbox.empty()) return {};
  std::deque<json>& inbox = it->second.inbox;
  std::vector<json> out(std::make_move_iterator(inbox.begin()),
                        std::make_move_iterator(inbox.end()));
  inbox.clear();
  return out;
}

std::optional<nlohmann::json> RosbridgeBroker::take_latest(std::string_view topic) {
  const auto it = impl_->topics.find(topic);
  if (it == impl_->topics.end() || it->second.inbox.empty()) return std::nullopt;
  std::deque<json>& inbox = it->second.inbox;
  json latest = std::move(inbox.back());
  inbox.clear();
  return latest;
}

void RosbridgeBroker::poll() {
  // A bounded share per call (the rest waits for the next), so that a flood cannot hold the
  // simulation's loop.
  std::vector<Incoming> items = impl_->server.drain(std::size_t{1} << 20);
  if (items.empty() && impl_->waiting.empty()) return;  // idle: no clock read, no work
  const Clock::time_point now = Clock::now();
  for (Incoming& item : items) {
    switch (item.kind) {
      case Incoming::Kind::opened:
        impl_->conns[item.connection].peer = std::move(item.text);
        break;
      case Incoming::Kind::closed:
        impl_->drop(item.connection);
        break;
      case Incoming::Kind::message:
        impl_->on_message(item.connection, item.text, now);
        break;
    }
  }
  impl_->flush(now);
}

std::size_t RosbridgeBroker::subscribers(std::string_view topic) const {
  const auto it = impl_->topics.find(topic);
  return it == impl_->topics.end() ? 0 : it->second.subscriptions.size();
}

std::size_t RosbridgeBroker::topic_count() const {
  return impl_->topics.size();
}

std::string RosbridgeBroker::topic_type(std::string_view topic) const {
  const auto it = impl_->topics.find(topic);
  return it == impl_->topics.end() ? std::string() : it->second.type;
}

BrokerStats RosbridgeBroker::stats() const {
  BrokerStats out = impl_->counters;
  out.connections = impl_->conns.size();
  out.link = impl_->server.stats();
  return out;
}

std::vector<BrokerConnectionStats> RosbridgeBroker::connections() const {
  std::vector<BrokerConnectionStats> out;
  out.reserve(impl_->conns.size());
  for (const auto& [id, c] : impl_->conns) {
    out.push_back({id, c.peer, c.bad_frames, c.bad_in_a_row, c.unsupported, c.subscribed.size(),
                   c.advertised.size()});
  }
  return out;
}

}  // namespace robocoop::environment::connectors
