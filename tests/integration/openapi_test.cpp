// The OpenAPI document (docs/openapi.yaml, served at /api/v1/openapi.json)
// against the running server, both ways: every route the server serves is
// documented and every documented operation is served, with the access the
// server enforces; every operation refuses the roles below its access; every
// body refuses an unknown member; every documented request example is
// accepted; and every answer (one per operation) has a documented status
// and validates against its schema (tests/integration/openapi_check.py).
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>

#include "server/api/routes.hpp"
#include "tests/integration/logged_in_server.hpp"

namespace we::server {
namespace {

constexpr const char* kMethods[] = {"get", "put", "post", "delete", "patch"};

http::verb verb_of(const std::string& method) {
  return method == "get"      ? http::verb::get
         : method == "put"    ? http::verb::put
         : method == "post"   ? http::verb::post
         : method == "delete" ? http::verb::delete_
                              : http::verb::patch;
}

class OpenApi : public LoggedInServer {
 protected:
  void SetUp() override {
    start();
    const auto r = as("-", http::verb::get, "/api/v1/openapi.json");  // public
    ASSERT_EQ(r.status, 200u) << r.body;
    EXPECT_EQ(r.content_type, "application/json");
    doc_ = json::parse(r.body);
  }
  /// A local $ref followed to what it names.
  const json& deref(const json& node) const {
    const json* n = &node;
    while (n->is_object() && n->contains("$ref"))
      n = &doc_.at(json::json_pointer((*n)["$ref"].get<std::string>().substr(1)));
    return *n;
  }
  struct Op {
    std::string path;    ///< the template
    std::string method;  ///< lower case
    json op;
    std::string target;  ///< the path with its parameters' examples
    /// The request body's schema and example (null: none documented).
    json body_schema;
    json body_example;
  };
  std::vector<Op> operations() const {
    std::vector<Op> out;
    for (const auto& [path, item] : doc_["paths"].items()) {
      for (const char* m : kMethods) {
        if (!item.contains(m)) continue;
        Op o{path, m, item[m], path, nullptr, nullptr};
        json params = item.value("parameters", json::array());
        for (const auto& p : item[m].value("parameters", json::array())) params.push_back(p);
        for (const auto& raw : params) {
          const auto& p = deref(raw);
          if (p["in"] != "path") continue;
          const std::string name = "{" + p["name"].get<std::string>() + "}";
          const auto at = o.target.find(name);
          EXPECT_TRUE(p.contains("example")) << path << ": path parameter " << name;
          if (at == std::string::npos || !p.contains("example")) continue;
          const auto& e = p["example"];
          o.target.replace(at, name.size(), e.is_string() ? e.get<std::string>() : e.dump());
        }
        if (o.op.contains("requestBody")) {
          const auto& content = deref(o.op["requestBody"])["content"]["application/json"];
          o.body_schema = content["schema"];
          if (content.contains("example")) o.body_example = content["example"];
        }
        out.push_back(std::move(o));
      }
    }
    return out;
  }
  std::string fresh_admin() { return grant(db_, "ada", db::Role::kAdmin); }

