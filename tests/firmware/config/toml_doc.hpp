#pragma once
// A tiny TOML document builder for table-driven config tests: sections of key = value
// lines (values as raw TOML text), rendered with the line number of every key recorded, so
// a test can check the line an error message reports without trusting the parser.
#include <cstddef>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace usv::fw::test {

struct Section {
  std::string header;  // "" (root), "[route]", "[[obstacle]]"
  std::vector<std::pair<std::string, std::string>> keys;
};

class TomlDoc {
 public:
  TomlDoc& section(const std::string& header) {
    sections_.push_back(Section{header, {}});
    return *this;
  }
  TomlDoc& kv(const std::string& key, const std::string& value) {
    sections_.back().keys.emplace_back(key, value);
    return *this;
  }

  // The n-th section with this header (n counts from 0), or nullptr.
  Section* find(const std::string& header, std::size_t n = 0) {
    for (Section& s : sections_) {
      if (s.header == header && n-- == 0) return &s;
    }
    return nullptr;
  }

  // Replaces the value of an existing key, or appends the key to the section.
  bool set(const std::string& header, const std::string& key, const std::string& value,
           std::size_t n = 0) {
    Section* s = find(header, n);
    if (s == nullptr) return false;
    for (auto& kv : s->keys) {
      if (kv.first == key) {
        kv.second = value;
        return true;
      }
    }
    s->keys.emplace_back(key, value);
    return true;
  }

  bool erase(const std::string& header, const std::string& key, std::size_t n = 0) {
    Section* s = find(header, n);
    if (s == nullptr) return false;
    for (auto it = s->keys.begin(); it != s->keys.end(); ++it) {
      if (it->first == key) {
        s->keys.erase(it);
        return true;
      }
    }
    return false;
  }

  bool erase_section(const std::string& header) {
    for (auto it = sections_.begin(); it != sections_.end(); ++it) {
      if (it->header == header) {
        sections_.erase(it);
        return true;
      }
    }
    return false;
  }

  // Renders the document; line_of("route.acceptance_radius_m") (or "obstacle[1].x_m")
  // is then the 1-based line of that key.
  std::string render() {
    lines_.clear();
    std::string out;
    int line = 1;
    std::map<std::string, int> array_index;
    for (const Section& s : sections_) {
      std::string prefix;
      if (!s.header.empty()) {
        out += s.header + "\n";
        ++line;
        if (s.header.rfind("[[", 0) == 0) {
          const std::string name = s.header.substr(2, s.header.size() - 4);
          prefix = name + "[" + std::to_string(array_index[name]++) + "].";
        } else {
          prefix = s.header.substr(1, s.header.size() - 2) + ".";
        }
      }
      for (const auto& kv : s.keys) {
        out += kv.first + " = " + kv.second + "\n";
        lines_[prefix + kv.first] = line++;
      }
      out += "\n";
      ++line;
    }
    return out;
  }

  int line_of(const std::string& dotted) const {
    auto it = lines_.find(dotted);
    return it == lines_.end() ? 0 : it->second;
  }

 private:
  std::vector<Section> sections_;
  std::map<std::string, int> lines_;
};

}  // namespace usv::fw::test
