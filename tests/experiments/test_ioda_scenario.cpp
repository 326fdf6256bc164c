// The strategy a scenario names in its `ioda:` section (DESIGN.md §4, §6): YAML inline or in
// its own file, NetLogo text by extension or with `format: netlogo`, the shipped default; and
// the consistency of interactions and matrices with the scenario's families, every problem
// located in the file and at the word that causes it.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "ioda_test_support.hpp"
#include "robocoop/engine/program.hpp"
#include "robocoop/experiments/scenario.hpp"
#include "scenario_test_support.hpp"

namespace robocoop::experiments {
namespace {

using ioda_test::cells_of;
using ioda_test::interactions_of;
using ioda_test::line_of;
using ioda_test::TempDir;
using ioda_test::updates_of;
using scenario_test::column_of;
using scenario_test::describe;
using scenario_test::errors_of;
using scenario_test::file_errors_of;
using scenario_test::first_is;
using scenario_test::is_diagnostic;

// Two robots of two families; the `ioda:` section (or nothing) follows, from line 9.
constexpr const char* kTwoFamilies = R"(robocoop: 1
name: ioda-test
families:
  Scout: {}
  Porter: {}
agents:
  - { id: S1, family: Scout, pose: [0, 0, 0], goal: [5, 0] }
  - { id: P1, family: Porter, pose: [0, 2, 0], goal: [5, 2] }
)";

std::string with_ioda(const std::string& ioda) {
  return kTwoFamilies + ioda;
}

Scenario load_text(const std::string& text, const std::string& name = "test.yaml") {
  try {
    return load_scenario_text(text, name);
  } catch (const InputError& e) {
    ADD_FAILURE() << "unexpected errors:\n" << describe(e.diagnostics());
    throw;
  }
}

Scenario load_path(const std::string& path) {
  try {
    return load_scenario(path);
  } catch (const InputError& e) {
    ADD_FAILURE() << "unexpected errors:\n" << describe(e.diagnostics());
    throw;
  }
}

std::vector<double> priorities(const engine::Program::Row& row) {
  std::vector<double> out;
  for (const engine::Program::Block& b : row.blocks) out.push_back(b.priority);
  return out;
}

// --- YAML ----------------------------------------------------------------------------------------

constexpr const char* kInlineStrategy = R"(ioda:
  interactions:
    - { name: Settle, trigger: ["goal-reached?"], condition: ["not:holding?"],
        actions: [hold-position] }
    - name: Help
      exclusive: true
      trigger:
        - "target:more-satisfied? fulfilment-better-at-target?"
        - satisfaction-gain-above-threshold?
      condition: "not:goal-reached? target:not:follows?"
      actions: adopt-waypoint-at-target
    - { name: Sense,
        actions: ["update-free-space update-position-belief", "target:share-strategy-values"] }
  matrix:
    - { source: Scout, interaction: Settle, priority: 50 }
    - { source: Scout, interaction: Help, priority: 20, target: Porter, distance: 4.5,
        policy: "BEST:satisfaction" }
    - { source: porter, interaction: help, priority: 20, target: Scout, distance: Infinity,
        policy: all-best:fulfilment }
    - { source: Porter, interaction: Sense, priority: 10, update: true }
    - { source: Scout, interaction: SENSE, priority: 10, update: true }
)";

const std::vector<std::string> kInlineInteractions = {
    "PARALLEL Settle | TRIGGER goal-reached? | CONDITION not:holding? | ACTIONS hold-position",
    "EXCLUSIVE Help | TRIGGER target:more-satisfied? fulfilment-better-at-target?"
    " | TRIGGER satisfaction-gain-above-threshold? | CONDITION not:goal-reached? "
    "not:target:follows?"
    " | ACTIONS adopt-waypoint-at-target",
    "PARALLEL Sense | ACTIONS update-free-space update-position-belief "
    "target:share-strategy-values",
};
const std::vector<std::string> kInlineCells = {
    "Scout Settle 50 nobody RANDOM [random]",
    "Scout Help 20 Porter 4.5 BEST:satisfaction [best satisfaction]",
    "porter help 20 Scout inf ALL-BEST:fulfilment [all_best fulfilment]",
};
const std::vector<std::string> kInlineUpdates = {"Porter Sense 10 UPDATE", "Scout SENSE 10 UPDATE"};

