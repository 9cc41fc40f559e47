/* Libraries opened on first use (util/dynlib.h, util/embree.h): a library
 * and its functions are found, and a missing library or function is an
 * error that names it rather than a crash. */
#include "test_common.h"

#include <string.h>

#include "util/dynlib.h"
#include "util/embree.h"

static void opens_a_library_and_calls_it(void **state)
{
    (void)state;
    double (*cosine)(double) = NULL;
    const char *const names[] = {"libcoil-test-no-such-library.so.1", "libm.so.6"};
    const coil_dynlib_symbol symbols[] = {{"cos", &cosine}};
    char err[256] = "";
    void *lib = coil_dynlib_open(names, 2, symbols, 1, err, sizeof err);
    assert_non_null(lib);
    assert_non_null(cosine);
    assert_near(cosine(0.0), 1.0, 0.0);
    coil_dynlib_close(lib);
}

static void a_missing_library_is_named(void **state)
{
    (void)state;
    double (*cosine)(double) = NULL;
    const char *const names[] = {"libcoil-test-no-such-library.so.1"};
    const coil_dynlib_symbol symbols[] = {{"cos", &cosine}};
    char err[256] = "";
    assert_null(coil_dynlib_open(names, 1, symbols, 1, err, sizeof err));
    assert_non_null(strstr(err, "cannot load libcoil-test-no-such-library.so.1"));
    assert_null(cosine);
}

static void a_missing_function_is_named(void **state)
{
    (void)state;
    double (*cosine)(double) = NULL, (*missing)(double) = NULL;
    const char *const names[] = {"libm.so.6"};
    const coil_dynlib_symbol symbols[] = {{"cos", &cosine}, {"coil_test_no_such_function", &missing}};
    char err[256] = "";
    assert_null(coil_dynlib_open(names, 1, symbols, 2, err, sizeof err));
    assert_non_null(strstr(err, "coil_test_no_such_function"));
}

/* Every function of the Embree table resolves, and the table works. */
static void embree_opens_whole(void **state)
{
    (void)state;
    coil_embree e;
    char err[256] = "";
    if (!coil_embree_open(&e, err, sizeof err)) fail_msg("%s", err);
    /* the pointers after the handle, read as bytes */
    const unsigned char *slots = (const unsigned char *)&e + offsetof(coil_embree, rtcNewDevice);
    for (size_t i = 0; i < (sizeof e - offsetof(coil_embree, rtcNewDevice)) / sizeof(void *); i++) {
        void *fn;
        memcpy(&fn, slots + i * sizeof fn, sizeof fn);
        assert_non_null(fn);
    }
    RTCDevice device = e.rtcNewDevice("threads=1,set_affinity=0,verbose=0");
    assert_non_null(device);
    RTCScene scene = e.rtcNewScene(device);
    e.rtcCommitScene(scene);
    e.rtcReleaseScene(scene);
    e.rtcReleaseDevice(device);
    coil_embree_close(&e);
    coil_embree_close(&e); /* twice is nothing */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(opens_a_library_and_calls_it),
        cmocka_unit_test(a_missing_library_is_named),
        cmocka_unit_test(a_missing_function_is_named),
        cmocka_unit_test(embree_opens_whole),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