  json doc_;
};

TEST_F(OpenApi, TheDocumentListsExactlyTheRoutesTheServerServesWithTheirAccess) {
  EXPECT_EQ(doc_["openapi"], "3.1.0");
  EXPECT_EQ(doc_["info"]["version"], "0.1.0");
  std::set<std::string> documented, served;
  for (const auto& o : operations()) {
    const std::string key = o.method + " " + o.path;
    documented.insert(key);
    const auto m = match_route(verb_of(o.method), o.target);
    ASSERT_NE(m.route, nullptr) << key << " is documented but no route serves " << o.target;
    EXPECT_EQ(m.route->path, o.path) << key;
    EXPECT_TRUE(m.method_allowed) << key << " is documented but the route has no " << o.method;
    const Access access =
        o.method == "get" ? m.route->read : m.route->change;  // the table's, not the handler's
    EXPECT_EQ(o.op.value("x-access", ""), to_string(access)) << key;
  }
  for (const auto& r : routes()) {
    std::string_view list = r.methods;
    while (!list.empty()) {
      const auto end = std::min(list.find(", "), list.size());
      std::string method(list.substr(0, end));
      for (auto& c : method) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      served.insert(method + " " + std::string(r.path));
      list.remove_prefix(std::min(end + 2, list.size()));
    }
  }
  for (const auto& s : served)
    EXPECT_TRUE(documented.contains(s)) << s << " is served, undocumented";
  for (const auto& d : documented)
    EXPECT_TRUE(served.contains(d)) << d << " is documented, not served";
  EXPECT_GE(served.size(), 55u);
}

TEST_F(OpenApi, EveryOperationRefusesTheRolesBelowItsAccess) {
  int checked = 0;
  for (const auto& o : operations()) {
    const std::string access = o.op["x-access"];
    const std::string body = o.method == "post" || o.method == "put" ? "{}" : "";
    const auto v = verb_of(o.method);
    const std::string key = o.method + " " + o.target;
    if (access != "public") {
      const auto r = as("-", v, o.target, body);
      EXPECT_EQ(r.status, 401u) << key << ": " << r.body;
      EXPECT_EQ(r.content_type, "application/problem+json") << key;
      ++checked;
    }
    if (access == "operator" || access == "admin") {
      const auto r = as(viewer_, v, o.target, body);
      EXPECT_EQ(r.status, 403u) << key << ": " << r.body;
      ++checked;
    }
    if (access == "admin") {
      const auto r = as(operator_, v, o.target, body);
      EXPECT_EQ(r.status, 403u) << key << ": " << r.body;
      ++checked;
    }
  }
  EXPECT_GE(checked, 60);
}

TEST_F(OpenApi, EveryBodyRefusesAnUnknownMemberByName) {
  int checked = 0;
  for (const auto& o : operations()) {
    if (o.body_schema.is_null()) continue;
    const auto r = as(fresh_admin(), verb_of(o.method), o.target, R"({"zz_unknown": 1})");
    const std::string key = o.method + " " + o.target;
    EXPECT_EQ(r.status, 400u) << key << ": " << r.body;
    EXPECT_EQ(r.content_type, "application/problem+json") << key;
    const auto p = json::parse(r.body, nullptr, false);
    EXPECT_EQ(p.is_object() ? p.value("field", "") : "", "zz_unknown") << key << ": " << r.body;
    ++checked;
  }
  EXPECT_GE(checked, 25);
}

TEST_F(OpenApi, EveryOperationIsServedItsExampleAcceptedAndItsAnswerDocumented) {
  json answers = json::array();
  for (const auto& o : operations()) {
    std::string body;
    if (!o.body_example.is_null())
      body = o.body_example.dump();
    else if (!o.body_schema.is_null())
      body = "{}";
    const auto r = as(fresh_admin(), verb_of(o.method), o.target, body);
    const std::string key = o.method + " " + o.target;
    EXPECT_NE(r.status, 405u) << key << ": " << r.body;
    EXPECT_EQ(r.body.find("no such endpoint"), std::string::npos) << key << ": " << r.body;
    if (!o.body_example.is_null()) {
      EXPECT_NE(r.status, 400u) << key << " refuses its documented example: " << r.body;
      EXPECT_NE(r.status, 415u) << key << ": " << r.body;
    }
    const bool text = r.content_type.find("json") != std::string::npos;
    answers.push_back({{"path", o.path},
                       {"method", o.method},
                       {"status", r.status},
                       {"content_type", r.content_type},
                       {"body", text ? r.body : std::string(r.body.empty() ? "" : "(binary)")}});
  }
  std::ofstream(dir_.path() / "openapi.json") << doc_.dump(1);
  std::ofstream(dir_.path() / "answers.json") << answers.dump(1);
  const auto out = dir_.path() / "check.txt";
  const std::string cmd =
      "/usr/bin/python3 " +
      (test::source_dir() / "tests" / "integration" / "openapi_check.py").string() + " " +
      dir_.path().string() + " > " + out.string() + " 2>&1";
  const int rc = std::system(cmd.c_str());
  std::stringstream printed;
  printed << std::ifstream(out).rdbuf();
  EXPECT_EQ(rc, 0) << printed.str();
  std::cout << printed.str();
  EXPECT_NE(printed.str().find("openapi_check: "), std::string::npos) << printed.str();
}

}  // namespace
}  // namespace we::server