TEST(IodaYaml, InlineInAScenario) {
  const Scenario sc = load_text(with_ioda(kInlineStrategy));
  ASSERT_NE(sc.strategy, nullptr);
  EXPECT_TRUE(sc.strategy_files.empty());
  EXPECT_TRUE(sc.warnings.empty()) << describe(sc.warnings);
  const engine::Specification& spec = sc.strategy->specification();
  EXPECT_EQ(interactions_of(spec), kInlineInteractions);
  EXPECT_EQ(cells_of(spec), kInlineCells);
  EXPECT_EQ(updates_of(spec), kInlineUpdates);
  // The scenario's families are the IODA families.
  ASSERT_EQ(sc.strategy->families().size(), 2u);
  const auto scout = sc.strategy->family_index("Scout");
  const auto porter = sc.strategy->family_index("porter");
  ASSERT_TRUE(scout && porter);
  EXPECT_EQ(priorities(sc.strategy->row(*scout)), (std::vector<double>{50, 20}));
  EXPECT_EQ(priorities(sc.strategy->row(*porter)), (std::vector<double>{20}));
  EXPECT_TRUE(sc.strategy->row(*scout).targeted);
  EXPECT_EQ(priorities(sc.strategy->update_row(*scout)), (std::vector<double>{10}));
  EXPECT_EQ(priorities(sc.strategy->update_row(*porter)), (std::vector<double>{10}));
  // The exclusive flag reaches the compiled cells; target-side actions of an update
  // interaction are dropped (no target), as in NetLogo.
  EXPECT_TRUE(sc.strategy->row(*scout).blocks[1].cells[0].exclusive);
  EXPECT_EQ(sc.strategy->update_row(*scout).blocks[0].cells[0].actions.size(), 2u);
}

TEST(IodaYaml, InItsOwnFile) {
  TempDir dir;
  std::string strategy = kInlineStrategy;
  strategy.replace(0, strategy.find('\n') + 1, "");  // drop `ioda:`
  // Unindent by two, so that `interactions:` and `matrix:` are top-level keys.
  std::string own;
  for (std::size_t at = 0; at < strategy.size();) {
    const std::size_t end = strategy.find('\n', at);
    own += strategy.substr(at + 2, end - at - 2) + "\n";
    at = end + 1;
  }
  const std::string file = dir.write("strategy/scouts.yaml", own);
  const std::string scn = dir.write(
      "scenario.yaml",
      with_ioda("ioda: { interactions: strategy/scouts.yaml, matrix: strategy/scouts.yaml }\n"));
  const Scenario sc = load_path(scn);
  ASSERT_NE(sc.strategy, nullptr);
  EXPECT_EQ(sc.strategy_files, (std::vector<std::string>{file, file}));
  const engine::Specification& spec = sc.strategy->specification();
  EXPECT_EQ(interactions_of(spec), kInlineInteractions);
  EXPECT_EQ(cells_of(spec), kInlineCells);
  EXPECT_EQ(updates_of(spec), kInlineUpdates);
}

TEST(IodaYaml, ErrorsInItsOwnFileNameThatFile) {
  TempDir dir;
  const std::string text = R"(interactions:
  - { name: Settle, actions: [hold-position] }
matrix:
  - { source: Scout, interaction: Setle, priority: 50 }
)";
  const std::string file = dir.write("own.yaml", text);
  const std::string scn =
      dir.write("scenario.yaml", with_ioda("ioda: { interactions: own.yaml, matrix: own.yaml }\n"));
  const auto d = file_errors_of(scn);
  ASSERT_EQ(d.size(), 1u) << describe(d);
  EXPECT_TRUE(first_is(d, file, 4, column_of(text, 4, "Setle"), "unknown interaction 'Setle'"));
}

