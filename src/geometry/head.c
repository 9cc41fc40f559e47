/* The built-in head: a smooth human head with neck, so the demo scene needs
 * no data file.
 *
 * The base shape is an implicit surface, f(p) < 0 inside: an egg-shaped
 * cranium, a face whose profile and width follow tables of the usual
 * proportions, and a neck, joined with a smooth (C2) minimum so there are no
 * creases. It is tessellated as a latitude/longitude lattice: each lattice
 * point is where a ray from a point inside the head leaves the base surface
 * (the base is star-shaped about that point). The facial features, ears
 * included, are then raised or sunk along the base normal as smooth bumps,
 * which cannot fold the surface. Latitudes are spaced by equal (weighted)
 * arc length along the meridians, so the long neck gets rings in proportion
 * to its length and the face gets more than its share.
 *
 * Axes: y up, the face towards +z, symmetric in x. Crown at y = 1.0, chin at
 * about y = 0.035, neck cut at y = -0.6. */
#include "geometry/mesh_data.h"

#include "core/context.h"
#include "core/error.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "util/mem.h"
#include "util/parallel.h"
#include "util/vecmath.h"

#define PI_D 3.14159265358979323846

typedef struct { double x, y, z; } dvec;

static dvec dv(double x, double y, double z) { dvec r = {x, y, z}; return r; }
static dvec dv_sub(dvec a, dvec b) { return dv(a.x - b.x, a.y - b.y, a.z - b.z); }
static double dv_dot(dvec a, dvec b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static double dv_len(dvec a) { return sqrt(dv_dot(a, a)); }

static double clampd(double x, double lo, double hi) { return x < lo ? lo : x > hi ? hi : x; }

/* fmin and fmax for the head's finite values, inline: base_field runs
 * about half a million times for a head, and libm's calls kept it from
 * being compiled as one piece of arithmetic. The same results (minsd and
 * maxsd, which libm's amount to without a NaN). */
static double mind(double a, double b) { return a < b ? a : b; }
static double maxd(double a, double b) { return a > b ? a : b; }

static double smoothstep(double e0, double e1, double x)
{
    double t = clampd((x - e0) / (e1 - e0), 0.0, 1.0);
    return t * t * (3.0 - 2.0 * t);
}

/* Cubic smooth minimum (Quilez, "Smooth minimum", 2013): equal to min(a, b)
 * when |a - b| >= k, twice differentiable everywhere. */
static double smooth_min(double a, double b, double k)
{
    double h = maxd(k - fabs(a - b), 0.0) / k;
    return mind(a, b) - h * h * h * k / 6.0;
}

static double smooth_max(double a, double b, double k) { return -smooth_min(-a, -b, k); }

/* Approximate distance to an axis-aligned ellipsoid (Quilez's bound
 * k0 (k0 - 1) / k1), accurate near the surface. */
static double ellipsoid(dvec p, dvec centre, dvec radii)
{
    dvec q = dv_sub(p, centre);
    dvec a = dv(q.x / radii.x, q.y / radii.y, q.z / radii.z);
    dvec b = dv(a.x / radii.x, a.y / radii.y, a.z / radii.z);
    double k0 = dv_len(a), k1 = dv_len(b);
    if (k1 == 0.0) return -mind(radii.x, mind(radii.y, radii.z));
    return k0 * (k0 - 1.0) / k1;
}

/* A smooth curve through (ys[i], values[i]): cubic Hermite segments with
 * finite-difference slopes, so it is C1; constant beyond the ends. */
static double profile(const double *ys, const double *values, int n, double y)
{
    if (y <= ys[0]) return values[0];
    if (y >= ys[n - 1]) return values[n - 1];
    int i = 0;
    while (y > ys[i + 1]) i++;
    double h = ys[i + 1] - ys[i], t = (y - ys[i]) / h;
    double m0 = i > 0 ? (values[i + 1] - values[i - 1]) / (ys[i + 1] - ys[i - 1]) : 0.0;
    double m1 = i + 2 < n ? (values[i + 2] - values[i]) / (ys[i + 2] - ys[i]) : 0.0;
    double t2 = t * t, t3 = t2 * t;
    return (2 * t3 - 3 * t2 + 1) * values[i] + (t3 - 2 * t2 + t) * h * m0 +
           (-2 * t3 + 3 * t2) * values[i + 1] + (t3 - t2) * h * m1;
}

/* ---- the base shape -------------------------------------------------------
 *
 * Cranium, face and neck only: a smooth surface that every ray from
 * head_centre crosses once. The facial features are added afterwards as
 * heights along its normal, which cannot fold the surface as features
 * modelled as solids would (a lip's upper side faces away from the centre). */

/* The face's front at x = 0, from under the chin to the forehead, where it
 * sinks below the cranium. Proportions follow the usual artists' canon: eyes
 * halfway between crown and chin, brow, nose base and chin a third apart. */
static const double face_front_y[] = {0.00, 0.05, 0.10, 0.20, 0.30, 0.40, 0.50, 0.60, 0.70, 0.75, 0.80};
static const double face_front_z[] = {0.28, 0.33, 0.36, 0.385, 0.395, 0.39, 0.38, 0.385, 0.375, 0.35, 0.30};
/* The face's half-width where it meets the sides of the head. */
static const double face_width_y[] = {0.00, 0.06, 0.12, 0.20, 0.30, 0.40, 0.50, 0.60, 0.70};
static const double face_width_x[] = {0.10, 0.16, 0.22, 0.27, 0.30, 0.32, 0.32, 0.29, 0.24};
#define COUNT(a) ((int)(sizeof(a) / sizeof((a)[0])))

/* Horizontal sections of the face are half-ellipses in front of z = -0.05
 * (depth from the profile) and shallower ones behind, joined with equal
 * tangents; cut below by the sloping line of the jaw. */
static double face_field(dvec p)
{
    const double axis_z = -0.05, back_depth = 0.12;
    double w = profile(face_width_y, face_width_x, COUNT(face_width_y), p.y);
    double depth = p.z > axis_z ? profile(face_front_y, face_front_z, COUNT(face_front_y), p.y) - axis_z
                                : back_depth;
    double u = p.x / w, v = (p.z - axis_z) / depth;
    double section = (sqrt(u * u + v * v) - 1.0) * w;
    /* The jaw's lower edge: y = 0.03 under the chin (z = 0.33), rising 0.39
     * per unit back towards the jaw angle. */
    double jaw_line = (0.03 + 0.39 * (0.33 - p.z) - p.y) / sqrt(1.0 + 0.39 * 0.39);
    double face = smooth_max(section, jaw_line, 0.04);
    return smooth_max(face, p.y - 0.8, 0.08);
}

static double base_field(dvec p)
{
    /* Cranium: an egg, fuller towards the back and the top. */
    double back = clampd(-(p.z + 0.05) / 0.45, -1.0, 1.0);
    double up = clampd((p.y - 0.6) / 0.4, -1.0, 1.0);
    double cranium = ellipsoid(p, dv(0.0, 0.6, -0.05),
                               dv(0.35 * (1.0 + 0.06 * back) * (1.0 + 0.03 * up), 0.40,
                                  0.45 * (1.0 + 0.02 * up)));
    double d = smooth_min(cranium, face_field(p), 0.1);

    /* Neck: an elliptic column from inside the head down to a rounded cut. */
    double neck = (dv_len(dv(p.x / 0.22, 0.0, (p.z + 0.07) / 0.22)) - 1.0) * 0.22;
    neck = smooth_max(neck, p.y - 0.35, 0.05);
    neck = smooth_max(neck, -0.6 - p.y, 0.04);
    return smooth_min(d, neck, 0.1);
}

/* Rays start here; the base shape is star-shaped about it. */
static const dvec head_centre = {0.0, 0.5, -0.03};

static dvec lattice_direction(double theta, double phi)
{
    /* phi = 0 looks backwards (-z), so the longitude seam is at the back. */
    return dv(-sin(theta) * sin(phi), cos(theta), -sin(theta) * cos(phi));
}

static dvec along_ray(dvec dir, double t)
{
    return dv(head_centre.x + dir.x * t, head_centre.y + dir.y * t, head_centre.z + dir.z * t);
}

/* Where the ray from the centre in direction dir leaves the base shape. */
static dvec base_point(dvec dir)
{
    const double max_distance = 2.0;
    double inside = 0.0, outside = max_distance, t = 0.0;
    /* March with steps below the field value (the field is close to a
     * distance near the surface), then bisect the last step. */
    while (t < max_distance) {
        double f = base_field(along_ray(dir, t));
        if (f > 0.0) {
            outside = t;
            break;
        }
        inside = t;
        t += mind(maxd(-0.5 * f, 0.002), 0.05);
    }
    for (int i = 0; i < 24; i++) {
        double mid = 0.5 * (inside + outside);
        if (base_field(along_ray(dir, mid)) > 0.0) outside = mid;
        else inside = mid;
    }
    return along_ray(dir, 0.5 * (inside + outside));
}

static dvec base_normal(dvec p)
{
    const double e = 1e-5;
    dvec g = dv(base_field(dv(p.x + e, p.y, p.z)) - base_field(dv(p.x - e, p.y, p.z)),
                base_field(dv(p.x, p.y + e, p.z)) - base_field(dv(p.x, p.y - e, p.z)),
                base_field(dv(p.x, p.y, p.z + e)) - base_field(dv(p.x, p.y, p.z - e)));
    double len = dv_len(g);
    return len > 0.0 ? dv(g.x / len, g.y / len, g.z / len) : dv(0.0, 1.0, 0.0);
}

/* ---- the features ------------------------------------------------------------
 *
 * Each feature is a smooth bump exp(-r^(2 power)) of the scaled offset from
 * its centre, raised (or sunk) along the base normal. Paired features are
 * listed for +x and mirrored. */

typedef struct feature {
    dvec centre, radii;
    double height;
    int mirrored;
    int power;        /* 1: Gaussian; 2: flatter top, steeper rim (the ears) */
} feature;

static const feature features[] = {
    {{0.0, 0.085, 0.36}, {0.075, 0.045, 0.12}, 0.028, 0, 1},    /* chin */
    {{0.0, 0.262, 0.39}, {0.055, 0.017, 0.12}, 0.02, 0, 1},     /* upper lip */
    {{0.0, 0.212, 0.39}, {0.048, 0.019, 0.12}, 0.02, 0, 1},     /* lower lip */
    {{0.11, 0.625, 0.37}, {0.075, 0.022, 0.12}, 0.018, 1, 1},   /* brow ridge */
    {{0.0, 0.61, 0.39}, {0.04, 0.03, 0.12}, 0.01, 0, 1},        /* glabella */
    {{0.115, 0.55, 0.35}, {0.06, 0.036, 0.12}, -0.045, 1, 1},   /* eye socket */
    {{0.115, 0.547, 0.35}, {0.036, 0.022, 0.12}, 0.028, 1, 1},  /* eyeball under the lids */
    {{0.2, 0.45, 0.25}, {0.07, 0.04, 0.08}, 0.022, 1, 1},       /* cheekbone */
    {{0.03, 0.372, 0.40}, {0.022, 0.018, 0.12}, 0.03, 1, 1},    /* wing of the nose */
    {{0.0, 0.405, 0.40}, {0.025, 0.022, 0.12}, 0.015, 0, 1},    /* tip of the nose */
    {{0.345, 0.47, -0.04}, {0.2, 0.09, 0.05}, 0.045, 1, 2},     /* ear */
};

static double bump(dvec p, const feature *f)
{
    dvec q = dv((p.x - f->centre.x) / f->radii.x, (p.y - f->centre.y) / f->radii.y,
                (p.z - f->centre.z) / f->radii.z);
    double r2 = dv_dot(q, q);
    return f->height * exp(-(f->power == 2 ? r2 * r2 : r2));
}

/* The nose ridge: a bump along the line from the bridge (y = 0.575) to the
 * tip (y = 0.405), rising and widening towards the tip, falling off faster
 * below the tip than above the bridge. */
static double nose_ridge(dvec p)
{
    const double bridge_y = 0.575, tip_y = 0.405;
    double t = clampd((bridge_y - p.y) / (bridge_y - tip_y), 0.0, 1.0);
    double beyond = p.y > bridge_y ? (p.y - bridge_y) / 0.03 : p.y < tip_y ? (tip_y - p.y) / 0.022 : 0.0;
    double half_width = 0.018 + 0.012 * t, height = 0.008 + 0.082 * t * sqrt(t);
    double across = p.x / half_width;
    return height * exp(-across * across - beyond * beyond) * smoothstep(0.1, 0.25, p.z);
}

static double feature_height(dvec p)
{
    double h = nose_ridge(p);
    for (int i = 0; i < COUNT(features); i++) {
        h += bump(p, &features[i]);
        if (features[i].mirrored) h += bump(dv(-p.x, p.y, p.z), &features[i]);
    }
    return h;
}

static dvec head_point(double theta, double phi)
{
    dvec p = base_point(lattice_direction(theta, phi));
    dvec n = base_normal(p);
    double h = feature_height(p);
    return dv(p.x + n.x * h, p.y + n.y * h, p.z + n.z * h);
}

/* ---- the lattice ---------------------------------------------------------------- */

/* Relative density of rings by height: finer across the face. */
static double ring_density(double y) { return 1.0 + 0.8 * exp(-((y - 0.38) / 0.22) * ((y - 0.38) / 0.22)); }

/* Finding a lattice point (head_point) is most of the head's cost, and the
 * points are independent: meridians and lattice rows are shared out over
 * the context's threads (util/parallel.h), each written where the serial
 * loop wrote it, so the head is the same for any thread count. */
enum { MERIDIANS = 8, SAMPLES = 256 };

/* Meridian m's running density-weighted arc length at each sample. */
static int meridian_lengths(void *user, int begin, int end)
{
    double *sums = user;
    for (int m = begin; m < end; m++) {
        double phi = 2.0 * PI_D * (m + 0.5) / MERIDIANS, sum = 0.0;
        dvec prev = head_point(0.0, phi);
        for (int i = 1; i <= SAMPLES; i++) {
            dvec p = head_point(PI_D * i / SAMPLES, phi);
            sum += dv_len(dv_sub(p, prev)) * ring_density(0.5 * (p.y + prev.y));
            sums[m * (SAMPLES + 1) + i] = sum;
            prev = p;
        }
    }
    return 1;
}

/* Latitudes theta[0..nlat] (0 = crown, pi = bottom of the neck) with equal
 * steps of density-weighted arc length averaged over several meridians. */
static int choose_latitudes(int nlat, int threads, double *theta)
{
    double *length = coil_calloc(SAMPLES + 1, sizeof *length);
    double *sums = coil_alloc(MERIDIANS * (SAMPLES + 1), sizeof *sums);
    if (!length || !sums) {
        free(length);
        free(sums);
        return 0;
    }
    coil_parallel(MERIDIANS, threads, 1, meridian_lengths, sums);
    /* the meridians' means added in the serial loop's order */
    for (int m = 0; m < MERIDIANS; m++)
        for (int i = 1; i <= SAMPLES; i++) length[i] += sums[m * (SAMPLES + 1) + i] / MERIDIANS;
    free(sums);
    theta[0] = 0.0;
    theta[nlat] = PI_D;
    int i = 1;
    for (int k = 1; k < nlat; k++) {
        double target = length[SAMPLES] * k / nlat;
        while (i < SAMPLES && length[i] < target) i++;
        double span = length[i] - length[i - 1];
        double f = span > 0.0 ? (target - length[i - 1]) / span : 0.0;
        theta[k] = PI_D * (i - 1 + f) / SAMPLES;
    }
    free(length);
    return 1;
}

/* Longitude of column u in [0, 1]: columns are denser towards the face
 * (phi = pi), by 1 / (1 - a) there; monotonic because a < 1. */
static double column_longitude(double u)
{
    const double a = 0.35;
    return 2.0 * PI_D * u + a * sin(2.0 * PI_D * u);
}

/* Height of the hairline above which the scalp begins, by the angle around
 * the head's vertical axis (0 at the face, pi at the back): y = 0.78 across
 * the forehead, 0.66 over the ears, 0.35 at the nape. A short cosine series
 * keeps it smooth. */
static double hairline_height(double angle)
{
    const double front = 0.78, side = 0.66, back = 0.35;
    double c1 = 0.5 * (front - back);
    double c0 = 0.25 * (front + back) + 0.5 * side;
    double c2 = c0 - side;
    return c0 + c1 * cos(angle) + c2 * cos(2.0 * angle);
}

static int in_scalp(coil_vec3 centroid)
{
    double angle = atan2(centroid.x, centroid.z - head_centre.z);
    return centroid.y > hairline_height(angle);
}

/* Vertex numbering: the crown 0, rings k = 1..nlat-1 of nlon + 1 columns
 * (the last repeats the first, at s = 1), then the bottom of the neck. */
typedef struct lattice { int nlat, nlon; } lattice;

static int lattice_vertex(const lattice *L, int k, int j)
{
    if (k == 0) return 0;
    if (k == L->nlat) return 1 + (L->nlat - 1) * (L->nlon + 1);
    return 1 + (k - 1) * (L->nlon + 1) + j;
}

/* The same vertex with the seam column merged into the first column. */
static int welded_vertex(const lattice *L, int v)
{
    int row = L->nlon + 1;
    if (v == 0) return 0;
    if (v == 1 + (L->nlat - 1) * row) return 1 + (L->nlat - 1) * L->nlon;
    return 1 + (v - 1) / row * L->nlon + (v - 1) % row % L->nlon;
}

/* The lattice's rows [begin, end) of points (P and st). */
typedef struct lattice_job {
    const lattice *L;
    const double *theta;
    coil_mesh_data *m;
} lattice_job;

static int lattice_rows(void *user, int begin, int end)
{
    const lattice_job *jb = user;
    const int nlat = jb->L->nlat, nlon = jb->L->nlon;
    for (int k = begin; k < end; k++) {
        int count = (k == 0 || k == nlat) ? 1 : nlon + 1;
        for (int j = 0; j < count; j++) {
            int v = lattice_vertex(jb->L, k, j);
            double phi = column_longitude((double)(j % nlon) / nlon);
            dvec p = head_point(jb->theta[k], phi);
            jb->m->P[v] = v3((float)p.x, (float)p.y, (float)p.z);
            jb->m->st[2 * (size_t)v] = count == 1 ? 0.5f : j == nlon ? 1.0f : (float)(phi / (2.0 * PI_D));
            jb->m->st[2 * (size_t)v + 1] = (float)(jb->theta[k] / PI_D);
        }
    }
    return 1;
}

static void emit_triangle(coil_mesh_data *m, int t, int a, int b, int c)
{
    m->tris[3 * t] = a;
    m->tris[3 * t + 1] = b;
    m->tris[3 * t + 2] = c;
}

coil_status coil_head_build(coil_context *ctx, int detail, coil_mesh_data *out)
{
    memset(out, 0, sizeof *out);
    if (detail < 1 || detail > 8) return coil_fail(ctx, COIL_ERROR_INPUT, "head detail %d is outside 1..8", detail);
    /* 2 nlon (nlat - 1) triangles: about 10,000 at detail 4. Longitudes are a
     * little denser than latitudes because the head is wider around than it
     * is long from crown to neck. */
    const int nlat = 16 * detail, nlon = 20 * detail;
    const int rings = nlat - 1, row = nlon + 1;
    const int nverts = 2 + rings * row;           /* the seam column doubled for st */
    const int nwelded = 2 + rings * nlon;
    const int ntris = 2 * nlon * rings;
    const lattice L = {nlat, nlon};

    coil_mesh_data m = {0}, welded = {0};
    double *theta = coil_alloc((size_t)nlat + 1, sizeof *theta);
    m.nverts = nverts;
    m.ntris = ntris;
    m.P = coil_alloc((size_t)nverts, sizeof *m.P);
    m.N = coil_alloc((size_t)nverts, sizeof *m.N);
    m.st = coil_alloc((size_t)nverts, 2 * sizeof *m.st);
    m.tris = coil_alloc((size_t)ntris, 3 * sizeof *m.tris);
    m.tri_group = coil_alloc((size_t)ntris, sizeof *m.tri_group);
    m.tri_material = coil_alloc((size_t)ntris, sizeof *m.tri_material);
    m.group_names = coil_calloc(2, sizeof *m.group_names);
    m.material_names = coil_calloc(2, sizeof *m.material_names);
    welded.nverts = nwelded;
    welded.ntris = ntris;
    welded.P = coil_alloc((size_t)nwelded, sizeof *welded.P);
    welded.tris = coil_alloc((size_t)ntris, 3 * sizeof *welded.tris);
    if (m.group_names) {
        m.ngroups = 2;
        m.group_names[0] = coil_strdup("skin");
        m.group_names[1] = coil_strdup("scalp");
    }
    if (m.material_names) {
        m.nmaterials = 2;
        m.material_names[0] = coil_strdup("skin");
        m.material_names[1] = coil_strdup("scalp");
    }
    if (!theta || !m.P || !m.N || !m.st || !m.tris || !m.tri_group || !m.tri_material ||
        !m.group_names || !m.material_names || !m.group_names[0] || !m.group_names[1] ||
        !m.material_names[0] || !m.material_names[1] || !welded.P || !welded.tris ||
        !choose_latitudes(nlat, ctx->threads, theta)) {
        free(theta);
        coil_mesh_data_free(&m);
        coil_mesh_data_free(&welded);
        return coil_fail_nomem(ctx, "building the head");
    }

    lattice_job jb = {&L, theta, &m};
    coil_parallel(nlat + 1, ctx->threads, 4, lattice_rows, &jb);

    int t = 0;
    for (int k = 0; k < nlat; k++)
        for (int j = 0; j < nlon; j++) {
            /* Counter-clockwise from outside: d/dtheta x d/dphi points
             * outwards with the direction convention above. */
            int a = lattice_vertex(&L, k, j), b = lattice_vertex(&L, k + 1, j);
            int c = lattice_vertex(&L, k + 1, j + 1), d = lattice_vertex(&L, k, j + 1);
            if (k == 0) {
                emit_triangle(&m, t++, a, b, c);     /* fan around the crown */
            } else if (k == nlat - 1) {
                emit_triangle(&m, t++, a, b, d);     /* fan around the bottom */
            } else {
                emit_triangle(&m, t++, a, b, c);
                emit_triangle(&m, t++, a, c, d);
            }
        }

    /* Normals over the welded lattice, so the st seam leaves no shading seam. */
    for (int v = 0; v < nverts; v++) welded.P[welded_vertex(&L, v)] = m.P[v];
    for (int i = 0; i < 3 * ntris; i++) welded.tris[i] = welded_vertex(&L, m.tris[i]);
    if (!coil_mesh_compute_normals(&welded)) {
        free(theta);
        coil_mesh_data_free(&m);
        coil_mesh_data_free(&welded);
        return coil_fail_nomem(ctx, "building the head");
    }
    for (int i = 0; i < 3 * ntris; i++) m.N[m.tris[i]] = welded.N[welded.tris[i]];

    for (int i = 0; i < ntris; i++) {
        const int *tri = m.tris + 3 * i;
        coil_vec3 c = v3_scale(v3_add(v3_add(m.P[tri[0]], m.P[tri[1]]), m.P[tri[2]]), 1.0f / 3.0f);
        m.tri_group[i] = m.tri_material[i] = in_scalp(c) ? 1 : 0;
    }
    free(theta);
    coil_mesh_data_free(&welded);
    *out = m;
    return COIL_OK;
}
