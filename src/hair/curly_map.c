#include "hair/curly_map.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "util/random.h"
#include "util/mem.h"
#include "util/vecmath.h"

/* Spline samples per quarter turn (one Catmull-Rom span). */
#define SAMPLES_PER_SPAN 6

enum { STREAM_CURLY_SPLINE = 41, STREAM_CURLY_POINT };

void coil_curly_params_defaults(coil_curly_params *p)
{
    p->density = 600;
    p->curl_radius = 0.03f;
    p->curl_frequency = 3.0f;
    p->strand_radius = 0.004f;
    p->depth = 0.3f;
    p->slice = 0.05f;
    p->length_variation = 0.3f;
    p->resolution = 256;
    p->seed = 0;
}

static coil_status bad(char *err, size_t errlen, coil_status st, const char *name, const char *rule, double v)
{
    snprintf(err, errlen, "curly map \"%s\" %s, got %g", name, rule, v);
    return st;
}

/* Control points of spline i span its height at a quarter turn each, with
 * two beyond each end for Catmull-Rom. */
static int spline_spans(const coil_curly_params *p) { return (int)ceilf(4.0f * p->curl_frequency * 1.3f * (1.0f + 2.0f * p->slice)) + 1; }

static int spline_points(const coil_curly_params *p) { return spline_spans(p) * SAMPLES_PER_SPAN + 1; }

/* Pixel visits: per layer every spline has about slice / (height per
 * sample) samples in the slab, each drawing a capsule of its length plus
 * the strand's width. */
double coil_curly_work(const coil_curly_params *p, int nlayers)
{
    double res = p->resolution;
    double step = 1.0 / (spline_points(p) > 1 ? spline_points(p) - 1 : 1);
    double in_slab = p->slice / step + 2.0;
    double r = p->strand_radius * res + 1.5;
    double seg = 2.0 * COIL_PI * p->curl_radius * 1.5 * res * step * 4.0 * p->curl_frequency + 2.0 * r;
    return (double)nlayers * p->density * in_slab * seg * 2.0 * r;
}

coil_status coil_curly_params_check(const coil_curly_params *p, char *err, size_t errlen)
{
    if (p->density < 1) return bad(err, errlen, COIL_ERROR_INPUT, "density", "must be at least 1", p->density);
    if (p->density > COIL_CURLY_MAX_DENSITY)
        return bad(err, errlen, COIL_ERROR_LIMIT, "density", "is over coil's limit of 100000 splines", p->density);
    if (p->resolution < 8) return bad(err, errlen, COIL_ERROR_INPUT, "resolution", "must be at least 8", p->resolution);
    if (p->resolution > COIL_CURLY_MAX_RESOLUTION)
        return bad(err, errlen, COIL_ERROR_LIMIT, "resolution", "is over coil's limit of 4096", p->resolution);
    if (!(p->curl_radius >= 0.0f && p->curl_radius <= 0.5f))
        return bad(err, errlen, COIL_ERROR_INPUT, "curlradius", "must be in 0..0.5 tile widths", p->curl_radius);
    if (!(p->curl_frequency >= 0.0f))
        return bad(err, errlen, COIL_ERROR_INPUT, "curlfrequency", "must be >= 0", p->curl_frequency);
    if (!(p->curl_frequency <= COIL_CURLY_MAX_TURNS))
        return bad(err, errlen, COIL_ERROR_LIMIT, "curlfrequency", "is over coil's limit of 64 turns", p->curl_frequency);
    if (!(p->strand_radius > 0.0f && p->strand_radius <= 0.05f))
        return bad(err, errlen, COIL_ERROR_INPUT, "strandradius", "must be in (0, 0.05] tile widths", p->strand_radius);
    if (!(p->depth > 0.0f && p->depth <= 100.0f))
        return bad(err, errlen, COIL_ERROR_INPUT, "depth", "must be in (0, 100] tile widths", p->depth);
    if (!(p->slice > 0.0f && p->slice <= 1.0f))
        return bad(err, errlen, COIL_ERROR_INPUT, "slice", "must be in (0, 1]", p->slice);
    if (!(p->length_variation >= 0.0f && p->length_variation <= 1.0f))
        return bad(err, errlen, COIL_ERROR_INPUT, "lengthvariation", "must be in 0..1", p->length_variation);
    return COIL_OK;
}

