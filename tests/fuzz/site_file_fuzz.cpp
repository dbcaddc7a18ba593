// The site file reader on arbitrary YAML text: yaml-cpp may refuse the text
// (its ParserException, before our reader runs); our reader then parses or
// throws ConfigError (never another exception, never a crash), and a site
// it returns passes the site's own validation (the reader never hands the
// robot a site it would refuse: a crossed zone, a ring in a pond).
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
    return 0;  // not YAML: load_yaml_file reports it with its line
  }
  try {
    const auto site = we::config::read_site(root, "fuzz.yaml");
    check(site.validate().empty(), "a site returned that its own validation refuses");
  } catch (const we::config::ConfigError& e) {
    check(!e.errors().empty(), "a ConfigError that names no problem");
  }
  return 0;
}
