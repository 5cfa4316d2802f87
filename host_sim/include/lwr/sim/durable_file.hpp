// Outputs that survive a stopped run (docs/scenarios.md "Outputs"):
//   writeFileAtomically  a result file (summary.json, campaign.csv) is written to PATH.tmp,
//                        flushed to disk and renamed onto PATH: a reader, or a run killed
//                        at any instant, finds the previous file, no file, or the whole new
//                        one, never a part;
//   LineFile             a per-tick log (log.csv, replay.txt) is formatted in memory and
//                        handed to the kernel in whole lines only: a killed run leaves a log
//                        whose every line is complete (the last ones may be missing).
#pragma once

#include <cstddef>
#include <cstdio>
#include <string>

namespace lwr::sim {

// Throws std::runtime_error naming the path when it cannot be written.
void writeFileAtomically(const std::string& path, const std::string& content);

// write(2) until all n bytes are out (a write may take them in parts); false on an error.
bool writeAll(int fd, const char* data, std::size_t n);

class LineFile {
 public:
  explicit LineFile(const std::string& path);  // throws std::runtime_error
  ~LineFile();
  LineFile(const LineFile&) = delete;
  LineFile& operator=(const LineFile&) = delete;

  std::FILE* stream() const { return buffer_; }  // format the current line here
  // The current line is complete: written out once kFlushBytes of whole lines are pending.
  void endLine();

 private:
  static constexpr std::size_t kFlushBytes = 64 * 1024;
  void writePending();

  std::string path_;
  int fd_ = -1;
  std::FILE* buffer_ = nullptr;  // open_memstream over data_ / size_
  char* data_ = nullptr;
  std::size_t size_ = 0;
};

}  // namespace lwr::sim
