/* Requests, parameter lists and declarations (RenderMan Interface 3.2,
 * section 2.2 and appendix C: the RIB binding). */
#include "scene/parser.h"

#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scene/hair_requests.h"
#include "util/mem.h"

/* ---- the request table ------------------------------------------------ */

static coil_status req_declare(coil_parser *p, const coil_request *req);
static coil_status req_version(coil_parser *p, const coil_request *req);

const coil_request_def coil_requests[] = {
    /* blocks */
    {"FrameBegin", "|i", coil_req_frame_begin, 0},
    {"FrameEnd", "", coil_req_frame_end, 0},
    {"MakeShadow", "ss", coil_req_make_shadow, 0},
    {"LightRig", "s", coil_req_light_rig, COIL_REQ_WORLD},
    {"WorldBegin", "", coil_req_world_begin, 0},
    {"WorldEnd", "", coil_req_world_end, 0},
    {"AttributeBegin", "", coil_req_attribute_begin, 0},
    {"AttributeEnd", "", coil_req_attribute_end, 0},
    {"TransformBegin", "", coil_req_transform_begin, 0},
    {"TransformEnd", "", coil_req_transform_end, 0},
    /* options: camera and image */
    {"Format", "iif", coil_req_format, COIL_REQ_OPTION},
    {"FrameAspectRatio", "f", coil_req_frame_aspect_ratio, COIL_REQ_OPTION},
    {"ScreenWindow", "ffff", coil_req_screen_window, COIL_REQ_OPTION},
    {"CropWindow", "ffff", coil_req_crop_window, COIL_REQ_OPTION},
    {"Projection", "s", coil_req_projection, COIL_REQ_OPTION},
    {"Clipping", "ff", coil_req_clipping, COIL_REQ_OPTION},
    {"PixelSamples", "ff", coil_req_pixel_samples, COIL_REQ_OPTION},
    {"PixelFilter", "sff", coil_req_pixel_filter, COIL_REQ_OPTION},
    {"Display", "sss", coil_req_display, COIL_REQ_OPTION},
    {"Option", "s", coil_req_option, COIL_REQ_OPTION},
    {"Hider", "s", coil_req_hider, COIL_REQ_OPTION},
    {"Exposure", "ff", coil_req_exposure, COIL_REQ_OPTION},
    {"Quantize", "siiif", coil_req_quantize, COIL_REQ_OPTION},
    {"Imager", "s", coil_req_imager, COIL_REQ_OPTION},
    /* attributes */
    {"ShadingRate", "f", coil_req_shading_rate, 0},
    {"ShadingInterpolation", "s", coil_req_shading_interpolation, 0},
    {"Sides", "i", coil_req_sides, 0},
    {"Color", "fff", coil_req_color, 0},
    {"Opacity", "fff", coil_req_opacity, 0},
    {"Surface", "s", coil_req_surface, 0},
    {"Atmosphere", "s", coil_req_atmosphere, 0},
    {"LightSource", "sh", coil_req_light_source, COIL_REQ_WORLD},
    {"Illuminate", "hi", coil_req_illuminate, COIL_REQ_WORLD},
    {"Attribute", "s", coil_req_attribute, 0},
    {"Orientation", "s", coil_req_orientation, 0},
    {"ReverseOrientation", "", coil_req_reverse_orientation, 0},
    {"Basis", "bibi", coil_req_basis, 0},
    /* transforms */
    {"Identity", "", coil_req_identity, 0},
    {"Transform", "M", coil_req_transform, 0},
    {"ConcatTransform", "M", coil_req_concat_transform, 0},
    {"Translate", "fff", coil_req_translate, 0},
    {"Rotate", "ffff", coil_req_rotate, 0},
    {"Scale", "fff", coil_req_scale, 0},
    {"Perspective", "f", coil_req_perspective, 0},
    {"CoordinateSystem", "s", coil_req_coordinate_system, 0},
    {"CoordSysTransform", "s", coil_req_coord_sys_transform, 0},
    /* geometry */
    {"Sphere", "ffff", coil_req_sphere, COIL_REQ_WORLD},
    {"Polygon", "", coil_req_polygon, COIL_REQ_WORLD},
    {"PointsPolygons", "II", coil_req_points_polygons, COIL_REQ_WORLD},
    {"Curves", "sIs", coil_req_curves, COIL_REQ_WORLD},
    {"Geometry", "s", coil_req_geometry, COIL_REQ_WORLD},
    /* straight hair (scene/hair_requests.c) */
    {"HairBegin", "s", coil_req_hair_begin, COIL_REQ_WORLD},
    {"HairEnd", "", coil_req_hair_end, COIL_REQ_WORLD},
    {"HairCollision", "s", coil_req_hair_collision, COIL_REQ_WORLD},
    {"HairScalp", "", coil_req_hair_scalp, COIL_REQ_WORLD},
    {"HairControlCurves", "", coil_req_hair_control_curves, COIL_REQ_WORLD},
    {"HairStyle", "s", coil_req_hair_style, COIL_REQ_WORLD},
    {"HairDuplicate", "i", coil_req_hair_duplicate, COIL_REQ_WORLD},
    {"HairInterpolate", "i", coil_req_hair_interpolate, COIL_REQ_WORLD},
    {"HairStray", "s|FF", coil_req_hair_stray, COIL_REQ_WORLD},
    {"HairPolyline", "", coil_req_hair_polyline, COIL_REQ_WORLD},
    {"HairEmit", "", coil_req_hair_emit, COIL_REQ_WORLD},
    {"HairTexture", "ss", coil_req_hair_texture, COIL_REQ_WORLD},
    {"HairCornrow", "", coil_req_hair_cornrow, COIL_REQ_WORLD},
    {"HairParting", "s", coil_req_hair_parting, COIL_REQ_WORLD},
    {"HairTwist", "", coil_req_hair_twist, COIL_REQ_WORLD},
    {"HairBraid", "", coil_req_hair_braid, COIL_REQ_WORLD},
    /* files and declarations */
    {"ReadArchive", "s", coil_req_read_archive, 0},
    {"Include", "s", coil_req_read_archive, 0},
    {"Declare", "ss", req_declare, 0},
    {"version", "f", req_version, 0},
};
const int coil_request_count = (int)(sizeof coil_requests / sizeof coil_requests[0]);

/* Standard RenderMan requests outside coil's subset: skipped with a warning.
 * Those with `end` open a block whose contents are skipped too (an object or
 * archive definition must not be drawn where it is defined). */
typedef struct unsupported_request { const char *name, *end; } unsupported_request;

