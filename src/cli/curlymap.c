/* coil curlymap PREFIX [--layers N] [--density N] ...: writes the curly
 * maps of a stack of layers once, as OpenEXR files, for HairLayers "maps"
 * to reuse (docs/hair-curly.md). The options are HairLayers' parameters. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/curlymap.h"
#include "state/curly_maps.h"

static int fail(const char *fmt, const char *arg)
{
    fprintf(stderr, "coil curlymap: error: ");
    fprintf(stderr, fmt, arg);
    fprintf(stderr, "\n(see coil --help)\n");
    return 2;
}

static int number(const char *s, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (errno || end == s || *end || !isfinite(v)) return 0;
    *out = v;
    return 1;
}

int coil_cli_curlymap(int argc, char **argv)
{
    coil_curly_params p;
    coil_curly_params_defaults(&p);
    const char *prefix = NULL;
    int layers = 20;
    double max_memory = 8.0 * 1024 * 1024 * 1024;
    for (int i = 2; i < argc; i++) {
        const char *a = argv[i];
        if (a[0] != '-') {
            if (prefix) return fail("more than one prefix given ('%s')", a);
            prefix = a;
            continue;
        }
        if (i + 1 >= argc) return fail("%s needs a value", a);
        double v;
        if (!number(argv[++i], &v)) return fail("'%s' is not a number", argv[i]);
        int whole = v == floor(v) && fabs(v) < 2e9;
        if (strcmp(a, "--layers") == 0 && whole) layers = (int)v;
        else if (strcmp(a, "--density") == 0 && whole) p.density = (int)v;
        else if (strcmp(a, "--resolution") == 0 && whole) p.resolution = (int)v;
        else if (strcmp(a, "--seed") == 0 && whole && v >= 0) p.seed = (uint64_t)v;
        else if (strcmp(a, "--curlradius") == 0) p.curl_radius = (float)v;
        else if (strcmp(a, "--curlfrequency") == 0) p.curl_frequency = (float)v;
        else if (strcmp(a, "--strandradius") == 0) p.strand_radius = (float)v;
        else if (strcmp(a, "--depth") == 0) p.depth = (float)v;
        else if (strcmp(a, "--slice") == 0) p.slice = (float)v;
        else if (strcmp(a, "--lengthvariation") == 0) p.length_variation = (float)v;
        else if (strcmp(a, "--max-memory") == 0 && v > 0) max_memory = v;
        else return fail("unknown option or bad value: '%s'", a);
    }
    if (!prefix) return fail("%s", "needs a file prefix (the maps are PREFIX.opacity.NN.exr, PREFIX.tangent.NN.exr)");
    char err[1024] = "";
    coil_context *ctx = coil_context_new();
    if (!ctx) return fail("%s", "out of memory");
    coil_context_set_memory_limit(ctx, (size_t)max_memory);
    coil_status st = coil_curly_maps_write(ctx, prefix, &p, layers, err, sizeof err);
    coil_context_free(ctx);
    if (st != COIL_OK) {
        fprintf(stderr, "coil curlymap: error: %s\n", err);
        return st == COIL_ERROR_IO ? 1 : 2;
    }
    return 0;
}
