// The --html replay: self-contained (no network), every robot's samples in it, the decisions
// (not the per-tick update interactions) and events listed, and nothing in the data that could
// end its script early.
#include <gtest/gtest.h>

#include "robocoop/experiments/replay_html.hpp"

namespace robocoop::experiments {
namespace {

Scenario two_robots() {
  return load_scenario_text(R"(robocoop: 1
name: "a <b> & c"
world:
  obstacles: [ { id: O1, circle: { center: [5, 5], radius: 1 } }, { id: O2, polygon: [[8, 0], [9, 0], [9, 1]] } ]
  landmarks: [ { id: L1, position: [0, 9] } ]
families: { Robot: {} }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0], goal: [3, 0] }
  - { id: R2, family: Robot, pose: [0, 2, 0], goal: [3, 2] }
)",
                            "replay.yaml");
}

TEST(ReplayHtml, SelfContainedWithEverySampleAndTheLog) {
  const Scenario sc = two_robots();
  std::vector<PoseRow> poses;
  for (int k = 0; k < 5; ++k)
    for (std::uint32_t a = 0; a < 2; ++a) {
      PoseRow p;
      p.t = 0.1 * k;
      p.agent = a;
      p.x = 0.5 * k;
      p.y = 2.0 * a;
      p.x_ref = p.x + 0.1;
      p.y_ref = p.y;
      poses.push_back(p);
    }
  const std::vector<EventRow> events = {{0.3, 1, "goal_reached", "</script><b>"}};
  std::vector<DecisionRow> decisions(2);
  decisions[0] = {0.2, 0, "Cooperate", "R2", 20.0, "BEST:satisfaction"};
  decisions[1] = {0.2, 1, "Perceive", "", 30.0, "UPDATE"};
  const std::string html = replay_html(sc.name, sc, poses, events, decisions);
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  // No network: no external script, style, image or link.
  for (const char* outside : {"http://", "https://", "src=", "href=", "@import"})
    EXPECT_EQ(html.find(outside), std::string::npos) << outside;
  // The title is escaped; the data cannot close the script.
  EXPECT_NE(html.find("<title>a &lt;b> &amp; c</title>"), std::string::npos);
  EXPECT_EQ(html.find("</script><b>"), std::string::npos);
  EXPECT_EQ(html.find("</script>"), html.rfind("</script>")) << "one script, closed once";
  // The world, the robots' samples (5 each, with their references), the log.
  EXPECT_NE(html.find("\"times\":[0.0,0.1,0.2,0.3,0.4]"), std::string::npos);
  EXPECT_NE(html.find("\"id\":\"R2\""), std::string::npos);
  EXPECT_NE(html.find("[2.0,2.0,0.0,2.1,2.0]"), std::string::npos)
      << "R2 at t = 0.4: x, y, theta, x_ref, y_ref";
  EXPECT_NE(html.find("\"circle\":[5.0,5.0,1.0]"), std::string::npos);
  EXPECT_NE(html.find("\"polygon\":[[8.0,0.0]"), std::string::npos);
  EXPECT_NE(html.find("R1 Cooperate -> R2"), std::string::npos);
  EXPECT_EQ(html.find("R2 Perceive"), std::string::npos) << "update interactions are not listed";
  EXPECT_NE(html.find("R2 [goal_reached]"), std::string::npos);
  for (const char* control : {"id=\"play\"", "id=\"time\"", "id=\"speed\"", "id=\"log\""})
    EXPECT_NE(html.find(control), std::string::npos) << control;
}

TEST(ReplayHtml, NoSamplesIsStillAPage) {
  const Scenario sc = two_robots();
  const std::string html = replay_html("empty", sc, {}, {}, {});
  EXPECT_NE(html.find("\"times\":[]"), std::string::npos);
  EXPECT_NE(html.find("</html>"), std::string::npos);
}

}  // namespace
}  // namespace robocoop::experiments
