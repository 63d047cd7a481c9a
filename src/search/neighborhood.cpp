#include "cloudforge/search/neighborhood.hpp"

#include <cmath>

#include "cloudforge/core/error.hpp"

namespace cloudforge {

void Neighborhood::validate() const {
  if (!(radius >= 0) || !std::isfinite(radius)) {
    throw InvalidArgument("radius", "must be a finite distance >= 0");
  }
  if (k == 0 && radius == 0) throw InvalidArgument("k/radius", "set k > 0, radius > 0, or both");
}

}  // namespace cloudforge
