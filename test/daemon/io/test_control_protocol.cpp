#include <catch2/catch.hpp>
#include <cstring>
#include <nlohmann/json.hpp>
#include <string>

#include "quadtrack/daemon/io/control_protocol.hpp"
#include "quadtrack/daemon/io/daemon_status.hpp"

using namespace quadtrack::daemon;

TEST_CASE("control_protocol: every command parses") {
  struct Case {
    const char* line;
    OperatorCommand command;
  };
  const Case cases[] = {
      {R"({"cmd":"status"})", OperatorCommand::kStatus},
      {R"({"cmd":"takeoff"})", OperatorCommand::kTakeoff},
      {R"({"cmd":"land"})", OperatorCommand::kLand},
      {R"({"cmd":"hold"})", OperatorCommand::kHold},
      {R"({"cmd":"mission","name":"square"})", OperatorCommand::kMission},
      {R"({"cmd":"emergency"})", OperatorCommand::kEmergency},
      {R"({"cmd":"reset"})", OperatorCommand::kReset},
  };
  for (const auto& c : cases) {
    INFO(c.line);
    const ParseResult r = parse_request(c.line);
    REQUIRE(r.ok);
    CHECK(r.error == nullptr);
    CHECK(r.request.command == c.command);
    // format_request is the inverse.
    const ParseResult again = parse_request(format_request(r.request));
    REQUIRE(again.ok);
    CHECK(again.request.command == c.command);
    CHECK(std::strcmp(again.request.mission, r.request.mission) == 0);
  }
  const ParseResult m = parse_request(" {\"name\" : \"square-2.b_c\", \"cmd\":\"mission\"}\r\n");
  REQUIRE(m.ok);
  CHECK(std::string(m.request.mission) == "square-2.b_c");
  const ParseResult s = parse_request(R"({"cmd":"status","json":true})");
  REQUIRE(s.ok);
  CHECK(s.request.json);
  CHECK_FALSE(parse_request(R"({"cmd":"status"})").request.json);
}

TEST_CASE("control_protocol: malformed requests get a reason") {
  struct Case {
    std::string line;
    const char* reason_contains;
  };
  const std::string long_name(64, 'a');
  const Case cases[] = {
      {"", "empty"},
      {"\n", "empty"},
      {"{", "malformed"},
      {"not json", "malformed"},
      {R"({"cmd":"status"} trailing)", "malformed"},
      {"{\"cmd\":\"st\xff\xfe\"}", "malformed"},  // not UTF-8
      {std::string("{\"cmd\":\"status\"\0}", 17), "NUL"},
      // nlohmann takes a NUL as the end of input: without the check this parses as land.
      {std::string("{\"cmd\":\"land\"}\0{\"cmd\":\"takeoff\"}", 32), "NUL"},
      {std::string("{\"cmd\":\"land\"}\0", 15), "NUL"},
      {"[1,2,3]", "not a JSON object"},
      {"\"status\"", "not a JSON object"},
      {"null", "not a JSON object"},
      {"{}", "missing"},
      {R"({"command":"status"})", "missing"},
      {R"({"cmd":7})", "not a string"},
      {R"({"cmd":null})", "not a string"},
      {R"({"cmd":["land"]})", "not a string"},
      {R"({"cmd":"fly"})", "unknown command"},
      {R"({"cmd":"LAND"})", "unknown command"},
      {R"({"cmd":"land","now":true})", "unknown field"},
      {R"({"cmd":"land","name":"square"})", "unknown field"},
      {R"({"cmd":"status","json":"yes"})", "not a boolean"},
      {R"({"cmd":"mission"})", "needs"},
      {R"({"cmd":"mission","name":3})", "not a string"},
      {R"({"cmd":"mission","name":""})", "1 to 63"},
      {R"({"cmd":"mission","name":"../etc"})", "1 to 63"},
      {R"({"cmd":"mission","name":"a b"})", "1 to 63"},
      {R"({"cmd":"mission","name":")" + long_name + R"("})", "1 to 63"},
      {std::string(kMaxRequestBytes + 1, ' '), "too long"},
      {std::string(400, '[') + std::string(400, ']'), "not a JSON object"},
  };
  for (const auto& c : cases) {
    INFO("line: " << c.line.substr(0, 80));
    ParseResult r;
    REQUIRE_NOTHROW(r = parse_request(c.line));
    CHECK_FALSE(r.ok);
    REQUIRE(r.error != nullptr);
    CHECK(std::string(r.error).find(c.reason_contains) != std::string::npos);
  }
  // The longest name that fits is accepted.
  const std::string name63(63, 'z');
  const ParseResult ok = parse_request(R"({"cmd":"mission","name":")" + name63 + R"("})");
  REQUIRE(ok.ok);
  CHECK(std::string(ok.request.mission) == name63);
}

