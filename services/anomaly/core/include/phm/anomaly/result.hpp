// result.hpp: phm::util::Result (common/util), the value-or-reason type of the core libraries.
#pragma once

#include "phm/util/result.hpp"

namespace phm::anomaly {
template <class T>
using Result = util::Result<T>;
}  // namespace phm::anomaly
