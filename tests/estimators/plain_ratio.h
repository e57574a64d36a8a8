#pragma once
// The test estimator of the light-set framework (plain_ratio.cpp): register it with
// integrator::register_integrator(plain_ratio_integrator()) and render with type "plain-ratio".

#include "integrator/direct_light_estimator.h"

namespace penumbra::test {

const integrator::Integrator& plain_ratio_integrator();

}  // namespace penumbra::test
