// The journal of a running campaign (DIR/campaign.partial.csv, docs/reliability.md §3): the
// campaign.csv header, then one line per finished run, each handed to the system in one
// write(2) and flushed to disk before the next run starts. A campaign killed at any instant
// leaves every finished run in it, at most the line being written cut; --resume reads it
// back and runs only what is missing.
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "campaign.hpp"
#include "lwr/sim/durable_file.hpp"

namespace lwr::campaign {

Journal::Journal(const std::string& path, const std::vector<RunRow>& done) : path_(path) {
  std::string text = csvHeaderLine();
  for (const RunRow& r : done) text += csvRowLine(r);
  sim::writeFileAtomically(path, text);  // the rows kept by a resume, without a cut tail
  fd_ = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd_ < 0) throw std::runtime_error("cannot append to " + path);
}

Journal::~Journal() { ::close(fd_); }

void Journal::append(const RunRow& r) {
  const std::string line = csvRowLine(r);
  if (!sim::writeAll(fd_, line.data(), line.size()) || ::fsync(fd_) != 0)
    throw std::runtime_error("cannot append to " + path_ + ": " + std::strerror(errno));
}

std::vector<RunRow> readJournal(const std::string& path) {
  const CsvLines f = readCsvLines(path);
  if (!f.cut_tail.empty()) {
    std::printf("resume: %s: dropped a line cut while it was written (%zu bytes)\n", path.c_str(),
                f.cut_tail.size());
  }
  return parseRows(path, f.lines, 1, f.lines.size());
}

}  // namespace lwr::campaign