size_t coil_curly_maps_bytes(const coil_curly_params *p, int nlayers)
{
    size_t pixels, bytes;
    if (nlayers < 0 || p->resolution < 0) return 0;
    if (!coil_mul_size((size_t)p->resolution, (size_t)p->resolution, &pixels)) return 0;
    if (!coil_mul_size(pixels, 4 * sizeof(float), &bytes)) return 0;
    if (!coil_mul_size(bytes, (size_t)nlayers, &bytes)) return 0;
    return bytes;
}

void coil_curly_tile_free(coil_curly_tile *t)
{
    free(t->P);
    memset(t, 0, sizeof *t);
}

static coil_vec3 catmull_rom(coil_vec3 a, coil_vec3 b, coil_vec3 c, coil_vec3 d, float u)
{
    float u2 = u * u, u3 = u2 * u;
    float wa = -0.5f * u3 + u2 - 0.5f * u, wb = 1.5f * u3 - 2.5f * u2 + 1.0f;
    float wc = -1.5f * u3 + 2.0f * u2 + 0.5f * u, wd = 0.5f * u3 - 0.5f * u2;
    return v3_add(v3_add(v3_scale(a, wa), v3_scale(b, wb)), v3_add(v3_scale(c, wc), v3_scale(d, wd)));
}

coil_status coil_curly_tile_build(const coil_curly_params *p, size_t memory_limit, coil_curly_tile *out, char *err,
                                  size_t errlen)
{
    memset(out, 0, sizeof *out);
    coil_status st = coil_curly_params_check(p, err, errlen);
    if (st != COIL_OK) return st;
    if (coil_curly_work(p, 1) > COIL_CURLY_MAX_WORK) {
        snprintf(err, errlen, "curly maps of %d splines at %d pixels with strand radius %g are over coil's work limit",
                 p->density, p->resolution, (double)p->strand_radius);
        return COIL_ERROR_LIMIT;
    }
    int points = spline_points(p), spans = spline_spans(p);
    size_t n, bytes;
    if (!coil_mul_size((size_t)p->density, (size_t)points, &n) || !coil_mul_size(n, sizeof(coil_vec3), &bytes) ||
        bytes > memory_limit) {
        snprintf(err, errlen, "a curly tile of %d splines is over the memory limit", p->density);
        return COIL_ERROR_LIMIT;
    }
    out->P = coil_alloc(n, sizeof *out->P);
    if (!out->P) {
        snprintf(err, errlen, "out of memory for a curly tile of %d splines", p->density);
        return COIL_ERROR_NOMEM;
    }
    out->params = *p;
    out->nsplines = p->density;
    out->points = points;
    coil_vec3 ctl[4];
    for (int i = 0; i < p->density; i++) {
        uint64_t id = (uint64_t)i;
#define R(k) coil_random4(p->seed, STREAM_CURLY_SPLINE, id, 0, (k))
        coil_vec3 root = v3(R(0), R(1), 0.0f);
        float lean_angle = 2.0f * COIL_PI * R(2), lean = 1.5f * p->curl_radius * R(3);
        float radius = p->curl_radius * (0.7f + 0.6f * R(4));
        float turns = p->curl_frequency * (0.8f + 0.5f * R(5));
        float hand = R(6) < 0.5f ? -1.0f : 1.0f;
        float phase = 2.0f * COIL_PI * R(7);
        float top = 1.0f - p->length_variation * R(8) + p->slice;
#undef R
        float bottom = -p->slice;
        /* Heights of the control points: spans quarter turns from below
         * the scalp to the spline's end (a straight spline when turns is 0). */
        float dz = (top - bottom) / (float)(spans - 1);
        for (int s = 0; s < points; s++) {
            int span = s / SAMPLES_PER_SPAN;
            if (span > spans - 2) span = spans - 2;
            float u = (float)(s - span * SAMPLES_PER_SPAN) / SAMPLES_PER_SPAN;
            for (int c = 0; c < 4; c++) {
                int j = span + c - 1;
                float z = bottom + dz * (float)j;
                float jitter_a = coil_random4(p->seed, STREAM_CURLY_POINT, id, (uint64_t)(j + 2), 0) - 0.5f;
                float jitter_r = coil_random4(p->seed, STREAM_CURLY_POINT, id, (uint64_t)(j + 2), 1) - 0.5f;
                float a = phase + hand * 2.0f * COIL_PI * turns * (z - bottom) + 0.6f * jitter_a;
                float r = radius * (1.0f + 0.5f * jitter_r);
                ctl[c] = v3(root.x + lean * z * cosf(lean_angle) + r * cosf(a),
                            root.y + lean * z * sinf(lean_angle) + r * sinf(a), z);
            }
            out->P[(size_t)i * (size_t)points + (size_t)s] = catmull_rom(ctl[0], ctl[1], ctl[2], ctl[3], u);
        }
    }
    return COIL_OK;
}