TEST(IodaYaml, MixedWithNetLogoFiles) {
  // NetLogo interactions, a YAML matrix: each file by its extension.
  TempDir dir;
  dir.write("scouts.interactions", "INTERACTION Settle\n  ACTIONS hold-position\nEND\n");
  const std::string matrix = dir.write(
      "scouts.yaml", "matrix:\n  - { source: Scout, interaction: settle, priority: 5 }\n");
  const std::string scn =
      dir.write("scenario.yaml",
                with_ioda("ioda: { interactions: scouts.interactions, matrix: scouts.yaml }\n"));
  const Scenario sc = load_path(scn);
  ASSERT_NE(sc.strategy, nullptr);
  EXPECT_EQ(cells_of(sc.strategy->specification()),
            (std::vector<std::string>{"Scout settle 5 nobody RANDOM [random]"}));
  EXPECT_EQ(sc.strategy_files.back(), matrix);
}

TEST(IodaNetLogo, TxtFilesWithFormatNetlogo) {
  TempDir dir;
  const std::string in = dir.write("ioda/interactions.txt",
                                   "; the scouts help the porters\n"
                                   "EXCLUSIVE INTERACTION Help\n"
                                   "  TRIGGER target:more-satisfied?\n"
                                   "  ACTIONS adopt-waypoint-at-target\n"
                                   "END\n");
  const std::string mx = dir.write("ioda/matrix.txt",
                                   "Scout\tHelp\t20\tPorter\t3\tBEST:satisfaction\n"
                                   "Porter Help 10 Scout\n");
  const std::string scn =
      dir.write("scenarios/scenario.yaml",
                with_ioda("ioda:\n  format: netlogo\n  interactions: ../ioda/interactions.txt\n"
                          "  matrix: ../ioda/matrix.txt\n"));
  const Scenario sc = load_path(scn);
  ASSERT_NE(sc.strategy, nullptr);
  EXPECT_EQ(sc.strategy_files, (std::vector<std::string>{in, mx}));
  const engine::Specification& spec = sc.strategy->specification();
  EXPECT_EQ(
      interactions_of(spec),
      (std::vector<std::string>{
          "EXCLUSIVE Help | TRIGGER target:more-satisfied? | ACTIONS adopt-waypoint-at-target"}));
  EXPECT_EQ(cells_of(spec), (std::vector<std::string>{
                                "Scout Help 20 Porter 3 BEST:satisfaction [best satisfaction]",
                                "Porter Help 10 Scout 0 RANDOM [random]"}));
  // The matrix's warnings become the scenario's.
  ASSERT_EQ(sc.warnings.size(), 1u) << describe(sc.warnings);
  EXPECT_TRUE(first_is(sc.warnings, mx, 2, 16, "no distance limit"));
}

TEST(IodaNetLogo, TxtWithoutAFormatIsAnError) {
  TempDir dir;
  dir.write("i.txt", "INTERACTION Help\nEND\n");
  dir.write("m.matrix", "Scout Help 1\n");
  const std::string text = with_ioda("ioda: { interactions: i.txt, matrix: m.matrix }\n");
  const std::string scn = dir.write("scenario.yaml", text);
  const auto d = file_errors_of(scn);
  ASSERT_EQ(d.size(), 1u) << describe(d);
  EXPECT_TRUE(
      first_is(d, scn, 9, column_of(text, 9, "i.txt"), "cannot tell the format of 'i.txt'"));
}

TEST(IodaYamlErrors, UnknownInteractionInTheMatrix) {
  const std::string text = with_ioda(R"(ioda:
  interactions:
    - { name: Settle, actions: [hold-position] }
  matrix:
    - { source: Scout, interaction: Settle, priority: 50 }
    - { source: Porter, interaction: Setle, priority: 50 }
)");
  const auto d = errors_of(text);
  ASSERT_EQ(d.size(), 1u) << describe(d);
  EXPECT_TRUE(
      first_is(d, "bad.yaml", 14, column_of(text, 14, "Setle"), "unknown interaction 'Setle'"));
}

