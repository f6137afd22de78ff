// Test support: a well-formedness check of the report's HTML (every element closed in order, void
// elements aside, comments skipped), shared by the report and autotune tests.
#pragma once

#include <string>
#include <vector>

namespace motortune::testing {

// Checks that every element is closed in order; returns "" or the first problem.
inline std::string well_formed(const std::string& html) {
  static const std::vector<std::string> kVoid = {"meta", "br", "hr", "img", "input", "link", "wbr"};
  std::vector<std::string> open;
  std::size_t at = 0;
  while ((at = html.find('<', at)) != std::string::npos) {
    if (html.compare(at, 4, "<!--") == 0) {
      at = html.find("-->", at);
      if (at == std::string::npos) return "unclosed comment";
      continue;
    }
    if (html.compare(at, 2, "<!") == 0) {
      at = html.find('>', at);
      continue;
    }
    const std::size_t end = html.find('>', at);
    if (end == std::string::npos) return "unclosed tag at " + std::to_string(at);
    const bool closing = html[at + 1] == '/';
    std::size_t name_start = at + (closing ? 2 : 1), name_end = name_start;
    while (name_end < end && (std::isalnum(static_cast<unsigned char>(html[name_end])) || html[name_end] == '-'))
      ++name_end;
    const std::string name = html.substr(name_start, name_end - name_start);
    if (name.empty()) return "stray '<' at " + std::to_string(at);
    if (closing) {
      if (open.empty() || open.back() != name)
        return "</" + name + "> closes <" + (open.empty() ? std::string("nothing") : open.back()) + "> at " + std::to_string(at);
      open.pop_back();
    } else if (html[end - 1] != '/' && std::find(kVoid.begin(), kVoid.end(), name) == kVoid.end()) {
      open.push_back(name);
      if (name == "style" || name == "pre") {  // raw text up to the closing tag
        const std::size_t close = html.find("</" + name + ">", end);
        if (close == std::string::npos) return "unclosed <" + name + ">";
        at = close;
        continue;
      }
    }
    at = end + 1;
  }
  return open.empty() ? "" : "unclosed <" + open.back() + ">";
}

}  // namespace motortune::testing
