// The work meter's measurement hook (lwr/qp/work_meter.hpp): empty in the product; weak,
// so that the certificate test's image can link its own timing probe instead.
#include "lwr/qp/work_meter.hpp"

namespace lwr::qp {

__attribute__((weak)) void workProbe(int /*unit_or_event*/, int /*size*/, int /*price*/) {}

}  // namespace lwr::qp