TEST(IodaYamlErrors, BadPolicy) {
  // Located at the value; a quoted value at its opening quote.
  const std::string text = with_ioda(R"(ioda:
  interactions:
    - { name: Help, actions: [adopt-waypoint-at-target] }
  matrix:
    - { source: Scout, interaction: Help, priority: 20, target: Porter, policy: NEAREST }
    - { source: Porter, interaction: Help, priority: 20, target: Scout, policy: "BEST" }
    - source: Porter
      interaction: Help
      priority: 10
      target: Scout
      policy: 'number:3-1'
)");
  const auto d = errors_of(text);
  ASSERT_EQ(d.size(), 3u) << describe(d);
  EXPECT_TRUE(is_diagnostic(d, 0, "bad.yaml", 13, column_of(text, 13, "NEAREST"),
                            "unknown target selection policy 'NEAREST'"));
  EXPECT_TRUE(is_diagnostic(d, 1, "bad.yaml", 14, column_of(text, 14, "\"BEST\""),
                            "BEST needs a reporter"));
  EXPECT_TRUE(is_diagnostic(d, 2, "bad.yaml", 19, column_of(text, 19, "'number"),
                            "minimum above its maximum"));
}

TEST(IodaYamlErrors, NegativeDistance) {
  const std::string text = with_ioda(R"(ioda:
  interactions:
    - { name: Help, actions: [adopt-waypoint-at-target] }
  matrix:
    - { source: Scout, interaction: Help, priority: 20, target: Porter, distance: -2 }
)");
  const auto d = errors_of(text);
  ASSERT_EQ(d.size(), 1u) << describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 13, column_of(text, 13, "-2"), ">= 0"));
}

TEST(IodaYamlErrors, UpdateLineWithATarget) {
  // Located at what an update line must not have, as a disturbance's `to`/`from` are (the
  // item's start may be lines above it).
  const std::string text = with_ioda(R"(ioda:
  interactions:
    - { name: Sense, actions: [update-free-space] }
  matrix:
    - source: Scout
      interaction: Sense
      priority: 10
      update: true
      target: Porter
)");
  const auto d = errors_of(text);
  ASSERT_EQ(d.size(), 1u) << describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 17, column_of(text, 17, "Porter"),
                       "an update line has no target, distance or policy"));
}

TEST(IodaYamlErrors, TermWithABadPrefixIsLocatedAtTheWord) {
  const std::string text = with_ioda(R"(ioda:
  interactions:
    - name: Help
      trigger: ["target:more-satisfied? nto:goal-reached?"]
      condition:
        - not:holding? tagret:follows?
        - 'has-goal?   not:not:following?'
      actions: "adopt-waypoint-at-target not:end-cooperation"
  matrix:
    - { source: Scout, interaction: Help, priority: 20, target: Porter }
)");
  const auto d = errors_of(text);
  ASSERT_EQ(d.size(), 4u) << describe(d);
  EXPECT_TRUE(is_diagnostic(d, 0, "bad.yaml", 12, column_of(text, 12, "nto:"),
                            "'nto:goal-reached?' is not a primitive"));
  EXPECT_TRUE(is_diagnostic(d, 1, "bad.yaml", 14, column_of(text, 14, "tagret:"),
                            "'tagret:follows?' is not a primitive"));
  EXPECT_TRUE(is_diagnostic(d, 2, "bad.yaml", 15, column_of(text, 15, "not:not:"),
                            "'not:not:following?' is not a primitive"));
  EXPECT_TRUE(is_diagnostic(d, 3, "bad.yaml", 16, column_of(text, 16, "not:end"),
                            "not: has no meaning for an action"));
}

