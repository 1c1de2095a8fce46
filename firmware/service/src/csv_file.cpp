#include <cerrno>
#include <system_error>

#include "rispa/service/telemetry_writer.hpp"

namespace rispa::service {

CsvFile::CsvFile(const std::string& path) : path_(path), file_(std::fopen(path.c_str(), "we")) {
  if (file_ == nullptr) throw std::system_error(errno, std::generic_category(), "telemetry file " + path);
}

CsvFile::~CsvFile() { std::fclose(file_); }

bool CsvFile::write(const std::string& text) noexcept {
  return std::fwrite(text.data(), 1, text.size(), file_) == text.size();
}

bool CsvFile::flush() noexcept { return std::fflush(file_) == 0; }

}  // namespace rispa::service
