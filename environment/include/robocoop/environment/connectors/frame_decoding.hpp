#pragma once
// Decoding rosbridge frames on the link's io thread rather than the owner's (DESIGN.md §10):
// parsing a frame near the 1 MiB limit takes tens of milliseconds, longer than a control period,
// and the owner (a robot's control loop, serve-sim's simulation) must not stall on it. The
// transport runs the hook on each received message before queuing it; the owner takes the
// frame already decoded.
#include <any>
#include <string>
#include <utility>

#include "robocoop/environment/connectors/rosbridge_protocol.hpp"
#include "robocoop/environment/connectors/websocket_link.hpp"

namespace robocoop::environment::connectors {

// The hook for WebSocketClient/WebSocketServer::set_frame_hook. decode_frame never throws.
// `keep_text`: false when the owner needs only the frame, so that a queued message does not
// hold both its text and its decoded form (the inbound byte budgets count the text).
inline FrameHook decode_frames_on_arrival(bool keep_text) {
  return [keep_text](Incoming& in) {
    in.decoded = decode_frame(in.text);
    if (!keep_text) std::string().swap(in.text);
  };
}

// The frame of a received message: the one decoded on arrival, or decoded now (a message that
// arrived before the hook was set).
inline Frame frame_of(Incoming& in) {
  if (auto* frame = std::any_cast<Frame>(&in.decoded)) return std::move(*frame);
  return decode_frame(in.text);
}

}  // namespace robocoop::environment::connectors