TEST(IodaYamlErrors, TermInAStringContinuedOnTheNextLine) {
  // A long trigger line wrapped inside its quotes: the word is on the second line.
  const std::string text = with_ioda(R"(ioda:
  interactions:
    - name: Help
      trigger: ["target:more-satisfied?
                 fulfilment-better-at-target? nto:goal-reached?"]
      actions: [adopt-waypoint-at-target]
  matrix:
    - { source: Scout, interaction: Help, priority: 20, target: Porter }
)");
  const auto d = errors_of(text);
  ASSERT_EQ(d.size(), 1u) << describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 13, column_of(text, 13, "nto:"),
                       "'nto:goal-reached?' is not a primitive"));
}

TEST(IodaYamlErrors, UnknownKeyInAnInteraction) {
  const std::string text = with_ioda(R"(ioda:
  interactions:
    - { name: Help, triggers: ["goal-reached?"], actions: [adopt-waypoint-at-target] }
  matrix:
    - { source: Scout, interaction: Help, priority: 20, target: Porter, distnace: 3 }
)");
  const auto d = errors_of(text);
  ASSERT_EQ(d.size(), 2u) << describe(d);
  EXPECT_TRUE(is_diagnostic(d, 0, "bad.yaml", 11, column_of(text, 11, "triggers"), "triggers"));
  EXPECT_TRUE(is_diagnostic(d, 1, "bad.yaml", 13, column_of(text, 13, "distnace"), "distnace"));
}

TEST(IodaYamlErrors, APerceptionInAFlowListIsQuoted) {
  // yaml-cpp does not read `?` inside a plain scalar of a flow collection: quote it (as
  // DESIGN.md §4 does). The YAML error is located at the `?`.
  const std::string text = with_ioda(R"(ioda:
  interactions:
    - { name: Settle, trigger: [goal-reached?], actions: [hold-position] }
  matrix:
    - { source: Scout, interaction: Settle, priority: 50 }
)");
  const auto d = errors_of(text);
  ASSERT_EQ(d.size(), 1u) << describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 11, column_of(text, 11, "?]"), "YAML syntax"));
}

TEST(IodaYamlErrors, DistanceOrPolicyWithoutATarget) {
  // Without `target:` the cell is degenerate and its distance and policy mean nothing; an
  // update line with them is an error, so this one must not pass without a word either.
  const std::string text = with_ioda(R"(ioda:
  interactions:
    - { name: Help, actions: [adopt-waypoint-at-target] }
  matrix:
    - { source: Scout, interaction: Help, priority: 20, distance: 5, policy: "BEST:satisfaction" }
)");
  try {
    const Scenario sc = load_scenario_text(text, "bad.yaml");
    ASSERT_FALSE(sc.warnings.empty()) << "a degenerate cell with a distance and a policy loads "
                                         "without a warning";
    EXPECT_EQ(sc.warnings[0].where.line, 13) << describe(sc.warnings);
  } catch (const InputError& e) {
    ASSERT_FALSE(e.diagnostics().empty());
    EXPECT_EQ(e.diagnostics()[0].where.line, 13) << describe(e.diagnostics());
  }
}

TEST(IodaYamlErrors, InteractionsWithoutAMatrix) {
  const std::string text = with_ioda(R"(ioda:
  interactions:
    - { name: Help, actions: [adopt-waypoint-at-target] }
)");
  const auto d = errors_of(text);
  ASSERT_EQ(d.size(), 1u) << describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 10, 3, "'ioda' needs both 'interactions' and 'matrix'"));
}

TEST(IodaYamlErrors, DuplicateInteraction) {
  const std::string text = with_ioda(R"(ioda:
  interactions:
    - { name: Help, actions: [adopt-waypoint-at-target] }
    - { name: help, actions: [end-cooperation] }
  matrix:
    - { source: Scout, interaction: Help, priority: 20, target: Porter }
)");
  const auto d = errors_of(text);
  ASSERT_EQ(d.size(), 1u) << describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 12, column_of(text, 12, "help"),
                       "duplicate interaction 'help' (first defined at bad.yaml:11)"));
}

