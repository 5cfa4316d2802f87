// ARM semihosting calls (ARM "Semihosting for AArch32 and AArch64", v2): r0 = operation,
// r1 = argument (block) pointer, `bkpt 0xAB` on M-profile; QEMU answers them when run
// with -semihosting-config enable=on,target=native.
#include <cstddef>
#include <cstdint>

#include "lwr/hal/cortex_m7/board.hpp"

namespace lwr::hal::cortex_m7 {
namespace {

enum Op : std::uint32_t {
  kSysOpen = 0x01,
  kSysClose = 0x02,
  kSysWrite0 = 0x04,
  kSysWrite = 0x05,
  kSysRead = 0x06,
  kSysFlen = 0x0C,
  kSysGetCmdline = 0x15,
  kSysExitExtended = 0x20,
};
constexpr std::uint32_t kAdpStoppedApplicationExit = 0x20026;

std::int32_t call(std::uint32_t op, const void* arg) {
  register std::uint32_t r0 __asm("r0") = op;
  register const void* r1 __asm("r1") = arg;
  __asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return static_cast<std::int32_t>(r0);
}

std::size_t length(const char* s) {
  std::size_t n = 0;
  while (s[n] != '\0') {
    ++n;
  }
  return n;
}

}  // namespace

void writeString(const char* text) { call(kSysWrite0, text); }

void writeChars(const char* text, std::size_t n) {
  // SYS_WRITE0 needs a terminator; write in chunks through a local buffer.
  char chunk[65];
  while (n > 0) {
    const std::size_t m = n < 64 ? n : 64;
    for (std::size_t i = 0; i < m; ++i) {
      chunk[i] = text[i];
    }
    chunk[m] = '\0';
    call(kSysWrite0, chunk);
    text += m;
    n -= m;
  }
}

void exitProgram(int code) {
  const std::uint32_t block[2] = {kAdpStoppedApplicationExit, static_cast<std::uint32_t>(code)};
  for (;;) {
    call(kSysExitExtended, block);
  }
}

int commandLine(char* buffer, std::size_t capacity) {
  std::uint32_t block[2] = {reinterpret_cast<std::uint32_t>(buffer),
                            static_cast<std::uint32_t>(capacity)};
  if (call(kSysGetCmdline, block) != 0) {
    return -1;
  }
  return static_cast<int>(block[1]);
}

int fileOpen(const char* path, FileMode mode) {
  const std::uint32_t block[3] = {reinterpret_cast<std::uint32_t>(path),
                                  static_cast<std::uint32_t>(mode),
                                  static_cast<std::uint32_t>(length(path))};
  return call(kSysOpen, block);
}

int fileRead(int handle, void* buffer, std::size_t n) {
  const std::uint32_t block[3] = {static_cast<std::uint32_t>(handle),
                                  reinterpret_cast<std::uint32_t>(buffer),
                                  static_cast<std::uint32_t>(n)};
  const std::int32_t not_read = call(kSysRead, block);  // returns bytes NOT read
  if (not_read < 0 || static_cast<std::size_t>(not_read) > n) {
    return -1;
  }
  return static_cast<int>(n - static_cast<std::size_t>(not_read));
}

int fileWrite(int handle, const void* buffer, std::size_t n) {
  const std::uint32_t block[3] = {static_cast<std::uint32_t>(handle),
                                  reinterpret_cast<std::uint32_t>(buffer),
                                  static_cast<std::uint32_t>(n)};
  return call(kSysWrite, block) == 0 ? static_cast<int>(n) : -1;
}

int fileLength(int handle) {
  const std::uint32_t block[1] = {static_cast<std::uint32_t>(handle)};
  return call(kSysFlen, block);
}

int fileClose(int handle) {
  const std::uint32_t block[1] = {static_cast<std::uint32_t>(handle)};
  return call(kSysClose, block);
}

}  // namespace lwr::hal::cortex_m7
