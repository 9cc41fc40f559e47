/* The scene as the renderer consumes it: options, lights, and primitives
 * whose geometry is already in camera space. The RIB front end (src/rib/)
 * builds it through the graphics state (src/state/); render/ reads it and
 * never changes it, so one scene can be rendered by several threads. */
#ifndef COIL_SCENE_SCENE_H
#define COIL_SCENE_SCENE_H

#include "coil/coil.h"
#include "coil/shader.h"
#include "image/display.h"
#include "util/mem.h"
#include "util/vecmath.h"

typedef enum coil_projection { COIL_PROJECTION_PERSPECTIVE, COIL_PROJECTION_ORTHOGRAPHIC } coil_projection;

typedef enum coil_filter_kind {
    COIL_FILTER_BOX, COIL_FILTER_TRIANGLE, COIL_FILTER_CATMULL_ROM,
    COIL_FILTER_GAUSSIAN, COIL_FILTER_SINC
} coil_filter_kind;

/* DisplayChannel "type name": a shader output a Display mode may name. */
typedef struct coil_display_channel {
    const char *name;
    int size;                  /* 3 (colour, point, vector, normal) or 1 (float) */
    int vector;                /* point, vector or normal */
} coil_display_channel;

typedef struct coil_options {
    int xres, yres;            /* Format; default 640 480 */
    float pixel_aspect;        /* default 1 */
    int xsamples, ysamples;    /* PixelSamples; default 2 2 */
    coil_filter_kind filter;   /* PixelFilter; default gaussian 2 2 */
    float filter_xwidth, filter_ywidth;
    coil_projection projection;/* default orthographic, as RenderMan */
    float fov;                 /* degrees; default 90 */
    int has_screen_window;
    float screen_window[4];    /* left right bottom top */
    float crop[4];             /* CropWindow xmin xmax ymin ymax; default 0 1 0 1 */
    float near_clip, far_clip; /* Clipping; default 1e-10 1e30 (RenderMan's epsilon, infinity) */
    coil_mat4 world_to_camera; /* the CTM at WorldBegin */
    int bucket_size;           /* Option "limits" "bucketsize"; default 32 */
    int grid_size;             /* Option "limits" "gridsize": max points per grid; default 256 */
    int ndisplays;
    coil_display *displays;    /* none given: one PNG "coil.png" rgba */
    uint64_t seed;             /* Option "render" "seed"; default 0 */
    float shadow_bias;         /* Option "shadow" "bias" (Aqsis "bias0"); default 0.01 */
    float shadow_slope_bias;   /* Option "shadow" "slopebias" (Aqsis "bias1"); default 1 */
    int depth_midpoint;        /* Hider "hidden" "depthfilter" "midpoint" */
    coil_hider hider;          /* Hider; COIL_HIDER_DEFAULT: "hidden" */
    int round_curves;          /* Hider "raytrace" "curves" "round" (1) or "flat" (0, default) */
    int blend_order_pixel;     /* Hider "blend" "order": "pixel" (1) or "segment" (0, default) */
    /* Pixel values (docs/scene-format.md, "Pixel values"): Exposure, Quantize
     * "rgba" and Option "coil" "transfer"; quantize_given: a Quantize "rgba"
     * request was read (else Display "bits" 16 widens the default to 16 bits). */
    coil_pixel_values pixels;
    int quantize_given;
    int nchannels;             /* DisplayChannel declarations */
    const coil_display_channel *channels;
    int has_background;        /* Imager "background" */
    coil_color background;     /* its "background" colour; default 0 0 0 */
} coil_options;

typedef struct coil_surface_instance {
    const coil_surface_shader_desc *desc;
    void *data;                /* desc->instance_size bytes, bound */
} coil_surface_instance;

typedef enum coil_shadow_source {
    COIL_SHADOW_NONE,          /* the light casts no shadows */
    COIL_SHADOW_AUTO,          /* "shadowname" "auto": a map made in the same render */
    COIL_SHADOW_FILE,          /* "shadowname" "file": a map from MakeShadow or a zfile */
    COIL_SHADOW_RAYTRACE       /* "shadowname" "raytrace": shadow rays (src/raytrace/) */
} coil_shadow_source;

/* How a light casts shadows, from its parameters (shade/instance.c). */
typedef struct coil_light_shadow {
    coil_shadow_source source;
    const char *file;          /* for COIL_SHADOW_FILE */
    int deep;                  /* "shadowtype" "deep": a deep shadow map (Lokovic & Veach) */
    int resolution;            /* "shadowmapsize"; default 1024 */
    int samples;               /* "samples": PCF samples per lookup; default 16 */
    float blur;                /* "blur": filter width as a fraction of the map; default 0 */
    float bias;                /* "bias"; NaN: Option "shadow" "bias" */
    float slope_bias;          /* "slopebias"; NaN: Option "shadow" "slopebias" */
    float threshold;           /* "shadowthreshold": opacity that blocks light; default 0.5 */
    int midpoint;              /* "shadowdepth" "midpoint" (Woo) instead of "min"; -1: Hider option */
    int regular;               /* "shadowsampling" "regular" instead of "stochastic" */
    int composite;             /* "shadowcomposite": separate scene and hair maps; default 1 */
} coil_light_shadow;