/* Draws the strand piece a-b (pixels; z ignored) of radius r pixels with
 * its tangent, wrapping around the tile. */
static void draw_piece(int res, float ax, float ay, float bx, float by, float r, coil_vec3 tangent,
                       float *best, float *tan_out)
{
    float x0 = fminf(ax, bx) - r - 1.0f, x1 = fmaxf(ax, bx) + r + 1.0f;
    float y0 = fminf(ay, by) - r - 1.0f, y1 = fmaxf(ay, by) + r + 1.0f;
    float dx = bx - ax, dy = by - ay, len2 = dx * dx + dy * dy;
    float inv_len2 = len2 > 0.0f ? 1.0f / len2 : 0.0f;
    /* A strand thinner than a pixel covers at most its width (a box filter). */
    float peak = 2.0f * r < 1.0f ? 2.0f * r : 1.0f;
    int px0 = (int)floorf(x0), px1 = (int)ceilf(x1);
    int wx0 = ((px0 % res) + res) % res;
    enum { RUN = 64 };
    for (int py = (int)floorf(y0); py <= (int)ceilf(y1); py++) {
        int wy = ((py % res) + res) % res;
        float cy = (float)py + 0.5f;
        /* A row in runs: first every pixel's coverage (arithmetic only, so
         * the loop vectorises), then the covered ones stored. */
        for (int run = px0, wx = wx0; run <= px1; run += RUN) {
            int m = px1 - run + 1 < RUN ? px1 - run + 1 : RUN;
            float cover[RUN];
            for (int k = 0; k < m; k++) {
                float cx = (float)(run + k) + 0.5f;
                float u = ((cx - ax) * dx + (cy - ay) * dy) * inv_len2;
                u = u < 0.0f ? 0.0f : u > 1.0f ? 1.0f : u;
                float ex = ax + u * dx - cx, ey = ay + u * dy - cy;
                float a = r + 0.5f - sqrtf(ex * ex + ey * ey);
                cover[k] = a > peak ? peak : a; /* peak > 0: the sign stays */
            }
            for (int k = 0; k < m; k++, wx = wx + 1 < res ? wx + 1 : 0) {
                float a = cover[k];
                if (!(a > 0.0f)) continue;
                size_t i = (size_t)wy * (size_t)res + (size_t)wx;
                /* Pieces of one strand meet at joints: each pixel takes a
                 * strand's best coverage, not the sum of its pieces. */
                if (a > best[i]) {
                    best[i] = a;
                    tan_out[3 * i] = tangent.x;
                    tan_out[3 * i + 1] = tangent.y;
                    tan_out[3 * i + 2] = tangent.z;
                }
            }
        }
    }
}

