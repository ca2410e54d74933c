#include "canboat_fixture.hpp"

#include <cstdlib>
#include <fstream>
#include <sstream>

namespace usv::test {

bool CanboatMessage::given(const std::string& key) const {
  const auto it = fields.find(key);
  return it != fields.end() && it->second != "-";
}

std::string CanboatMessage::text(const std::string& key) const {
  const std::string& v = fields.at(key);
  return v == "-" ? std::string() : canboat_unpercent(v);
}

std::vector<CanboatMessage> read_canboat_fixture(const std::string& path) {
  std::vector<CanboatMessage> out;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    CanboatMessage m;
    s >> m.recording >> m.line >> m.pgn >> m.source;
    std::string kv;
    while (s >> kv) {
      const std::size_t eq = kv.find('=');
      m.fields[kv.substr(0, eq)] = eq == std::string::npos ? std::string() : kv.substr(eq + 1);
    }
    out.push_back(std::move(m));
  }
  return out;
}

CanboatByLine canboat_by_line(std::vector<CanboatMessage> messages) {
  CanboatByLine by_line;
  for (CanboatMessage& m : messages) {
    auto key = std::make_pair(m.recording, m.line);
    by_line.emplace(std::move(key), std::move(m));
  }
  return by_line;
}

std::string canboat_unpercent(const std::string& s) {
  if (s == "%") return "";
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size()) {
      out.push_back(static_cast<char>(std::strtol(s.substr(i + 1, 2).c_str(), nullptr, 16)));
      i += 2;
    } else {
      out.push_back(s[i]);
    }
  }
  return out;
}

}  // namespace usv::test
