#pragma once
// A uniquely named file under the temporary directory, removed when the object goes.

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace rispa::testing {

class TempFile {
 public:
  TempFile(const std::string& name, const std::string& contents)
      : path_(std::filesystem::temp_directory_path() / ("rispa-model-" + std::to_string(::getpid()) + "-" +
                                                        std::to_string(counter()++) + "-" + name)) {
    std::ofstream(path_) << contents;
  }
  ~TempFile() {
    std::error_code ignored;
    std::filesystem::remove(path_, ignored);
  }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;

  [[nodiscard]] std::string path() const { return path_.string(); }

 private:
  static int& counter() {
    static int value = 0;
    return value;
  }
  std::filesystem::path path_;
};

}  // namespace rispa::testing