// --- consistency with the scenario's families ----------------------------------------------------

// A strategy in NetLogo files next to a scenario with the families Scout and Porter.
class Consistency : public ::testing::Test {
 protected:
  // Writes the two files and a scenario naming them; its path.
  std::string write(const std::string& interactions, const std::string& matrix) {
    interactions_ = dir_.write("scouts.interactions", interactions);
    matrix_ = dir_.write("scouts.matrix", matrix);
    return dir_.write(
        "scenario.yaml",
        with_ioda("ioda: { interactions: scouts.interactions, matrix: scouts.matrix }\n"));
  }
  std::vector<Diagnostic> errors(const std::string& interactions, const std::string& matrix) {
    return file_errors_of(write(interactions, matrix));
  }
  std::string matrix_line(int line) const {
    return "(matrix line " + matrix_ + ":" + std::to_string(line) + ")";
  }

  TempDir dir_;
  std::string interactions_, matrix_;
};

constexpr const char* kSettleAndHelp =
    "INTERACTION Settle\n"
    "  TRIGGER goal-reached?\n"
    "  ACTIONS hold-position\n"
    "END\n"
    "EXCLUSIVE INTERACTION Help\n"
    "  TRIGGER target:more-satisfied?\n"
    "  ACTIONS adopt-waypoint-at-target\n"
    "END\n";

TEST_F(Consistency, UnknownFamilyInAMatrixLine) {
  const auto d =
      errors(kSettleAndHelp,
             "Scout Settle 50\nDrone Settle 50\nScout Help 20 Drones 5 BEST:satisfaction\n");
  ASSERT_EQ(d.size(), 2u) << describe(d);
  EXPECT_TRUE(is_diagnostic(d, 0, matrix_, 2, 1, "unknown family 'Drone'"));
  EXPECT_TRUE(is_diagnostic(d, 1, matrix_, 3, 15, "unknown family 'Drones'"));
}

TEST_F(Consistency, PerceptionTheFamilyDoesNotProvide) {
  // Located at the term, once per matrix line that puts it on a family.
  const auto d =
      errors("INTERACTION Settle\n  TRIGGER goal-reached? sunny?\n  ACTIONS hold-position\nEND\n",
             "Scout Settle 50\nPorter Settle 40\n");
  ASSERT_EQ(d.size(), 2u) << describe(d);
  EXPECT_TRUE(
      is_diagnostic(d, 0, interactions_, 2, 25,
                    "interaction 'Settle' needs the perception 'sunny?' of family 'Scout' "
                    "(its source here, in its trigger), which that family does not provide"));
  EXPECT_NE(d[0].message.find(matrix_line(1)), std::string::npos) << d[0].message;
  EXPECT_TRUE(is_diagnostic(d, 1, interactions_, 2, 25, "of family 'Porter'"));
  EXPECT_NE(d[1].message.find(matrix_line(2)), std::string::npos) << d[1].message;
}

TEST_F(Consistency, TargetPerception) {
  const auto d = errors(
      "INTERACTION Help\n"
      "  CONDITION not:goal-reached? not:target:sleepy?\n"
      "  ACTIONS adopt-waypoint-at-target\n"
      "END\n",
      "Scout Help 20 Porter 5 BEST:satisfaction\n");
  ASSERT_EQ(d.size(), 1u) << describe(d);
  EXPECT_TRUE(first_is(d, interactions_, 2, 31,
                       "needs the perception 'sleepy?' of family 'Porter' (its target here, in its "
                       "condition)"));
  EXPECT_NE(d[0].message.find(matrix_line(1)), std::string::npos) << d[0].message;
}

TEST_F(Consistency, ReporterUsedAsAPerception) {
  const auto d = errors("INTERACTION Help\n  TRIGGER satisfaction\nEND\n", "Scout Help 1\n");
  ASSERT_EQ(d.size(), 1u) << describe(d);
  EXPECT_TRUE(first_is(d, interactions_, 2, 11, "'satisfaction' is not a perception"));
}