static const unsupported_request unsupported[] = {
    {"Patch", NULL}, {"PatchMesh", NULL}, {"NuPatch", NULL}, {"TrimCurve", NULL},
    {"SubdivisionMesh", NULL}, {"HierarchicalSubdivisionMesh", NULL}, {"Blobby", NULL},
    {"Procedural", NULL}, {"Procedural2", NULL}, {"Cone", NULL}, {"Cylinder", NULL},
    {"Disk", NULL}, {"Torus", NULL}, {"Paraboloid", NULL}, {"Hyperboloid", NULL},
    {"Points", NULL}, {"GeneralPolygon", NULL}, {"PointsGeneralPolygons", NULL},
    {"MotionBegin", NULL}, {"MotionEnd", NULL},
    {"ObjectBegin", "ObjectEnd"}, {"ObjectEnd", NULL}, {"ObjectInstance", NULL},
    {"ArchiveBegin", "ArchiveEnd"}, {"ArchiveEnd", NULL},
    {"SolidBegin", NULL}, {"SolidEnd", NULL},
    {"MakeTexture", NULL}, {"MakeLatLongEnvironment", NULL},
    {"MakeCubeFaceEnvironment", NULL}, {"MakeBump", NULL},
    {"Interior", NULL}, {"Exterior", NULL}, {"Displacement", NULL},
    {"AreaLightSource", NULL}, {"TextureCoordinates", NULL}, {"DepthOfField", NULL},
    {"Shutter", NULL}, {"Deformation", NULL}, {"Detail", NULL}, {"DetailRange", NULL},
    {"RelativeDetail", NULL}, {"GeometricApproximation", NULL}, {"Bound", NULL},
    {"Matte", NULL}, {"Skew", NULL}, {"ColorSamples", NULL}, {"PixelVariance", NULL},
    {"ClippingPlane", NULL}, {"ScopedCoordinateSystem", NULL}, {"Resource", NULL},
    {"ResourceBegin", NULL}, {"ResourceEnd", NULL}, {"IfBegin", NULL}, {"ElseIf", NULL},
    {"Else", NULL}, {"IfEnd", NULL}, {"ErrorHandler", NULL}, {"System", NULL},
    {"Camera", NULL}, {"Shader", NULL}, {"PixelSampleImager", NULL}, {"DisplayChannel", NULL},
    {"Integrator", NULL}, {"Bxdf", NULL}, {"Pattern", NULL}, {"Light", NULL},
    {"DisplayFilter", NULL}, {"SampleFilter", NULL}, {"EditBegin", NULL}, {"EditEnd", NULL},
    {"ShadingGroup", NULL}, {"Begin", NULL}, {"End", NULL},
};

static int name_equals(const char *a, const char *b, size_t blen)
{
    return strncmp(a, b, blen) == 0 && a[blen] == '\0';
}

const coil_request_def *coil_find_request(const char *name, size_t length)
{
    for (int i = 0; i < coil_request_count; i++) {
        const char *n = coil_requests[i].name;
        if (n[0] == name[0] && name_equals(n, name, length)) return &coil_requests[i];
    }
    return NULL;
}

static const unsupported_request *find_unsupported(const char *name, size_t length)
{
    for (size_t i = 0; i < sizeof unsupported / sizeof unsupported[0]; i++)
        if (unsupported[i].name[0] == name[0] && name_equals(unsupported[i].name, name, length))
            return &unsupported[i];
    return NULL;
}

/* Levenshtein distance, for "did you mean". Names are short; longer ones are cut. */
static int edit_distance(const char *a, size_t la, const char *b)
{
    enum { MAXN = 48 };
    size_t lb = strlen(b);
    if (la > MAXN) la = MAXN;
    if (lb > MAXN) lb = MAXN;
    int row[MAXN + 1];
    for (size_t j = 0; j <= lb; j++) row[j] = (int)j;
    for (size_t i = 1; i <= la; i++) {
        int diag = row[0];
        row[0] = (int)i;
        for (size_t j = 1; j <= lb; j++) {
            int up = row[j];
            int cost = a[i - 1] == b[j - 1] ? 0 : 1;
            int best = diag + cost;
            if (up + 1 < best) best = up + 1;
            if (row[j - 1] + 1 < best) best = row[j - 1] + 1;
            row[j] = best;
            diag = up;
        }
    }
    return row[lb];
}

static const char *suggest_request(const char *name, size_t length)
{
    const char *best = NULL;
    int best_d = INT_MAX;
    for (int i = 0; i < coil_request_count; i++) {
        int d = edit_distance(name, length, coil_requests[i].name);
        if (d < best_d) best_d = d, best = coil_requests[i].name;
    }
    for (size_t i = 0; i < sizeof unsupported / sizeof unsupported[0]; i++) {
        int d = edit_distance(name, length, unsupported[i].name);
        if (d < best_d) best_d = d, best = unsupported[i].name;
    }
    /* Close enough to be a typo: a third of the name, at least one edit. */
    int limit = (int)length / 3;
    if (limit < 1) limit = 1;
    return best_d <= limit ? best : NULL;
}

/* ---- declarations ------------------------------------------------------ */

typedef struct standard_decl {
    const char *name;
    coil_param_class storage;
    coil_param_type type;
    int size;
} standard_decl;

