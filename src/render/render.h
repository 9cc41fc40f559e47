/* The render driver (render/render.c): see coil_render in coil/coil.h. */
#ifndef COIL_RENDER_RENDER_H
#define COIL_RENDER_RENDER_H

#include "coil/coil.h"
#include "render/random.h"

#endif
