#include "rispa/config/overrides.hpp"

#include <string_view>

#include "rispa/config/bounded_text.hpp"

namespace rispa::config {
namespace {

constexpr const char* kSource = "--set";

[[noreturn]] void fail(std::size_t index, const std::string& key, const std::string& message) {
  throw ConfigError(kSource, static_cast<int64_t>(index + 1), key, message);
}

std::vector<std::string_view> segments(std::string_view key) {
  std::vector<std::string_view> out;
  for (std::size_t start = 0;;) {
    const std::size_t dot = key.find('.', start);
    out.push_back(key.substr(start, dot == std::string_view::npos ? std::string_view::npos : dot - start));
    if (dot == std::string_view::npos) return out;
    start = dot + 1;
  }
}

}  // namespace

std::vector<Override> parse_overrides(std::span<const std::string> assignments) {
  std::vector<Override> out;
  for (std::size_t n = 0; n < assignments.size(); ++n) {
    const std::string& text = assignments[n];
    const std::size_t eq = text.find('=');
    if (eq == std::string::npos) fail(n, "", "expected section.key=value");
    Override o;
    o.key = text.substr(0, eq);
    for (std::string_view s : segments(o.key)) {
      if (s.empty()) fail(n, o.key, "expected a dotted key such as controller.mode");
    }
    const std::string value = text.substr(eq + 1);
    toml::table parsed;
    bool one_value = false;
    try {
      parsed = toml::parse(std::string_view("v = " + value), std::string_view(kSource));
      one_value = parsed.size() == 1;
    } catch (const toml::parse_error&) {
    }
    // Not one TOML value (a bare word such as sdre): the string itself.
    o.value_holder = one_value ? std::move(parsed) : toml::table{{"v", value}};
    out.push_back(std::move(o));
  }
  return out;
}

void apply_overrides(toml::table& root, const std::vector<Override>& overrides) {
  for (std::size_t n = 0; n < overrides.size(); ++n) {
    const std::vector<std::string_view> path = segments(overrides[n].key);
    toml::table* table = &root;
    for (std::size_t s = 0; s + 1 < path.size(); ++s) {
      toml::node* node = table->get(path[s]);
      if (node == nullptr) node = &table->insert(path[s], toml::table{}).first->second;
      table = node->as_table();
      if (table == nullptr) fail(n, overrides[n].key, "'" + bounded(path[s]) + "' is not a table");
    }
    table->insert_or_assign(path.back(), *overrides[n].value_holder.get("v"));
  }
}

void rethrow_for_overrides(const ConfigError& error, const std::vector<Override>& overrides) {
  // The last override of a key wins, so it is the one to blame.
  for (std::size_t n = overrides.size(); n-- > 0;) {
    const std::string& key = overrides[n].key;
    const bool on_path = error.key() == key || (!error.key().empty() && key.starts_with(error.key() + "."));
    if (on_path) throw ConfigError(kSource, static_cast<int64_t>(n + 1), error.key(), error.message());
  }
  throw error;
}

}  // namespace rispa::config
