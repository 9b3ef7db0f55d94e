// tracer/field_lines.h — removed at merge: the field overlay's public functions
// (render_field_lines, composite_field_lines) are in tracer/render.h; this forwarder keeps
// cli/cmd_demo.cpp (another part of issue 19) building until it includes render.h.
#pragma once

#include "tracer/render.h"  // removed at merge