TEST_CASE("control_protocol: a duplicate key is refused - the last one would win (issue 25)") {
  // nlohmann keeps the last value of a repeated key: without the check the
  // first line is a land request that reads as status to anyone who looks at
  // its first "cmd".
  const std::string cases[] = {
      R"({"cmd":"status","cmd":"land"})",
      R"({"cmd":"land","cmd":"land"})",
      R"({"cmd":"status","c\u006dd":"emergency"})",  // the same key, escaped
      R"({"cmd":"mission","name":"square","name":"other"})",
      R"({"cmd":"status","json":true,"json":false})",
  };
  for (const auto& line : cases) {
    INFO("line: " << line);
    const ParseResult r = parse_request(line);
    CHECK_FALSE(r.ok);
    REQUIRE(r.error != nullptr);
    CHECK(std::string(r.error) == "duplicate key in the request");
  }
  // Equal keys in different objects are not duplicates (and a nested object is still refused).
  const ParseResult nested = parse_request(R"({"cmd":"status","json":{"cmd":1}})");
  CHECK_FALSE(nested.ok);
  CHECK(std::string(nested.error).find("not a boolean") != std::string::npos);
  CHECK(parse_request(R"({"cmd":"land"})").ok);
}

TEST_CASE("control_protocol: random bytes never throw and never pass as a command by accident") {
  std::uint64_t seed = 12345;
  const auto next = [&seed] {
    seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<unsigned>(seed >> 33);
  };
  const std::string alphabet = "{}[]\":,cmdstauklnoh 0123456789truefalsnl\\\x01\xff";
  int accepted = 0;
  for (int i = 0; i < 20000; ++i) {
    std::string line;
    const unsigned n = next() % 64;
    for (unsigned k = 0; k < n; ++k) line += alphabet[next() % alphabet.size()];
    ParseResult r;
    REQUIRE_NOTHROW(r = parse_request(line));
    if (r.ok) {
      ++accepted;
      CHECK(nlohmann::json::parse(line, nullptr, false).is_object());
    } else {
      CHECK(r.error != nullptr);
    }
  }
  INFO("accepted " << accepted);
  SUCCEED();
}

TEST_CASE("control_protocol: a verdict reply - accepted or refused with the reason") {
  const std::string accepted = reply_verdict(Verdict::kAccepted, "none");
  CHECK(accepted.find('\n') == accepted.size() - 1);
  const auto a = nlohmann::json::parse(accepted);
  CHECK(a["ok"] == true);
  CHECK(a["verdict"] == "accepted");
  CHECK_FALSE(a.contains("reason"));
  const std::string refused = reply_verdict(Verdict::kRefused, "operator_emergency");
  CHECK(refused.find('\n') == refused.size() - 1);
  const auto r = nlohmann::json::parse(refused);
  CHECK(r["ok"] == false);
  CHECK(r["verdict"] == "refused");
  CHECK(r["reason"] == "operator_emergency");
  CHECK(r["error"] == "operator_emergency");
}

TEST_CASE("control_protocol: pending and in-effect verdicts are ok - not accepted - with a reason") {
  const auto p = nlohmann::json::parse(reply_verdict(Verdict::kPending, "navdata_lost"));
  CHECK(p["ok"] == true);
  CHECK(p["verdict"] == "pending");
  CHECK(p["reason"] == "navdata_lost");
  CHECK_FALSE(p.contains("error"));
  const auto e = nlohmann::json::parse(reply_verdict(Verdict::kInEffect, "drone_landed"));
  CHECK(e["ok"] == true);
  CHECK(e["verdict"] == "in_effect");
  CHECK(e["reason"] == "drone_landed");
}

TEST_CASE("control_protocol: replies are one JSON line") {
  const auto ok = nlohmann::json::parse(reply_ok());
  CHECK(ok["ok"] == true);
  CHECK(reply_ok().back() == '\n');

  const std::string err = reply_error("bad \"thing\"\n\xff");
  CHECK(err.back() == '\n');
  CHECK(err.find('\n') == err.size() - 1);
  const auto e = nlohmann::json::parse(err);
  CHECK(e["ok"] == false);
  CHECK(e["error"].get<std::string>().rfind("bad \"thing\"\n", 0) == 0);

  DaemonStatus status;
  set_text(status.state, "flying");
  status.d_m = 0.25;
  const std::string line = reply_ok(status);
  CHECK(line.find('\n') == line.size() - 1);
  const auto s = nlohmann::json::parse(line);
  CHECK(s["ok"] == true);
  CHECK(s["status"]["state"] == "flying");
  CHECK(s["status"]["d_m"] == Approx(0.25));
}