void coil_curly_slice(const coil_curly_tile *tile, float height, float *opacity, float *tangent)
{
    const coil_curly_params *p = &tile->params;
    int res = p->resolution;
    size_t npix = (size_t)res * (size_t)res;
    float lo = height - 0.5f * p->slice, hi = height + 0.5f * p->slice;
    float r = p->strand_radius * (float)res;
    /* opacity holds the transmission 1 - alpha while drawing. */
    for (size_t i = 0; i < npix; i++) {
        opacity[i] = 1.0f;
        tangent[3 * i] = tangent[3 * i + 1] = tangent[3 * i + 2] = 0.0f;
    }
    /* `strand`: the coverage of the strand being drawn (its pieces meet at
     * joints, so a pixel takes the strand's best piece, not their sum);
     * `best`: per pixel the best coverage over the strands so far, whose
     * tangent wins. Strands combine as independent coverages. */
    float *strand = coil_calloc(npix, sizeof *strand);
    float *best = coil_calloc(npix, sizeof *best);
    float *strand_tan = coil_calloc(npix * 3, sizeof *strand_tan);
    if (!strand || !best || !strand_tan) {
        /* Callers checked the memory limit; an allocation failure leaves an
         * empty (bald) slice rather than a half-drawn one. */
        for (size_t i = 0; i < npix; i++) opacity[i] = 0.0f;
        free(strand);
        free(best);
        free(strand_tan);
        return;
    }
    for (int i = 0; i < tile->nsplines; i++) {
        const coil_vec3 *P = tile->P + (size_t)i * (size_t)tile->points;
        int first = -1, last = -1;
        for (int s = 0; s + 1 < tile->points; s++) {
            coil_vec3 a = P[s], b = P[s + 1];
            if (b.z < lo || a.z > hi || !(b.z > a.z)) continue;
            /* The piece of segment a-b inside the slab. */
            float u0 = a.z < lo ? (lo - a.z) / (b.z - a.z) : 0.0f;
            float u1 = b.z > hi ? (hi - a.z) / (b.z - a.z) : 1.0f;
            coil_vec3 d = v3_sub(b, a);
            coil_vec3 q0 = v3_add(a, v3_scale(d, u0)), q1 = v3_add(a, v3_scale(d, u1));
            coil_vec3 t = v3_normalize(v3(d.x, d.y, d.z * p->depth));
            draw_piece(res, q0.x * (float)res, q0.y * (float)res, q1.x * (float)res, q1.y * (float)res, r, t, strand,
                       strand_tan);
            if (first < 0) first = s;
            last = s;
        }
        if (first < 0) continue;
        /* Fold this strand into the map over the pixels it reached, and
         * clear them for the next strand. */
        float x0 = 1e30f, x1 = -1e30f, y0 = 1e30f, y1 = -1e30f;
        for (int s = first; s <= last + 1 && s < tile->points; s++) {
            x0 = fminf(x0, P[s].x), x1 = fmaxf(x1, P[s].x);
            y0 = fminf(y0, P[s].y), y1 = fmaxf(y1, P[s].y);
        }
        int px0 = (int)floorf(x0 * (float)res - r - 2.0f), px1 = (int)ceilf(x1 * (float)res + r + 2.0f);
        int py0 = (int)floorf(y0 * (float)res - r - 2.0f), py1 = (int)ceilf(y1 * (float)res + r + 2.0f);
        if (px1 - px0 >= res) px0 = 0, px1 = res - 1;
        if (py1 - py0 >= res) py0 = 0, py1 = res - 1;
        for (int py = py0; py <= py1; py++) {
            int wy = ((py % res) + res) % res;
            for (int px = px0, wx = ((px0 % res) + res) % res; px <= px1; px++, wx = wx + 1 < res ? wx + 1 : 0) {
                size_t k = (size_t)wy * (size_t)res + (size_t)wx;
                float a = strand[k];
                if (!(a > 0.0f)) continue;
                opacity[k] *= 1.0f - a;
                if (a > best[k]) {
                    best[k] = a;
                    tangent[3 * k] = strand_tan[3 * k];
                    tangent[3 * k + 1] = strand_tan[3 * k + 1];
                    tangent[3 * k + 2] = strand_tan[3 * k + 2];
                }
                strand[k] = 0.0f;
            }
        }
    }
    for (size_t i = 0; i < npix; i++) {
        opacity[i] = coil_round_to_half(1.0f - opacity[i]);
        /* Stored as (T + 1) / 2, the tangent-map convention (coil/texture.h). */
        for (int c = 0; c < 3; c++) tangent[3 * i + c] = coil_round_to_half(0.5f + 0.5f * tangent[3 * i + c]);
    }
    free(strand);
    free(best);
    free(strand_tan);
}

float coil_round_to_half(float v)
{
    if (!isfinite(v) || v == 0.0f) return v;
    float a = fabsf(v);
    if (a >= 65520.0f) return v > 0 ? INFINITY : -INFINITY;
    float q;
    if (a >= 0x1p-14f) {
        /* A normal half has 11 significant bits: round the float's 24 to
         * 11 with ties to even on its bits (a carry into the exponent is
         * the right result too). */
        uint32_t bits;
        memcpy(&bits, &a, sizeof bits);
        bits += 0x0fffu + ((bits >> 13) & 1u);
        bits &= ~0x1fffu;
        memcpy(&q, &bits, sizeof q);
    } else {
        /* Below, a fixed step of 2^-24 (ties to even in the default
         * rounding mode). */
        q = nearbyintf(a * 0x1p24f) * 0x1p-24f;
    }
    return v < 0 ? -q : q;
}
