/* libFuzzer target: the Wavefront OBJ parser (coil_obj_parse) on arbitrary
 * bytes, under a 64 MiB memory limit. A parsed mesh must be consistent:
 * every triangle index names a vertex. */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include "geometry/mesh_data.h"

#define FUZZ_MEMORY_LIMIT ((size_t)64 << 20)

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    coil_mesh_data mesh;
    coil_context *ctx = coil_context_new(); /* a fresh message for each input */
    if (!ctx) abort();
    coil_status st = coil_obj_parse(ctx, (const char *)data, size, "fuzz.obj", FUZZ_MEMORY_LIMIT, &mesh);
    const char *err = coil_context_error(ctx);
    if (st == COIL_OK) {
        if (mesh.nverts <= 0 || mesh.ntris <= 0 || !mesh.P || !mesh.tris) abort();
        for (long i = 0; i < 3L * mesh.ntris; i++)
            if (mesh.tris[i] < 0 || mesh.tris[i] >= mesh.nverts) abort();
        for (int t = 0; t < mesh.ntris; t++)
            if (mesh.tri_group[t] < 0 || mesh.tri_group[t] >= mesh.ngroups ||
                mesh.tri_material[t] < 0 || mesh.tri_material[t] >= mesh.nmaterials)
                abort();
    } else if (err[0] == '\0') {
        abort(); /* every failure explains itself */
    }
    coil_mesh_data_free(&mesh);
    coil_context_free(ctx);
    return 0;
}
