// The fault schedule reader on arbitrary YAML text: yaml-cpp may refuse the
// text; our reader parses or throws ConfigError, and every fault it returns
// passes FaultSpec::validate (an injector built from it cannot throw).
#include <yaml-cpp/yaml.h>

#include <string>

#include "robot/config/site_config.hpp"
#include "tests/fuzz/fuzz_input.hpp"

using we::fuzz::check;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  YAML::Node root;
  try {
    root = YAML::Load(std::string(reinterpret_cast<const char*>(data), size));
  } catch (const YAML::ParserException&) {
    return 0;
  }
  try {
    for (const auto& f : we::config::read_faults(root, "fuzz.yaml"))
      check(f.validate().empty(), "a fault returned that its own validation refuses");
  } catch (const we::config::ConfigError& e) {
    check(!e.errors().empty(), "a ConfigError that names no problem");
  }
  return 0;
}