typedef struct coil_light {
    const coil_light_shader_desc *desc;
    void *data;
    unsigned flags;            /* COIL_LIGHT_* */
    int handle;                /* the RIB light handle, or -1 */
    /* Where the light is, for shadow cameras (camera space): from the
     * standard "from", "to" and "coneangle" parameters. */
    int is_spot, is_distant, is_point;
    coil_vec3 from, to;
    float coneangle;           /* radians, spotlights */
    coil_light_shadow shadow;
} coil_light;

/* Attributes shared by the primitives declared under them. Immutable once a
 * primitive refers to them. */
typedef struct coil_attributes {
    coil_color color;          /* Color; default 1 1 1 */
    coil_color opacity;        /* Opacity; default 1 1 1 */
    const coil_surface_instance *surface; /* default "defaultsurface" */
    float shading_rate;        /* ShadingRate: micropolygon area in pixels; default 1 */
    int smooth;                /* ShadingInterpolation "smooth" (1) or "constant" (0); default 0 */
    int two_sided;             /* Sides 2 (default) or 1 */
    int hair;                  /* hair: goes into the hair shadow maps (LeBlanc's composite maps) */
    int nlights;               /* lights that are on for these primitives */
    const int *lights;         /* indices into coil_scene.lights */
} coil_attributes;

typedef enum coil_prim_kind {
    COIL_PRIM_SPHERE, COIL_PRIM_MESH, COIL_PRIM_CURVES,
    COIL_PRIM_QUADRIC, COIL_PRIM_PATCHES, COIL_PRIM_POINTS
} coil_prim_kind;

typedef struct coil_sphere {
    float radius, zmin, zmax, thetamax; /* thetamax in degrees, as RenderMan */
    coil_mat4 to_camera;       /* object to camera */
    coil_mat4 from_camera;     /* its inverse, for normals */
} coil_sphere;

/* A triangle mesh (polygons are triangulated by the builder), camera space.
 * Optional per-vertex arrays are NULL when absent. */
typedef struct coil_mesh {
    int nverts, ntris;
    const coil_vec3 *P;
    const coil_vec3 *N;        /* vertex normals, or NULL: faceted */
    const float *st;           /* 2 per vertex, or NULL: s,t = u,v */
    const coil_color *Cs;      /* per vertex, or NULL: the attribute colour */
    const coil_color *Os;      /* per vertex, or NULL: the attribute opacity */
    const int *tris;           /* 3 vertex indices per triangle */
    /* The faces REYES dices (coil_mesh_faces): 4 vertex indices each, a
     * convex planar quad in winding order made of two neighbouring
     * triangles, or one triangle (its 3 vertices and -1). NULL: each
     * triangle is a face. */
    int nfaces;
    const int *faces;
} coil_mesh;

/* Pairs neighbouring triangles (t, t+1) that make a convex, planar quad
 * into one face, as RenderMan renderers dice a four-sided polygon as one
 * bilinear patch rather than two degenerate ones (half the micropolygons
 * of a triangle diced as a collapsed quad cover nothing new). Allocates
 * mesh->faces in the arena; returns 0 if out of memory. */
int coil_mesh_faces(coil_arena *a, coil_mesh *mesh);

typedef enum coil_curve_basis {
    COIL_BASIS_BEZIER, COIL_BASIS_BSPLINE, COIL_BASIS_CATMULL_ROM, COIL_BASIS_HERMITE,
    COIL_BASIS_POWER
} coil_curve_basis;

/* RenderMan Curves, camera space. Cubic curves use `basis` with `vstep`
 * (bezier 3, b-spline 1, catmull-rom 1, hermite 2, power 4). */
typedef struct coil_curves {
    int ncurves;
    int cubic;                 /* 0: linear */
    int periodic;              /* "periodic" wrap */
    coil_curve_basis basis;
    int vstep;
    const int *nverts;         /* control points per curve */
    const int *first_vertex;   /* index of each curve's first point in P */
    const int *first_varying;  /* index of each curve's first varying value */
    int total_verts, total_varying;
    const coil_vec3 *P;
    float constant_width;      /* used when width is NULL; default 1 */
    const float *width;        /* per varying value, or NULL */
    const coil_color *Cs;      /* per varying value, or NULL */
    const coil_color *Os;      /* per varying value, or NULL */
    const coil_vec3 *N;        /* per varying value: ribbon normal, or NULL: face the camera */
} coil_curves;

/* The quadrics other than the sphere (RI spec 3.2, section 5.3), in object
 * space with their transform. theta = u * thetamax; along v:
 *   cylinder  a = radius zmin zmax        z = zmin + v (zmax - zmin)
 *   cone      a = height radius           r = radius (1 - v), z = v height
 *   disk      a = height radius           r = radius (1 - v), z = height
 *   paraboloid a = rmax zmin zmax         z as cylinder, r = rmax sqrt(z / zmax)
 *   hyperboloid a = x1 y1 z1 x2 y2 z2     the line (1 - v) p1 + v p2 turned by theta
 *   torus     a = major minor phimin phimax (radians)
 *             phi = phimin + v (phimax - phimin), r = major + minor cos phi, z = minor sin phi */
