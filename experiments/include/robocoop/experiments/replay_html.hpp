#pragma once
// `--html`: one self-contained HTML file that replays a run (DESIGN.md §11) — play, pause,
// scrub, speed; robots with headings and footprints, trails, obstacles, landmarks, sensing and
// radio ranges, the planned trajectory ahead of each robot, and the decisions (but the update
// interactions, which every robot runs every tick) and events as they happen. No network: the data
// and the player are inline.
#include <span>
#include <string>

#include "robocoop/experiments/records.hpp"
#include "robocoop/experiments/scenario.hpp"

namespace robocoop::experiments {

std::string replay_html(const std::string& title, const Scenario& scenario,
                        std::span<const PoseRow> poses, std::span<const EventRow> events,
                        std::span<const DecisionRow> decisions);

}  // namespace robocoop::experiments
