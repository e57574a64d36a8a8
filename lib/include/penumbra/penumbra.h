#pragma once
// Penumbra's public API in one include: scenes, mesh IO, lights and their closed forms,
// rendering. The colour stage (OCIO output transforms, EXR and PNG IO) is in penumbra/color/.

#include "penumbra/atomic_file.h"
#include "penumbra/camera.h"
#include "penumbra/error.h"
#include "penumbra/flip.h"
#include "penumbra/image.h"
#include "penumbra/irradiance.h"
#include "penumbra/light.h"
#include "penumbra/math.h"
#include "penumbra/mesh.h"
#include "penumbra/mesh_analysis.h"
#include "penumbra/mesh_io.h"
#include "penumbra/metrics.h"
#include "penumbra/plugin.h"
#include "penumbra/render.h"
#include "penumbra/render_report.h"
#include "penumbra/scene.h"
#include "penumbra/scene_loader.h"
#include "penumbra/version.h"