typedef enum coil_quadric_kind {
    COIL_QUADRIC_CYLINDER, COIL_QUADRIC_CONE, COIL_QUADRIC_DISK, COIL_QUADRIC_PARABOLOID,
    COIL_QUADRIC_HYPERBOLOID, COIL_QUADRIC_TORUS
} coil_quadric_kind;

typedef struct coil_quadric {
    coil_quadric_kind kind;
    float a[6];
    float thetamax;            /* radians */
    coil_mat4 to_camera, from_camera;
    /* Cs, Os, st at the corners (u,v) = (0,0) (1,0) (0,1) (1,1), when given
     * (constant, uniform: 1 value; varying, vertex: 4); else the
     * attributes and s,t = u,v */
    int has_cs, has_os, has_st;
    coil_color cs[4], os[4];
    float st[8];
} coil_quadric;

/* Rational Bezier patches of one degree pair, camera space: what Patch,
 * PatchMesh (every basis converted to Bezier), NuPatch (each knot span)
 * and Geometry "teapot" become. A control point is `stride` floats:
 * x w, y w, z w, w, then the vertex primitive variables times w (Cs at
 * cs_at, Os at os_at, s t at st_at; -1 when absent). u varies fastest. */
#define COIL_PATCH_MAX_DEGREE 15
typedef struct coil_patches {
    int npatches;
    int udeg, vdeg;            /* 1 .. COIL_PATCH_MAX_DEGREE */
    int stride, cs_at, os_at, st_at;
    const float *cp;           /* npatches * (udeg+1) * (vdeg+1) * stride */
    const float *range;        /* 4 per patch: the surface's u0 u1 v0 v1 (what shaders see as u, v) */
    const coil_color *Cs, *Os; /* 4 per patch at corners (u0,v0) (u1,v0) (u0,v1) (u1,v1), or NULL */
    const float *st;           /* 8 per patch: s, t at the same corners, or NULL */
} coil_patches;

/* RenderMan Points: discs of `width` facing the eye, camera space. */
typedef struct coil_points {
    int npoints;
    const coil_vec3 *P;
    float constant_width;      /* used when width is NULL; default 1 */
    const float *width;        /* per point, or NULL */
    const coil_color *Cs, *Os; /* per point, or NULL */
} coil_points;

typedef struct coil_primitive {
    coil_prim_kind kind;
    const coil_attributes *attr;
    union {
        const coil_sphere *sphere;
        const coil_mesh *mesh;
        const coil_curves *curves;
        const coil_quadric *quadric;
        const coil_patches *patches;
        const coil_points *points;
    } u;
} coil_primitive;

/* MakeShadow "zfile" "map": run when the render reaches it. */
typedef struct coil_make_shadow_step {
    const char *zfile, *map;
    const char *path; /* the request's file, line and column, for errors when it runs */
    int line, col;
} coil_make_shadow_step;

/* PixelFilter widths in pixels: one rule, checked at the request and again
 * by the renderer for scenes built through the API. */
#define COIL_FILTER_WIDTH_MIN 0.1f
#define COIL_FILTER_WIDTH_MAX 16.0f

/* A file the scene was read from (scene file, archive, OBJ, mask, texture), by
 * device and inode, so that a render can refuse to write over one. */
typedef struct coil_input_file {
    uint64_t dev, ino;
    struct coil_input_file *next;
} coil_input_file;

/* A scene file holds one or more frames (FrameBegin/FrameEnd); each is a
 * coil_scene, chained in order, rendered one after another. */
struct coil_scene {
    coil_arena arena;          /* owns everything below */
    coil_input_file *inputs;   /* files read while building this frame (arena) */
    coil_scene *next_frame;    /* the next frame, or NULL */
    int nbefore, nafter;       /* MakeShadow requests to run before and after this frame */
    coil_make_shadow_step *before, *after;
    coil_options options;
    int nlights;
    size_t lights_cap;
    coil_light *lights;        /* heap array (realloc'ed while building) */
    int nprims;
    size_t prims_cap;
    coil_primitive *prims;     /* heap array */
    int warnings;              /* warnings issued while loading */
    size_t name_compares;      /* key comparisons in the load's name tables (tests: a lookup stays O(1)) */
};

/* Options as RenderMan defines them before any request. */
void coil_options_defaults(coil_options *opt);

/* Scene storage helpers used by the builder (state/build.c). */
coil_scene *coil_scene_alloc(void);
coil_primitive *coil_scene_add_primitive(coil_scene *scene);
coil_light *coil_scene_add_light(coil_scene *scene);
/* Notes that the scene read `path` (nothing if it cannot be found); 0 if out of memory. */
int coil_scene_note_input(coil_scene *scene, const char *path);

/* 1 when a frame's every Display is a zfile: a depth pass that writes no
 * image (farm depth passes, turntables that leave such frames unturned). */
int coil_frame_writes_only_zfiles(const coil_options *options);

#endif
