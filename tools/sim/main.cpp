#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <iostream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "quadtrack/config/schema_json.hpp"
#include "sim_schema.hpp"

namespace {
constexpr const char* kUsage =
    "usage: quadtrack-sim run --config FILE [--set key=value ...] [--duration S] [--out "
    "flight.csv]\n"
    "       quadtrack-sim serve --config FILE [--set key=value ...] [--duration S]\n"
    "       quadtrack-sim tpc --dt S --lag-s T [--delay-s L] [--x0 M] [--channel x|y|z]\n"
    "                         [--config FILE] [--set control.tpc.KEY=VALUE ...] < reference\n"
    "       quadtrack-sim --print-schema   (its config keys: type, default, range, unit, doc; "
    "JSON)\n";
}

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << kUsage;
    return 64;
  }
  // stdout carries what scripts parse (the JSON summary, the ports line): logs go to stderr.
  spdlog::set_default_logger(spdlog::stderr_color_mt("quadtrack-sim"));
  const std::string command = argv[1];
  const std::vector<std::string> args(argv + 2, argv + argc);
  if (command == "run") return quadtrack::sim_tool::run_command(args);
  if (command == "serve") return quadtrack::sim_tool::serve_command(args);
  if (command == "tpc") return quadtrack::sim_tool::tpc_command(args);
  if (command == "--print-schema") {
    std::cout << quadtrack::config::schema_json(quadtrack::sim_tool::sim_schema());
    return 0;
  }
  if (command == "--help" || command == "-h") {
    std::cout << kUsage;
    return 0;
  }
  std::cerr << "quadtrack-sim: unknown command '" << command << "'\n" << kUsage;
  return 64;
}
