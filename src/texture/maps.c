/* Maps built on the lookups: bump maps (Blinn 1978, "Simulation of Wrinkled
 * Surfaces"), tangent maps (a unit vector per texel, the textured hair
 * layers' strand direction: thesis appendix A), and reading texture()
 * options from shader parameters. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "texture/texture.h"
#include "util/vecmath.h"

#define CHUNK 64

static coil_vec3 unit_or(coil_vec3 v, coil_vec3 fallback)
{
    float len = v3_length(v);
    return len > 0.0f && isfinite(len) ? v3_scale(v, 1.0f / len) : fallback;
}

/* (s, t) half a step (ds, dt) back and forward. */
static void half_steps(int n, const float *s, const float *t, const float *ds, const float *dt, float *s0,
                       float *t0, float *s1, float *t1)
{
    for (int k = 0; k < n; k++) {
        s0[k] = s[k] - 0.5f * ds[k];
        t0[k] = t[k] - 0.5f * dt[k];
        s1[k] = s[k] + 0.5f * ds[k];
        t1[k] = t[k] + 0.5f * dt[k];
    }
}

void coil_texture_bump(const coil_texture *tex, const coil_texture_options *opt, const coil_shading_grid *grid,
                       const float *s, const float *t, float amplitude, coil_vec3 *Nout)
{
    if (!grid || !Nout || grid->count <= 0 || !grid->N) return;
    if (!s) s = grid->s;
    if (!t) t = grid->t;
    coil_texture_options one;
    if (opt) one = *opt;
    else coil_texture_options_init(&one);
    one.channels = 1;
    const coil_vec3 up = v3(0.0f, 0.0f, 1.0f);
    float dsu[CHUNK], dtu[CHUNK], dsv[CHUNK], dtv[CHUNK];
    float s0[CHUNK], t0[CHUNK], s1[CHUNK], t1[CHUNK];
    float hu0[CHUNK], hu1[CHUNK], hv0[CHUNK], hv1[CHUNK];
    for (int first = 0; first < grid->count; first += CHUNK) {
        int n = grid->count - first < CHUNK ? grid->count - first : CHUNK;
        int bumped = tex && s && t && grid->dPdu && grid->dPdv && grid->du && grid->dv;
        if (bumped) {
            coil_texture_grid_footprint(grid, s, t, first, n, dsu, dtu, dsv, dtv);
            /* Central differences of the height across one micropolygon
             * along u and along v, each lookup filtered over the point's
             * footprint, so the slope stays inside the surface's span. */
            half_steps(n, s + first, t + first, dsu, dtu, s0, t0, s1, t1);
            coil_texture_lookup(tex, &one, n, s0, t0, dsu, dtu, dsv, dtv, hu0);
            coil_texture_lookup(tex, &one, n, s1, t1, dsu, dtu, dsv, dtv, hu1);
            half_steps(n, s + first, t + first, dsv, dtv, s0, t0, s1, t1);
            coil_texture_lookup(tex, &one, n, s0, t0, dsu, dtu, dsv, dtv, hv0);
            coil_texture_lookup(tex, &one, n, s1, t1, dsu, dtu, dsv, dtv, hv1);
        }
        for (int k = 0; k < n; k++) {
            int i = first + k;
            coil_vec3 nn = unit_or(grid->N[i], up);
            if (!bumped) {
                Nout[i] = nn;
                continue;
            }
            coil_vec3 Pu = grid->dPdu[i], Pv = grid->dPdv[i];
            coil_vec3 cross = v3_cross(Pu, Pv);
            float du = grid->du[i], dv = grid->dv[i];
            if (!(v3_length(cross) > 0.0f) || !(fabsf(du) > 0.0f) || !(fabsf(dv) > 0.0f)) {
                Nout[i] = nn;
                continue;
            }
            /* Heights per unit u and v. */
            float dhdu = amplitude * (hu1[k] - hu0[k]) / du, dhdv = amplitude * (hv1[k] - hv0[k]) / dv;
            coil_vec3 X = v3_add(cross, v3_add(v3_scale(v3_cross(nn, Pv), dhdu), v3_scale(v3_cross(Pu, nn), dhdv)));
            /* dPdu x dPdv may face away from N (orientation, flipped
             * normals): the bumped normal keeps N's side. */
            if (v3_dot(cross, nn) < 0.0f) X = v3_scale(X, -1.0f);
            Nout[i] = unit_or(X, nn);
        }
    }
}

