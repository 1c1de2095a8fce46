#pragma once
// A uniquely named scratch directory under /tmp, removed with everything in it when the object goes.
// One helper for every test that writes files (daemon, service and model tests).

#include <stdlib.h>

#include <filesystem>
#include <stdexcept>
#include <string>

#include "text_file.hpp"

namespace rispa::testing {

class ScratchDir {
 public:
  explicit ScratchDir(const std::string& prefix = "rispa-test") {
    std::string name = "/tmp/" + prefix + "-XXXXXX";
    if (::mkdtemp(name.data()) == nullptr) throw std::runtime_error("mkdtemp failed for " + name);
    path_ = name;
  }
  ~ScratchDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  [[nodiscard]] const std::string& path() const noexcept { return path_; }
  [[nodiscard]] std::string file(const std::string& name) const { return path_ + "/" + name; }
  // Writes `text` to the file `name` in the directory and returns its path.
  std::string write(const std::string& name, const std::string& text) const {
    const std::string path = file(name);
    write_file(path, text);
    return path;
  }

 private:
  std::string path_;
};

}  // namespace rispa::testing
