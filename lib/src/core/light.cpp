#include "penumbra/light.h"

namespace penumbra {

const char* light_type_name(const Light& light) {
  return std::holds_alternative<RectLight>(light) ? "rect" : "linear";
}

}  // namespace penumbra