TEST_F(Consistency, UnknownAction) {
  const auto d =
      errors("INTERACTION Help\n  ACTIONS adopt-waypoint-at-target dance target:applaud\nEND\n",
             "Scout Help 20 Porter 5\n");
  ASSERT_EQ(d.size(), 2u) << describe(d);
  EXPECT_TRUE(is_diagnostic(d, 0, interactions_, 2, 36,
                            "needs the action 'dance' of family 'Scout' (its source here)"));
  EXPECT_TRUE(is_diagnostic(d, 1, interactions_, 2, 42,
                            "needs the action 'applaud' of family 'Porter' (its target here)"));
  EXPECT_NE(d[1].message.find(matrix_line(1)), std::string::npos) << d[1].message;
}

TEST_F(Consistency, UnknownActionOfAnUpdateInteraction) {
  const auto d = errors("INTERACTION Sense\n  ACTIONS update-free-space sense-more\nEND\n",
                        "\nScout Sense 10 UPDATE\n");
  ASSERT_EQ(d.size(), 1u) << describe(d);
  EXPECT_TRUE(first_is(d, interactions_, 2, 29, "needs the action 'sense-more'"));
  EXPECT_NE(d[0].message.find(matrix_line(2)), std::string::npos) << d[0].message;
}

TEST_F(Consistency, UnknownBestReporter) {
  const auto d = errors(kSettleAndHelp,
                        "Scout Help 20 Porter 5 BEST:mood\nPorter Help 20 Scout 5 FILTER:choosy\n");
  ASSERT_EQ(d.size(), 2u) << describe(d);
  EXPECT_TRUE(is_diagnostic(d, 0, matrix_, 1, 24,
                            "policy BEST:mood needs the reporter 'mood' of family 'Porter' (the "
                            "target)"));
  EXPECT_TRUE(is_diagnostic(d, 1, matrix_, 2, 24,
                            "needs the reporter 'choosy' of family 'Porter' (the source)"));
}

TEST_F(Consistency, TargetSideTermsOfADegenerateCellAreDropped) {
  // As in NetLogo: with no target, `target:` terms and actions are neither run nor required.
  const Scenario sc = load_path(write(
      "INTERACTION Wave\n  TRIGGER target:sleepy?\n  ACTIONS hold-position target:wave-back\nEND\n",
      "Scout Wave 10\nPorter Wave 5 nobody\n"));
  ASSERT_NE(sc.strategy, nullptr);
  for (const char* family : {"Scout", "Porter"}) {
    SCOPED_TRACE(family);
    const auto f = sc.strategy->family_index(family);
    ASSERT_TRUE(f);
    const auto& cell = sc.strategy->row(*f).blocks.at(0).cells.at(0);
    ASSERT_EQ(cell.triggers.size(), 1u);
    EXPECT_TRUE(cell.triggers[0].empty());  // an empty line is true
    EXPECT_EQ(cell.actions.size(), 1u);
  }
}

TEST(IodaConsistency, InlineYamlPerceptionIsLocatedInTheString) {
  const std::string text = with_ioda(R"(ioda:
  interactions:
    - { name: Settle, trigger: ["goal-reached?   sunny?"], actions: [hold-position] }
  matrix:
    - { source: Porter, interaction: Settle, priority: 50 }
)");
  const auto d = errors_of(text);
  ASSERT_EQ(d.size(), 1u) << describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 11, column_of(text, 11, "sunny?"),
                       "needs the perception 'sunny?' of family 'Porter'"));
  EXPECT_NE(d[0].message.find("(matrix line bad.yaml:13)"), std::string::npos) << d[0].message;
}

// --- the shipped default strategy ----------------------------------------------------------------

