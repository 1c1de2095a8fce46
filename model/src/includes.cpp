#include "rispa/config/includes.hpp"

#include <filesystem>
#include <set>
#include <string_view>

#include "rispa/config/bounded_text.hpp"
#include "rispa/config/section_reader.hpp"

namespace rispa::config {
namespace {

constexpr std::string_view kIncludeKey = "include";

int64_t line_of(const toml::node& node) { return static_cast<int64_t>(node.source().begin.line); }

std::string file_of(const toml::node& node, const std::string& fallback) {
  return node.source().path ? *node.source().path : fallback;
}

[[noreturn]] void set_twice(const toml::node& existing, const toml::node& added, const std::string& key,
                            const std::string& added_file) {
  throw ConfigError(file_of(added, added_file), line_of(added), key,
                    "also set in " + bounded(file_of(existing, "?"), kMaxQuotedPathBytes) + ":" +
                        std::to_string(line_of(existing)) + ": a key may be set in one file only");
}

void merge_table(toml::table& into, toml::table& from, const std::string& prefix, const std::string& file);

std::optional<int64_t> index_of(const toml::node& element) {
  const toml::table* table = element.as_table();
  if (table == nullptr) return std::nullopt;
  const toml::node* index = table->get("index");
  if (index == nullptr || !index->is_integer()) return std::nullopt;
  return index->as_integer()->get();
}

void merge_array_of_tables(toml::array& into, toml::array& from, const std::string& key,
                           const std::string& file) {
  const std::size_t own = into.size();
  for (std::size_t n = 0; n < from.size(); ++n) {
    toml::table& element = *from.get(n)->as_table();
    toml::table* match = nullptr;
    if (const auto index = index_of(element)) {
      for (std::size_t m = 0; m < own && match == nullptr; ++m) {
        if (index_of(*into.get(m)) == index) match = into.get(m)->as_table();
      }
    } else if (n < own) {
      match = into.get(n)->as_table();
    }
    const std::string element_key = key + "[" + std::to_string(n + 1) + "]";
    if (match == nullptr) {
      into.push_back(std::move(element));
      continue;
    }
    // The matching `index` is the same value, not a key set twice.
    if (index_of(element)) element.erase("index");
    merge_table(*match, element, element_key, file);
  }
}

void merge_table(toml::table& into, toml::table& from, const std::string& prefix, const std::string& file) {
  for (auto&& [name, node] : from) {
    const std::string key = prefix.empty() ? std::string(name.str()) : prefix + "." + std::string(name.str());
    toml::node* existing = into.get(name.str());
    if (existing == nullptr) {
      // `from` is consumed: its values move into `into`. (A structured binding cannot be captured before
      // clang 16, hence the copy of the name.)
      const std::string_view inserted = name.str();
      node.visit([&into, inserted](auto& concrete) { into.insert(inserted, std::move(concrete)); });
    } else if (existing->is_table() && node.is_table()) {
      merge_table(*existing->as_table(), *node.as_table(), key, file);
    } else if (existing->is_array_of_tables() && node.is_array_of_tables()) {
      merge_array_of_tables(*existing->as_array(), *node.as_array(), key, file);
    } else {
      set_twice(*existing, node, key, file);
    }
  }
}

// The included paths in order, each checked: a string naming a file not named before.
std::vector<std::filesystem::path> included_paths(const toml::table& root, const std::string& path) {
  std::vector<std::filesystem::path> paths;
  const toml::node* include = root.get(kIncludeKey);
  if (include == nullptr) return paths;
  const auto fail = [&](const toml::node& at, const std::string& message) {
    throw ConfigError(path, line_of(at), std::string(kIncludeKey), message);
  };
  const toml::array* array = include->as_array();
  if (array == nullptr) fail(*include, "expected an array of file names (include = [\"calibration.toml\"])");
  const std::filesystem::path base = std::filesystem::path(path).parent_path();
  std::set<std::filesystem::path> seen;
  for (const toml::node& element : *array) {
    const auto* name = element.as_string();
    if (name == nullptr || name->get().empty()) fail(element, "each entry is a file name (a string)");
    const std::filesystem::path included = (base / name->get()).lexically_normal();
    if (!seen.insert(included).second)
      fail(element, "'" + bounded(name->get(), kMaxQuotedPathBytes) + "' twice");
    std::error_code error;
    if (!std::filesystem::is_regular_file(included, error)) {
      fail(element, "included file '" + bounded(included.string(), kMaxQuotedPathBytes) +
                        "' does not exist (or is not a file)");
    }
    paths.push_back(included);
  }
  return paths;
}

}  // namespace

toml::table parse_file_with_includes(const std::string& path) {
  toml::table root = parse_file(path);
  const std::vector<std::filesystem::path> paths = included_paths(root, path);
  root.erase(kIncludeKey);
  for (const std::filesystem::path& included : paths) {
    toml::table part = parse_file(included.string());
    if (const toml::node* nested = part.get(kIncludeKey)) {
      throw ConfigError(included.string(), line_of(*nested), std::string(kIncludeKey),
                        "an included file may not include others");
    }
    merge_table(root, part, "", included.string());
  }
  return root;
}

}  // namespace rispa::config
