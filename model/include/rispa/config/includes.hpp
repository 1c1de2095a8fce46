#pragma once
// Configuration files that include others: a top-level `include = ["calibration.toml", ...]` (paths
// relative to the including file) merges those files into it, so that what a tool measured (a sensor
// calibration, an identified model) lives in its own auto-generated file and the user's file keeps its
// comments. Merging: tables merge key by key; arrays of tables element by element, an element with an
// integer `index` (as [[model.hcs]]) with the element of the same index, any other by position ([[sensor]]
// number N with number N); what has no counterpart is added. A key set in two files is an error naming both
// files and lines. Every merged value keeps its own file and line, which SectionReader's errors name.

#include <toml++/toml.h>

#include <initializer_list>
#include <string>
#include <string_view>

namespace rispa::config {

// parse_file() of `path` with its includes merged (an included file may not include further). A missing,
// unreadable or duplicated included file, an `include` that is not an array of strings, or a key set twice
// is a ConfigError naming the file, line and key.
toml::table parse_file_with_includes(const std::string& path);

// Adds `entry` (written as given: a path relative to the configuration's directory) to the top-level
// `include` array of the configuration file `config_path` unless it is there already, by a small text edit
// that keeps every other byte (comments, layout): into the existing array, or as a new `include` line
// before the first table. Returns whether the file changed. The edited text is checked to parse before it
// replaces the file (written to a temporary file, then renamed). A ConfigError says what went wrong.
bool add_include(const std::string& config_path, const std::string& entry);

// Removes the lines holding `keys` in every [[<array>]] table of the file (each key on lines of its own,
// as written by hand), leaving a comment that says where they went (`moved_to`). Returns how many keys went.
// For a first calibration: the file's own tables give way to the included calibration file.
int remove_array_table_keys(const std::string& config_path, const std::string& array,
                            std::initializer_list<std::string_view> keys, const std::string& moved_to);

// Writes `text` to a temporary file beside `path`, then renames it over `path` (keeping its permissions): a
// reader sees the old file or the new one, never half of one. A ConfigError on failure.
void write_file_atomically(const std::string& path, const std::string& text);

}  // namespace rispa::config