TEST(IodaDefault, RobotRowsApplyToEveryFamily) {
  const Scenario sc = load_text(R"(robocoop: 1
name: leader-and-follower
families:
  Leader: {}
  Follower: {}
agents:
  - { id: L1, family: Leader, pose: [0, 0, 0], goal: [10, 0] }
  - { id: F1, family: Follower, pose: [-1, 1, 0], leader: L1, offset: [-1.0, 1.0] }
)");
  ASSERT_NE(sc.strategy, nullptr);
  EXPECT_TRUE(sc.warnings.empty()) << describe(sc.warnings);
  EXPECT_EQ(sc.strategy_files, (std::vector<std::string>{"experiments/ioda/robots.interactions",
                                                         "experiments/ioda/robots.matrix"}));
  const engine::Specification& spec = sc.strategy->specification();
  // Degenerate `Robot` cells once per family; `Robot` -> `Robot` cells once per pair.
  const std::vector<std::string> expected_cells = {
      "Leader StopAtGoal 50 nobody RANDOM [random]",
      "Follower StopAtGoal 50 nobody RANDOM [random]",
      "Leader SaveEnergy 40 nobody RANDOM [random]",
      "Follower SaveEnergy 40 nobody RANDOM [random]",
      "Leader EndCooperation 35 nobody RANDOM [random]",
      "Follower EndCooperation 35 nobody RANDOM [random]",
      "Leader FollowLeader 30 Leader inf BEST:leadership [best leadership]",
      "Leader FollowLeader 30 Follower inf BEST:leadership [best leadership]",
      "Follower FollowLeader 30 Leader inf BEST:leadership [best leadership]",
      "Follower FollowLeader 30 Follower inf BEST:leadership [best leadership]",
      "Leader Sidestep 25 nobody RANDOM [random]",
      "Follower Sidestep 25 nobody RANDOM [random]",
      "Leader GiveWay 24 Leader 3 BEST:closeness [best closeness]",
      "Leader GiveWay 24 Follower 3 BEST:closeness [best closeness]",
      "Follower GiveWay 24 Leader 3 BEST:closeness [best closeness]",
      "Follower GiveWay 24 Follower 3 BEST:closeness [best closeness]",
      "Leader Cooperate 20 Leader 5 BEST:satisfaction [best satisfaction]",
      "Leader Cooperate 20 Follower 5 BEST:satisfaction [best satisfaction]",
      "Follower Cooperate 20 Leader 5 BEST:satisfaction [best satisfaction]",
      "Follower Cooperate 20 Follower 5 BEST:satisfaction [best satisfaction]",
  };
  EXPECT_EQ(cells_of(spec), expected_cells);
  EXPECT_EQ(updates_of(spec), (std::vector<std::string>{
                                  "Leader Localise 30 UPDATE", "Follower Localise 30 UPDATE",
                                  "Leader Perceive 20 UPDATE", "Follower Perceive 20 UPDATE",
                                  "Leader Broadcast 10 UPDATE", "Follower Broadcast 10 UPDATE"}));
  for (const char* family : {"Leader", "Follower"}) {
    SCOPED_TRACE(family);
    const auto f = sc.strategy->family_index(family);
    ASSERT_TRUE(f);
    const engine::Program::Row& row = sc.strategy->row(*f);
    EXPECT_EQ(priorities(row), (std::vector<double>{50, 40, 35, 30, 25, 24, 20}));
    EXPECT_TRUE(row.targeted);
    EXPECT_EQ(row.blocks[3].cells.size(), 2u);  // FollowLeader, on either family
    EXPECT_EQ(priorities(sc.strategy->update_row(*f)), (std::vector<double>{30, 20, 10}));
  }
}

TEST(IodaDefault, OneFamilyNamedRobot) {
  const Scenario sc = load_text(R"(robocoop: 1
name: one-family
families:
  Robot: {}
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0], goal: [10, 0] }
)");
  ASSERT_NE(sc.strategy, nullptr);
  EXPECT_EQ(sc.strategy->specification().cells.size(), 7u);
  EXPECT_EQ(sc.strategy->specification().updates.size(), 3u);
}

}  // namespace
}  // namespace robocoop::experiments