void coil_texture_tangent(const coil_texture *tex, const coil_texture_options *opt, const coil_shading_grid *grid,
                          const float *s, const float *t, coil_vec3 *Tout)
{
    if (!grid || !Tout || grid->count <= 0) return;
    if (!s) s = grid->s;
    if (!t) t = grid->t;
    coil_color rgb[CHUNK];
    for (int first = 0; first < grid->count; first += CHUNK) {
        int n = grid->count - first < CHUNK ? grid->count - first : CHUNK;
        int mapped = tex && s && t;
        if (mapped) {
            /* A sub-grid view so the footprint sees the grid's neighbours. */
            float dsu[CHUNK], dtu[CHUNK], dsv[CHUNK], dtv[CHUNK], out[CHUNK * 3];
            coil_texture_options three;
            if (opt) three = *opt;
            else coil_texture_options_init(&three);
            three.channels = 3;
            coil_texture_grid_footprint(grid, s, t, first, n, dsu, dtu, dsv, dtv);
            coil_texture_lookup(tex, &three, n, s + first, t + first, dsu, dtu, dsv, dtv, out);
            for (int k = 0; k < n; k++) rgb[k] = (coil_color){out[3 * k], out[3 * k + 1], out[3 * k + 2]};
        }
        for (int k = 0; k < n; k++) {
            int i = first + k;
            coil_vec3 z = unit_or(grid->N ? grid->N[i] : v3(0, 0, 1), v3(0, 0, 1));
            coil_vec3 pu = grid->dPdu ? grid->dPdu[i] : v3(1, 0, 0);
            coil_vec3 x = unit_or(v3_sub(pu, v3_scale(z, v3_dot(pu, z))), unit_or(pu, v3(1, 0, 0)));
            if (!mapped) {
                Tout[i] = x;
                continue;
            }
            coil_vec3 y = v3_cross(z, x);
            float tx = 2.0f * rgb[k].r - 1.0f, ty = 2.0f * rgb[k].g - 1.0f, tz = 2.0f * rgb[k].b - 1.0f;
            coil_vec3 T = v3_add(v3_add(v3_scale(x, tx), v3_scale(y, ty)), v3_scale(z, tz));
            Tout[i] = unit_or(T, x);
        }
    }
}

/* ---- options from shader parameters ------------------------------------ */

static const coil_param *find_prefixed(const coil_param_list *params, const char *prefix, const char *name)
{
    char full[128];
    snprintf(full, sizeof full, "%s%s", prefix ? prefix : "", name);
    return coil_param_find(params, full);
}

static coil_status bad(char *err, size_t errlen, const char *prefix, const char *name, const char *what)
{
    if (err && errlen) snprintf(err, errlen, "parameter \"%s%s\" %s", prefix ? prefix : "", name, what);
    return COIL_ERROR_INPUT;
}

/* A finite number >= 0 into *out when the parameter is given. */
static coil_status read_nonnegative(const coil_param_list *params, const char *prefix, const char *name,
                                    float *out, float *also, char *err, size_t errlen)
{
    const coil_param *p = find_prefixed(params, prefix, name);
    if (!p) return COIL_OK;
    if ((p->type != COIL_PARAM_FLOAT && p->type != COIL_PARAM_INTEGER) || !p->floats || p->count != 1)
        return bad(err, errlen, prefix, name, "must be one float");
    if (!(p->floats[0] >= 0.0f) || !isfinite(p->floats[0]))
        return bad(err, errlen, prefix, name, "must be a finite number >= 0");
    *out = p->floats[0];
    if (also) *also = p->floats[0];
    return COIL_OK;
}

