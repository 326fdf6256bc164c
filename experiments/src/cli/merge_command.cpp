#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "robocoop/experiments/database.hpp"

namespace robocoop::experiments::cli {

namespace fs = std::filesystem;

int merge_command(const MergeArgs& args) {
  // Every input is checked before the output is touched: bad input writes nothing.
  for (const std::string& in : args.inputs) {
    std::error_code ec;
    if (!fs::is_regular_file(in)) {
      std::cerr << in << ":1:1: error: no such database\n";
      return 2;
    }
    if (fs::exists(args.out) && fs::equivalent(in, args.out, ec)) {
      std::cerr << in << ":1:1: error: the output is also an input\n";
      return 2;
    }
    try {
      check_robocoop_database(in);
    } catch (const DatabaseError& e) {
      std::cerr << in << ":1:1: error: " << e.what() << "\n";
      return 2;
    }
  }
  try {
    const fs::path parent = fs::path(args.out).parent_path();
    if (!parent.empty()) fs::create_directories(parent);
    Database db(args.out);
    Database::MergeCount total;
    for (const std::string& in : args.inputs) {
      const Database::MergeCount c = db.merge_from(in);
      total.added += c.added;
      total.replaced += c.replaced;
      total.kept += c.kept;
    }
    if (!args.quiet)
      std::cout << args.out << ": " << total.added << " runs added, " << total.replaced
                << " replaced by a done one, " << total.kept << " already there\n";
  } catch (const DatabaseError& e) {
    std::cerr << args.out << ":1:1: error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}

}  // namespace robocoop::experiments::cli
