// Version string of the firmware build (placeholder source so the library always has one TU).
namespace lwr {
const char* firmwareVersion() { return "0.1"; }
}  // namespace lwr