static coil_status read_wrap(const coil_param_list *params, const char *prefix, const char *name,
                             coil_texture_wrap *out, coil_texture_wrap *also, char *err, size_t errlen)
{
    const coil_param *p = find_prefixed(params, prefix, name);
    if (!p) return COIL_OK;
    coil_texture_wrap w;
    if (p->type != COIL_PARAM_STRING || p->count != 1 || !p->strings ||
        !coil_texture_wrap_from_name(p->strings[0], &w))
        return bad(err, errlen, prefix, name, "is \"periodic\", \"clamp\" or \"black\"");
    *out = w;
    if (also) *also = w;
    return COIL_OK;
}

coil_status coil_texture_options_read(coil_texture_options *opt, const coil_param_list *params, const char *prefix,
                                      char *err, size_t errlen)
{
    if (!opt || !params) return COIL_OK;
    coil_status st = read_nonnegative(params, prefix, "blur", &opt->sblur, &opt->tblur, err, errlen);
    if (st == COIL_OK) st = read_nonnegative(params, prefix, "sblur", &opt->sblur, NULL, err, errlen);
    if (st == COIL_OK) st = read_nonnegative(params, prefix, "tblur", &opt->tblur, NULL, err, errlen);
    if (st == COIL_OK) st = read_nonnegative(params, prefix, "width", &opt->swidth, &opt->twidth, err, errlen);
    if (st == COIL_OK) st = read_nonnegative(params, prefix, "swidth", &opt->swidth, NULL, err, errlen);
    if (st == COIL_OK) st = read_nonnegative(params, prefix, "twidth", &opt->twidth, NULL, err, errlen);
    if (st == COIL_OK) st = read_wrap(params, prefix, "wrap", &opt->swrap, &opt->twrap, err, errlen);
    if (st == COIL_OK) st = read_wrap(params, prefix, "swrap", &opt->swrap, NULL, err, errlen);
    if (st == COIL_OK) st = read_wrap(params, prefix, "twrap", &opt->twrap, NULL, err, errlen);
    if (st != COIL_OK) return st;
    const coil_param *p = find_prefixed(params, prefix, "fill");
    if (p) {
        if ((p->type != COIL_PARAM_FLOAT && p->type != COIL_PARAM_INTEGER) || !p->floats || p->count != 1 ||
            !isfinite(p->floats[0]))
            return bad(err, errlen, prefix, "fill", "must be one finite float");
        opt->fill = p->floats[0];
    }
    p = find_prefixed(params, prefix, "firstchannel");
    if (p) {
        if ((p->type != COIL_PARAM_FLOAT && p->type != COIL_PARAM_INTEGER) || !p->floats || p->count != 1 ||
            !(p->floats[0] >= 0.0f && p->floats[0] < COIL_TEXTURE_MAX_CHANNELS) ||
            p->floats[0] != floorf(p->floats[0]))
            return bad(err, errlen, prefix, "firstchannel", "must be an integer 0..15");
        opt->first_channel = (int)p->floats[0];
    }
    p = find_prefixed(params, prefix, "filter");
    if (p) {
        const char *name = p->type == COIL_PARAM_STRING && p->count == 1 && p->strings ? p->strings[0] : "";
        if (strcmp(name, "trilinear") == 0) opt->filter = COIL_TEXTURE_TRILINEAR;
        else if (strcmp(name, "anisotropic") == 0) opt->filter = COIL_TEXTURE_ANISOTROPIC;
        else return bad(err, errlen, prefix, "filter", "is \"trilinear\" or \"anisotropic\"");
    }
    return COIL_OK;
}
