/* SPDX-License-Identifier: GPL-3.0-or-later */
/* geardyn.h: umbrella header of libgeardyn */
#ifndef GEARDYN_GEARDYN_H_
#define GEARDYN_GEARDYN_H_

#include "gd_status.h"
#include <geardyn/gd_version.h>
#include "gd_case.h"
#include "gd_geometry.h"
#include "gd_mesh.h"
#include "gd_model.h"
#include "gd_sim.h"
#include "gd_io.h"
#include "gd_run.h"
#include "gd_analysis.h"
#include "gd_sweep.h"
#include "gd_summary.h"
#include "gd_sweep_table.h"
#include "gd_orbit.h"
#include "gd_embed.h"
#include "gd_json.h"

#endif
