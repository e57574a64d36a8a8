#pragma once
// The scene as Python holds it: a Scene, and how long loading it took (the statistics' load
// time, as the command line reports it).

#include "penumbra/scene.h"

namespace penumbra::python {

struct PythonScene : Scene {
  double load_seconds = 0;
};

}  // namespace penumbra::python