/* RI 3.2 table 5.1 plus the standard shaders' and coil's own parameters. */
static const standard_decl standard_decls[] = {
    {"P", COIL_CLASS_VERTEX, COIL_PARAM_POINT, 3},
    {"Pw", COIL_CLASS_VERTEX, COIL_PARAM_POINT, 4},
    {"Pz", COIL_CLASS_VERTEX, COIL_PARAM_FLOAT, 1},
    {"N", COIL_CLASS_VARYING, COIL_PARAM_NORMAL, 3},
    {"Np", COIL_CLASS_UNIFORM, COIL_PARAM_NORMAL, 3},
    {"Cs", COIL_CLASS_VARYING, COIL_PARAM_COLOR, 3},
    {"Os", COIL_CLASS_VARYING, COIL_PARAM_COLOR, 3},
    {"st", COIL_CLASS_VARYING, COIL_PARAM_FLOAT, 2},
    {"s", COIL_CLASS_VARYING, COIL_PARAM_FLOAT, 1},
    {"t", COIL_CLASS_VARYING, COIL_PARAM_FLOAT, 1},
    {"width", COIL_CLASS_VARYING, COIL_PARAM_FLOAT, 1},
    {"constantwidth", COIL_CLASS_CONSTANT, COIL_PARAM_FLOAT, 1},
    {"from", COIL_CLASS_UNIFORM, COIL_PARAM_POINT, 3},
    {"to", COIL_CLASS_UNIFORM, COIL_PARAM_POINT, 3},
    {"lightcolor", COIL_CLASS_UNIFORM, COIL_PARAM_COLOR, 3},
    {"specularcolor", COIL_CLASS_UNIFORM, COIL_PARAM_COLOR, 3},
    {"intensity", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"Ka", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"Kd", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"Ks", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"roughness", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"coneangle", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"conedeltaangle", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"beamdistribution", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"shadowname", COIL_CLASS_UNIFORM, COIL_PARAM_STRING, 1},
    {"texturename", COIL_CLASS_UNIFORM, COIL_PARAM_STRING, 1},
    {"__nondiffuse", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"__nonspecular", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"fov", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"bucketsize", COIL_CLASS_UNIFORM, COIL_PARAM_INTEGER, 2},
    {"gridsize", COIL_CLASS_UNIFORM, COIL_PARAM_INTEGER, 1},
    {"seed", COIL_CLASS_UNIFORM, COIL_PARAM_INTEGER, 1},
    {"bits", COIL_CLASS_UNIFORM, COIL_PARAM_INTEGER, 1},
    {"filename", COIL_CLASS_UNIFORM, COIL_PARAM_STRING, 1},
    {"groups", COIL_CLASS_UNIFORM, COIL_PARAM_STRING, 1},
    {"detail", COIL_CLASS_UNIFORM, COIL_PARAM_INTEGER, 1},
    {"name", COIL_CLASS_UNIFORM, COIL_PARAM_STRING, 1},
    {"jitter", COIL_CLASS_UNIFORM, COIL_PARAM_INTEGER, 1},
    /* shadows (docs/shadows.md) */
    {"samples", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"blur", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"bias", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"bias0", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"bias1", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"slopebias", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"shadowmapsize", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"shadowthreshold", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"shadowcomposite", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"shadowdepth", COIL_CLASS_UNIFORM, COIL_PARAM_STRING, 1},
    {"shadowsampling", COIL_CLASS_UNIFORM, COIL_PARAM_STRING, 1},
    {"shadowtype", COIL_CLASS_UNIFORM, COIL_PARAM_STRING, 1},
    {"depthfilter", COIL_CLASS_UNIFORM, COIL_PARAM_STRING, 1},
    {"shadows", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"distance", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    /* the "hair" surface shader (docs/shaders.md) */
    {"Kn", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"Kb", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"Fr", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"Ft", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    /* straight hair (docs/scene-format.md, "Hair") and Attribute "coil" "hair" */
    {"hair", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"file", COIL_CLASS_UNIFORM, COIL_PARAM_STRING, 1},
    {"offset", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"group", COIL_CLASS_UNIFORM, COIL_PARAM_STRING, 1},
    {"material", COIL_CLASS_UNIFORM, COIL_PARAM_STRING, 1},
    {"plane", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 6},
    {"cone", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 4},
    {"conecentre", COIL_CLASS_UNIFORM, COIL_PARAM_POINT, 3},
    {"mask", COIL_CLASS_UNIFORM, COIL_PARAM_STRING, 1},
    {"parts", COIL_CLASS_UNIFORM, COIL_PARAM_STRING, 1},
    {"parting", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 6},
    {"length", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"segments", COIL_CLASS_UNIFORM, COIL_PARAM_INTEGER, 1},
    {"normal", COIL_CLASS_UNIFORM, COIL_PARAM_STRING, 1},
    {"nvertices", COIL_CLASS_UNIFORM, COIL_PARAM_INTEGER, 1},
    {"direction", COIL_CLASS_UNIFORM, COIL_PARAM_VECTOR, 3},
    {"strength", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"stiffness", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"falloff", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"amplitude", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"wavelength", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"phase", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"randomphase", COIL_CLASS_UNIFORM, COIL_PARAM_INTEGER, 1},
    {"range", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 2},
    {"minlength", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"amount", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"keepcontrols", COIL_CLASS_UNIFORM, COIL_PARAM_INTEGER, 1},
    {"neighbours", COIL_CLASS_UNIFORM, COIL_PARAM_INTEGER, 1},
    {"power", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"points", COIL_CLASS_UNIFORM, COIL_PARAM_INTEGER, 1},
    {"ramp", COIL_CLASS_UNIFORM, COIL_PARAM_INTEGER, 1},
    {"maxangle", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"maxsegments", COIL_CLASS_UNIFORM, COIL_PARAM_INTEGER, 1},
    {"rootwidth", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"tipwidth", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"colourvariation", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    /* braids, twists, cornrows and the "cluster" shader (docs/hair-braids.md) */
    {"curves", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"radius", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"twist", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"angle", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"flatness", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"invert", COIL_CLASS_UNIFORM, COIL_PARAM_INTEGER, 1},
    {"taper", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"taperstart", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"sides", COIL_CLASS_UNIFORM, COIL_PARAM_INTEGER, 1},
    {"clusterradius", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"layers", COIL_CLASS_UNIFORM, COIL_PARAM_INTEGER, 1},
    {"layerradii", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"darkening", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"start", COIL_CLASS_UNIFORM, COIL_PARAM_POINT, 3},
    {"end", COIL_CLASS_UNIFORM, COIL_PARAM_POINT, 3},
    {"u", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"v", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"rows", COIL_CLASS_UNIFORM, COIL_PARAM_INTEGER, 1},
    {"height", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"centre", COIL_CLASS_UNIFORM, COIL_PARAM_POINT, 3},
    {"axis", COIL_CLASS_UNIFORM, COIL_PARAM_VECTOR, 3},
    {"front", COIL_CLASS_UNIFORM, COIL_PARAM_VECTOR, 3},
    {"cells", COIL_CLASS_UNIFORM, COIL_PARAM_INTEGER, 1},
    {"layer", COIL_CLASS_UNIFORM, COIL_PARAM_INTEGER, 1},
    {"lift", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"guides", COIL_CLASS_UNIFORM, COIL_PARAM_INTEGER, 1},
    {"resolution", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"strands", COIL_CLASS_UNIFORM, COIL_PARAM_INTEGER, 1},
    {"minwidth", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"maxwidth", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"brightness", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"wave", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"pattern", COIL_CLASS_UNIFORM, COIL_PARAM_STRING, 1},
    {"softness", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"model", COIL_CLASS_UNIFORM, COIL_PARAM_STRING, 1},
    {"colormap", COIL_CLASS_UNIFORM, COIL_PARAM_STRING, 1},
    {"opacitymap", COIL_CLASS_UNIFORM, COIL_PARAM_STRING, 1},
    {"bumpmap", COIL_CLASS_UNIFORM, COIL_PARAM_STRING, 1},
    {"opacitychannel", COIL_CLASS_UNIFORM, COIL_PARAM_INTEGER, 1},
    {"bumpchannel", COIL_CLASS_UNIFORM, COIL_PARAM_INTEGER, 1},
    {"Km", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"groove", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"srepeat", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
    {"trepeat", COIL_CLASS_UNIFORM, COIL_PARAM_FLOAT, 1},
};

static const coil_decl *standard_decl_find(const char *name, coil_decl *tmp)
{
    for (size_t i = 0; i < sizeof standard_decls / sizeof standard_decls[0]; i++)
        if (strcmp(standard_decls[i].name, name) == 0) {
            tmp->name = standard_decls[i].name;
            tmp->storage = standard_decls[i].storage;
            tmp->type = standard_decls[i].type;
            tmp->size = standard_decls[i].size;
            return tmp;
        }
    return NULL;
}

const coil_decl *coil_parse_find_decl(const coil_parser *p, const char *name)
{
    for (int i = p->ndecls - 1; i >= 0; i--)
        if (strcmp(p->decls[i].name, name) == 0) return &p->decls[i];
    return NULL;
}

static int word_equals(const char *w, size_t n, const char *s) { return strlen(s) == n && memcmp(w, s, n) == 0; }

/* Splits "[class] type[n] [name]". On success the name (with want_name) points into text. */
static int parse_decl_words(const char *text, int want_name, coil_decl *out, const char **name,
                            size_t *name_len, char *err, size_t errlen)
{
    const char *words[4];
    size_t lens[4];
    int n = 0;
    const char *s = text;
    for (;;) {
        while (*s == ' ' || *s == '\t') s++;
        if (!*s) break;
        const char *w = s;
        while (*s && *s != ' ' && *s != '\t') s++;
        if (n == 4) {
            snprintf(err, errlen, "bad declaration \"%s\": too many words", text);
            return 0;
        }
        words[n] = w;
        lens[n] = (size_t)(s - w);
        n++;
    }
    int need = want_name ? 2 : 1;
    if (n < need || n > need + 1) {
        snprintf(err, errlen, "bad declaration \"%s\"", text);
        return 0;
    }
    int k = 0;
    out->storage = COIL_CLASS_UNIFORM;
    if (n == need + 1) {
        static const char *const classes[] = {"constant", "uniform", "varying", "vertex", "facevarying"};
        int found = -1;
        for (int c = 0; c < 5; c++)
            if (word_equals(words[0], lens[0], classes[c])) found = c;
        if (found < 0) {
            snprintf(err, errlen, "unknown storage class '%.*s' in \"%s\"", (int)lens[0], words[0], text);
            return 0;
        }
        out->storage = (coil_param_class)found;
        k = 1;
    }
    /* type, with an optional [n] */
    const char *t = words[k];
    size_t tl = lens[k];
    int arraylen = 1;
    const char *br = memchr(t, '[', tl);
    if (br) {
        const char *q = br + 1;
        long v = 0;
        while (q < t + tl && *q >= '0' && *q <= '9' && v < 1000000) v = v * 10 + (*q++ - '0');
        if (q == br + 1 || q != t + tl - 1 || *q != ']' || v < 1 || v >= 1000000) {
            snprintf(err, errlen, "bad array size in \"%s\"", text);
            return 0;
        }
        arraylen = (int)v;
        tl = (size_t)(br - t);
    }
    static const struct { const char *name; coil_param_type type; int size; } types[] = {
        {"float", COIL_PARAM_FLOAT, 1}, {"integer", COIL_PARAM_INTEGER, 1}, {"int", COIL_PARAM_INTEGER, 1},
        {"string", COIL_PARAM_STRING, 1}, {"color", COIL_PARAM_COLOR, 3}, {"point", COIL_PARAM_POINT, 3},
        {"vector", COIL_PARAM_VECTOR, 3}, {"normal", COIL_PARAM_NORMAL, 3}, {"matrix", COIL_PARAM_MATRIX, 16},
        {"hpoint", COIL_PARAM_POINT, 4},
    };
    int found = -1;
    for (int i = 0; i < (int)(sizeof types / sizeof types[0]); i++)
        if (word_equals(t, tl, types[i].name)) found = i;
    if (found < 0) {
        snprintf(err, errlen, "unknown type '%.*s' in \"%s\"", (int)tl, t, text);
        return 0;
    }
    out->type = types[found].type;
    out->size = types[found].size * arraylen;
    out->name = NULL;
    if (want_name) {
        *name = words[k + 1];
        *name_len = lens[k + 1];
    }
    return 1;
}

int coil_parse_declaration(coil_parser *p, const char *text, int want_name, coil_decl *out,
                           char *err, size_t errlen)
{
    const char *name = NULL;
    size_t len = 0;
    if (!parse_decl_words(text, want_name, out, &name, &len, err, errlen)) return 0;
    if (want_name) {
        char *copy = coil_arena_alloc(&p->work, len + 1, 1);
        if (!copy) {
            snprintf(err, errlen, "out of memory");
            return 0;
        }
        memcpy(copy, name, len);
        out->name = copy;
    }
    return 1;
}

/* ---- messages ---------------------------------------------------------- */

coil_status coil_parse_error(coil_parser *p, int line, int col, coil_status status, const char *fmt, ...)
{
    char msg[COIL_ERROR_MAX];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    return coil_fail(p->ctx, status, "%s:%d:%d: error: %s", p->path, line, col, msg);
}

coil_status coil_parse_error_ctx(coil_parser *p, int line, int col, coil_status status, const char *request)
{
    char msg[COIL_ERROR_MAX];
    snprintf(msg, sizeof msg, "%s", p->ctx->error);
    if (request) return coil_parse_error(p, line, col, status, "%s: %s", request, msg);
    return coil_parse_error(p, line, col, status, "%s", msg);
}

void coil_parse_warn(coil_parser *p, int line, int col, const char *fmt, ...)
{
    char msg[COIL_ERROR_MAX];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    p->scene->warnings++;
    coil_warn(p->ctx, "%s:%d:%d: warning: %s", p->path, line, col, msg);
}

int coil_parse_first_time(coil_parser *p, const char *key)
{
    for (int i = 0; i < p->nwarned; i++)
        if (strcmp(p->warned[i], key) == 0) return 0;
    if (p->nwarned == p->warned_cap) {
        int cap = p->warned_cap ? p->warned_cap * 2 : 16;
        const char **w = coil_realloc(p->warned, (size_t)cap, sizeof *w);
        if (!w) return 1; /* out of memory: warn again rather than fail */
        p->warned = w;
        p->warned_cap = cap;
    }
    const char *copy = coil_arena_strdup(&p->work, key);
    if (!copy) return 1;
    p->warned[p->nwarned++] = copy;
    return 1;
}

/* ---- buffers ----------------------------------------------------------- */

static int grow(void **buf, size_t *cap, size_t need, size_t elem)
{
    if (need <= *cap) return 1;
    size_t ncap = *cap ? *cap : 1024;
    while (ncap < need) {
        if (ncap > SIZE_MAX / 2) return 0;
        ncap *= 2;
    }
    void *b = coil_realloc(*buf, ncap, elem);
    if (!b) return 0;
    *buf = b;
    *cap = ncap;
    return 1;
}

static coil_status out_of_memory(coil_parser *p)
{
    return coil_parse_error(p, p->tok.line, p->tok.col, COIL_ERROR_NOMEM, "out of memory");
}

/* Appends a string (len bytes + NUL) to the string pool; returns its offset. */
static int pool_string(coil_parser *p, const char *s, size_t len, size_t *offset)
{
    if (len > SIZE_MAX - p->slen - 1) return 0;
    if (!grow((void **)&p->sbuf, &p->scap, p->slen + len + 1, 1)) return 0;
    memcpy(p->sbuf + p->slen, s, len);
    p->sbuf[p->slen + len] = '\0';
    *offset = p->slen;
    p->slen += len + 1;
    return 1;
}

/* Adds a string value; returns its index among the request's strings. */
static int push_string_value(coil_parser *p, const char *s, size_t len, size_t *index)
{
    size_t off;
    if (!pool_string(p, s, len, &off)) return 0;
    if (!grow((void **)&p->soff, &p->soff_cap, p->scount + 1, sizeof *p->soff)) return 0;
    p->soff[p->scount] = off;
    *index = p->scount++;
    return 1;
}

/* ---- reading tokens ---------------------------------------------------- */

static coil_status advance(coil_parser *p)
{
    if (coil_lexer_next(p->lexer, &p->tok) == COIL_TOKEN_ERROR)
        return coil_parse_error(p, p->tok.line, p->tok.col, p->lexer->error_status, "%s", p->lexer->error);
    return COIL_OK;
}

static const char *token_description(const coil_token *t)
{
    switch (t->kind) {
    case COIL_TOKEN_NUMBER: return "a number";
    case COIL_TOKEN_STRING: return "a string";
    case COIL_TOKEN_LBRACKET: return "an array";
    case COIL_TOKEN_RBRACKET: return "']'";
    case COIL_TOKEN_NAME: return "a request name";
    default: return "the end of the file";
    }
}

static int fits_int(double v) { return v >= INT_MIN && v <= INT_MAX && v == floor(v); }

/* Reads a bracketed array (p->tok is '['). Numbers go to fbuf (or ibuf when
 * want_ints), strings to the string pool. */
static coil_status read_array(coil_parser *p, const char *request, int want_ints, int *is_string,
                              size_t *first, int *count)
{
    coil_token open = p->tok;
    int strings = -1; /* unknown until the first value */
    size_t start = want_ints ? p->icount : p->fcount;
    size_t sstart = p->scount;
    for (;;) {
        coil_status st = advance(p);
        if (st != COIL_OK) return st;
        coil_token_kind k = p->tok.kind;
        if (k == COIL_TOKEN_NUMBER) {
            if (strings == 1) goto mixed;
            strings = 0;
            if (want_ints) {
                if (!fits_int(p->tok.number))
                    return coil_parse_error(p, p->tok.line, p->tok.col, COIL_ERROR_INPUT,
                                            "%s: expected an integer, got '%.*s'", request,
                                            (int)p->tok.length, p->tok.text);
                if (p->icount == p->icap && !grow((void **)&p->ibuf, &p->icap, p->icount + 1, sizeof *p->ibuf))
                    return out_of_memory(p);
                p->ibuf[p->icount++] = (int)p->tok.number;
            } else {
                if (p->fcount == p->fcap && !grow((void **)&p->fbuf, &p->fcap, p->fcount + 1, sizeof *p->fbuf))
                    return out_of_memory(p);
                p->fbuf[p->fcount++] = (float)p->tok.number;
            }
        } else if (k == COIL_TOKEN_STRING) {
            if (strings == 0 || want_ints) goto mixed;
            strings = 1;
            size_t idx;
            if (!push_string_value(p, p->tok.text, p->tok.length, &idx)) return out_of_memory(p);
        } else if (k == COIL_TOKEN_RBRACKET) {
            break;
        } else if (k == COIL_TOKEN_LBRACKET) {
            return coil_parse_error(p, p->tok.line, p->tok.col, COIL_ERROR_INPUT,
                                    "%s: '[' inside an array", request);
        } else {
            return coil_parse_error(p, open.line, open.col, COIL_ERROR_INPUT,
                                    "%s: unmatched '[' (array not closed before %s)", request,
                                    token_description(&p->tok));
        }
        continue;
    mixed:
        return coil_parse_error(p, p->tok.line, p->tok.col, COIL_ERROR_INPUT,
                                want_ints ? "%s: expected integers in the array, got a string"
                                          : "%s: mixed numbers and strings in one array", request);
    }
    *is_string = strings == 1;
    if (strings == 1) {
        *first = sstart;
        *count = (int)(p->scount - sstart);
    } else {
        size_t n = (want_ints ? p->icount : p->fcount) - start;
        if (n > INT_MAX) return coil_parse_error(p, open.line, open.col, COIL_ERROR_LIMIT, "%s: array too long", request);
        *first = start;
        *count = (int)n;
    }
    return advance(p);
}

static coil_status read_args(coil_parser *p, coil_request *req)
{
    const char *sig = req->def->args;
    const char *name = req->name;
    int total = 0;
    for (const char *s = sig; *s; s++) total += *s != '|';
    int optional = 0;
    for (const char *s = sig; *s; s++) {
        char c = *s;
        if (c == '|') {
            optional = 1;
            continue;
        }
        const coil_token *t = &p->tok;
        int numeric = (c == 'f' || c == 'i' || c == 'M' || c == 'F' || c == 'I');
        if (t->kind == COIL_TOKEN_NAME || t->kind == COIL_TOKEN_EOF ||
            (optional && numeric && t->kind == COIL_TOKEN_STRING)) {
            if (optional) break;
            return coil_parse_error(p, req->line, req->col, COIL_ERROR_INPUT,
                                    "%s: expected %d argument%s, got %d", name, total,
                                    total == 1 ? "" : "s", req->nargs);
        }
        if (t->kind == COIL_TOKEN_RBRACKET)
            return coil_parse_error(p, t->line, t->col, COIL_ERROR_INPUT, "unmatched ']'");
        coil_arg *a = &req->args[req->nargs];
        memset(a, 0, sizeof *a);
        a->line = t->line;
        a->col = t->col;
        int argno = req->nargs + 1;
        switch (c) {
        case 'f':
        case 'i': {
            if (t->kind == COIL_TOKEN_LBRACKET) {
                /* a run of numbers given as one array */
                int run = 0;
                while (s[run] == 'f' || s[run] == 'i') run++;
                int is_string, count;
                size_t first;
                coil_source_pos at = {t->line, t->col};
                coil_status st = read_array(p, name, 0, &is_string, &first, &count);
                if (st != COIL_OK) return st;
                if (is_string || count != run)
                    return coil_parse_error(p, at.line, at.col, COIL_ERROR_INPUT,
                                            "%s: expected an array of %d numbers", name, run);
                for (int k = 0; k < run; k++) {
                    coil_arg *b = &req->args[req->nargs++];
                    memset(b, 0, sizeof *b);
                    b->kind = COIL_ARG_NUMBER;
                    b->line = at.line;
                    b->col = at.col;
                    double v = p->fbuf[first + (size_t)k];
                    if (s[k] == 'i' && !fits_int(v))
                        return coil_parse_error(p, at.line, at.col, COIL_ERROR_INPUT,
                                                "%s: argument %d should be an integer", name, req->nargs);
                    b->number = (float)v;
                    b->integer = s[k] == 'i' ? (int)v : 0;
                }
                s += run - 1;
                continue;
            }
            if (t->kind != COIL_TOKEN_NUMBER)
                return coil_parse_error(p, t->line, t->col, COIL_ERROR_INPUT,
                                        "%s: argument %d should be a number, not %s", name, argno,
                                        token_description(t));
            if (c == 'i' && !fits_int(t->number))
                return coil_parse_error(p, t->line, t->col, COIL_ERROR_INPUT,
                                        "%s: argument %d should be an integer, not '%.*s'", name, argno,
                                        (int)t->length, t->text);
            a->kind = COIL_ARG_NUMBER;
            a->number = (float)t->number;
            a->integer = c == 'i' ? (int)t->number : 0;
            break;
        }
        case 's':
            if (t->kind != COIL_TOKEN_STRING)
                return coil_parse_error(p, t->line, t->col, COIL_ERROR_INPUT,
                                        "%s: argument %d should be a string, not %s", name, argno,
                                        token_description(t));
            a->kind = COIL_ARG_STRING;
            if (!push_string_value(p, t->text, t->length, &a->first)) return out_of_memory(p);
            break;
        case 'h':
            if (t->kind == COIL_TOKEN_STRING) {
                a->kind = COIL_ARG_STRING;
                if (!push_string_value(p, t->text, t->length, &a->first)) return out_of_memory(p);
            } else if (t->kind == COIL_TOKEN_NUMBER && fits_int(t->number)) {
                a->kind = COIL_ARG_NUMBER;
                a->number = (float)t->number;
                a->integer = (int)t->number;
            } else {
                return coil_parse_error(p, t->line, t->col, COIL_ERROR_INPUT,
                                        "%s: argument %d should be a light handle (an integer or a string)",
                                        name, argno);
            }
            break;
        case 'b':
            if (t->kind == COIL_TOKEN_STRING) {
                a->kind = COIL_ARG_STRING;
                if (!push_string_value(p, t->text, t->length, &a->first)) return out_of_memory(p);
            } else if (t->kind == COIL_TOKEN_LBRACKET) {
                int is_string, count;
                coil_status st = read_array(p, name, 0, &is_string, &a->first, &count);
                if (st != COIL_OK) return st;
                if (is_string || count != 16)
                    return coil_parse_error(p, a->line, a->col, COIL_ERROR_INPUT,
                                            "%s: argument %d should be a basis name or 16 numbers", name, argno);
                a->kind = COIL_ARG_NUMBERS;
                a->count = 16;
                req->nargs++;
                continue;
            } else {
                return coil_parse_error(p, t->line, t->col, COIL_ERROR_INPUT,
                                        "%s: argument %d should be a basis name or 16 numbers", name, argno);
            }
            break;
        case 'I':
        case 'F':
            if (t->kind == COIL_TOKEN_LBRACKET) {
                int is_string, count;
                coil_status st = read_array(p, name, c == 'I', &is_string, &a->first, &count);
                if (st != COIL_OK) return st;
                if (is_string)
                    return coil_parse_error(p, a->line, a->col, COIL_ERROR_INPUT,
                                            "%s: argument %d should be an array of numbers", name, argno);
                a->kind = c == 'I' ? COIL_ARG_INTS : COIL_ARG_NUMBERS;
                a->count = count;
                req->nargs++;
                continue;
            }
            if (t->kind != COIL_TOKEN_NUMBER)
                return coil_parse_error(p, t->line, t->col, COIL_ERROR_INPUT,
                                        "%s: argument %d should be an array of %s, not %s", name, argno,
                                        c == 'I' ? "integers" : "numbers", token_description(t));
            if (c == 'I') {
                if (!fits_int(t->number))
                    return coil_parse_error(p, t->line, t->col, COIL_ERROR_INPUT,
                                            "%s: expected an integer, got '%.*s'", name, (int)t->length, t->text);
                if (!grow((void **)&p->ibuf, &p->icap, p->icount + 1, sizeof *p->ibuf)) return out_of_memory(p);
                a->first = p->icount;
                p->ibuf[p->icount++] = (int)t->number;
                a->kind = COIL_ARG_INTS;
            } else {
                if (!grow((void **)&p->fbuf, &p->fcap, p->fcount + 1, sizeof *p->fbuf)) return out_of_memory(p);
                a->first = p->fcount;
                p->fbuf[p->fcount++] = (float)t->number;
                a->kind = COIL_ARG_NUMBERS;
            }
            a->count = 1;
            break;
        case 'M': {
            int count = 0;
            if (t->kind == COIL_TOKEN_LBRACKET) {
                int is_string;
                coil_status st = read_array(p, name, 0, &is_string, &a->first, &count);
                if (st != COIL_OK) return st;
                if (is_string) count = -1;
            } else if (t->kind == COIL_TOKEN_NUMBER) {
                a->first = p->fcount;
                while (p->tok.kind == COIL_TOKEN_NUMBER && count < 16) {
                    if (!grow((void **)&p->fbuf, &p->fcap, p->fcount + 1, sizeof *p->fbuf)) return out_of_memory(p);
                    p->fbuf[p->fcount++] = (float)p->tok.number;
                    count++;
                    coil_status st = advance(p);
                    if (st != COIL_OK) return st;
                }
            }
            if (count != 16)
                return coil_parse_error(p, a->line, a->col, COIL_ERROR_INPUT,
                                        "%s: argument %d should be a matrix of 16 numbers", name, argno);
            a->kind = COIL_ARG_NUMBERS;
            a->count = 16;
            req->nargs++;
            continue;
        }
        default:
            return coil_parse_error(p, req->line, req->col, COIL_ERROR_RENDER,
                                    "%s: bad signature in the request table", name);
        }
        req->nargs++;
        coil_status st = advance(p);
        if (st != COIL_OK) return st;
    }
    return COIL_OK;
}

static coil_status read_params(coil_parser *p, coil_request *req)
{
    const char *rname = req->name;
    while (p->tok.kind == COIL_TOKEN_STRING) {
        coil_token nt = p->tok;
        coil_decl decl;
        int declared = 1;
        size_t name_off;
        if (memchr(nt.text, ' ', nt.length) || memchr(nt.text, '\t', nt.length)) {
            char err[256];
            const char *word;
            size_t wlen;
            if (!parse_decl_words(nt.text, 1, &decl, &word, &wlen, err, sizeof err))
                return coil_parse_error(p, nt.line, nt.col, COIL_ERROR_INPUT, "%s: %s", rname, err);
            if (!pool_string(p, word, wlen, &name_off)) return out_of_memory(p);
        } else {
            const coil_decl *d = coil_parse_find_decl(p, nt.text);
            coil_decl tmp;
            if (!d) d = standard_decl_find(nt.text, &tmp);
            if (d) decl = *d;
            else declared = 0;
            if (!pool_string(p, nt.text, nt.length, &name_off)) return out_of_memory(p);
        }
        coil_status st = advance(p);
        if (st != COIL_OK) return st;
        int is_string = 0, count = 0;
        size_t first = 0;
        const char *pname = p->sbuf + name_off;
        switch (p->tok.kind) {
        case COIL_TOKEN_NUMBER:
            if (!grow((void **)&p->fbuf, &p->fcap, p->fcount + 1, sizeof *p->fbuf)) return out_of_memory(p);
            first = p->fcount;
            p->fbuf[p->fcount++] = (float)p->tok.number;
            count = 1;
            st = advance(p);
            break;
        case COIL_TOKEN_STRING:
            if (!push_string_value(p, p->tok.text, p->tok.length, &first)) return out_of_memory(p);
            is_string = 1;
            count = 1;
            st = advance(p);
            break;
        case COIL_TOKEN_LBRACKET:
            st = read_array(p, rname, 0, &is_string, &first, &count);
            break;
        case COIL_TOKEN_RBRACKET:
            return coil_parse_error(p, p->tok.line, p->tok.col, COIL_ERROR_INPUT, "unmatched ']'");
        default:
            return coil_parse_error(p, nt.line, nt.col, COIL_ERROR_INPUT, "%s: parameter \"%s\" has no value",
                                    rname, p->sbuf + name_off);
        }
        if (st != COIL_OK) return st;
        pname = p->sbuf + name_off; /* the pool may have moved */
        if (!declared) {
            decl.storage = COIL_CLASS_UNIFORM;
            decl.type = is_string ? COIL_PARAM_STRING : COIL_PARAM_FLOAT;
            decl.size = 1;
            char key[300];
            snprintf(key, sizeof key, "undeclared:%s", pname);
            if (coil_parse_first_time(p, key))
                coil_parse_warn(p, nt.line, nt.col, "%s: parameter \"%s\" is not declared; assuming \"uniform %s\"",
                                rname, pname, is_string ? "string" : "float");
        }
        if (count > 0 && is_string != (decl.type == COIL_PARAM_STRING))
            return coil_parse_error(p, nt.line, nt.col, COIL_ERROR_INPUT, "%s: \"%s\" should be %s, not %s",
                                    rname, pname, decl.type == COIL_PARAM_STRING ? "strings" : "numbers",
                                    is_string ? "strings" : "numbers");
        if (decl.size > 1 && count % decl.size != 0)
            return coil_parse_error(p, nt.line, nt.col, COIL_ERROR_INPUT,
                                    "%s: \"%s\" has %d values, not a multiple of %d", rname, pname, count,
                                    decl.size);
        if (p->nraw == p->raw_cap) {
            size_t cap = (size_t)p->raw_cap;
            if (!grow((void **)&p->raw, &cap, cap + 1, sizeof *p->raw) || cap > INT_MAX) return out_of_memory(p);
            p->raw_cap = (int)cap;
        }
        coil_raw_param *r = &p->raw[p->nraw++];
        r->name = name_off;
        r->type = decl.type;
        r->storage = decl.storage;
        r->is_string = is_string || decl.type == COIL_PARAM_STRING;
        r->first = first;
        r->count = count;
        r->pos.line = nt.line;
        r->pos.col = nt.col;
    }
    return COIL_OK;
}

/* Turns offsets into pointers once the request's buffers stop growing. */
static coil_status finalize_request(coil_parser *p, coil_request *req)
{
    if (!grow((void **)&p->sptr, &p->sptr_cap, p->scount + 1, sizeof *p->sptr)) return out_of_memory(p);
    for (size_t k = 0; k < p->scount; k++) p->sptr[k] = p->sbuf + p->soff[k];
    if (p->nraw > p->items_cap) {
        coil_param *items = coil_realloc(p->items, (size_t)p->nraw, sizeof *items);
        if (!items) return out_of_memory(p);
        p->items = items;
        coil_source_pos *pos = coil_realloc(p->item_pos, (size_t)p->nraw, sizeof *pos);
        if (!pos) return out_of_memory(p);
        p->item_pos = pos;
        p->items_cap = p->nraw;
    }
    static const float no_floats[1] = {0.0f};
    static const int no_ints[1] = {0};
    for (int i = 0; i < p->nraw; i++) {
        const coil_raw_param *r = &p->raw[i];
        coil_param *it = &p->items[i];
        it->name = p->sbuf + r->name;
        it->type = r->type;
        it->storage = r->storage;
        it->count = r->count;
        it->floats = r->is_string ? NULL : (p->fbuf ? p->fbuf + r->first : no_floats);
        it->strings = r->is_string ? p->sptr + r->first : NULL;
        p->item_pos[i] = r->pos;
    }
    req->params.items = p->items;
    req->params.count = p->nraw;
    req->param_pos = p->item_pos;
    for (int i = 0; i < req->nargs; i++) {
        coil_arg *a = &req->args[i];
        if (a->kind == COIL_ARG_STRING) a->string = p->sptr[a->first];
        /* An empty array before any number was read: the buffer may still
         * be NULL, and NULL + 0 is undefined. */
        else if (a->kind == COIL_ARG_NUMBERS) a->floats = p->fbuf ? p->fbuf + a->first : no_floats;
        else if (a->kind == COIL_ARG_INTS) a->ints = p->ibuf ? p->ibuf + a->first : no_ints;
    }
    return COIL_OK;
}

coil_source_pos coil_param_pos(const coil_request *req, const char *name)
{
    int index;
    if (coil_request_param(req, name, &index)) return req->param_pos[index];
    coil_source_pos here = {req->line, req->col};
    return here;
}

const coil_param *coil_request_param(const coil_request *req, const char *name, int *index)
{
    for (int i = req->params.count - 1; i >= 0; i--)
        if (strcmp(req->params.items[i].name, name) == 0) {
            if (index) *index = i;
            return &req->params.items[i];
        }
    return NULL;
}

/* Skips a request's arguments: everything up to the next request name. */
static coil_status skip_request(coil_parser *p)
{
    coil_status st = advance(p);
    while (st == COIL_OK && p->tok.kind != COIL_TOKEN_NAME && p->tok.kind != COIL_TOKEN_EOF) st = advance(p);
    return st;
}

static coil_status parse_request(coil_parser *p)
{
    coil_token nt = p->tok;
    if (nt.kind != COIL_TOKEN_NAME) {
        if (nt.kind == COIL_TOKEN_RBRACKET)
            return coil_parse_error(p, nt.line, nt.col, COIL_ERROR_INPUT, "unmatched ']'");
        return coil_parse_error(p, nt.line, nt.col, COIL_ERROR_INPUT, "expected a request name, got %s",
                                token_description(&nt));
    }
    if (p->skip_end) {
        if (name_equals(p->skip_begin, nt.text, nt.length)) p->skip_depth++;
        else if (name_equals(p->skip_end, nt.text, nt.length) && --p->skip_depth == 0) p->skip_end = NULL;
        return skip_request(p);
    }
    int motion_end = nt.length == 9 && memcmp(nt.text, "MotionEnd", 9) == 0;
    if (p->motion == 2 && !motion_end) return skip_request(p);

    const coil_request_def *def = coil_find_request(nt.text, nt.length);
    if (!def) {
        const unsupported_request *u = find_unsupported(nt.text, nt.length);
        if (u) {
            /* A block's closer (MotionEnd, ObjectEnd, ...) was announced by its opener. */
            size_t n = strlen(u->name);
            int closer = n > 3 && strcmp(u->name + n - 3, "End") == 0;
            if (!closer && coil_parse_first_time(p, u->name))
                coil_parse_warn(p, nt.line, nt.col, "'%s' is not supported by coil; skipped", u->name);
            if (u->end) {
                p->skip_begin = u->name;
                p->skip_end = u->end;
                p->skip_depth = 1;
            }
            /* Motion blocks: keep the first time sample of the request inside. */
            if (strcmp(u->name, "MotionBegin") == 0) p->motion = 1;
            if (motion_end) p->motion = 0;
            return skip_request(p);
        }
        const char *guess = suggest_request(nt.text, nt.length);
        if (guess)
            return coil_parse_error(p, nt.line, nt.col, COIL_ERROR_INPUT,
                                    "unknown request '%.*s' (did you mean '%s'?)", (int)nt.length, nt.text, guess);
        return coil_parse_error(p, nt.line, nt.col, COIL_ERROR_INPUT, "unknown request '%.*s'",
                                (int)nt.length, nt.text);
    }
    if (p->motion == 1) p->motion = 2;

    coil_request req;
    req.def = def;
    req.name = def->name;
    req.line = nt.line;
    req.col = nt.col;
    req.nargs = 0;
    p->fcount = p->icount = p->slen = p->scount = 0;
    p->nraw = 0;
    coil_status st = advance(p);
    if (st == COIL_OK) st = read_args(p, &req);
    if (st == COIL_OK) st = read_params(p, &req);
    if (st != COIL_OK) return st;
    if (p->tok.kind == COIL_TOKEN_NUMBER || p->tok.kind == COIL_TOKEN_LBRACKET) {
        if (p->nraw == 0)
            return coil_parse_error(p, p->tok.line, p->tok.col, COIL_ERROR_INPUT,
                                    "%s: too many arguments (%s takes %d)", def->name, def->name, req.nargs);
        return coil_parse_error(p, p->tok.line, p->tok.col, COIL_ERROR_INPUT,
                                "%s: expected a parameter name, got %s", def->name, token_description(&p->tok));
    }
    if (p->tok.kind == COIL_TOKEN_RBRACKET)
        return coil_parse_error(p, p->tok.line, p->tok.col, COIL_ERROR_INPUT, "unmatched ']'");
    st = finalize_request(p, &req);
    if (st != COIL_OK) return st;
    if ((def->flags & COIL_REQ_OPTION) && (p->state.in_world || p->state.world_seen))
        return coil_parse_error(p, req.line, req.col, COIL_ERROR_INPUT, "%s: options must come before WorldBegin",
                                def->name);
    if ((def->flags & COIL_REQ_WORLD) && !p->state.in_world)
        return coil_parse_error(p, req.line, req.col, COIL_ERROR_INPUT,
                                "%s: must be inside WorldBegin/WorldEnd", def->name);
    return def->handler(p, &req);
}

/* ---- small handlers ---------------------------------------------------- */

static coil_status req_declare(coil_parser *p, const coil_request *req)
{
    coil_decl d;
    char err[256];
    const char *name = req->args[0].string;
    if (!name[0] || strchr(name, ' '))
        return coil_parse_error(p, req->args[0].line, req->args[0].col, COIL_ERROR_INPUT,
                                "Declare: bad parameter name \"%s\"", name);
    if (!coil_parse_declaration(p, req->args[1].string, 0, &d, err, sizeof err))
        return coil_parse_error(p, req->args[1].line, req->args[1].col, COIL_ERROR_INPUT, "Declare: %s", err);
    d.name = coil_arena_strdup(&p->work, name);
    if (!d.name) return out_of_memory(p);
    if (p->ndecls == p->decls_cap) {
        size_t cap = (size_t)p->decls_cap;
        if (!grow((void **)&p->decls, &cap, cap + 1, sizeof *p->decls) || cap > INT_MAX) return out_of_memory(p);
        p->decls_cap = (int)cap;
    }
    p->decls[p->ndecls++] = d;
    return COIL_OK;
}

static coil_status req_version(coil_parser *p, const coil_request *req)
{
    (void)p;
    (void)req;
    return COIL_OK;
}

/* ---- files ------------------------------------------------------------- */

coil_status coil_parser_init(coil_parser *p, coil_context *ctx, coil_scene *scene)
{
    memset(p, 0, sizeof *p);
    p->ctx = ctx;
    p->scene = scene;
    coil_arena_init(&p->work);
    coil_state_init(&p->state, ctx, scene, &p->work);
    p->path = "";
    p->dir = "";
    return COIL_OK;
}

void coil_parser_free(coil_parser *p)
{
    coil_state_free(&p->state);
    free(p->fbuf);
    free(p->ibuf);
    free(p->sbuf);
    free(p->soff);
    free(p->sptr);
    free(p->raw);
    free(p->items);
    free(p->item_pos);
    free(p->decls);
    free(p->warned);
    coil_arena_free(&p->work);
}

coil_status coil_parse_text(coil_parser *p, const char *text, size_t length, const char *path, const char *dir)
{
    const char *outer_path = p->path, *outer_dir = p->dir;
    coil_lexer *outer_lexer = p->lexer;
    coil_token outer_tok = p->tok;
    coil_lexer lexer;
    coil_lexer_init(&lexer, text, length);
    p->lexer = &lexer;
    p->path = path;
    p->dir = dir ? dir : "";
    coil_status st = advance(p);
    while (st == COIL_OK && p->tok.kind != COIL_TOKEN_EOF) st = parse_request(p);
    /* An ObjectBegin (or ArchiveBegin) left open swallows the rest of the
     * file, WorldEnd included: name it rather than the world. */
    if (st == COIL_OK && p->depth == 0 && p->skip_end)
        st = coil_parse_error(p, p->tok.line, p->tok.col, COIL_ERROR_INPUT,
                              "%s is never closed (no %s before the end of the file)", p->skip_begin, p->skip_end);
    if (st == COIL_OK && p->depth == 0 && p->motion)
        st = coil_parse_error(p, p->tok.line, p->tok.col, COIL_ERROR_INPUT,
                              "MotionBegin is never closed (no MotionEnd before the end of the file)");
    coil_lexer_free(&lexer);
    p->lexer = outer_lexer;
    p->tok = outer_tok;
    p->path = outer_path;
    p->dir = outer_dir;
    return st;
}

coil_status coil_parse_finish(coil_parser *p)
{
    if (p->state.nblocks > 0) {
        const coil_block *b = &p->state.blocks[p->state.nblocks - 1];
        const char *begin = coil_block_begin_name(b->kind);
        const char *end = b->kind == COIL_BLOCK_FRAME ? "FrameEnd"
                        : b->kind == COIL_BLOCK_WORLD ? "WorldEnd"
                        : b->kind == COIL_BLOCK_ATTRIBUTE ? "AttributeEnd" : "TransformEnd";
        return coil_fail(p->ctx, COIL_ERROR_INPUT, "%s:%d:%d: error: %s is never closed (no %s before the end of the file)",
                         b->path, b->line, b->col, begin, end);
    }
    return coil_state_finish_frames(&p->state);
}

const char *coil_parse_resolve_path(coil_parser *p, const char *name)
{
    if (name[0] == '/' || !p->dir || !p->dir[0]) return coil_arena_strdup(&p->work, name);
    size_t dl = strlen(p->dir), nl = strlen(name);
    char *r = coil_arena_alloc(&p->work, dl + nl + 2, 1);
    if (!r) return NULL;
    memcpy(r, p->dir, dl);
    size_t k = dl;
    if (p->dir[dl - 1] != '/') r[k++] = '/';
    memcpy(r + k, name, nl + 1);
    return r;
}
